#!/usr/bin/env bash
# The acoustic rendering mode in the distributed system: the world service
# renders and listens, four processes follow, and in lockstep every pose at
# every tick equals the in-process run's.
. "$(dirname "$0")/lib.sh"
S=$SRC/config/scenarios/acoustic4.txtpb
"$BUILD/shoal" formation --config "$S" --network "$NET" --controller network --trace "$WORK/inproc.trace" \
  --no-plot -o "$WORK/inproc" > "$WORK/inproc.log" 2>&1 || fail "in-process run failed"
"$BUILD/shoal" launch --scenario "$S" --network "$NET" --trace --domain "$DOMAIN" -o "$WORK/run" \
  > "$WORK/launch.log" 2>&1 || fail "launch failed: $(tail -1 "$WORK/launch.log")"
lines=$(wc -l < "$WORK/inproc.trace")
[ "$lines" -ge 12000 ] || fail "in-process trace has only $lines lines"
cmp "$WORK/inproc.trace" "$WORK/run/world.trace" || fail "distributed poses differ from the in-process run"
echo "ok: $lines pose lines identical in the acoustic rendering mode"
