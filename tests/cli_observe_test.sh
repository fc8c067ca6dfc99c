#!/usr/bin/env bash
# shoal observe from the command line: an observer rides along the two-lap
# test and reports; each study runs and writes its report, and holds its own
# headline (a surprise first more often than the goal rule at the same false
# alarms; an escape the greedy follower never finds); bad input is one line,
# exit 2, nothing written.
set -u
SHOAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/cli_lib.sh"
ok() { echo "ok   $1"; passes=$((passes+1)); }
bad() { echo "FAIL $1"; cat "$T/out" "$T/err" 2>/dev/null; fails=$((fails+1)); }

"$SHOAL" explore --seed 1 --seconds 100 -o "$T/ex" --no-plot > /dev/null 2>&1 || bad "explore"
M=$T/ex/memory-purposeful.pb
if "$SHOAL" observe "$M" --no-plot -o "$T/run" > "$T/out" 2> "$T/err"; then
  grep -q "clusters of 2 pairs" "$T/out" && grep -q "located: " "$T/out" && ok "observe a two-lap run" || bad "observe output"
  /usr/bin/python3 - "$T/run/observe.json" <<'PY' && ok "observe report: series, graph and counts agree" || bad "observe report"
import json, sys
d = json.load(open(sys.argv[1]))
s, g, c = d["series"], d["graph"], d["counts"]
assert len(s["time_s"]) == len(s["surprise_rate"]) == len(s["progress"]) > 100
assert d["two_lap"]["completed"] and d["two_lap"]["lost_leader_events"] == 0
assert sum(n["visits"] for n in g["nodes"]) == c["ticks"] - c["unknown"] - 1  # the first tick is no whole situation
assert sum(1 for n in g["nodes"] if n["goal"]) == 1
PY
else bad "observe a two-lap run"; fi

if "$SHOAL" observe --study detection --seeds 3 --calibration-seeds 5 -o "$T/det" > "$T/out" 2> "$T/err"; then
  /usr/bin/python3 - "$T/det/detection.json" <<'PY' && ok "detection: both rules within the calibrated alarms; surprise first more often" || bad "detection report"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["calibration"]["goal_alarms"] <= d["calibration"]["allowed_alarms"] == 0
assert d["calibration"]["surprise_alarms"] <= 0
assert len(d["runs"]) == 3 and d["surprise_first"] > d["goal_first"], (d["surprise_first"], d["goal_first"])
PY
else bad "detection study"; fi

if "$SHOAL" observe --study traps --seeds 3 -o "$T/traps" > "$T/out" 2> "$T/err"; then
  /usr/bin/python3 - "$T/traps/traps.json" <<'PY' && ok "traps: the observer escapes where classic logic alone does not" || bad "traps report"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["greedy_escaped"] == 0 and d["observer_escaped"] >= 2, (d["greedy_escaped"], d["observer_escaped"])
PY
else bad "traps study"; fi

if "$SHOAL" observe --study postulates --seeds 4 -o "$T/post" > "$T/out" 2> "$T/err"; then
  /usr/bin/python3 - "$T/post/postulates.json" <<'PY' && ok "postulates: six rows, mirrors give a memory without right turns some held runs" || bad "postulates report"
import json, sys
d = json.load(open(sys.argv[1]))
rows = {(r["memory"], r["postulates"]): r for r in d["rows"]}
assert len(rows) == 6
assert rows[("no right turns", False)]["held"] == 0 and rows[("no right turns", True)]["held"] >= 1
PY
else bad "postulates study"; fi

expect_error "no memory" "give a MEMORY file" -- "$SHOAL" observe -o "$T/e1"
expect_error "missing memory file" "nope.pb: cannot open" -- "$SHOAL" observe "$T/nope.pb" -o "$T/e2"
"$SHOAL" explore --seed 1 --seconds 0.06 -o "$T/tiny" --no-plot > /dev/null 2>&1
expect_error "a memory too short" "memory-purposeful.pb: memory has 3 pairs; the cluster graph needs at least two situations of 2" \
  -- "$SHOAL" observe "$T/tiny/memory-purposeful.pb" -o "$T/e3"
expect_error "a threshold out of range" "^shoal: --threshold 2: expected 0 < rate < 1" -- "$SHOAL" observe "$M" --threshold 2 -o "$T/e4"
expect_error "an unknown study" "--study bogus: expected detection, traps, wall or postulates" -- "$SHOAL" observe --study bogus -o "$T/e5"
expect_error "detection takes no memory" "takes no MEMORY" -- "$SHOAL" observe "$M" --study detection -o "$T/e6"
for d in e1 e2 e3 e4 e5 e6; do [ -e "$T/$d" ] && { echo "FAIL $d: a report was written"; fails=$((fails+1)); }; done

echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
