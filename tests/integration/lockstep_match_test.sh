#!/usr/bin/env bash
# World + console (autopilot, two-lap course) + 4 robot processes in lockstep:
# the poses of every robot at every tick must equal the in-process run's,
# bit for bit. Extra arguments go to `shoal launch` (e.g. --robot-dds cyclonedds).
. "$(dirname "$0")/lib.sh"
S=$SRC/config/scenarios/distributed5.txtpb
"$BUILD/shoal" formation --config "$S" --network "$NET" --controller network --trace "$WORK/inproc.trace" \
  --no-plot -o "$WORK/inproc" > "$WORK/inproc.log" 2>&1 || fail "in-process run failed"
"$BUILD/shoal" launch --scenario "$S" --network "$NET" --trace --save-memories --domain "$DOMAIN" -o "$WORK/run" "$@" \
  > "$WORK/launch.log" 2>&1 || fail "launch failed: $(tail -1 "$WORK/launch.log")"
lines=$(wc -l < "$WORK/inproc.trace")
[ "$lines" -gt 50000 ] || fail "in-process trace has only $lines lines"
cmp "$WORK/inproc.trace" "$WORK/run/world.trace" || fail "distributed poses differ from the in-process run"
[ "$(json "$WORK/run/world.json" 'd["leader_finished"]')" = True ] || fail "the leader did not finish the course"
# Hosted robots are served in batches (one sample per host per tick each way).
if [[ " $* " == *" --robots-per-process "* ]]; then
  batched=$(json "$WORK/run/world.json" 'd["batched_robots"]')
  [ "$batched" = 4 ] || fail "expected the 4 hosted robots served in batches, the world served $batched so"
fi
# Each robot saved its recent memory on shutdown: the last memory_length
# (3000) pairs it lived, ending at the last tick it answered.
for i in 1 2 3 4; do
  "$BUILD/shoal" memory inspect "$WORK/run/memory-robot$i.pb" > "$WORK/mem$i.txt" 2>&1 || fail "robot $i's memory: $(cat "$WORK/mem$i.txt")"
  grep -q "^.*: 3000 sensor/action pairs" "$WORK/mem$i.txt" || fail "robot $i's memory: $(head -1 "$WORK/mem$i.txt")"
  grep -q "robot $i, recorded by shoal-robot under 'network v1'" "$WORK/mem$i.txt" || fail "robot $i's memory header: $(sed -n 2p "$WORK/mem$i.txt")"
done
echo "ok: $lines pose lines identical ($(json "$WORK/run/world.json" 'd["ticks"]') ticks, $*)"
