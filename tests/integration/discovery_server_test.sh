#!/usr/bin/env bash
# A fleet that finds its peers through a Fast DDS discovery server named by
# host (--discovery-server, here $SHOAL_DISCOVERY_SERVER=ds), every process
# on a "host" of its own (network namespaces), in lockstep:
#  1. the world, the console and robot 1 find each other through ds;
#  2. the server is SIGKILLed and another comes up on a new address, and the
#     name "ds" moves to it (each namespace's /etc/hosts);
#  3. every running process says, in one line, that it follows the server to
#     its new address, and robot 2, started only now and knowing only the new
#     server, meets them: the world starts and runs to the end, its poses
#     those of `shoal formation` in one process.
# Needs root (ip netns); exits 77 (ctest: skipped) and says why otherwise.
. "$(dirname "$0")/lib.sh"
. "$(dirname "$0")/netns_lib.sh"
netns_setup
lan ds world console robot1 robot2 ds2
name_ip ds 10.77.0.1
inproc_line 40
export SHOAL_DISCOVERY_SERVER=ds
common=(--scenario "$S" --domain "$DOMAIN" --dds fastdds --fastdds-transport udp)
command -v fast-discovery-server > /dev/null || skip "no fast-discovery-server (fastdds-tools; tools/install-deps installs it)"
# exec: every use is in the background, and $! must be the process itself.
on() { local h=$1; shift; exec ip netns exec "$TAG-$h" "$@"; }
# A server's id is the last byte of its address (see --discovery-server).
on ds fast-discovery-server -i 1 -l 10.77.0.1 -p 11811 > "$WORK/ds.log" 2>&1 & DS=$!
PIDS+=($DS)
on world "$BUILD/shoal-world" "${common[@]}" --trace "$WORK/world.trace" --report "$WORK/world.json" \
  > "$WORK/world.log" 2>&1 & W=$!
on console "$BUILD/shoal-console" "${common[@]}" --autopilot --network "$NET" > "$WORK/console.log" 2>&1 & PIDS+=($!)
on robot1 "$BUILD/shoal-robot" --id 1 "${common[@]}" > "$WORK/robot1.log" 2>&1 & PIDS+=($!)
wait_for_log "$WORK/robot1.log" 20 "follows robot 0" || fail "robot 1 never got its assignment through ds"

kill -KILL "$DS"
wait "$DS" 2> /dev/null || true
kill -0 "$DS" 2> /dev/null && fail "the first discovery server is still running"
on ds2 fast-discovery-server -i 6 -l 10.77.0.6 -p 11811 > "$WORK/ds2.log" 2>&1 & PIDS+=($!)
name_ip ds 10.77.0.6
for p in world console robot1; do
  wait_for_log "$WORK/$p.log" 10 "discovery server ds:11811 is now at 10.77.0.6 (was 10.77.0.1)" ||
    fail "$p did not follow the server to its new address"
done
on robot2 "$BUILD/shoal-robot" --id 2 "${common[@]}" > "$WORK/robot2.log" 2>&1 & PIDS+=($!)
rc=0
wait "$W" || rc=$?
[ $rc = 0 ] || fail "the world exited $rc: robot 2 never met the fleet through the new server"
cmp -s "$WORK/inproc.trace" "$WORK/world.trace" || fail "the poses differ from the in-process run"
grep -q "follows robot 1" "$WORK/robot2.log" || fail "robot 2 never got its assignment"
echo "ok: world, console and robot 1 followed ds to its new address; robot 2, started after, met them; poses exact"
