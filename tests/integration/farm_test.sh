#!/usr/bin/env bash
# The learning farm as real processes (two shoal-farm workers, shoal farm ask
# in a robot's place): bad input of every kind answered with LEARN_FAILED and
# a one-line reason while the workers go on serving; a worker SIGKILLed in
# the middle of a GA, whose job the other finishes with one controller; a
# corrupt spool file set aside; a whole farm restarted with a job spooled.
. "$(dirname "$0")/lib.sh"
SHOAL=$BUILD/shoal
common=(--domain "$DOMAIN")
# $MEMORY_WAIT: how long a worker waits for a request's memory (2 s: the
# missing-memory case fails fast).
start_worker() {  # id [extra flags]: appends to its log, so restarts keep the history
  local id=$1
  shift
  "$BUILD/shoal-farm" --worker "$id" --spool "$WORK/spool-$id" --max-pairs 20000 --memory-wait "${MEMORY_WAIT:-2}" \
    --max-queued-per-robot 2 --deadline 1 "${common[@]}" "$@" >> "$WORK/farm-$id.log" 2>&1 &
  PIDS+=($!)
  eval "W$id=$!"
}
ask() {  # name [shoal farm ask flags]: its output in $WORK/NAME.out, its exit status in $WORK/NAME.rc
  local name=$1
  shift
  set +e
  "$SHOAL" farm ask "${common[@]}" "$@" > "$WORK/$name.out" 2>&1
  echo $? > "$WORK/$name.rc"
  set -e
}
expect_failed() {  # name pattern
  [ "$(cat "$WORK/$1.rc")" = 2 ] || fail "$1: exit $(cat "$WORK/$1.rc"), expected 2: $(cat "$WORK/$1.out")"
  grep -q "failed (worker .*$2" "$WORK/$1.out" || fail "$1: no LEARN_FAILED saying /$2/: $(cat "$WORK/$1.out")"
}

# A memory to learn from, one too big for the farm, one with no turns.
"$SHOAL" explore --explorer purposeful --seconds 100 --seed 1 -o "$WORK/explore" > /dev/null
MEM=$WORK/explore/memory-purposeful.pb
"$SHOAL" explore --explorer purposeful --seconds 500 --seed 2 -o "$WORK/explore-big" > /dev/null
BIG=$WORK/explore-big/memory-purposeful.pb
"$SHOAL" memory drop "$MEM" --action left -o "$WORK/no-left.pb" > /dev/null
"$SHOAL" memory drop "$WORK/no-left.pb" --action right -o "$WORK/straight.pb" > /dev/null

start_worker 1
start_worker 2
wait_for_log "$WORK/farm-1.log" 20 "up (" || fail "worker 1 did not start"
wait_for_log "$WORK/farm-2.log" 20 "up (" || fail "worker 2 did not start"

# 1. A good request: done, one controller, its version the one asked for.
ask good --robot 3 --memory "$MEM" --learner reactive --parameters "population=20 generations=20" --version 7 --wait 60
[ "$(cat "$WORK/good.rc")" = 0 ] || fail "a good request failed: $(cat "$WORK/good.out")"
grep -q "controller v7 (reactive) pushed for it" "$WORK/good.out" || fail "no v7: $(cat "$WORK/good.out")"
grep -q "controllers pushed for request .*: 1$" "$WORK/good.out" || fail "not one controller: $(cat "$WORK/good.out")"

# 2. Bad input, each a one-line reason, the workers still serving afterwards.
ask unknown --robot 3 --memory "$MEM" --learner hebbian --version 8 --wait 20
expect_failed unknown "learner 'hebbian': expected .*ga-sim"
ask badparam --robot 3 --memory "$MEM" --learner reactive --parameters "colour=3" --version 8 --wait 20
expect_failed badparam "parameters: 'colour': not a setting of any learner"
ask teacher --robot 3 --memory "$MEM" --learner onboard-estimation --version 8 --wait 20
expect_failed teacher "needs a teacher's samples: it stays onboard"
ask nomemory --robot 4 --no-memory --learner reactive --version 8 --wait 20
expect_failed nomemory "robot 4 has no memory .* in worker .*'s spool"
ask big --robot 3 --memory "$BIG" --learner reactive --version 8 --wait 20
expect_failed big "25000 pairs, more than the farm accepts (20000)"
ask straight --robot 3 --memory "$WORK/straight.pb" --learner reactive --version 8 --wait 30
expect_failed straight "the memory has no usable turns (0 left, [0-9]* straight, 0 right examples)"
# A flood from one robot: slow jobs, more than it may have queued. 400
# generations of 60 take under a second since the GA's SIMD lanes: a job
# could end before the last request of the flood arrived, and none be
# refused. 2 000 take about 4 s.
FLOOD=()
for i in 1 2 3 4 5; do
  ask flood$i --robot 5 --memory "$MEM" --learner ga-sim --parameters "population=60 generations=2000 stall=0" \
    --version $((10 + i)) --seed $i --wait 120 &
  FLOOD+=($!)
done
for j in "${FLOOD[@]}"; do wait "$j" || true; done
# One robot's versions only increase: a request whose version was overtaken
# by a later one's push is refused as stale, whichever order they ran in.
refused=0 served=0 stale=0
for f in "$WORK"/flood*.out; do
  if grep -q "controllers pushed for request .*: 1$" "$f"; then served=$((served + 1))
  elif grep -q "requests queued already (at most 2)" "$f"; then refused=$((refused + 1))
  elif grep -q "was pushed v[0-9]* already, not older than this request's" "$f"; then stale=$((stale + 1))
  fi
done
[ "$refused" -ge 1 ] || fail "no request of the flood was refused: $(cat "$WORK"/flood*.out)"
[ "$served" -ge 1 ] || fail "the flood left none served: $(cat "$WORK"/flood*.out)"
[ $((refused + served + stale)) -ge 5 ] || fail "a request of the flood got no answer: $(cat "$WORK"/flood*.out)"
echo "flood of 5: $refused refused as a flood, $stale as stale, $served served"
ask after --robot 3 --memory "$MEM" --learner reactive --parameters "population=20 generations=20" --version 20 --wait 60
[ "$(cat "$WORK/after.rc")" = 0 ] || fail "the farm stopped serving after bad input: $(cat "$WORK/after.out")"

# 3. The worker that owns a job is SIGKILLed mid-GA: the other finishes it,
#    the robot gets one controller, and the killed worker's spool kept it.
"$SHOAL" farm ask "${common[@]}" --robot 6 --memory "$MEM" --learner ga-sim \
  --parameters "population=60 generations=1500 stall=0" --version 30 --wait 300 > "$WORK/kill.out" 2>&1 &
ASK=$!
wait_for_log "$WORK/kill.out" 30 "running (worker" || fail "the slow job never ran: $(cat "$WORK/kill.out")"
OWNER=$(grep -m1 -o "running (worker [0-9]*" "$WORK/kill.out" | grep -o "[0-9]*$")
OTHER=$((3 - OWNER))
kill_owner_mid_job "$WORK/kill.out" "$ASK"
REQ=$(head -1 "$WORK/kill.out" | grep -o "request [0-9]*" | grep -o "[0-9]*")
grep -q "request_id: $REQ" "$WORK/spool-$OWNER/jobs/$REQ.job" || fail "the killed worker's spool lost the job"
[ -f "$WORK/spool-$OWNER/memories/6-$REQ.mem" ] || fail "the killed worker's spool lost the memory"
echo "worker $OWNER killed mid-GA: worker $OTHER finished in $KILL_S s after the kill"

# 4. The killed worker restarts: it learns the job was done elsewhere (the
#    other's heartbeat lists it, and the pushed controller names it) while it
#    listens (3.5 s) before running anything, marks it done in its spool and
#    does not run it again.
start_worker "$OWNER"
wait_for_log "$WORK/farm-$OWNER.log" 20 "up (.*not done" || fail "worker $OWNER did not restart"
for k in $(seq 100); do grep -q "state: DONE" "$WORK/spool-$OWNER/jobs/$REQ.job" && break; sleep 0.1; done
grep -q "state: DONE" "$WORK/spool-$OWNER/jobs/$REQ.job" ||
  fail "the restarted worker did not learn that request $REQ was done: $(cat "$WORK/spool-$OWNER/jobs/$REQ.job")"
sleep 5  # past its startup listening and a newcomer's pause: it would have started the job by now
[ "$(grep -c "request $REQ: ga-sim" "$WORK/farm-$OWNER.log")" = 1 ] || fail "the restarted worker ran the finished job again"
grep -c "request $REQ done" "$WORK"/farm-*.log | grep -q ":1$" || fail "request $REQ done more than once"

# 5. A corrupt spool file is set aside; the worker serves on.
kill -INT "$(eval echo \$W$OTHER)"
wait "$(eval echo \$W$OTHER)" || fail "worker $OTHER did not stop cleanly"
printf 'request_id: "not a number"\n' > "$WORK/spool-$OTHER/jobs/999.job"
start_worker "$OTHER"
wait_for_log "$WORK/farm-$OTHER.log" 20 "set aside a bad spool file: .*999.job: not a job file" ||
  fail "the corrupt job file was not reported"
[ -f "$WORK/spool-$OTHER/jobs/bad/999.job" ] || fail "the corrupt job file was not moved aside"

# 6. The whole farm restarted with a job queued: it is finished after the restart.
for id in 1 2; do kill -INT "$(eval echo \$W$id)"; done
for id in 1 2; do wait "$(eval echo \$W$id)" || true; done
start_worker 1
wait_for_log "$WORK/farm-1.log" 20 "up (" || fail "worker 1 did not restart"
"$SHOAL" farm ask "${common[@]}" --robot 9 --memory "$MEM" --learner ga-sim \
  --parameters "population=60 generations=1000 stall=0" --version 40 --wait 300 > "$WORK/restart.out" 2>&1 &
ASK=$!
wait_for_log "$WORK/restart.out" 30 "running (worker 1)" || fail "the job never ran: $(cat "$WORK/restart.out")"
kill -INT "$W1"
wait "$W1" || true
# Worker 2 gets the memory from worker 1's hand-on; once, under a loaded
# suite, that took more than 2 s and worker 2 failed the job for want of it.
MEMORY_WAIT=10 start_worker 1
MEMORY_WAIT=10 start_worker 2
wait "$ASK" || fail "the spooled job was not finished after the farm restarted: $(cat "$WORK/restart.out")"
grep -q "controllers pushed for request .*: 1$" "$WORK/restart.out" || fail "not one controller: $(cat "$WORK/restart.out")"
"$SHOAL" farm status "${common[@]}" > "$WORK/status.out"
grep -q "^2 worker(s) heard" "$WORK/status.out" || fail "farm status: $(cat "$WORK/status.out")"
echo "ok: bad input refused with reasons, a killed worker's job finished once by the other, a corrupt spool file set aside, a restarted farm finished its spooled job"
