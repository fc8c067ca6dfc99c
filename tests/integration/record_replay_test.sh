#!/usr/bin/env bash
# shoal record / replay (common/record) on real processes:
#  1. `shoal record` takes every topic of a 4-robot lockstep tree run
#     (readings carry the siblings' bands, so repulsion is in the actions)
#     from tick 0 to the end, losing no reading and no action.
#  2. `shoal replay --step --check` plays the readings, clock, assignment and
#     controller back as a hardware source to an unchanged shoal-robot
#     hosting robots 1-3: every action it makes is the recorded one, bit for
#     bit. A second recorder hears the replayed readings, marked hardware.
#     Without the recorded controller (classic logic instead) the check fails.
#  3. A real-time session recorded by shoal launch --record, replayed at
#     four times its pace (--rate 4), takes a quarter of the recorded span,
#     and at least 99 % of the actions come back, none different.
#  4. The recording cut mid-sample replays up to there: one line names the
#     cut, exit 2, and the samples before it still play and match.
#  5. Bad input: a file that is no recording, an existing output.
#  6. With DDS-Security the replay's identity plays readings and the clock
#     (the console the rest) with the same result, and may not write
#     shoal/controller; the observer's identity records it.
. "$(dirname "$0")/lib.sh"
S=$WORK/tree.txtpb
cat > "$S" << SCEN
formation { kind: TREE robots: 4 minutes: 0.4 course: "two_lap" seed: 5 }
distributed { clock: LOCKSTEP start_timeout_s: 60 start_delay_s: 3 }
SCEN
# 3 s before tick 0: under a loaded ctest -j the recorder may take longer
# than launch --record's 1 s to match the new world's writers.
REC=$WORK/session.rec
"$BUILD/shoal" record --domain "$DOMAIN" --until-finished -o "$REC" > "$WORK/record.log" 2>&1 &
R=$!
PIDS+=($R)
wait_for_log "$WORK/record.log" 10 "recording 15 topic(s)" || fail "the recorder did not start"
"$BUILD/shoal" launch --scenario "$S" --network "$NET" --domain "$DOMAIN" -o "$WORK/run" > "$WORK/launch.log" 2>&1 ||
  fail "launch failed: $(tail -1 "$WORK/launch.log")"
wait "$R" || fail "the recorder failed: $(cat "$WORK/record.log")"
[ -f "$REC" ] && [ ! -e "$REC.part" ] || fail "no finished recording at $REC"
"$BUILD/shoal" record inspect "$REC" > "$WORK/inspect.txt" 2>&1 || fail "inspect: $(cat "$WORK/inspect.txt")"
ticks=$(json "$WORK/run/world.json" 'd["ticks"]')
last=$((ticks - 1))
for topic in sensor action; do
  row=$(grep "^shoal/$topic " "$WORK/inspect.txt") || fail "no shoal/$topic in the recording: $(cat "$WORK/inspect.txt")"
  read -r _ _ samples _ _ _ span missing robots <<< "$row"
  # At least one per robot and tick: the world re-sends a reading now and then, a robot its answer.
  [ "$span" = "0-$last" ] && [ "$missing" = 0 ] && [ "$robots" = 1-3 ] && [ "$samples" -ge $((3 * ticks)) ] ||
    fail "shoal/$topic: expected ticks 0-$last of robots 1-3, none missing: $row"
done
grep -q "^shoal/controller .* 1-3$" "$WORK/inspect.txt" || fail "the controllers were not recorded: $(cat "$WORK/inspect.txt")"

# 2. Lockstep replay into a fresh robot process, and a recorder of what it sends.
robot() {  # LOG [ARGS]: robots 1-3 in one unchanged shoal-robot, on this test's domain (pid in RP)
  local log=$1
  shift
  "$BUILD/shoal-robot" --ids 1-3 --domain "$DOMAIN" --world-timeout 3 "$@" > "$WORK/$log.log" 2>&1 &
  RP=$!
  PIDS+=($RP)
}
stop_robot() {  # LOG: a robot stays up for a next world once this one finished; stop it
  # "the world finished; stopped", or "world lost: ...; stopped" if the
  # best-effort clock saying so was lost.
  wait_for_log "$WORK/$1.log" 10 "; stopped" || fail "the robot of $1 did not stop acting after the replay"
  kill -INT "$RP"
  wait "$RP" || fail "the robot of $1 did not stop cleanly"
}
robot replay-robot
"$BUILD/shoal" record --domain "$DOMAIN" --topics sensor -o "$WORK/heard.rec" > "$WORK/heard.log" 2>&1 &
H=$!
PIDS+=($H)
wait_for_log "$WORK/heard.log" 10 "recording 1 topic(s)" || fail "the second recorder did not start"
"$BUILD/shoal" replay "$REC" --domain "$DOMAIN" --step --check --readers 2 > "$WORK/replay.txt" 2>&1 ||
  fail "lockstep replay: $(cat "$WORK/replay.txt")"
grep -q "check: $((3 * ticks)) recorded actions; $((3 * ticks)) identical bit for bit, 0 differ, 0 not answered" \
  "$WORK/replay.txt" || fail "lockstep replay: $(cat "$WORK/replay.txt")"
sleep 0.5
kill -INT "$H"
wait "$H" || fail "the second recorder failed: $(cat "$WORK/heard.log")"
"$BUILD/shoal" record inspect "$WORK/heard.rec" --samples 100000 > "$WORK/heard.txt" 2>&1 || fail "inspect heard.rec"
# Protobuf's text leaves out a zero enum (SOURCE_SIM): every reading must say hardware.
readings=$(grep -c "^[0-9.]* shoal/sensor " "$WORK/heard.txt" || true)
hw=$(grep -c "^[0-9.]* shoal/sensor .*source: SOURCE_HARDWARE" "$WORK/heard.txt" || true)
[ "$readings" -ge $((3 * ticks)) ] && [ "$hw" = "$readings" ] ||
  fail "the replayed readings are not all marked hardware ($hw of $readings heard, $((3 * ticks)) played)"
stop_robot replay-robot

# The check can fail: without the recorded controller, a robot that runs
# classic logic answers otherwise.
robot classic-robot --controller classic
rc=0
"$BUILD/shoal" replay "$REC" --domain "$DOMAIN" --step --check --topics sensor,world_clock,formation \
  > "$WORK/classic.txt" 2>&1 || rc=$?
[ $rc = 1 ] && grep -q "identical bit for bit, [1-9][0-9]* differ" "$WORK/classic.txt" ||
  fail "classic logic passed for the recorded network: exit $rc: $(tail -1 "$WORK/classic.txt")"
stop_robot classic-robot

# 3. Pace: a real-time session (50 Hz; a lockstep one ran at thousands of
# ticks a second, which no robot keeps up with unpaced), recorded by
# shoal launch --record, replayed at four times its pace.
RT=$WORK/realtime.rec
"$BUILD/shoal" launch --scenario "$S" --network "$NET" --domain "$DOMAIN" --clock real-time \
  --set 'formation { minutes: 0.1 }' --record "$RT" --record-topics sensor,action,world_clock,formation,controller \
  -o "$WORK/rt" > "$WORK/rt-launch.log" 2>&1 || fail "real-time launch --record failed: $(tail -1 "$WORK/rt-launch.log")"
rt_ticks=$(json "$WORK/rt/world.json" 'd["ticks"]')
robot paced-robot
# Best effort and not waited for: an answer may be lost (exit 1, "not
# answered"), but none may differ, and at most 1 % may be missing.
"$BUILD/shoal" replay "$RT" --domain "$DOMAIN" --rate 4 --check > "$WORK/paced.txt" 2>&1 || true
same=$(sed -n 's/.*; \([0-9]*\) identical bit for bit, 0 differ, .*/\1/p' "$WORK/paced.txt")
[ -n "$same" ] && [ "$same" -ge $((3 * rt_ticks * 99 / 100)) ] ||
  fail "paced replay of $rt_ticks ticks: $(cat "$WORK/paced.txt")"
# "in T s (W s of it waiting for robots to be ready; R s of recording)": T - W is R / 4.
read -r took waited span_s <<< "$(sed -n 's/.* in \([0-9.]*\) s (\([0-9.]*\) s of it waiting.*; \([0-9.]*\) s of recording).*/\1 \2 \3/p' "$WORK/paced.txt")"
python3 -c "import sys; t,w,s=map(float,sys.argv[1:]); sys.exit(0 if s/4*0.95 <= t-w <= s/4*1.25+0.3 else 1)" "$took" "$waited" "$span_s" ||
  fail "paced replay played $span_s s of recording in $took s, $waited s of it waiting for the robot (--rate 4)"
stop_robot paced-robot

# 4. Cut mid-sample.
size=$(stat -c %s "$REC")
cut=$((size * 6 / 10))
head -c $cut "$REC" > "$WORK/cut.rec"
# A length that falls between two samples is a whole, shorter recording (a
# run here once hit one); a byte less is mid-sample, since none is 1 byte.
if "$BUILD/shoal" record inspect "$WORK/cut.rec" > /dev/null 2>&1; then head -c $((cut - 1)) "$REC" > "$WORK/cut.rec"; fi
robot cut-robot
rc=0
"$BUILD/shoal" replay "$WORK/cut.rec" --domain "$DOMAIN" --step --check > "$WORK/cut.txt" 2> "$WORK/cut.err" || rc=$?
[ $rc = 2 ] || fail "a cut recording: exit $rc, not 2: $(cat "$WORK/cut.txt" "$WORK/cut.err")"
[ "$(wc -l < "$WORK/cut.err")" = 1 ] && grep -q "^shoal: $WORK/cut.rec: cut in sample [0-9]* at byte [0-9]*" "$WORK/cut.err" ||
  fail "the cut is not one line naming it: $(cat "$WORK/cut.err")"
played=$(sed -n 's/.* \([0-9]*\) identical bit for bit, 0 differ, 0 not answered.*/\1/p' "$WORK/cut.txt")
[ -n "$played" ] && [ "$played" -gt $ticks ] || fail "the samples before the cut did not play and match: $(cat "$WORK/cut.txt")"
rc=0
"$BUILD/shoal" record inspect "$WORK/cut.rec" > /dev/null 2>&1 || rc=$?
[ $rc = 2 ] || fail "inspect of a cut recording: exit $rc, not 2"

# 5. Bad input.
echo "not a recording" > "$WORK/junk.rec"
rc=0
"$BUILD/shoal" replay "$WORK/junk.rec" --domain "$DOMAIN" > "$WORK/junk.txt" 2>&1 || rc=$?
[ $rc = 2 ] && grep -qx "shoal: $WORK/junk.rec: not a shoal recording (expected it to start with SHOALREC)" "$WORK/junk.txt" ||
  fail "a file that is no recording: exit $rc: $(cat "$WORK/junk.txt")"
before=$(md5sum < "$REC")
rc=0
"$BUILD/shoal" record --domain "$DOMAIN" --seconds 1 -o "$REC" > "$WORK/again.txt" 2>&1 || rc=$?
[ $rc = 2 ] && grep -q "exists; give another file or --force" "$WORK/again.txt" && [ "$(md5sum < "$REC")" = "$before" ] ||
  fail "recording over an existing file: exit $rc: $(cat "$WORK/again.txt")"
# 6. DDS-Security: the replay's own identity may publish readings and the
# clock, nothing else; the console sends the formation and the controller as
# it would live, and the actions are again the recorded ones.
secure="no openssl: the secure replay not tried"
if command -v openssl > /dev/null; then
  KS=$WORK/keys
  "$SRC/tools/make-certs" "$KS" --robots 3 --farm 0 > "$WORK/make-certs.log" 2>&1 || fail "make-certs failed"
  robot secure-robot --security "$KS"
  "$BUILD/shoal-console" --scenario "$S" --autopilot --network "$NET" --domain "$DOMAIN" --security "$KS" \
    > "$WORK/secure-console.log" 2>&1 &
  C=$!
  PIDS+=($C)
  "$BUILD/shoal" record --domain "$DOMAIN" --security "$KS" --topics sensor,action -o "$WORK/secure.rec" \
    > "$WORK/secure-record.log" 2>&1 &
  H=$!
  PIDS+=($H)
  wait_for_log "$WORK/secure-record.log" 20 "recording 2 topic(s)" || fail "the secure recorder did not start"
  "$BUILD/shoal" replay "$REC" --domain "$DOMAIN" --security "$KS" --step --check --match-wait 30 --readers 2 \
    > "$WORK/secure.txt" 2>&1 || fail "secure replay: $(cat "$WORK/secure.txt")"
  grep -q "replayed .* of 2 topic(s)" "$WORK/secure.txt" && \
    grep -q "check: $((3 * ticks)) recorded actions; $((3 * ticks)) identical bit for bit, 0 differ" "$WORK/secure.txt" ||
    fail "secure replay: $(cat "$WORK/secure.txt")"
  stop_robot secure-robot
  kill -INT "$C" "$H"
  wait "$H" || fail "the secure recorder failed: $(cat "$WORK/secure-record.log")"
  "$BUILD/shoal" record inspect "$WORK/secure.rec" > "$WORK/secure-inspect.txt" 2>&1 || fail "inspect secure.rec"
  # A robot may say an answer twice (it repeats one when it hears a reading again).
  for topic in sensor action; do
    read -r _ _ samples _ _ _ span missing robots <<< "$(grep "^shoal/$topic " "$WORK/secure-inspect.txt")"
    [ "$span" = "0-$last" ] && [ "$missing" = 0 ] && [ "$robots" = 1-3 ] && [ "$samples" -ge $((3 * ticks)) ] ||
      fail "the secure recorder (observer) did not hear every $topic sample: $(cat "$WORK/secure-inspect.txt")"
  done
  rc=0
  "$BUILD/shoal" replay "$REC" --domain "$DOMAIN" --security "$KS" --topics controller > "$WORK/secure-push.txt" 2>&1 || rc=$?
  [ $rc = 2 ] && grep -q "cannot create a writer on shoal/controller (with DDS-Security: enclave replay" "$WORK/secure-push.txt" ||
    fail "the replay's identity wrote shoal/controller: exit $rc: $(cat "$WORK/secure-push.txt")"
  secure="secure too (recorded as observer), and refused shoal/controller"
fi
echo "ok: $((3 * ticks)) actions replayed bit for bit in lockstep, $same of $((3 * rt_ticks)) real-time ones at --rate 4 ($span_s s of recording in $took s, $waited s waiting); the cut file played $played before its cut; $secure"
