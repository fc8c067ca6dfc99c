#!/usr/bin/env bash
# The punctuated anytime loop with every process real (shoal launch: world,
# console, robots, two farm workers), in lockstep:
#  1. a fouled microphone (robot 2's left ear to 0.3 gain at 60 s): robot 2
#     notices, records, asks; a worker learns (ga-sim) and pushes; the robot
#     runs the controller from the tick the request named, on probation;
#  2. the same run again gives the same poses, bit for bit, with the farm in
#     the loop;
#  3. with no farm, the robot learns onboard at the same point;
#  4. a bad network pushed by hand is rolled back within its probation, under
#     a new version that the farm re-issues.
. "$(dirname "$0")/lib.sh"
SHOAL=$BUILD/shoal
S=$WORK/fouled.txtpb
cat > "$S" <<'SCEN'
formation {
  kind: LINE robots: 4 minutes: 3 course: "two_lap" loop_course: true seed: 7
  events { at_s: 60 robot: 2 left_gain: 0.3 }
}
distributed { clock: LOCKSTEP }
anytime { enabled: true record_s: 4 lockstep_delay_s: 1 }
SCEN
run() {  # out-dir [launch flags]
  local out=$1
  shift
  timeout 240 "$SHOAL" launch --scenario "$S" --network "$NET" --domain "$DOMAIN" --trace -o "$out" "$@" \
    > "$out.summary" 2>&1 || fail "launch $out failed: $(cat "$out.summary")"
}

# 1. The loop, with a farm of two workers.
run "$WORK/a" --farm 2 --event-logs
R=$WORK/a/robot-2.log
grep -q "noticed goal failure at tick" "$R" || fail "robot 2 never noticed the fouled ear"
grep -q "asking the farm: request .* (ga-sim, .* pairs since tick" "$R" || fail "robot 2 never asked the farm"
grep -q "acknowledged by worker [12]" "$R" || fail "no worker acknowledged robot 2's request"
EFF=$(grep -m1 -o "to take effect at tick [0-9]*" "$R" | grep -o "[0-9]*$")
grep -q "controller v2 (ga-sim) active at tick $EFF, on probation" "$R" ||
  fail "v2 did not take effect at the promised tick $EFF: $(grep 'v2 ' "$R")"
grep -Eq "(kept|rolled back) v2" "$R" || fail "v2's probation never ended"
for req in $(grep -o "asking the farm: request [0-9]*" "$R" | grep -o "[0-9]*$"); do
  n=$(cat "$WORK"/a/farm-*.log | grep -c "request $req done" || true)
  [ "$n" = 1 ] || fail "request $req was done $n times"
done
# Every robot's versions only increase.
for f in "$WORK"/a/robot-*.log; do
  grep -E -o "controller v[0-9]+ \(.*\) active" "$f" | grep -E -o "^controller v[0-9]+" | grep -o "[0-9]*$" | sort -nc ||
    fail "$f: versions went back"
done
# The same from the run's history: every request acknowledged was spooled and
# ended once, each got one controller, versions only increased.
"$SHOAL" history check "$WORK/a/events" > "$WORK/a.history" || fail "history: $(grep -m3 violation "$WORK/a.history")"
grep -q "[1-9][0-9]* request(s) acknowledged" "$WORK/a.history" || fail "history: no request acknowledged: $(head -1 "$WORK/a.history")"
asked=$(grep -c "asking the farm" "$R")
echo "robot 2: $asked request(s), $(grep -c ' active at tick' "$R") controller(s) run, $(grep -c 'rolled back' "$R") rollback(s)"

# 2. Again: the same poses, however the farm's timing fell.
run "$WORK/b" --farm 2
cmp -s "$WORK/a/world.trace" "$WORK/b/world.trace" || fail "two lockstep runs with the farm differ"
diff <(grep -o "active at tick [0-9]*" "$WORK/a/robot-2.log") <(grep -o "active at tick [0-9]*" "$WORK/b/robot-2.log") ||
  fail "the controllers took effect at other ticks"

# 3. No farm: held at the promised tick, nobody acknowledges, the robot learns onboard (twice).
run "$WORK/c" --farm 0 --event-logs
R=$WORK/c/robot-2.log
"$SHOAL" history check "$WORK/c/events" > "$WORK/c.history" || fail "history (onboard): $(grep -m3 violation "$WORK/c.history")"
grep -q "no farm worker acknowledged request" "$R" || fail "robot 2 did not give up on the absent farm"
# v2 was the unanswered request's; what is learned onboard is newer.
grep -q "controller v3 (ga-sim onboard, .*) active at tick $EFF" "$R" ||
  fail "robot 2 did not learn onboard at tick $EFF: $(grep 'v[23]' "$R")"
# Held 3 s and more (longer than the world's 1 s timeout), the next tick still
# waits for the leader's command: again, the same poses.
run "$WORK/c2" --farm 0
cmp -s "$WORK/c/world.trace" "$WORK/c2/world.trace" || fail "two lockstep runs with onboard learning differ"

# 4. A bad network pushed by hand (it goes straight whatever it hears) runs on
#    probation and is rolled back; the farm re-issues v1's network as v51.
B=$WORK/healthy.txtpb
cat > "$B" <<'SCEN'
formation { kind: LINE robots: 4 minutes: 20 course: "two_lap" loop_course: true seed: 7 }
distributed { clock: LOCKSTEP }
anytime { enabled: true }
SCEN
sed 's/^weights: .*/weights: 0/' "$NET" > "$WORK/straight.txtpb"
timeout 240 "$SHOAL" launch --scenario "$B" --network "$NET" --domain "$DOMAIN" -o "$WORK/d" --farm 1 --event-logs \
  > "$WORK/d.summary" 2>&1 & PIDS+=($!); L=$!
wait_for_log "$WORK/d/robot-2.log" 30 "controller v1 .* active" || fail "the robots never started"
sleep 1
"$SHOAL" farm push --domain "$DOMAIN" --robot 2 --network "$WORK/straight.txtpb" --version 50 --linger 1 \
  --event-log "$WORK/d/events/push.jsonl" > "$WORK/push.out"
wait "$L" || fail "the run with a bad push failed: $(cat "$WORK/d.summary")"
R=$WORK/d/robot-2.log
grep -q "controller v50 (.*) active at tick .*, on probation" "$R" || fail "v50 never ran on probation"
grep -q "rolled back v50 at tick .*: v1's network runs again as v51" "$R" || fail "v50 was not rolled back: $(tail -5 "$R")"
on=$(grep -m1 -o "controller v50 (.*) active at tick [0-9]*" "$R" | grep -o "[0-9]*$")
off=$(grep -m1 -o "rolled back v50 at tick [0-9]*" "$R" | grep -o "[0-9]*$")
[ $((off - on)) -le 1000 ] || fail "the rollback took $((off - on)) ticks, more than the 20 s probation"
wait_for_log "$WORK/d/farm-1.log" 1 "rollback for robot 2 -> v51" || fail "the farm did not re-issue the rollback"
[ "$(grep -c 'controller v50 (.*) active' "$R")" = 1 ] || fail "v50 ran twice"
"$SHOAL" history check "$WORK/d/events" > "$WORK/d.history" || fail "history (rollback): $(grep -m3 violation "$WORK/d.history")"
# The robot's own result for v50 reached the farm, which keeps it by version.
grep -q "^robot 2 version 50 tick $off kept 0 level" "$WORK/d/farm-1/results/2-v50.txt" ||
  fail "the farm did not keep robot 2's result for v50: $(cat "$WORK/d/farm-1/results/"* 2>&1)"
# The console shows each robot's version and learning state as they change.
C=$WORK/d/console.log
grep -q "robot 2: v50 probation" "$C" || fail "the console did not show v50 on probation: $(grep 'robot 2' "$C" | tail -5)"
grep -q "robot 2: v51 watching (noticed [0-9]*, kept [0-9]*, rolled back 1," "$C" ||
  fail "the console did not show the rollback to v51: $(grep 'robot 2' "$C" | tail -5)"
echo "ok: fouled ear noticed, farm controller at tick $EFF (twice the same run), onboard without a farm, bad push rolled back after $((off - on)) ticks"
