#!/usr/bin/env bash
# The graph observer on real robots (shoal launch, lockstep, onboard
# learning only): every robot builds its observer from its own memory, its
# status carries the observer's figures to the console, a surprise starts a
# recording as a goal failure does (anytime { graph { notice } }), and with
# notice off it is only reported. A bad graph { } setting is refused at its line.
. "$(dirname "$0")/lib.sh"
SHOAL=$BUILD/shoal
scenario() {  # file notice
  cat > "$1" <<SCEN
formation {
  kind: LINE robots: 4 minutes: 2 course: "two_lap" loop_course: true seed: 7
  events { at_s: 60 robot: 2 left_gain: 0.3 }
}
distributed { clock: LOCKSTEP }
anytime { enabled: true record_s: 4 lockstep_delay_s: 1 graph { enabled: true build_after_s: 40 notice: $2 } }
SCEN
}
run() {  # scenario out
  timeout 240 "$SHOAL" launch --scenario "$1" --network "$NET" --domain "$DOMAIN" --farm 0 -o "$2" > "$2.summary" 2>&1 ||
    fail "launch $2 failed: $(cat "$2.summary")"
}

# 1. Built on every robot, 40 s in (the first 10 s skipped: 1500 pairs); a surprise is noticed.
scenario "$WORK/on.txtpb" true
run "$WORK/on.txtpb" "$WORK/on"
for r in 1 2 3; do
  grep -q "graph observer built from 1500 pairs since tick 500: [0-9]* clusters" "$WORK/on/robot-$r.log" ||
    fail "robot $r built no graph observer from its memory"
done
grep -h "noticed a surprise at tick [0-9]* (surprise rate [0-9.]* above 0.100" "$WORK"/on/robot-*.log > "$WORK/noticed" ||
  fail "no robot noticed a surprise"
R=$(grep -l "noticed a surprise" "$WORK"/on/robot-*.log | head -1)
T=$(grep -m1 -o "noticed a surprise at tick [0-9]*" "$R" | grep -o "[0-9]*$")
# What follows is the anytime loop's: the memory since the surprise asked for, then learned onboard (no farm).
grep -q "asking the farm: request [0-9]* (ga-sim, [0-9]* pairs since tick $T)" "$R" || fail "$R: the surprise at $T led to no request"
grep -A4 "pairs since tick $T)" "$R" | grep -q "(ga-sim onboard, " || fail "$R: the surprise at $T led to no onboard learning"
# The console heard the observer's figures in the robots' status.
grep -q "graph observers 3 (" "$WORK/on/console.log" || fail "the console never heard three graph observers"
grep -Eq "robot [123]: surprised \(surprise [0-9.]*, (cluster [0-9]+ \([0-9.]+\)|nowhere it remembers), " "$WORK/on/console.log" ||
  fail "the console reported no surprise with its cluster"

# 2. notice: false: the same surprises reported, none noticed.
scenario "$WORK/off.txtpb" false
run "$WORK/off.txtpb" "$WORK/off"
! grep -q "noticed a surprise" "$WORK"/off/robot-*.log || fail "a surprise was noticed with notice: false"
grep -q "surprised: surprise rate" "$WORK"/off/robot-*.log || fail "no surprise reported with notice: false"

# 3. A bad setting: one line at its field, before anything starts.
cat > "$WORK/bad.txtpb" <<'SCEN'
anytime {
  graph { enabled: true build_after_s: 40 skip_s: 50 }
}
SCEN
if "$SHOAL" launch --scenario "$WORK/bad.txtpb" --network "$NET" --domain "$DOMAIN" -o "$WORK/bad" > "$WORK/bad.out" 2>&1; then
  fail "a skip_s past build_after_s was taken"
fi
grep -q "bad.txtpb:2:.*skip_s = 50.* expected 0 <= s < build_after_s (40" "$WORK/bad.out" || fail "bad setting: $(cat "$WORK/bad.out")"
echo "graph observer: built on 3 robots, surprise noticed at tick $T on $(basename "$R" .log); notice off reports only"
