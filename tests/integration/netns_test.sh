#!/usr/bin/env bash
# "Several hosts" on one machine: the world, the console and each robot in a
# network namespace of its own, Fast DDS over UDP only (no shared memory
# between "hosts"). Three runs:
#   1. one LAN (veth pairs on a bridge), multicast discovery: the lockstep
#      run completes and its poses equal the in-process run's;
#   2. routed subnets (a router namespace, one subnet per host): unicast is
#      routed, multicast is not, so without a discovery server nothing is
#      discovered (the negative control: the world gives up);
#   3. the same subnets with the Fast DDS discovery server on its own host,
#      every participant its client: the run completes again, same poses.
# Needs root (ip netns); exits 77 (ctest: skipped) and says why otherwise.
. "$(dirname "$0")/lib.sh"
. "$(dirname "$0")/netns_lib.sh"
netns_setup
HOSTS=(world console robot1 robot2 robot3 ds)
# routed: namespaces r$TAG-NAME at 10.78.N.2/24 behind a router at 10.78.N.1.
routed() {
  local n=1 h ns rt=r$TAG-router
  ip netns add "$rt" && NSS+=("$rt")
  ip -n "$rt" link set lo up
  ip netns exec "$rt" sysctl -qw net.ipv4.ip_forward=1
  for h in "${HOSTS[@]}"; do
    ns=r$TAG-$h
    ip netns add "$ns" || fail "ip netns add $ns"
    NSS+=("$ns")
    ip link add "r$TAG$n" netns "$rt" type veth peer name eth0 netns "$ns"
    ip -n "$rt" addr add "10.78.$n.1/24" dev "r$TAG$n"
    ip -n "$rt" link set "r$TAG$n" up
    ip -n "$ns" addr add "10.78.$n.2/24" dev eth0
    ip -n "$ns" link set lo up
    ip -n "$ns" link set eth0 up
    ip -n "$ns" route add default via "10.78.$n.1"
    ip -n "$ns" route add 224.0.0.0/4 dev eth0  # sent, never forwarded
    [ "$h" = ds ] && IP_ds=10.78.$n.2
    n=$((n + 1))
  done
}
lan "${HOSTS[@]}"

S=$WORK/scenario.txtpb
cat > "$S" <<'SCEN'
formation { kind: LINE robots: 4 minutes: 1 course: "two_lap" loop_course: false seed: 5 }
distributed { clock: LOCKSTEP start_timeout_s: 20 }
SCEN
"$BUILD/shoal" formation --config "$S" --network "$NET" --controller network --trace "$WORK/inproc.trace" \
  --no-plot -o "$WORK/inproc" > "$WORK/inproc.log" 2>&1 || fail "in-process run failed"

# run PREFIX NAME [ENV=VALUE...]: the whole formation, one process per namespace.
run() {
  local P=$1 name=$2 w i
  shift 2
  local dir=$WORK/$name
  mkdir -p "$dir"
  local common=(--scenario "$S" --domain "$DOMAIN" --dds fastdds --fastdds-transport udp)
  ip netns exec "$P-world" env "$@" "$BUILD/shoal-world" "${common[@]}" --trace "$dir/world.trace" \
    --report "$dir/world.json" > "$dir/world.log" 2>&1 & w=$!
  ip netns exec "$P-console" env "$@" "$BUILD/shoal-console" "${common[@]}" --autopilot --network "$NET" \
    > "$dir/console.log" 2>&1 & PIDS+=($!)
  for i in 1 2 3; do
    ip netns exec "$P-robot$i" env "$@" "$BUILD/shoal-robot" --id $i "${common[@]}" > "$dir/robot$i.log" 2>&1 & PIDS+=($!)
  done
  local rc=0
  wait $w || rc=$?
  local p
  for p in "${PIDS[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
  PIDS=()
  return $rc
}

run "$TAG" multicast || fail "multicast discovery: the world exited $?"
cmp "$WORK/inproc.trace" "$WORK/multicast/world.trace" || fail "multicast run: poses differ from the in-process run"

routed
sed -i 's/start_timeout_s: 20/start_timeout_s: 6/' "$S"
set +e
run "r$TAG" blocked
rc=$?
set -e
[ $rc = 2 ] || fail "with multicast not routed and no discovery server the world should give up (exit 2), got $rc"
grep -q "not ready after" "$WORK/blocked/world.log" || fail "the world did not say why it gave up"

sed -i 's/start_timeout_s: 6/start_timeout_s: 20/' "$S"
ip netns exec "r$TAG-ds" fastdds discovery -i 0 -l "$IP_ds" -p 11811 > "$WORK/discovery-server.log" 2>&1 & PIDS_DS=$!
sleep 1
run "r$TAG" discovery-server ROS_DISCOVERY_SERVER="$IP_ds:11811" || fail "discovery server: the world exited $?"
kill -INT $PIDS_DS 2>/dev/null || true
cmp "$WORK/inproc.trace" "$WORK/discovery-server/world.trace" || fail "discovery-server run: poses differ"
echo "ok: 6 namespaces on one bridge, multicast discovery: run identical to in-process;" \
  "6 routed subnets, no multicast: nothing discovered; discovery server at $IP_ds:11811: run identical to in-process"
