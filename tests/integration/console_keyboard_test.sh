#!/usr/bin/env bash
# The keyboard console in a pseudo-terminal: it draws the map and the status,
# arrow keys change the wanted heading and speed, the leader follows them in
# the world, and 'q' quits cleanly.
. "$(dirname "$0")/lib.sh"
command -v script > /dev/null || { echo "SKIP: no 'script' (bsdutils) for a pseudo-terminal"; exit 77; }
S=$WORK/scenario.txtpb
sed -e 's/clock: LOCKSTEP/clock: REAL_TIME/' -e 's/minutes: 10/minutes: 0.2/' \
  "$SRC/config/scenarios/distributed5.txtpb" > "$S"
sed -i 's/robots: 5/robots: 2/' "$S"
common=(--scenario "$S" --domain "$DOMAIN")
"$BUILD/shoal-world" "${common[@]}" --report "$WORK/world.json" > "$WORK/world.log" 2>&1 & PIDS+=($!); W=$!
"$BUILD/shoal-robot" --id 1 "${common[@]}" --controller classic > "$WORK/robot1.log" 2>&1 & PIDS+=($!)
# Right arrow (15 deg clockwise), up arrow twice (+0.4 m/s), then q once the world is done.
( sleep 3; printf '\033[C'; sleep 0.3; printf '\033[A'; sleep 0.3; printf '\033[A'; sleep 12; printf 'q' ) |
  timeout 30 script -qfc "$BUILD/shoal-console ${common[*]}" "$WORK/tui.txt" > /dev/null 2>&1 || fail "console exited $?"
wait "$W" || fail "the world exited $?"
grep -aq "shoal console" "$WORK/tui.txt" || fail "no terminal UI drawn"
grep -aq "wanted -15), speed .* (wanted 1.4)" "$WORK/tui.txt" || fail "the keys did not change the wanted heading/speed"
# The leader's pose, as the world publishes it, shows the commands took effect.
grep -aq "leader: heading -15 deg (wanted -15), speed 1.4 m/s (wanted 1.4)" "$WORK/tui.txt" ||
  fail "the leader did not take the new heading and speed"
grep -aq "robot 1: " "$WORK/tui.txt" || fail "no robot status shown"
[ "$(json "$WORK/world.json" 'd["ticks"]')" = 600 ] || fail "the world did not run its 600 ticks"
echo "ok: keyboard console drew $(grep -ac 'shoal console' "$WORK/tui.txt") frames; keys steered the leader"
