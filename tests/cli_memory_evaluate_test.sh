#!/usr/bin/env bash
# shoal explore / memory / evaluate from the command line: a memory is
# recorded, inspected, mirrored and exported; damaged memory files, bad
# courses and controllers that do not fit are refused with one line naming
# the problem, non-zero exit, and nothing written or replaced.
set -u
SHOAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/cli_lib.sh"

check() {  # check NAME COMMAND...: passes if the command succeeds
  local name=$1; shift
  if "$@" >"$T/out" 2>"$T/err"; then echo "ok   $name"; passes=$((passes+1));
  else echo "FAIL $name:"; cat "$T/out" "$T/err"; fails=$((fails+1)); fi
}

check "explore records a memory" "$SHOAL" explore --explorer purposeful --seconds 10 -o "$T/ex" --no-plot --csv
M=$T/ex/memory-purposeful.pb
check "the memory file is there" test -s "$M"
check "memory inspect" "$SHOAL" memory inspect "$M"
grep -q "500 sensor/action pairs" "$T/out" || { echo "FAIL inspect: pair count"; cat "$T/out"; fails=$((fails+1)); }
"$SHOAL" memory csv "$M" -o "$T/m.csv"
[ "$(($(wc -l <"$T/m.csv") - 1))" = 500 ] && cmp -s "$T/m.csv" "$T/ex/memory-purposeful.csv" \
  && { echo "ok   csv export: 500 rows, same as explore --csv"; passes=$((passes+1)); } \
  || { echo "FAIL csv export"; fails=$((fails+1)); }
check "memory mirror" "$SHOAL" memory mirror "$M" -o "$T/mirrored.pb"
check "memory merge" "$SHOAL" memory merge "$M" "$M" -o "$T/merged.pb"
grep -q "1000 sensor/action pairs" "$T/out" || { echo "FAIL merge: pair count"; cat "$T/out"; fails=$((fails+1)); }
"$SHOAL" memory csv "$T/merged.pb" | /usr/bin/python3 -c 'import csv,sys; t=[int(r["tick"]) for r in csv.DictReader(sys.stdin)]; gaps=[b-a for a,b in zip(t,t[1:]) if b-a!=1]; assert gaps==[2], gaps' \
  && { echo "ok   merged memory: one tick gap where they join"; passes=$((passes+1)); } || { echo "FAIL merge gap"; fails=$((fails+1)); }
/usr/bin/python3 - "$T/m.csv" "$T/mirrored.pb" "$SHOAL" <<'PY' && { echo "ok   mirrored memory: left and right counts swapped in"; passes=$((passes+1)); } || { echo "FAIL mirrored counts"; fails=$((fails+1)); }
import csv, subprocess, sys
rows = list(csv.DictReader(open(sys.argv[1])))
left = sum(r["action"] == "-1" for r in rows); right = sum(r["action"] == "1" for r in rows)
out = subprocess.run([sys.argv[3], "memory", "csv", sys.argv[2]], capture_output=True, text=True, check=True).stdout.splitlines()[1:]
acts = [l.split(",")[5] for l in out]
assert len(acts) == 1000, len(acts)
assert acts.count("-1") == left + right and acts.count("1") == left + right, (left, right, acts.count("-1"), acts.count("1"))
PY

# Damaged copies of the memory.
/usr/bin/python3 - "$M" "$T" <<'PY'
import struct, sys, zlib
src, out = sys.argv[1], sys.argv[2]
b = open(src, "rb").read()
open(out + "/truncated.pb", "wb").write(b[:len(b) - 100])
flip = bytearray(b); flip[len(b) // 2] ^= 0x20; open(out + "/flipped.pb", "wb").write(flip)
ver = bytearray(b); ver[8] = 9; open(out + "/version.pb", "wb").write(ver)
open(out + "/notmemory.pb", "wb").write(b"P5\n" + b"\0" * 100)
def varint(buf, i):
    v = s = 0
    while True:
        c = buf[i]; i += 1; v |= (c & 0x7f) << s; s += 7
        if c < 0x80: return v, i
def field(payload, number):
    i = 0
    while i < len(payload):
        tag, i = varint(payload, i); n, i = varint(payload, i)
        if tag >> 3 == number: return i
        i += n
    raise SystemExit("field %d not found" % number)
def rewrap(payload):
    return b[:12] + struct.pack("<QI", len(payload), zlib.crc32(bytes(payload)) & 0xffffffff) + bytes(payload)
p = bytearray(b[24:]); at = field(p, 2); p[at:at + 8] = struct.pack("<d", float("nan"))   # left[0]
open(out + "/nan.pb", "wb").write(rewrap(p))
p = bytearray(b[24:]); at = field(p, 5); p[at] = 4                                        # action[0] = 2
open(out + "/action.pb", "wb").write(rewrap(p))
PY
expect_error "truncated memory" "truncated.pb: truncated: header says" -- "$SHOAL" memory inspect "$T/truncated.pb"
expect_error "bad checksum" "flipped.pb: checksum mismatch" -- "$SHOAL" memory inspect "$T/flipped.pb"
expect_error "wrong version" "version.pb: format version 9: this build reads version 1" -- "$SHOAL" memory inspect "$T/version.pb"
expect_error "not a memory" "notmemory.pb: not a shoal memory file" -- "$SHOAL" memory inspect "$T/notmemory.pb"
expect_error "NaN value" "nan.pb: left\[0\] = nan: expected a finite number" -- "$SHOAL" memory inspect "$T/nan.pb"
expect_error "unknown action" "action.pb: action\[0\] = 2: expected -1 \(left\), 0 \(straight\) or 1 \(right\)" -- "$SHOAL" memory inspect "$T/action.pb"
cp "$T/mirrored.pb" "$T/keep.pb"
expect_error "mirror of a damaged memory" "flipped.pb: checksum" -- "$SHOAL" memory mirror "$T/flipped.pb" -o "$T/keep.pb"
cmp -s "$T/keep.pb" "$T/mirrored.pb" && { echo "ok   existing memory kept after a failed mirror"; passes=$((passes+1)); } \
  || { echo "FAIL a failed mirror replaced its output"; fails=$((fails+1)); }

# Courses and controllers.
printf 'name: "bow"\nwaypoint { x: 0 y: 0 }\nwaypoint { x: 10 y: 10 }\nwaypoint { x: 10 y: 0 }\nwaypoint { x: 0 y: 10 }\n' >"$T/bow.txtpb"
expect_error "self-crossing course" "bow.txtpb:2:.*crosses itself \(segment 0-1 crosses segment 2-3\)" -- "$SHOAL" evaluate --course "$T/bow.txtpb" --controller classic -o "$T/e1" --no-plot
printf 'name: "dup"\nwaypoint { x: 0 y: 0 }\nwaypoint { x: 0 y: 0 }\nwaypoint { x: 5 y: 0 }\n' >"$T/zero.txtpb"
expect_error "zero-length segment" "zero.txtpb:2:.*zero-length" -- "$SHOAL" evaluate --course "$T/zero.txtpb" --controller classic -o "$T/e2" --no-plot
expect_error "network that does not fit" "four_inputs.txt: network reads 4 inputs" -- "$SHOAL" evaluate --controller classic "network:$(dirname "$0")/data/four_inputs.txt" -o "$T/e3" --no-plot
expect_error "unknown controller" "controller 'braitenberg': expected classic, behavior" -- "$SHOAL" evaluate --controller braitenberg -o "$T/e4" --no-plot
expect_error "bad explorer pattern" "pattern step 'X1'" -- "$SHOAL" explore --explorer pattern --set 'explore { controller { explorer { pattern: "S1 X1" } } }' -o "$T/e5" --no-plot
for d in e1 e2 e3 e4 e5 e6; do
  if [ -e "$T/$d" ]; then echo "FAIL output left behind by a failed run: $d"; fails=$((fails+1)); fi
done

# Learning from the memory (no candidate network is ever tried on a robot).
check "learn reactive" "$SHOAL" learn --algorithm reactive "$M" -o "$T/reactive.pb" --quiet --generations 30
check "learn principle parts" "$SHOAL" learn --algorithm principle-parts "$M" -o "$T/parts.pb" --quiet --generations 30
check "learn sensor prediction" "$SHOAL" learn --algorithm sensor-prediction "$M" -o "$T/sp.pb" --training-set "$T/sp.csv" --quiet --generations 30
head -1 "$T/sp.csv" | grep -q "reward_left,reward_straight,reward_right" \
  && { echo "ok   sensor prediction's training set carries its rewards"; passes=$((passes+1)); } || { echo "FAIL sensor prediction csv"; fails=$((fails+1)); }
expect_error "codebook size 0" "codebook_size = 0: expected >= 1" -- "$SHOAL" learn --algorithm sensor-prediction "$M" -o "$T/l6.pb" --codebook-size 0 --quiet
check "learn cluster graph" "$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/graph.pb" --graph "$T/graph.json" --quiet --generations 30
/usr/bin/python3 -c 'import json,sys; g=json.load(open(sys.argv[1])); assert g["nodes"] and g["edges"] and g["goals"] and g["nodes"][g["goals"][0]]["to_goal"] == 0' "$T/graph.json" \
  && { echo "ok   the cluster graph is saved with nodes, edges and its goal"; passes=$((passes+1)); } || { echo "FAIL graph JSON"; fails=$((fails+1)); }
expect_error "goal cluster that does not exist" "goal cluster 99999 does not exist: the graph has [0-9]+ clusters" -- "$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/l5.pb" --goal-cluster 99999 --quiet
expect_error "negative floyd_max_clusters" "floyd_max_clusters = -2: expected >= 0" -- "$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/l9.pb" --floyd-max-clusters -2 --quiet
expect_error "goal cluster -5" "goal_cluster = -5: expected a cluster index >= 0 \(or -1" -- "$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/l10.pb" --goal-cluster -5 --quiet
"$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/bfs.txtpb" --floyd-max-clusters 0 --graph "$T/bfs.json" --quiet --generations 5 >/dev/null 2>&1
grep -q 'paths=breadth-first' "$T/bfs.txtpb" && /usr/bin/python3 -c 'import json,sys; g=json.load(open(sys.argv[1])); assert g["nodes"][g["goals"][0]]["to_goal"] == 0' "$T/bfs.json" \
  && { echo "ok   --floyd-max-clusters 0: breadth-first paths, recorded"; passes=$((passes+1)); } || { echo "FAIL breadth-first paths"; fails=$((fails+1)); }
expect_error "cluster graph stride 0" "stride = 0: expected >= 1" -- "$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/l8.pb" --stride 0 --quiet
"$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/dissw.txtpb" --one-action-windows --quiet --generations 5 >"$T/dissw.out" 2>&1
grep -q 'path_steps=0' "$T/dissw.txtpb" && grep -q 'path_steps=1' <("$SHOAL" learn --algorithm cluster-graph "$M" -o "$T/steps.txtpb" --quiet --generations 5 >/dev/null 2>&1; cat "$T/steps.txtpb") \
  && ! grep -q "path steps" "$T/dissw.out" \
  && { echo "ok   --one-action-windows (the dissertation's windows) is taken and recorded"; passes=$((passes+1)); } \
  || { echo "FAIL --one-action-windows not recorded"; fails=$((fails+1)); }
# The ambiguity table from scratch, one memory: it runs and its row adds up
# (symmetric passes and resolved runs of 1 memory at each speed), and the
# learn flags reach the learner.
"$SHOAL" study --part ambiguity --ambiguity-seeds 1-1 --learners cluster-graph -o "$T/at" >"$T/at.out" 2>&1
grep -qE '^cluster-graph +[01] / [01] +[01] / [01] +[01] / 1 +[0-9.]+ deg$' "$T/at.out" \
  && { echo "ok   study --part ambiguity gives a row per learner"; passes=$((passes+1)); } || { echo "FAIL study --part ambiguity:"; cat "$T/at.out"; fails=$((fails+1)); }
# Robustness: each follower on every course and condition; the grid in the report, the plots beside it.
"$SHOAL" study --part robustness --memories 2 --learners "classic logic,reactive" --conditions "noise 2%,left gain 0.6" \
  --courses two_lap,zigzag_gentle --aside -o "$T/rob" >"$T/rob.out" 2>&1
/usr/bin/python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))["robustness"]
assert r["courses"] == ["two_lap", "zigzag_gentle", "aside_hairpins", "aside_pentagon"], r["courses"]
assert r["aside"] == [False, False, True, True], r["aside"]
assert [l["learner"] for l in r["learners"]] == ["classic logic", "reactive"]
for l in r["learners"]:
    assert [c["condition"] for c in l["conditions"]] == ["noise 2%", "left gain 0.6"]
    for c in l["conditions"]:
        for cell in c["courses"]:
            assert cell["followers"] == 2 and 0 <= cell["held"] <= 2, cell
' "$T/rob/study.json" && grep -q "^the worst course per learner x condition" "$T/rob.out" \
  && [ -s "$T/rob/robustness_courses.png" ] && [ -s "$T/rob/robustness_conditions.png" ] \
  && { echo "ok   study --part robustness: 2 learners x 2 conditions x 4 courses, 2 followers each, and its heat maps"; passes=$((passes+1)); } \
  || { echo "FAIL study --part robustness:"; cat "$T/rob.out"; fails=$((fails+1)); }
expect_error "study robustness: an unknown condition" "--conditions 'noise 3%': expected 'noise 2%'" -- "$SHOAL" study --part robustness --conditions "noise 3%" -o "$T/rob2"
expect_error "study robustness: a course that is not there" "--courses no_such_course: .*no_such_course" -- "$SHOAL" study --part robustness --courses no_such_course -o "$T/rob3"
expect_error "study robustness: flags of its own only" "--memories: not used by --part table" -- "$SHOAL" study --part table --memories 3 -o "$T/rob4"
"$SHOAL" study --help | grep -q "one-action-windows" \
  && { echo "ok   study --help offers the learn flags"; passes=$((passes+1)); } || { echo "FAIL study --help"; fails=$((fails+1)); }
expect_error "study ambiguity seeds backwards" "--ambiguity-seeds 3-1: expected A-B with A <= B" -- "$SHOAL" study --part ambiguity --ambiguity-seeds 3-1
expect_error "study ambiguity bad learner flag" "rbf_threshold = 0.0*: expected" -- "$SHOAL" study --part ambiguity --ambiguity-seeds 1-1 --learners cluster-graph --rbf-threshold 0
check "a learned network is a controller" "$SHOAL" evaluate --controller "network:$T/parts.pb" --seeds 1 -o "$T/evl" --no-plot
expect_error "threshold out of range" "threshold = 1.50*: expected 0 < threshold < 1" -- "$SHOAL" learn --algorithm reactive "$M" -o "$T/l1.pb" --threshold 1.5 --quiet
"$SHOAL" explore --explorer purposeful --seconds 0.1 -o "$T/tiny" --no-plot >/dev/null 2>&1
expect_error "memory shorter than a run" "principle parts needs at least 16" -- "$SHOAL" learn --algorithm principle-parts "$T/tiny/memory-purposeful.pb" -o "$T/l2.pb" --quiet
# The dissertation's choices stay one flag away: reactive's count of all examples,
# principle parts' one-action dropping runs; both are recorded in the network.
"$SHOAL" learn --algorithm reactive "$M" -o "$T/share.txtpb" --fitness share --quiet --generations 5 >/dev/null 2>&1
"$SHOAL" learn --algorithm principle-parts "$M" -o "$T/one.txtpb" --one-action-dropping --quiet --generations 5 >/dev/null 2>&1
"$SHOAL" learn --algorithm principle-parts "$M" -o "$T/any.txtpb" --quiet --generations 5 >/dev/null 2>&1
grep -q 'fitness=share' "$T/share.txtpb" && grep -q 'share of examples right' "$T/share.txtpb" \
  && grep -q 'dropping_any_action=0' "$T/one.txtpb" && grep -q 'dropping_any_action=1' "$T/any.txtpb" && grep -q 'fitness=per-class' "$T/any.txtpb" \
  && { echo "ok   --fitness share and --one-action-dropping are taken and recorded"; passes=$((passes+1)); } \
  || { echo "FAIL flags for the dissertation's choices not recorded"; fails=$((fails+1)); }
expect_error "a fitness sensor prediction cannot take" "--fitness share: sensor prediction's fitness is the predicted energy gain" -- "$SHOAL" learn --algorithm sensor-prediction "$M" -o "$T/l7.pb" --fitness share --quiet
expect_error "dissertation's text format cannot hold the transform" "expected a .pb or .txtpb file .*cannot record the input transform" -- "$SHOAL" learn --algorithm reactive "$M" -o "$T/l3.txt" --quiet
"$SHOAL" explore --explorer pattern --seconds 20 -o "$T/pat" --no-plot >/dev/null 2>&1
"$SHOAL" learn --algorithm principle-parts "$T/pat/memory-pattern.pb" -o "$T/l4.pb" --no-mirror --quiet --generations 5 >/dev/null 2>"$T/warn"
grep -q "warning: memory has no right turns: enable mirroring or explore longer" "$T/warn" \
  && { echo "ok   a memory without right turns is flagged"; passes=$((passes+1)); } || { echo "FAIL no warning:"; cat "$T/warn"; fails=$((fails+1)); }
for f in l1.pb l2.pb l3.txt l5.pb l6.pb l7.pb l8.pb l9.pb l10.pb; do
  if [ -e "$T/$f" ]; then echo "FAIL network written by a failed learn: $f"; fails=$((fails+1)); fi
done

# Onboard estimation: a teacher's samples, then a network that names the sector.
check "explore --teach" "$SHOAL" explore --teach --positions 20 -o "$T/teach"
grep -q "20 places in each sector" "$T/out" || { echo "FAIL teach summary"; cat "$T/out"; fails=$((fails+1)); }
check "learn onboard estimation" "$SHOAL" learn --algorithm onboard-estimation "$T/teach/memory-teach.pb" -o "$T/onboard.pb" --quiet
grep -q "samples labelled source left 100, front 100, right 100" "$T/out" || { echo "FAIL onboard counts"; cat "$T/out"; fails=$((fails+1)); }
"$SHOAL" learn --algorithm onboard-estimation "$M" -o "$T/onboard2.pb" --quiet --generations 2 >/dev/null 2>"$T/warn"
grep -q "not by a teacher (shoal explore --teach)" "$T/warn" \
  && { echo "ok   a memory that is not a teacher's is flagged"; passes=$((passes+1)); } || { echo "FAIL no teacher warning"; cat "$T/warn"; fails=$((fails+1)); }
expect_error "front sector too wide" "front_deg = 95.0*: expected 0 < front_deg < 90" -- "$SHOAL" explore --teach --front-deg 95 -o "$T/teach2"
[ -e "$T/teach2/memory-teach.pb" ] && { echo "FAIL teach wrote a memory on bad input"; fails=$((fails+1)); }

# Assumption 3 of the dissertation: a memory lacking right turns. With mirroring the
# learners still turn right and hold the course; without it they lose the
# leader, and learn warns. (Sensor prediction is checked below for the
# warning only: from these noise-free memories its mirrored networks do not
# hold either — common/learn/README.md, "Incomplete memories".)
"$SHOAL" explore --explorer purposeful --seconds 100 -o "$T/full" --no-plot >/dev/null 2>&1
check "memory drop right" "$SHOAL" memory drop "$T/full/memory-purposeful.pb" --action right -o "$T/noright.pb"
grep -q "right 0 (0.0 %)" "$T/out" || { echo "FAIL drop: right turns left in"; cat "$T/out"; fails=$((fails+1)); }
for alg in principle-parts cluster-graph; do
  for mode in mirror no-mirror; do
    flag=""; [ "$mode" = no-mirror ] && flag="--no-mirror"
    "$SHOAL" learn --algorithm "$alg" "$T/noright.pb" -o "$T/nr-$alg-$mode.pb" --quiet $flag >/dev/null 2>"$T/warn"
    warned=0
    if [ "$mode" = mirror ]; then grep -q "memory has no" "$T/warn" && warned=1
    else grep -q "memory has no right turns: enable mirroring or explore longer" "$T/warn" && warned=1; fi
    "$SHOAL" evaluate --controller "network:$T/nr-$alg-$mode.pb" --seeds 3 -o "$T/ev-nr" --no-plot --json >"$T/nr.json" 2>/dev/null
    /usr/bin/python3 - "$T/nr.json" "$mode" "$warned" <<'PY' && { echo "ok   $alg, memory without right turns, $mode: as the dissertation says"; passes=$((passes+1)); } || { echo "FAIL $alg $mode without right turns"; fails=$((fails+1)); }
import json, sys
m = json.load(open(sys.argv[1]))["runs"][0]["median"]
mode, warned = sys.argv[2], sys.argv[3] == "1"
if mode == "mirror":
    assert not warned and m["lost_leader_events_total"] == 0 and m["mean_distance_m"] < 3, (warned, m)
else:
    assert warned and (m["lost_leader_events_total"] > 0 or m["mean_distance_m"] > 10), (warned, m)
PY
  done
done

# A memory lacking right turns whole (a robot that never turns right, not
# holes cut in a memory): sensor prediction with mirroring holds the course.
"$SHOAL" explore --explorer purposeful --seed 1 --set 'explore { controller { explorer { no_right_turns: true } } }' -o "$T/whole" --no-plot >/dev/null 2>&1
"$SHOAL" memory inspect "$T/whole/memory-purposeful.pb" | grep -q "with --set 'explore { controller { explorer { no_right_turns: true } } }'" \
  && { echo "ok   the memory's header names its --set overrides"; passes=$((passes+1)); } || { echo "FAIL header without --set"; fails=$((fails+1)); }
# Principle parts without mirroring, from that memory, never re-aligns after a
# turn: the table says "-" (not 0.00, "at once") and the JSON null.
"$SHOAL" learn --algorithm principle-parts "$T/whole/memory-purposeful.pb" -o "$T/whole-pp.pb" --no-mirror --quiet >/dev/null 2>&1
"$SHOAL" evaluate --controller "network:$T/whole-pp.pb" --seeds 3 -o "$T/ev-pp" --no-plot >"$T/pp.out" 2>&1
grep -qE '^network:whole-pp.pb +3 +3 .* - +[0-9]+ +[0-9]+$' "$T/pp.out" && grep -q "lost leader" "$T/pp.out" \
  && /usr/bin/python3 -c 'import json,sys; assert json.load(open(sys.argv[1]))["runs"][0]["median"]["mean_realign_s"] is None' "$T/ev-pp/evaluate.json" \
  && { echo "ok   no turn re-aligned: '-' in the table, null in the JSON"; passes=$((passes+1)); } || { echo "FAIL re-align column:"; cat "$T/pp.out"; fails=$((fails+1)); }
"$SHOAL" learn --algorithm sensor-prediction "$T/whole/memory-purposeful.pb" -o "$T/whole-sp.pb" --quiet >/dev/null 2>&1
"$SHOAL" evaluate --controller "network:$T/whole-sp.pb" --seeds 3 -o "$T/ev-whole" --no-plot --json >"$T/whole.json" 2>/dev/null
/usr/bin/python3 -c 'import json,sys; m=json.load(open(sys.argv[1]))["runs"][0]["median"]; assert m["lost_leader_events_total"] == 0 and m["mean_distance_m"] < 3, m' "$T/whole.json" \
  && grep -q "right 0 (0.0 %)" <("$SHOAL" memory inspect "$T/whole/memory-purposeful.pb") \
  && { echo "ok   sensor prediction, memory recorded without right turns, mirror: holds"; passes=$((passes+1)); } \
  || { echo "FAIL sensor prediction on a whole memory without right turns"; fails=$((fails+1)); }

# Sensor prediction's codebook names right turns as best in some situations
# even when the memory never took one, so the memory itself is what is checked.
sp_ok=1
"$SHOAL" learn --algorithm sensor-prediction "$T/noright.pb" -o "$T/nr-sp.pb" --quiet --no-mirror >/dev/null 2>"$T/warn" || sp_ok=0
"$SHOAL" learn --algorithm sensor-prediction "$T/full/memory-purposeful.pb" -o "$T/full-sp.pb" --quiet --no-mirror >/dev/null 2>"$T/warn-full" || sp_ok=0
[ "$sp_ok" = 1 ] && grep -q "memory has no right turns: enable mirroring or explore longer" "$T/warn" && ! grep -q "memory has no" "$T/warn-full" \
  && { echo "ok   sensor prediction warns of a memory without right turns, and only then"; passes=$((passes+1)); } \
  || { echo "FAIL sensor prediction's warning:"; cat "$T/warn" "$T/warn-full"; fails=$((fails+1)); }

# Q-learning online, its table as a controller; the sample-efficiency study.
check "qlearn" "$SHOAL" qlearn --seconds 20 -o "$T/q.txt"
check "a Q table is a controller" "$SHOAL" evaluate --controller "qtable:$T/q.txt" --seeds 1 -o "$T/evq" --no-plot
head -c 60 "$T/q.txt" >"$T/qcut.txt"
expect_error "truncated Q table" "qcut.txt:[0-9]+: " -- "$SHOAL" evaluate --controller "qtable:$T/qcut.txt" -o "$T/e6" --no-plot
check "study" "$SHOAL" study --budgets 5 --q-budgets 20 --ga-generations 1 --seeds 1 -o "$T/study"
/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); names=[l["learner"] for l in d["learners"]]; assert len(names)==6 and "q-learning" in names and "sensor-prediction" in names, names' "$T/study/study.json" \
  && { echo "ok   study report: six learners"; passes=$((passes+1)); } || { echo "FAIL study report"; fails=$((fails+1)); }

# A two-lap comparison that works.
check "evaluate two controllers" "$SHOAL" evaluate --compare classic behavior --seeds 2 -o "$T/ev" --no-plot
/usr/bin/python3 - "$T/ev/evaluate.json" <<'PY' && { echo "ok   evaluate report: 2 runs x 2 seeds, 8 turns each"; passes=$((passes+1)); } || { echo "FAIL evaluate report"; fails=$((fails+1)); }
import json, sys
d = json.load(open(sys.argv[1]))
assert [r["controller"] for r in d["runs"]] == ["classic", "behavior"]
for r in d["runs"]:
    assert len(r["per_seed"]) == 2 and all(s["completed"] and len(s["turns"]) == 8 for s in r["per_seed"]), r["controller"]
PY
check "ambiguity test" "$SHOAL" evaluate --ambiguity --compare classic behavior -o "$T/amb"

echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
