#!/usr/bin/env bash
# The tool end to end: train-sim writes a network, a table and a report;
# results depend on the seed only (not the thread count); formation runs the
# grown network and the classic baseline side by side.
set -u
SHOAL=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0; passes=0
check() { if eval "$2"; then echo "ok   $1"; passes=$((passes+1)); else echo "FAIL $1"; fails=$((fails+1)); fi; }
PY=/usr/bin/python3; [ -x $PY ] || PY=python3

"$SHOAL" train-sim --sessions 2 --generations 15 --threads 1 -o "$T/a" --no-plot >"$T/a.log" 2>&1
check "train-sim exits 0" "[ $? -eq 0 ]"
check "network, dissertation-format copy, table and report written" "[ -s $T/a/network.pb ] && [ -s $T/a/network.txt ] && [ -s $T/a/train.csv ] && [ -s $T/a/train.json ]"
check "report has one history per session and a mean curve" \
  "$PY -c \"import json,sys; j=json.load(open('$T/a/train.json')); sys.exit(0 if len(j['sessions'])==2 and len(j['mean_curve'])==15 else 1)\""
"$SHOAL" train-sim --sessions 2 --generations 15 --threads 2 -o "$T/b" --no-plot >/dev/null 2>&1
check "same seed, 1 vs 2 threads: identical network" "cmp -s $T/a/network.txt $T/b/network.txt"
"$SHOAL" train-sim --sessions 2 --generations 15 --seed 5 -o "$T/c" --no-plot >/dev/null 2>&1
check "another seed: another network" "! cmp -s $T/a/network.txt $T/c/network.txt"

"$SHOAL" formation --robots 6 --minutes 2 --network "$T/a/network.pb" --controller network,classic -o "$T/f" --no-plot --json >"$T/f.json" 2>"$T/f.err"
check "formation exits 0" "[ $? -eq 0 ]"
check "formation reports both controllers with per-pair statistics" \
  "$PY -c \"import json,sys; j=json.load(open('$T/f.json')); r=j['runs']; sys.exit(0 if [x['controller'] for x in r]==['network','classic'] and len(r[0]['pairs'])==5 else 1)\""
"$SHOAL" formation --robots 6 --minutes 2 --network "$T/a/network.txt" --controller network -o "$T/g" --no-plot --json >"$T/g.json" 2>&1
check "the dissertation-format network drives the same formation as the .pb" \
  "$PY -c \"import json,sys; a=json.load(open('$T/f.json'))['runs'][0]; b=json.load(open('$T/g.json'))['runs'][0]; sys.exit(0 if a['mean_distance']==b['mean_distance'] and a['collisions']==b['collisions'] else 1)\""
"$SHOAL" formation --kind tree --robots 7 --minutes 1 --controller classic -o "$T/t" --no-plot --json >"$T/t.json" 2>&1
check "tree formation reports sibling separation" \
  "$PY -c \"import json,sys; r=json.load(open('$T/t.json'))['runs'][0]; sys.exit(0 if 'sibling_min_separation' in r else 1)\""
# The tree scenario grows its follower in sibling pairs and keeps the session
# whose network holds the scenario's tree best. Sessions 3 and 4 (of the 12
# the scenario grows): only session 4's follower holds the tree, and it must
# be the one chosen; with it the 8-robot tree holds on the two-lap course
# (no follower lost) with siblings more than a collision radius apart.
SRC=$(cd "$(dirname "$0")/.." && pwd)
"$SHOAL" train-sim --config "$SRC/config/scenarios/tree8.txtpb" --seed 3 --sessions 2 -o "$T/tree" --no-plot >"$T/tree.log" 2>&1
check "train-sim grows sibling-pair followers and chooses by the formation" \
  "$PY -c \"import json,sys; j=json.load(open('$T/tree/train.json')); t=j['formation_trials']; print('   ', [x['lost_leader_events'] for x in t], 'lost; chose', j['chosen_session']); sys.exit(0 if len(t)==2 and t[0]['lost_leader_events']>0 and t[1]['lost_leader_events']==0 and j['chosen_session']==1 else 1)\""
"$SHOAL" formation --config "$SRC/config/scenarios/tree8.txtpb" --seed 2 --network "$T/tree/network.pb" \
  --controller network -o "$T/tree" --no-plot --json >"$T/tree.json" 2>&1
check "8-robot tree holds: no lost leader, siblings > 1 m apart after settling" \
  "$PY -c \"import json,sys; r=json.load(open('$T/tree.json'))['runs'][0]; print('   ', r['lost_leader_events'], 'lost,', round(r['sibling_min_separation'],2), 'm'); sys.exit(0 if r['lost_leader_events']==0 and r['sibling_min_separation']>1.0 else 1)\""
# The dissertation's own chirps and listener (acoustic4_dissertation): the same line heard
# through rendered sound and, with --analytic, through the model.
"$SHOAL" formation --config "$SRC/config/scenarios/acoustic4_dissertation.txtpb" --minutes 2.5 --seed 3 --controller classic \
  -o "$T/ac" --no-plot --json >"$T/ac.json" 2>&1
"$SHOAL" formation --config "$SRC/config/scenarios/acoustic4_dissertation.txtpb" --minutes 2.5 --seed 3 --controller classic \
  --analytic -o "$T/an" --no-plot --json >"$T/an.json" 2>&1
check "the dissertation's listener holds the line, rendered and analytic alike" \
  "$PY -c \"import json,sys; a=json.load(open('$T/ac.json')); b=json.load(open('$T/an.json')); ra=a['runs'][0]; rb=b['runs'][0]; print('   ', a['sensors'], round(ra['mean_distance'],2), 'm,', ra['lost_leader_events'], 'lost;', b['sensors'], round(rb['mean_distance'],2), 'm,', rb['lost_leader_events'], 'lost'); sys.exit(0 if a['sensors']=='acoustic rendering' and b['sensors']=='analytic' and ra['lost_leader_events']==0 and rb['lost_leader_events']==0 and ra['max_distance']<8 and ra['mean_distance']!=rb['mean_distance'] else 1)\""
# The demo's follower keeps its distance (keep_distance_m): its 10-robot
# line holds with no contact after the first 30 s, at most 1.5 m apart on
# average. Grown by distance alone (the band removed), the same line is in
# contact all the time: the band, not the choice in the formation, keeps
# them apart.
"$SHOAL" train-sim -o "$T/demo" --no-plot >"$T/demo.log" 2>&1
"$SHOAL" formation --network "$T/demo/network.pb" --controller network -o "$T/demo" --no-plot --json >"$T/demo.json" 2>&1
check "the demo's follower keeps its distance: no lost leader, no contact after settling, mean <= 1.5 m" \
  "$PY -c \"import json,sys; r=json.load(open('$T/demo.json'))['runs'][0]; print('   ', r['lost_leader_events'], 'lost,', r['collisions_after_settle'], 'contacts after settling,', round(r['mean_distance'],3), 'm'); sys.exit(0 if r['lost_leader_events']==0 and r['collisions_after_settle']==0 and 1.0 < r['mean_distance'] <= 1.5 else 1)\""
grep -v "keep_distance_m" "$SRC/config/scenarios/demo.txtpb" > "$T/noband.txtpb"
"$SHOAL" train-sim --config "$T/noband.txtpb" -o "$T/noband" --no-plot >"$T/noband.log" 2>&1
"$SHOAL" formation --network "$T/noband/network.pb" --controller network -o "$T/noband" --no-plot --json >"$T/noband.json" 2>&1
check "grown by distance alone, the same line is in contact (> 1000 contacts after settling)" \
  "$PY -c \"import json,sys; r=json.load(open('$T/noband.json'))['runs'][0]; print('   ', r['collisions_after_settle'], 'contacts after settling,', round(r['mean_distance'],3), 'm'); sys.exit(0 if r['collisions_after_settle']>1000 else 1)\""
for c in train-sim formation demo bench; do
  "$SHOAL" $c --help >/dev/null 2>&1
  check "$c --help" "[ $? -eq 0 ]"
done
echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
