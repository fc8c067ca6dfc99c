#!/usr/bin/env bash
# Process-level faults: a second process claiming a running robot's id, the
# world disappearing under running robots (and a new one taking over), a
# malformed scenario file, a bad Fast DDS profile file.
. "$(dirname "$0")/lib.sh"
S=$WORK/two.txtpb
cat > "$S" <<'SCEN'
formation { kind: LINE robots: 3 minutes: 5 course: "two_lap" seed: 3 }
distributed { clock: REAL_TIME }
SCEN
common=(--scenario "$S" --domain "$DOMAIN")

# 1. Two processes, one robot id: the second refuses to start.
"$BUILD/shoal-robot" --id 1 "${common[@]}" > "$WORK/robot1.log" 2>&1 & PIDS+=($!)
wait_for_log "$WORK/robot1.log" 10 "up (" || fail "robot 1 did not start"
sleep 0.5
set +e
timeout 30 "$BUILD/shoal-robot" --id 1 "${common[@]}" > "$WORK/robot1-twin.log" 2>&1
rc=$?
set -e
[ $rc = 2 ] || fail "the second robot 1 exited $rc, expected 2"
grep -q "robot 1 is already running as .*refusing to start a second one" "$WORK/robot1-twin.log" ||
  fail "the second robot 1 did not say why it refused"

# 2. The world disappears: the robots stop (a stop action) and say so, and keep running.
"$BUILD/shoal-robot" --id 2 "${common[@]}" > "$WORK/robot2.log" 2>&1 & PIDS+=($!); R2=$!
"$BUILD/shoal-console" "${common[@]}" --autopilot --network "$NET" > "$WORK/console.log" 2>&1 & PIDS+=($!)
"$BUILD/shoal-world" "${common[@]}" > "$WORK/world.log" 2>&1 & PIDS+=($!); W=$!
wait_for_log "$WORK/world.log" 20 "running" || fail "the world never started"
sleep 2
kill -KILL "$W"
wait "$W" 2>/dev/null || true
wait_for_log "$WORK/robot2.log" 5 "world lost: no sensor reading for" || fail "robot 2 did not notice the world was gone"
kill -0 "$R2" || fail "robot 2 died with the world"
# A new world starts from tick 0: the running robot and console take it up.
"$BUILD/shoal-world" "${common[@]}" > "$WORK/world2.log" 2>&1 & PIDS+=($!); W2=$!
wait_for_log "$WORK/world2.log" 20 "running" || fail "the second world never started"
wait_for_log "$WORK/robot2.log" 10 "a new world started" || fail "robot 2 did not take up the new world"
wait_for_log "$WORK/robot2.log" 10 "world back at tick" || fail "robot 2 did not answer the new world"
kill -INT "$W2"
wait "$W2" 2>/dev/null || true
kill -INT "$R2"
for ((i = 0; i < 50; i++)); do kill -0 "$R2" 2>/dev/null || break; sleep 0.1; done
kill -0 "$R2" 2>/dev/null && fail "robot 2 did not stop within 5 s of SIGINT"
wait "$R2" || fail "robot 2 did not shut down cleanly after SIGINT"

# 3. A malformed scenario: one line naming the file and place, non-zero exit.
printf 'formation {\n  robots: 3\n  minutes: -1\n}\n' > "$WORK/bad.txtpb"
for svc in shoal-world shoal-console shoal-robot; do
  set +e
  args=(--scenario "$WORK/bad.txtpb")
  [ $svc = shoal-robot ] && args+=(--id 1)
  [ $svc = shoal-console ] && args+=(--autopilot)
  "$BUILD/$svc" "${args[@]}" > "$WORK/bad-$svc.out" 2>&1
  rc=$?
  set -e
  [ $rc -ne 0 ] || fail "$svc accepted a bad scenario"
  [ "$(wc -l < "$WORK/bad-$svc.out")" = 1 ] || fail "$svc printed more than one line: $(cat "$WORK/bad-$svc.out")"
  grep -q "bad.txtpb:3:.*minutes" "$WORK/bad-$svc.out" || fail "$svc: $(cat "$WORK/bad-$svc.out")"
done
printf 'formation { robots: 3 \n' > "$WORK/broken.txtpb"
set +e; "$BUILD/shoal-world" --scenario "$WORK/broken.txtpb" > "$WORK/broken.out" 2>&1; rc=$?; set -e
[ $rc -ne 0 ] && grep -q "broken.txtpb:2" "$WORK/broken.out" || fail "truncated scenario: $(cat "$WORK/broken.out")"
# 4. A Fast DDS profile file that is missing or does not parse is an error, not a silent fallback.
echo "<not xml" > "$WORK/bad-profiles.xml"
for f in "$WORK/bad-profiles.xml" "$WORK/missing.xml"; do
  set +e
  FASTRTPS_DEFAULT_PROFILES_FILE=$f timeout 20 "$BUILD/shoal-world" "${common[@]}" --dds fastdds > "$WORK/profile.out" 2>&1
  rc=$?
  set -e
  [ $rc = 2 ] || fail "profile file $f: exit $rc, expected 2"
  grep -q "FASTRTPS_DEFAULT_PROFILES_FILE = $f: " "$WORK/profile.out" || fail "profile file $f: $(tail -1 "$WORK/profile.out")"
done
echo "ok: duplicate id refused; world loss stops robots, a new world is taken up; malformed scenarios refused ($(cat "$WORK/bad-shoal-world.out"))"
