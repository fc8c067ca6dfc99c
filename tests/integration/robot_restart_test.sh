#!/usr/bin/env bash
# SIGKILL one robot process mid-run (real time), start it again: it must get
# its formation assignment and its controller from the transient-local topics,
# rejoin, and the line must recover; the world counts the gap and carries on.
# Shared-memory segments the killed process left are cleaned up.
. "$(dirname "$0")/lib.sh"
S=$WORK/scenario.txtpb
sed -e 's/minutes: 10/minutes: 1/' -e 's/clock: LOCKSTEP/clock: REAL_TIME/' \
  "$SRC/config/scenarios/distributed5.txtpb" > "$S"
common=(--scenario "$S" --domain "$DOMAIN")
"$BUILD/shoal-world" "${common[@]}" --report "$WORK/world.json" > "$WORK/world.log" 2>&1 & PIDS+=($!); WPID=$!
"$BUILD/shoal-console" "${common[@]}" --autopilot --network "$NET" > "$WORK/console.log" 2>&1 & PIDS+=($!)
for i in 1 2 3 4; do
  "$BUILD/shoal-robot" --id $i "${common[@]}" > "$WORK/robot$i.log" 2>&1 & PIDS+=($!)
  [ $i = 2 ] && R2=$!
done
wait_for_log "$WORK/world.log" 30 "running" || fail "the world never started"
sleep 12
kill -KILL "$R2"
wait "$R2" 2>/dev/null || true
wait_for_log "$WORK/world.log" 10 "robot 2 is gone" || fail "the world did not notice robot 2 was gone"
"$BUILD/shoal-robot" --id 2 "${common[@]}" > "$WORK/robot2-restarted.log" 2>&1 & PIDS+=($!)
wait_for_log "$WORK/world.log" 15 "robot 2 (re)joined" || fail "robot 2 did not rejoin"
grep -q "controller v1 .* active" "$WORK/robot2-restarted.log" || fail "the restarted robot got no controller"
grep -q "follows robot 1" "$WORK/robot2-restarted.log" || fail "the restarted robot got no assignment"
wait "$WPID" || fail "the world exited with $?"
R=$WORK/world.json
[ "$(json "$R" 'int(d["missing_actions"] > 0)')" = 1 ] || fail "the world counted no gap"
for f in 2 3 4; do
  final=$(json "$R" "[p for p in d['pairs'] if p['follower'] == $f][0]['final']")
  [ "$(/usr/bin/python3 -c "print(int($final < 4))")" = 1 ] || fail "follower $f ended $final m from its leader"
done
fastdds shm clean > /dev/null 2>&1 || true
left=$(orphan_segments)
[ "$left" = 0 ] || fail "$left shared-memory segment(s) left by dead processes"
echo "ok: robot 2 killed and restarted; gap of $(json "$R" 'd["missing_actions"]') robot-ticks counted;" \
  "final distances $(json "$R" '[round(p["final"], 2) for p in d["pairs"]]') m; no orphaned shared memory"
