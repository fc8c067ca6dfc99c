#!/usr/bin/env bash
# tools/tables: a README's generated block is refreshed from its report, and
# a missing or wrong report is a one-line error that names it.
set -uo pipefail
TABLES="$(dirname "$0")/../tools/tables"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0 passes=0
ok() { echo "ok   $1"; passes=$((passes+1)); }
bad() { echo "FAIL $1"; fails=$((fails+1)); }
cat > "$T/study.json" <<'J'
{"table_7_1": [{"learner": "classic logic", "learning": "none", "human_in_loop": "designer", "physical_repetition": "no",
  "robot_seconds_median": 0, "learn_wall_s_median": 0.0, "followers_holding": 10, "followers": 10, "runs_held": 100,
  "runs": 100, "mean_distance_m_median": 1.5812, "max_distance_m_median": 1.62, "max_distance_m_worst": 1.64,
  "max_course_diff_deg_median": 88.81, "turn_reversals_per_min_median": 2.34}],
 "ambiguity": [{"learner": "cluster-graph", "memories": 2, "fast_symmetric": 2, "fast_resolved": 1, "slow_symmetric": 1,
  "slow_resolved": 0, "two_lap_held": 2, "course_diff_deg": [5.0, 7.0], "failures": []}]}
J
"$TABLES" render table71 "$T/study.json" | grep -qF '| classic logic | none | designer | no | 0 | 0.00 s | 10/10 | 100/100 | 1.58 m | 1.62 (1.6) | 88.8° | 2.3 |' \
  && ok "render table71" || bad "render table71: $("$TABLES" render table71 "$T/study.json")"
cat > "$T/rob.json" <<'J'
{"robustness": {"courses": ["two_lap", "zigzag_sharp", "aside_pentagon"], "aside": [false, false, true],
  "conditions": [{"name": "noise 2%"}, {"name": "noise 6%"}],
  "learners": [{"learner": "reactive", "conditions": [
    {"condition": "noise 2%", "courses": [{"course": "two_lap", "held": 9, "followers": 10, "turn_reversals_per_min": [1, 3]},
      {"course": "zigzag_sharp", "held": 3, "followers": 10, "turn_reversals_per_min": [5]},
      {"course": "aside_pentagon", "held": 0, "followers": 10, "turn_reversals_per_min": [900]}]},
    {"condition": "noise 6%", "courses": [{"course": "two_lap", "held": 10, "followers": 10, "turn_reversals_per_min": [2]},
      {"course": "zigzag_sharp", "held": 10, "followers": 10, "turn_reversals_per_min": [2]},
      {"course": "aside_pentagon", "held": 1, "followers": 10, "turn_reversals_per_min": [2]}]}]}]}}
J
"$TABLES" render robustness-conditions "$T/rob.json" | grep -qF '| reactive | 3/10 zigzag\_sharp | 10/10 |' \
  && ok "render robustness-conditions: the worst course of the set, the aside course apart" \
  || bad "render robustness-conditions: $("$TABLES" render robustness-conditions "$T/rob.json")"
"$TABLES" render robustness-reversals "$T/rob.json" | grep -qF '| reactive | 3.0 | 2.0 |' \
  && ok "render robustness-reversals: medians over the set's runs" \
  || bad "render robustness-reversals: $("$TABLES" render robustness-reversals "$T/rob.json")"
"$TABLES" render robustness-courses "$T/rob.json" | grep -qF '| reactive | 9/10 | 3/10 | 0/10 |' \
  && ok "render robustness-courses: the first condition" \
  || bad "render robustness-courses: $("$TABLES" render robustness-courses "$T/rob.json")"
printf 'intro\n<!-- table ambiguity: true => %s -->\nstale row\n<!-- /table -->\noutro\n' "$T/study.json" > "$T/README.md"
(cd "$(dirname "$0")/.." && tools/tables update "$T/README.md" > /dev/null 2>&1)
grep -qF '| cluster-graph | 2 / 1 | 1 / 0 | 2 / 2 | 6.0° |' "$T/README.md" && ! grep -q 'stale row' "$T/README.md" \
  && grep -q '^intro$' "$T/README.md" && grep -q '^outro$' "$T/README.md" \
  && ok "update replaces the block and nothing else" || { bad "update"; cat "$T/README.md"; }
out=$("$TABLES" render table71 "$T/missing.json" 2>&1); rc=$?
[ $rc = 2 ] && [ "$(echo "$out" | wc -l)" = 1 ] && echo "$out" | grep -q "missing.json" \
  && ok "a missing report is one line, exit 2" || bad "missing report: rc $rc: $out"
out=$("$TABLES" render evaluate "$T/study.json" 2>&1); rc=$?
[ $rc = 2 ] && echo "$out" | grep -q "expected a field 'runs'" && ok "the wrong report is named" || bad "wrong report: $out"
echo "plain text" > "$T/none.md"
out=$("$TABLES" update "$T/none.md" 2>&1); rc=$?
[ $rc = 2 ] && echo "$out" | grep -q "no generated table" && ok "a file without blocks is an error" || bad "no blocks: $out"
echo "$passes passed, $fails failed"
[ $fails = 0 ]
