#!/usr/bin/env bash
# DDS-Security on Cyclone DDS (its plugins from Debian's libddsc0debian
# folder), on the keystore tools/make-certs writes for Fast DDS:
#  1. a secure lockstep run with every process on Cyclone DDS equals the
#     in-process run, bit for bit;
#  2. robot 2's identity may not write shoal/controller: refused locally;
#  3. secure Fast DDS <-> Cyclone DDS does not interoperate here: a Fast DDS
#     push (console identity) never matches a secure Cyclone robot, while
#     the same pair without security matches (the control);
#  4. on Cyclone alone, the secure robot is matched by the console's
#     identity (the control), and by neither a participant without
#     certificates nor a rogue whose permissions grant shoal/controller but
#     are signed by a CA of its own (its local check passes; the robot's
#     access control refuses it).
. "$(dirname "$0")/lib.sh"
command -v openssl > /dev/null || { echo "SKIP: no openssl (tools/install-deps installs it)"; exit 77; }
KS=$WORK/keys
"$SRC/tools/make-certs" "$KS" --robots 3 --farm 0 > "$WORK/make-certs.log" 2>&1 || fail "make-certs failed"
inproc_line 60
"$BUILD/shoal" launch --scenario "$S" --network "$NET" --dds cyclonedds --security "$KS" --trace --domain "$DOMAIN" \
  -o "$WORK/run" > "$WORK/launch.log" 2>&1 || fail "secure Cyclone launch failed: $(tail -1 "$WORK/launch.log")"
cmp "$WORK/inproc.trace" "$WORK/run/world.trace" || fail "secure Cyclone poses differ from the in-process run"

push() {  # LOG DDS ARGS...: a network to robot 1
  local log=$1 dds=$2
  shift 2
  "$BUILD/shoal" farm push --robot 1 --network "$NET" --version 7 --match-wait 10 --linger 1 --domain "$DOMAIN" \
    --dds "$dds" "$@" > "$WORK/$log.log" 2>&1
}
rc=0
push robot2-push cyclonedds --security "$KS" --enclave robot-2 || rc=$?
[ $rc = 2 ] && grep -q "create writer on shoal/controller: Not Allowed By Security" "$WORK/robot2-push.log" ||
  fail "robot 2's identity writing shoal/controller on Cyclone: exit $rc: $(cat "$WORK/robot2-push.log")"

robot() {  # LOG ARGS...: a Cyclone robot 1
  local log=$1
  shift
  "$BUILD/shoal-robot" --id 1 --dds cyclonedds --domain "$DOMAIN" "$@" > "$WORK/$log.log" 2>&1 &
  RP=$!
  PIDS+=($RP)
  wait_for_log "$WORK/$log.log" 20 "up (" || fail "the Cyclone robot did not start: $(cat "$WORK/$log.log")"
}
robot plain-robot
push plain-push fastdds || fail "the insecure push failed: $(cat "$WORK/plain-push.log")"
grep -q "(1 reader(s) matched)" "$WORK/plain-push.log" ||
  fail "insecure Fast DDS -> Cyclone did not match (the control): $(tail -1 "$WORK/plain-push.log")"
kill -INT "$RP"
wait "$RP" || true
robot secure-robot --security "$KS"
push secure-push fastdds --security "$KS" || fail "the secure push failed to run: $(tail -1 "$WORK/secure-push.log")"
kill -0 "$RP" 2> /dev/null || fail "the secure Cyclone robot was not running during the push: $(cat "$WORK/secure-robot.log")"
grep -q "(0 reader(s) matched)" "$WORK/secure-push.log" ||
  fail "secure Fast DDS -> Cyclone matched: interop works now; update common/security/README.md: $(tail -1 "$WORK/secure-push.log")"

push console-push cyclonedds --security "$KS" || fail "the secure Cyclone push failed: $(tail -1 "$WORK/console-push.log")"
grep -q "(1 reader(s) matched)" "$WORK/console-push.log" ||
  fail "the console's identity did not match the secure Cyclone robot: $(tail -1 "$WORK/console-push.log")"
push nocert-push cyclonedds || fail "the Cyclone push without certificates failed to run: $(tail -1 "$WORK/nocert-push.log")"
grep -q "(0 reader(s) matched)" "$WORK/nocert-push.log" ||
  fail "a Cyclone participant without certificates matched the secure robot: $(tail -1 "$WORK/nocert-push.log")"
R=$WORK/rogue
make_rogue "$KS" "$R"
push rogue-push cyclonedds --security "$R" --enclave robot-2 ||
  fail "the Cyclone rogue could not even write: $(tail -1 "$WORK/rogue-push.log")"
grep -q "(0 reader(s) matched)" "$WORK/rogue-push.log" ||
  fail "a Cyclone rogue with foreign-signed permissions matched the robot: $(tail -1 "$WORK/rogue-push.log")"
kill -0 "$RP" 2> /dev/null || fail "the secure Cyclone robot stopped: $(tail -2 "$WORK/secure-robot.log")"
echo "ok: secure Cyclone lockstep exact, robot-2 refused shoal/controller; secure Fast DDS -> Cyclone: no match (insecure: matched);" \
  "Cyclone: console matched, no certificates and a rogue CA not"
