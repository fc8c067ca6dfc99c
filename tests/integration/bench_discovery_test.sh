#!/usr/bin/env bash
# bench discovery end to end: three peer processes per DDS find each other,
# each reports its full match, and the table says so (a bench prints figures;
# what is checked here is that it measured something real, not its timing).
source "$(dirname "$0")/lib.sh" "$@"

for dds in fastdds cyclonedds; do
  "$BUILD/shoal" bench discovery --discovery-participants 3 --discovery-dds $dds --discovery-timeout 30 \
    --discovery-first-domain "$DOMAIN" --discovery-out "$WORK/$dds" > "$WORK/$dds.log" 2>&1 ||
    fail "bench discovery on $dds exited non-zero"
  row=$(grep -E "^$dds +3 " "$WORK/$dds.log") || fail "no row for $dds"
  echo "$row" | grep -q "3 / 3 of 3" || fail "$dds: not every peer matched all three: $row"
  for i in 0 1 2; do
    read -r created matched _ < "$WORK/$dds/$dds-3/peer-$i" || fail "$dds: peer $i wrote no report"
    [ "$matched" -gt "$created" ] || fail "$dds: peer $i never matched ($created $matched)"
  done
  echo "ok   $dds: 3 participants matched"
done
