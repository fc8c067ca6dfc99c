#!/usr/bin/env bash
# The learning farm on "several hosts": two shoal-farm workers and a robot
# (shoal farm ask) each in a network namespace of its own, Fast DDS over UDP
# only, each worker with its own spool. The worker that owns a slow job is
# SIGKILLed mid-GA; the other, on another host, finishes it from its own
# spool (it received the memory and the request over the network, not from
# a shared folder): one controller, the version asked for.
# Needs root (ip netns); exits 77 (ctest: skipped) and says why otherwise.
. "$(dirname "$0")/lib.sh"
. "$(dirname "$0")/netns_lib.sh"
netns_setup
lan farm1 farm2 robot
SHOAL=$BUILD/shoal
common=(--domain "$DOMAIN" --dds fastdds --fastdds-transport udp)
"$SHOAL" explore --explorer purposeful --seconds 100 --seed 1 -o "$WORK/explore" > /dev/null
MEM=$WORK/explore/memory-purposeful.pb
for id in 1 2; do
  ip netns exec "$TAG-farm$id" "$BUILD/shoal-farm" --worker $id --spool "$WORK/spool-$id" --deadline 1 "${common[@]}" \
    > "$WORK/farm-$id.log" 2>&1 &
  PIDS+=($!)
  eval "W$id=$!"
done
wait_for_log "$WORK/farm-1.log" 20 "up (" || fail "worker 1 did not start"
wait_for_log "$WORK/farm-2.log" 20 "up (" || fail "worker 2 did not start"
ip netns exec "$TAG-robot" "$SHOAL" farm ask "${common[@]}" --robot 6 --memory "$MEM" --learner ga-sim \
  --parameters "population=60 generations=1500 stall=0" --version 30 --wait 300 > "$WORK/ask.out" 2>&1 &
ASK=$!
wait_for_log "$WORK/ask.out" 40 "running (worker" || fail "the job never ran: $(cat "$WORK/ask.out")"
OWNER=$(grep -m1 -o "running (worker [0-9]*" "$WORK/ask.out" | grep -o "[0-9]*$")
OTHER=$((3 - OWNER))
REQ=$(head -1 "$WORK/ask.out" | grep -o "request [0-9]*" | grep -o "[0-9]*")
# Both spools hold the job before the kill: the other's copy came over UDP
# from another namespace (handed on, or from the robot itself).
for id in 1 2; do
  for k in $(seq 50); do [ -f "$WORK/spool-$id/jobs/$REQ.job" ] && break; sleep 0.1; done
  [ -f "$WORK/spool-$id/jobs/$REQ.job" ] || fail "worker $id's own spool never held request $REQ"
  [ -f "$WORK/spool-$id/memories/6-$REQ.mem" ] || fail "worker $id's own spool never held the memory"
done
kill_owner_mid_job "$WORK/ask.out" "$ASK"
grep -q "controller v30 (ga-sim) pushed for it" "$WORK/ask.out" || fail "not v30: $(cat "$WORK/ask.out")"
echo "ok: 3 namespaces, UDP only; worker $OWNER killed mid-GA, worker $OTHER finished from its own spool" \
  "$KILL_S s after the kill, one controller"
