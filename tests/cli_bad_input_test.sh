#!/usr/bin/env bash
# Bad input to the shoal tool: each case must exit non-zero with one line on
# stderr naming the file, line and field (or value) and what was expected, and
# must leave no output file behind (nor replace one that was there).
set -u
SHOAL=$1
T=$(mktemp -d)
echo "learn { reactive { threshold: 1.5 } }" > "$T/bad-learn.txtpb"
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/cli_lib.sh"

printf 'train {\n  ga {\n    populaton: 30\n  }\n}\n' >"$T/typo.txtpb"
expect_error "misspelled field" "typo.txtpb:3:.*populaton" -- "$SHOAL" train-sim --config "$T/typo.txtpb" -o "$T/o1" --no-plot
printf 'train {\n  ga { population: 1 }\n}\n' >"$T/pop.txtpb"
expect_error "population < 2 in file" "pop.txtpb:2:.*population = 1: expected >= 2" -- "$SHOAL" train-sim --config "$T/pop.txtpb" -o "$T/o2" --no-plot
expect_error "population < 2 on the command line" "command line.*population = 1" -- "$SHOAL" train-sim --population 1 -o "$T/o3" --no-plot
printf 'train {\n  ga {\n    elite_fraction: 1.2\n  }\n}\n' >"$T/elite.txtpb"
expect_error "elite fraction outside (0, 1)" "elite.txtpb:3:.*elite_fraction" -- "$SHOAL" train-sim --config "$T/elite.txtpb" -o "$T/o4" --no-plot
printf 'train {\n  sibling_pair: true\n  contact_penalty_m: -1\n}\n' >"$T/pen.txtpb"
expect_error "negative contact penalty" "pen.txtpb:3:.*contact_penalty_m: expected >= 0" -- "$SHOAL" train-sim --config "$T/pen.txtpb" -o "$T/o4b" --no-plot
printf 'train {\n  contact_penalty_m: 1\n}\n' >"$T/nopair.txtpb"
expect_error "contact penalty without the sibling-pair test" "nopair.txtpb:2:.*contact_penalty_m is used only by the sibling-pair test" -- "$SHOAL" train-sim --config "$T/nopair.txtpb" -o "$T/o4g" --no-plot
printf 'train {\n  keep_distance_m: -1\n}\n' >"$T/keep.txtpb"
expect_error "negative keep distance" "keep.txtpb:2:.*keep_distance_m = -1: expected >= 0" -- "$SHOAL" train-sim --config "$T/keep.txtpb" -o "$T/o4k" --no-plot
printf 'train {\n  too_close_weight: 2\n}\n' >"$T/weight.txtpb"
expect_error "a too-close weight without a keep distance" "weight.txtpb:2:.*too_close_weight is used only with keep_distance_m > 0" -- "$SHOAL" train-sim --config "$T/weight.txtpb" -o "$T/o4w" --no-plot
printf 'train {\n  sibling_pair: true\n  keep_distance_m: 1.2\n}\n' >"$T/keeppair.txtpb"
expect_error "a keep distance with the sibling-pair test" "keeppair.txtpb:.*keep_distance_m: only for the follow task of one follower" -- "$SHOAL" train-sim --config "$T/keeppair.txtpb" -o "$T/o4p" --no-plot
printf 'train {\n  choose_in_formation: true\n}\n' >"$T/choose.txtpb"
expect_error "choose_in_formation without a formation" "choose.txtpb:2:.*no formation section" -- "$SHOAL" train-sim --config "$T/choose.txtpb" -o "$T/o4c" --no-plot
printf 'formation {\n  kind: TREE\n  repel { bearing_gain: 0 }\n}\n' >"$T/repel.txtpb"
expect_error "tree repulsion without a bearing gain" "repel.txtpb:3:.*bearing_gain > 0" -- "$SHOAL" formation --config "$T/repel.txtpb" --controller classic -o "$T/o4d" --no-plot
printf 'formation {\n  classic { turn_fraction: 0 }\n}\n' >"$T/turn.txtpb"
expect_error "classic logic that cannot turn" "turn.txtpb:2:.*turn_fraction: expected \\(0, 1\\]" -- "$SHOAL" formation --config "$T/turn.txtpb" --controller classic -o "$T/o4e" --no-plot
printf 'formation {\n  kind: TREE\n  repel {\n    yield_tie: 2\n  }\n}\n' >"$T/tie.txtpb"
expect_error "tree yield tie outside (0, 1]" "tie.txtpb:4:.*yield_tie = 2.*expected 0 < yield_tie <= 1" -- "$SHOAL" formation --config "$T/tie.txtpb" --controller classic -o "$T/o4f" --no-plot
printf 'explore {\n  source: PASSING\n  passing { max_speed_mps: 5 }\n}\n' >"$T/pass.txtpb"
expect_error "passing source faster than a robot" "pass.txtpb:3:.*max_speed_mps = 5.*expected <= top_speed_mps" -- "$SHOAL" explore --scenario "$T/pass.txtpb" -o "$T/o4h" --no-plot
printf 'explore {\n  controller {\n    explorer {\n      purposeful_turn_fraction: 1.5\n    }\n  }\n}\n' >"$T/ptf.txtpb"
expect_error "purposeful explorer turning past its body" "ptf.txtpb:4:.*purposeful_turn_fraction = 1.5.*expected \\(0, 1\\]" -- "$SHOAL" explore --scenario "$T/ptf.txtpb" -o "$T/o4p" --no-plot
printf 'ambiguity {\n  warm_up_s: 9\n}\n' >"$T/warm.txtpb"
expect_error "ambiguity warm-up into the last metre" "warm.txtpb:2:.*warm_up_s = 9.*expected <= 4.43" -- "$SHOAL" evaluate --ambiguity --scenario "$T/warm.txtpb" --controller classic -o "$T/o4i"
printf 'formation {\n  sim { sensor_offset_m: 9 }\n}\n' >"$T/offset.txtpb"
expect_error "sensor offset outside 0.25-5 m" "offset.txtpb:2:.*sensor_offset_m.*0.25..5" -- "$SHOAL" formation --config "$T/offset.txtpb" --controller classic -o "$T/o5" --no-plot
expect_error "band plan too full" "5 robots do not fit in 300-4000 Hz.*: 4 fit" -- "$SHOAL" bands --robots 5
expect_error "band on a 2nd harmonic" "band 1 \\(700-900 Hz\\) is on the 2nd harmonic of band 0 \\(600-1000 Hz\\)" -- "$SHOAL" bands --check 300-500 700-900
"$SHOAL" bands --json | /usr/bin/python3 -c 'import json,sys; b=[(x["lo_hz"],x["hi_hz"]) for x in json.load(sys.stdin)]; assert b==[(300,500),(1200,1400),(1600,1800),(2000,2200)], b' \
  && { echo "ok   shoal bands: Table 4.3"; passes=$((passes+1)); } || { echo "FAIL shoal bands table 4.3"; fails=$((fails+1)); }
printf 'formation {\n  robots: 5\n  acoustics { chirp_s: 0.1 }\n}\n' >"$T/bands.txtpb"
expect_error "more robots than bands" "bands.txtpb: 5 robots do not fit in 300-4000 Hz.*: 4 fit" -- "$SHOAL" formation --config "$T/bands.txtpb" --controller classic -o "$T/o5b" --no-plot
printf 'formation {\n  robots: 3\n  acoustics { sample_rate_hz: 2400 }\n}\n' >"$T/nyq.txtpb"
expect_error "band above Nyquist" "nyq.txtpb: chirp band ends at 1400.* Hz: above the Nyquist frequency 1200.* Hz" -- "$SHOAL" formation --config "$T/nyq.txtpb" --controller classic -o "$T/o5c" --no-plot
printf 'formation {\n  robots: 5\n  minutes: -3\n}\n' >"$T/neg.txtpb"
expect_error "negative time" "neg.txtpb:3:.*minutes" -- "$SHOAL" formation --config "$T/neg.txtpb" --controller classic -o "$T/o6" --no-plot
printf 'name: "short"\nwaypoint { x: 0 y: 0 }\n' >"$T/one.txtpb"
expect_error "course with one waypoint" "one.txtpb:2:.*at least 2" -- "$SHOAL" formation --course "$T/one.txtpb" --controller classic -o "$T/o7" --no-plot
printf 'name: "dup"\nwaypoint { x: 0 y: 0 }\nwaypoint { x: 0 y: 0 }\nwaypoint { x: 5 y: 0 }\n' >"$T/zero.txtpb"
expect_error "course with a zero-length segment" "zero.txtpb:2:.*zero-length" -- "$SHOAL" formation --course "$T/zero.txtpb" --controller classic -o "$T/o7b" --no-plot

# Networks: grow a tiny one to damage.
"$SHOAL" train-sim --generations 2 --population 4 -o "$T/net" --no-plot >/dev/null 2>&1 || { echo "FAIL setup: train-sim"; exit 1; }
head -n 17 "$T/net/network.txt" >"$T/truncated.txt"
expect_error "truncated network file" "truncated.txt:17: file ends early" -- "$SHOAL" formation --network "$T/truncated.txt" --minutes 1 -o "$T/o8" --no-plot
sed 's/^\(-\?[0-9.]*\) /\1x /' "$T/net/network.txt" | sed -n '1,40p' >"$T/malformed.txt"
expect_error "malformed network file" "malformed.txt:13:.*not a finite number" -- "$SHOAL" formation --network "$T/malformed.txt" --minutes 1 -o "$T/o9" --no-plot
head -c 40 "$T/net/network.pb" >"$T/cut.pb"
expect_error "truncated binary network" "cut.pb: .*truncated" -- "$SHOAL" formation --network "$T/cut.pb" --minutes 1 -o "$T/o10" --no-plot
BIN=$(dirname "$SHOAL")
expect_error "robot claim range upside down" "claim range '5-2': the first id is above the last" -- "$BIN/shoal-robot" --claim 5-2
expect_error "robot claim range with the leader" "claim range '0-3': robot 0 is the leader" -- "$BIN/shoal-robot" --claim 0-3
expect_error "robot claim and a fixed id" "--id excludes --claim" -- "$BIN/shoal-robot" --claim 1-3 --id 2
expect_error "service scenario override that does not parse" "command line:1:.*Expected integer, got: x" -- "$BIN/shoal-world" --set 'formation { robots: x }'
expect_error "network input count does not match the ears" "four_inputs.txt: network reads 4 inputs.*gives 2 .*or 3" -- "$SHOAL" formation --network "$(dirname "$0")/data/four_inputs.txt" --minutes 1 -o "$T/o11" --no-plot
# A flag given an out-of-range value is refused, never taken for "not given"
# (each once fell back to the scenario's value), and the parser's own errors
# are one shoal: line with exit 2 like every other.
expect_error "explore --seconds 0" "seconds = 0.0*: expected 0 < seconds <= 3600" -- "$SHOAL" explore --seconds 0 -o "$T/o13" --no-plot
expect_error "explore --seconds nan" "seconds = nan: expected" -- "$SHOAL" explore --seconds nan -o "$T/o14" --no-plot
expect_error "explore --seconds 3601" "seconds = 3601.0*: expected 0 < seconds <= 3600" -- "$SHOAL" explore --seconds 3601 -o "$T/o23" --no-plot
expect_error "evaluate --ambiguity --seeds" "--seeds: not used by --ambiguity" -- "$SHOAL" evaluate --ambiguity --controller classic --seeds 3 -o "$T/o24" --no-plot
expect_error "train-sim --threads -1" "--threads -1: expected >= 0" -- "$SHOAL" train-sim --threads -1 -o "$T/o25" --no-plot
expect_error "study: another part's flag" "--budgets: not used by --part table" -- "$SHOAL" study --part table --budgets 5 -o "$T/o26"
expect_error "study model: a bad ear gain" "left_gain = 0.000000: expected 0 < gain <= 10" -- "$SHOAL" study --part model --ears 0,1 -o "$T/o31"
expect_error "study model: no matched ears among the candidates" "candidate_gains: expected 1 among them" -- "$SHOAL" study --part model --candidate-gains 0.5,0.7 -o "$T/o32"
expect_error "study model: flags of its own only" "--ears: not used by --part table" -- "$SHOAL" study --part table --ears 0.5,1 -o "$T/o33"
expect_error "study: a learner flag outside ambiguity" "--rbf-threshold: not used by --part efficiency" -- "$SHOAL" study --part efficiency --rbf-threshold 0.8 -o "$T/o27"
expect_error "learn: a bad learn { } in the scenario" "bad-learn.txtpb:1:.*threshold = 1.5" -- "$SHOAL" learn --algorithm reactive "$T/none.pb" -o "$T/o28.pb" --scenario "$T/bad-learn.txtpb"
expect_error "explore --seed -3" "--seed -3: expected >= 0" -- "$SHOAL" explore --seed -3 -o "$T/o15" --no-plot
expect_error "evaluate --noise -0.5" "sensor_noise = -0.50*: expected 0 <= noise < 1" -- "$SHOAL" evaluate --controller classic --noise -0.5 -o "$T/o16" --no-plot
expect_error "evaluate --seeds 0" "seeds = 0: expected >= 1" -- "$SHOAL" evaluate --controller classic --seeds 0 -o "$T/o17" --no-plot
expect_error "formation --robots 0" "robots = 0: expected >= 2" -- "$SHOAL" formation --robots 0 --controller classic -o "$T/o18" --no-plot
expect_error "formation --minutes -1" "minutes = -1.0*: expected > 0" -- "$SHOAL" formation --minutes -1 --controller classic -o "$T/o19" --no-plot
expect_error "launch --domain -1" "--domain -1: expected a DDS domain id >= 0" -- "$SHOAL" launch --domain -1 -o "$T/o20"
expect_error "learn --balance 1.5" "--balance 1.5: expected 0 to 1" -- "$SHOAL" learn --algorithm reactive "$T/none.pb" -o "$T/o28b.pb" --balance 1.5
expect_error "learn --restarts 0" "--restarts 0: expected 1 to 64" -- "$SHOAL" learn --algorithm reactive "$T/none.pb" -o "$T/o28c.pb" --restarts 0
expect_error "a choice not offered" "^shoal: --algorithm: cluster-grap not in" -- "$SHOAL" learn --algorithm cluster-grap "$T/none.pb" -o "$T/o21.pb"
"$SHOAL" learn --algorithm cluster-grap "$T/none.pb" -o "$T/o21.pb" >/dev/null 2>&1
[ $? -eq 2 ] && { echo "ok   parser errors exit 2"; passes=$((passes+1)); } || { echo "FAIL parser error exit code"; fails=$((fails+1)); }
expect_error "study ambiguity learner" "learner 'cluster-grap': expected onboard-estimation, reactive" -- "$SHOAL" study --part ambiguity --learners cluster-grap -o "$T/o22"

# Nothing half-written: failed runs created no report folders...
for d in o1 o2 o3 o4 o5 o6 o7 o7b o8 o9 o10 o11 o13 o14 o15 o16 o17 o18 o19 o20 o21.pb o22 o23 o24 o25 o26 o27 o28.pb o31 o32 o33; do
  if [ -e "$T/$d" ]; then echo "FAIL output left behind by a failed run: $d"; fails=$((fails+1)); fi
done
# ...and a failing run does not replace an existing network.
cp "$T/net/network.pb" "$T/keep.pb"
"$SHOAL" train-sim --config "$T/pop.txtpb" --network-out "$T/keep.pb" -o "$T/o12" --no-plot >/dev/null 2>&1
if cmp -s "$T/keep.pb" "$T/net/network.pb"; then echo "ok   existing network kept after a failed run"; passes=$((passes+1));
else echo "FAIL existing network changed by a failed run"; fails=$((fails+1)); fi

echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
