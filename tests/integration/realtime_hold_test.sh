#!/usr/bin/env bash
# The same five robots in real time (50 Hz wall clock) for one minute: the
# line must hold (no follower loses its leader). Late actions are reported,
# not failed on: they depend on how loaded the machine is.
. "$(dirname "$0")/lib.sh"
S=$SRC/config/scenarios/distributed5.txtpb
"$BUILD/shoal" launch --scenario "$S" --network "$NET" --clock real-time --set 'formation { minutes: 1 }' \
  --domain "$DOMAIN" -o "$WORK/run" "$@" > "$WORK/launch.log" 2>&1 || fail "launch failed: $(tail -1 "$WORK/launch.log")"
R=$WORK/run/world.json
[ "$(json "$R" 'd["ticks"]')" = 3000 ] || fail "expected 3000 ticks"
[ "$(json "$R" 'd["lost_leader_events"]')" = 0 ] || fail "a follower lost its leader"
[ "$(json "$R" 'int(d["max_distance_m"] < 5)')" = 1 ] || fail "max distance $(json "$R" 'd["max_distance_m"]') m"
echo "ok: real time held: $(json "$R" '"mean %.2f m, max %.2f m, late %d of %d, latency p50 %.0f us p99 %.0f us" % (d["mean_distance_m"], d["max_distance_m"], d["late_actions"], d["ticks"]*4, d["latency_us"]["p50"], d["latency_us"]["p99"])')"
