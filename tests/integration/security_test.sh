#!/usr/bin/env bash
# DDS-Security (--security KEYSTORE, common/security/README.md), real
# processes on one keystore made by tools/make-certs, in lockstep:
#  1. world, console and robot 1 start secure; the world waits for robot 2.
#  2. While it waits, every way of pushing a controller to robot 1 that the
#     permissions forbid is tried, and robot 1 applies none of them:
#     - a participant without certificates: it never matches;
#     - robot 2's identity, valid but with no grant for shoal/controller: the
#       writer is refused locally, in one line naming the enclave;
#     - a rogue whose permissions grant shoal/controller, signed by a CA of
#       its own (so its local check passes): robot 1 refuses it (no match);
#     and an insecure robot 2 is not heard by the world.
#  3. Faulty keystores fail loudly, one line each and a non-zero exit: an
#     expired grant, a tampered permissions file.
#  4. A secure farm worker takes robot 3's memory, learns and pushes one
#     controller to it (robot 3 runs in no formation here).
#  5. The secure robot 2 starts; the run ends, and its poses are those of the
#     in-process run, bit for bit. Robot 1 ran only the console's v1.
#  6. The same through the scenario's switch, distributed { security }.
. "$(dirname "$0")/lib.sh"
command -v openssl > /dev/null || { echo "SKIP: no openssl (tools/install-deps installs it)"; exit 77; }
KS=$WORK/keys
"$SRC/tools/make-certs" "$KS" --robots 3 --farm 1 > "$WORK/make-certs.log" 2>&1 || fail "make-certs failed"
inproc_line 150
common=(--scenario "$S" --domain "$DOMAIN" --dds fastdds --fastdds-transport udp)
secure=("${common[@]}" --security "$KS")

"$BUILD/shoal-world" "${secure[@]}" --trace "$WORK/world.trace" --report "$WORK/world.json" > "$WORK/world.log" 2>&1 &
W=$!
PIDS+=($W)
"$BUILD/shoal-console" "${secure[@]}" --autopilot --network "$NET" > "$WORK/console.log" 2>&1 & PIDS+=($!)
"$BUILD/shoal-robot" --id 1 "${secure[@]}" > "$WORK/robot1.log" 2>&1 & PIDS+=($!)
"$BUILD/shoal-farm" --worker 1 --spool "$WORK/farm-1" "${secure[@]}" > "$WORK/farm-1.log" 2>&1 & PIDS+=($!)
wait_for_log "$WORK/robot1.log" 20 "controller v1 " || fail "secure robot 1 never got the console's controller"
wait_for_log "$WORK/robot1.log" 5 "follows robot 0" || fail "secure robot 1 never got its assignment"

push() {  # LOG VERSION ARGS...: shoal farm push of a network to robot 1
  local log=$1 v=$2
  shift 2
  "$BUILD/shoal" farm push --robot 1 --network "$NET" --version "$v" --match-wait 4 --linger 2 \
    "${common[@]:2}" "$@" > "$WORK/$log.log" 2>&1
}
push insecure-push 500 || fail "the insecure push failed to run: $(cat "$WORK/insecure-push.log")"
grep -q "(0 reader(s) matched)" "$WORK/insecure-push.log" ||
  fail "a participant without certificates matched: $(cat "$WORK/insecure-push.log")"

rc=0
push robot2-push 501 --security "$KS" --enclave robot-2 || rc=$?
[ $rc = 2 ] || fail "robot 2's identity writing shoal/controller: exit $rc, not 2 (refused)"
grep -q "cannot create a writer on shoal/controller (with DDS-Security: enclave robot-2" "$WORK/robot2-push.log" ||
  fail "the local refusal does not say why: $(cat "$WORK/robot2-push.log")"

# The rogue (lib.sh): robot 2's real identity with a controller grant signed
# by a CA of its own.
R=$WORK/rogue
make_rogue "$KS" "$R"
# The refusal is robot 1's own (its access control plugin), not the rogue's.
# In a loaded suite robot 1 once never heard of the 6 s rogue at all (the
# world, console and worker refused it): up to three rogues, every one of
# them matching no reader.
for try in 1 2 3; do
  push rogue-push 502 --security "$R" --enclave robot-2 || fail "the rogue could not even write: $(cat "$WORK/rogue-push.log")"
  grep -q "(0 reader(s) matched)" "$WORK/rogue-push.log" ||
    fail "a rogue with foreign-signed permissions matched a robot: $(cat "$WORK/rogue-push.log")"
  grep -q "Error validating remote permissions.*Failed verification of the permissions file" "$WORK/robot1.log" && break
  [ $try = 3 ] && fail "robot 1 did not say it refused the rogue's permissions (3 rogues)"
done

# A farm worker serves a robot identity: upload, learn (ga-sim), push.
# Robot 3 is in no formation here, so its controller changes no run.
"$BUILD/shoal" explore --explorer purposeful --seconds 5 --no-plot -o "$WORK/explore" > "$WORK/explore.log" 2>&1 ||
  fail "explore failed"
"$BUILD/shoal" farm ask --robot 3 --memory "$WORK/explore/memory-purposeful.pb" --learner ga-sim "${common[@]:2}" \
  --security "$KS" > "$WORK/ask.log" 2>&1 || fail "the secure farm did not answer robot 3: $(cat "$WORK/ask.log")"
grep -q "controllers pushed for request .*: 1$" "$WORK/ask.log" || fail "not one controller: $(cat "$WORK/ask.log")"

# An insecure robot 2: it hears nothing, and the world does not count it.
"$BUILD/shoal-robot" --id 2 "${common[@]}" > "$WORK/insecure-robot2.log" 2>&1 & R2=$!
PIDS+=($R2)
sleep 4
for v in 500 501 502; do
  grep -q "controller v$v" "$WORK/robot1.log" && fail "robot 1 heard controller v$v"
done
grep -q "follows robot" "$WORK/insecure-robot2.log" && fail "the insecure robot 2 got an assignment"
grep -q "all robots ready" "$WORK/world.log" && fail "the world started: it counted the insecure robot 2 in"
kill -INT "$R2"
wait "$R2" 2> /dev/null || true

# Faulty keystores: one line, non-zero, before DDS is touched.
bad() {  # NAME EXPECTED KEYSTORE
  local rc=0
  "$BUILD/shoal-robot" --id 2 "${common[@]}" --security "$3" > "$WORK/$1.log" 2>&1 || rc=$?
  [ $rc = 2 ] || fail "$1: robot 2 exited $rc, not 2 (bad input)"
  grep -q -- "$2" "$WORK/$1.log" || fail "$1: expected '$2', got: $(cat "$WORK/$1.log")"
  [ "$(grep -c . "$WORK/$1.log")" = 1 ] || fail "$1: more than one line: $(cat "$WORK/$1.log")"
}
cp -r "$KS" "$WORK/expired"
"$SRC/tools/make-certs" "$WORK/expired" --robots 2 --farm 1 --days -1 > /dev/null || fail "make-certs (expired) failed"
bad expired "permissions.p7s: the grant for CN=robot-2,O=Shoal,C=NO expired at" "$WORK/expired"
cp -r "$KS" "$WORK/tampered"
sed -i 's|<topic>shoal/robot_claim</topic>|<topic>shoal/controller</topic>|' "$WORK/tampered/enclaves/robot-2/permissions.p7s"
bad tampered "robot-2/permissions.p7s: its signature does not verify" "$WORK/tampered"

"$BUILD/shoal-robot" --id 2 "${secure[@]}" > "$WORK/robot2.log" 2>&1 & PIDS+=($!)
rc=0
wait "$W" || rc=$?
[ $rc = 0 ] || fail "the secure world exited $rc"
cmp -s "$WORK/inproc.trace" "$WORK/world.trace" || fail "the secure run's poses differ from the in-process run"
# Distinct versions: a robot that joined again gets v1 once more.
[ "$(grep -o "controller v[0-9]* .*active" "$WORK/robot1.log" | cut -d' ' -f2 | sort -u)" = v1 ] ||
  fail "robot 1 ran another controller than the console's v1"

# 6. The scenario's switch, distributed { security }, relative to the
# scenario's folder: every service reads it (a missing keystore is refused
# with the field's line), and shoal launch from another folder runs the
# same session secure, exactly. With every grant in it expired, the launch
# stops at once: the launched processes do use the scenario's keystore.
kill -INT "${PIDS[@]}" 2> /dev/null || true  # the first session's robots and farm worker
for p in "${PIDS[@]}"; do wait "$p" 2> /dev/null || true; done
PIDS=()
SITE=$WORK/site
mkdir -p "$SITE"
cp -r "$KS" "$SITE/keys"
cp -r "$WORK/expired" "$SITE/keys-expired"  # every grant expired
sed 's/^distributed { /distributed { security: "keys" /' "$S" > "$SITE/line.txtpb"
sed 's/^distributed { /distributed { security: "nokeys" /' "$S" > "$SITE/missing.txtpb"
for svc in shoal-world "shoal-robot --id 1" "shoal-console --autopilot" "shoal-farm --worker 1 --spool $WORK/farm-x"; do
  rc=0
  (cd / && $BUILD/$svc --scenario "$SITE/missing.txtpb" > "$WORK/missing.log" 2>&1) || rc=$?
  [ $rc = 2 ] || fail "$svc with a scenario naming a missing keystore: exit $rc, not 2"
  grep -q "missing.txtpb:[0-9]*:[0-9]*: security: no such keystore folder $SITE/nokeys (tools/make-certs" "$WORK/missing.log" ||
    fail "$svc did not name the scenario's keystore field: $(cat "$WORK/missing.log")"
done
# The flag wins: the scenario's missing keystore is not even looked at.
rc=0
"$BUILD/shoal-robot" --id 2 --scenario "$SITE/missing.txtpb" --security "$WORK/tampered" > "$WORK/flag-wins.log" 2>&1 || rc=$?
[ $rc = 2 ] && grep -q "robot-2/permissions.p7s: its signature does not verify" "$WORK/flag-wins.log" ||
  fail "--security did not win over the scenario's keystore: exit $rc: $(cat "$WORK/flag-wins.log")"
launch=(--config "$SITE/line.txtpb" --network "$NET" --dds fastdds --fastdds-transport udp --domain "$DOMAIN" --trace)
(cd / && env -u SHOAL_SECURITY "$BUILD/shoal" launch "${launch[@]}" -o "$WORK/launched" > "$WORK/launched.log" 2>&1) ||
  fail "shoal launch with distributed { security } failed: $(tail -3 "$WORK/launched.log")"
cmp -s "$WORK/inproc.trace" "$WORK/launched/world.trace" || fail "the launched secure run's poses differ from the in-process run"
grep -q "security: \"$SITE/keys\"" "$WORK/launched/scenario.txtpb" ||
  fail "the launched scenario does not name the keystore absolutely: $(grep security "$WORK/launched/scenario.txtpb")"
sed -i 's|security: "keys"|security: "keys-expired"|' "$SITE/line.txtpb"
rc=0
(cd / && env -u SHOAL_SECURITY "$BUILD/shoal" launch "${launch[@]}" -o "$WORK/expired-run" > "$WORK/expired-run.log" 2>&1) || rc=$?
[ $rc != 0 ] || fail "shoal launch ran although every grant in the scenario's keystore has expired"
# The first process to refuse it stops the launch (the others may be stopped before they read it).
grep -q "permissions.p7s: the grant for CN=[a-z0-9-]*,O=Shoal,C=NO expired" "$WORK"/expired-run/*.log ||
  fail "no process refused the scenario's expired keystore: $(tail -2 "$WORK/expired-run.log")"

echo "ok: secure lockstep exact; a secure farm job; no certificates: no match; robot identity: refused locally; rogue CA: refused by" \
  "robot 1; expired and tampered keystores: one line each; the scenario's keystore switch: read by every service, launched exactly"
