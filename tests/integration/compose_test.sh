#!/usr/bin/env bash
# The fleet in docker-compose (deploy/): world, console, two farm workers and
# robot containers that are one scaled service, each claiming its own id.
#   1. 8 robot containers start; 2 more are scaled up later: the first takes
#      the last free id (9) and the world, waiting in lockstep, starts; the
#      second stands by as a spare. The run completes and its poses equal
#      the in-process run's bit for bit (the line held exactly as it does
#      in one process); each id 1-9 was claimed once, and each robot
#      followed its leader and ran the console's v1. Both farm workers are
#      heard from a container on the fleet's network. The fleet's history
#      (every service's --event-log) passes shoal history check.
#   2. The container holding robot 4 is SIGKILLed: the spare takes over id 4.
#   3. The same run through a Fast DDS discovery server (docker-compose.ds.yml):
#      same poses. Then a shorter one with 20 % of every robot container's
#      UDP datagrams dropped (iptables in the container's namespace): the
#      same poses as in one process, only slower.
#      And the shorter run secure (docker-compose.secure.yml): same poses;
#      a container without the keystore hears none of the fleet.
#   4. In one real-time run through the discovery server (2.5 min), hostile
#      conditions: the server's container is replaced and comes back on a new
#      address, and every container says it follows it there; robot 3's
#      container is restarted 10 times in a minute, and its last start claims
#      id 3 again while no other container claims anything; a container
#      scaled up after both, knowing only the new server, hears ids 1-9 held
#      and stands by. Meanwhile robot 5's ear is fouled at 20 s with the
#      anytime loop on: it asks the farm workers, one acknowledges and pushes,
#      and the robot runs what it got. The run completes and its history holds.
# Starts dockerd when none answers (and stops it after); builds or reuses the
# images (tools/fleet image). Needs root, docker.io, docker-compose and
# debootstrap (tools/install-deps); exits 77 (ctest: skipped) saying which is
# missing otherwise.
. "$(dirname "$0")/lib.sh"
skip() { echo "SKIP: $*" >&2; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root (to start dockerd and run containers)"
DOCKER=/usr/bin/docker
for t in "$DOCKER" docker-compose debootstrap dockerd; do
  command -v "$t" > /dev/null || skip "$t is not installed (tools/install-deps installs it)"
done
export SHOAL_BUILD_DIR=$BUILD SHOAL_OUT=$WORK/out SHOAL_FLEET=shoaltest$$ SHOAL_DOCKERD_LOG=$WORK/dockerd.log
FLEET=$SRC/tools/fleet
STARTED_ENGINE=0
compose_files=(-f "$SRC/deploy/docker-compose.yml")
dc() { docker-compose -p "$SHOAL_FLEET" "${compose_files[@]}" "$@"; }
# FORWARD's policy before an engine this test starts sets it to DROP.
FORWARD_POLICY=$(iptables -S FORWARD 2> /dev/null | awk '$1 == "-P" {print $3}')
PLACEHOLDER=""
compose_cleanup() {
  # KEEP=1: every container's log kept beside the test's own.
  if [ "${KEEP:-0}" = 1 ]; then
    mkdir -p "$WORK/containers"
    for c in $(dc ps -q 2> /dev/null); do "$DOCKER" logs -t "$c" > "$WORK/containers/$c.log" 2>&1 || true; done
  fi
  [ -n "$PLACEHOLDER" ] && { "$DOCKER" rm -f "$PLACEHOLDER" > /dev/null 2>&1 || true; }
  dc down -v --remove-orphans --timeout 2 > /dev/null 2>&1 || true
  if [ "$STARTED_ENGINE" = 1 ] && [ -f /var/run/docker.pid ]; then
    local pid
    pid=$(cat /var/run/docker.pid)
    kill "$pid" 2> /dev/null || true
    for _ in $(seq 1 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.2; done
    # The host as it was: other tests bridge network namespaces.
    [ -n "$FORWARD_POLICY" ] && { iptables -P FORWARD "$FORWARD_POLICY" 2> /dev/null || true; }
  fi
  return 0
}
trap 'compose_cleanup; cleanup' EXIT

if ! "$DOCKER" info > /dev/null 2>&1; then
  "$FLEET" engine || fail "could not start dockerd"
  STARTED_ENGINE=1
fi
t0=$(date +%s)
"$FLEET" image 2> "$WORK/image.log" || fail "tools/fleet image failed: $(tail -3 "$WORK/image.log")"
echo "images ready in $(( $(date +%s) - t0 )) s"

SC=$SRC/config/scenarios/fleet.txtpb
"$BUILD/shoal" formation --config "$SC" --network "$NET" --controller network --trace "$WORK/inproc.trace" \
  --no-plot -o "$WORK/inproc" > "$WORK/inproc.log" 2>&1 || fail "in-process run failed"
export SHOAL_ROBOTS=10 SHOAL_FOLLOWERS=9 SHOAL_CLOCK=lockstep

# logs_of SERVICE: its containers' logs, without compose's prefixes, in $WORK/SERVICE.log.
logs_of() { dc logs --no-color "$1" 2> /dev/null | sed 's/^[^|]*| //' > "$WORK/$1.log"; }
# wait_world SECONDS: until the world container has exited.
wait_world() {
  local i id
  for ((i = 0; i < $1 * 2; i++)); do
    id=$(dc ps -q world)
    [ -n "$id" ] && [ "$("$DOCKER" inspect -f '{{.State.Status}}' "$id")" = exited ] && return 0
    sleep 0.5
  done
  return 1
}
count() { grep -c -- "$2" "$1" || true; }

# 1. Eight robots, then two late containers.
mkdir -p "$SHOAL_OUT"
t0=$(date +%s%N)
dc up -d --scale robot=8 > "$WORK/up.log" 2>&1 || fail "docker-compose up: $(tail -3 "$WORK/up.log")"
for ((i = 0; i < 120; i++)); do
  logs_of robot
  [ "$(count "$WORK/robot.log" '] claimed this id')" -ge 8 ] && break
  sleep 0.5
done
[ "$(count "$WORK/robot.log" '] claimed this id')" = 8 ] || fail "8 robot containers should claim 8 ids, claimed: $(grep -o 'robot [0-9]*\] claimed' "$WORK/robot.log" | tr '\n' ' ')"
logs_of world
grep -q "waiting for followers" "$WORK/world.log" || fail "the lockstep world should wait for the ninth follower"
dc up -d --no-recreate --scale robot=10 >> "$WORK/up.log" 2>&1 || fail "docker-compose up --scale robot=10 failed"
wait_world 120 || fail "the world did not finish within 120 s"
first_to_done=$(( ($(date +%s%N) - t0) / 1000000 ))
logs_of world
logs_of robot
logs_of console
code=$("$DOCKER" inspect -f '{{.State.ExitCode}}' "$(dc ps -q world)")
[ "$code" = 0 ] || fail "the world exited $code"
[ "$(json "$SHOAL_OUT/world.json" "d['complete'] and d['missing_actions'] == 0")" = True ] ||
  fail "world.json: not complete or actions missing"
cmp "$WORK/inproc.trace" "$SHOAL_OUT/world.trace" || fail "the compose run's poses differ from the in-process run's"
for id in 1 2 3 4 5 6 7 8 9; do
  n=$(count "$WORK/robot.log" "\[robot $id\] claimed this id")
  [ "$n" = 1 ] || fail "robot $id was claimed $n times (expected once)"
  [ "$(count "$WORK/robot.log" "\[robot $id\] follows robot $((id - 1))\$")" = 1 ] || fail "robot $id did not get its assignment (follow robot $((id - 1))) once"
  [ "$(count "$WORK/robot.log" "\[robot $id\] controller v1 .* active")" = 1 ] || fail "robot $id did not run the console's v1 once"
done
[ "$(count "$WORK/robot.log" "standing by as a spare")" = 1 ] || fail "the tenth container should stand by as a spare"
# The late joiner: one of the two containers scaled up last holds robot 9.
late=$(dc ps -q robot | wc -l)
[ "$late" = 10 ] || fail "expected 10 robot containers, found $late"
grep -q "lockstep, 10 robots" "$WORK/world.log" || fail "the world should run 10 robots"
dc run --rm --no-deps -T console shoal farm status --seconds 4 > "$WORK/farm-status.log" 2>&1 ||
  fail "shoal farm status in a container failed"
grep -q "^2 worker(s) heard" "$WORK/farm-status.log" || fail "both farm workers should be heard: $(head -1 "$WORK/farm-status.log")"
"$BUILD/shoal" history check "$SHOAL_OUT/events" > "$WORK/history.log" 2>&1 ||
  fail "the fleet's history breaks an invariant: $(grep -m3 'violation\|error' "$WORK/history.log")"
grep -q "9 robot(s) applied 9 controller(s)" "$WORK/history.log" || fail "history: expected 9 robots applying 9 controllers: $(head -1 "$WORK/history.log")"
echo "ok: 10 robot containers (2 scaled up late) claimed ids 1-9 once each and a spare; lockstep run identical to in-process; 2 farm workers heard (up to world done: ${first_to_done} ms)"

# 2. Kill robot 4's container: the spare takes over its id.
holder=""
for c in $(dc ps -q robot); do
  # grep -c reads to the end: an early exit (grep -q) could SIGPIPE docker logs under pipefail.
  if [ "$("$DOCKER" logs "$c" 2>&1 | grep -c "\[robot 4\] claimed this id")" != 0 ]; then holder=$c; fi
done
[ -n "$holder" ] || fail "no container holds robot 4"
"$DOCKER" kill -s KILL "$holder" > /dev/null
for ((i = 0; i < 40; i++)); do
  logs_of robot
  grep -q "\[robot 4\] claimed this id from 1-9 after standing by" "$WORK/robot.log" && break
  sleep 0.5
done
grep -q "\[robot 4\] claimed this id from 1-9 after standing by" "$WORK/robot.log" || fail "the spare did not take over robot 4 within 20 s of its container's SIGKILL"
sleep 1
"$BUILD/shoal" history check "$SHOAL_OUT/events" > "$WORK/history2.log" 2>&1 ||
  fail "after the takeover the history breaks an invariant: $(grep -m3 'violation\|error' "$WORK/history2.log")"
echo "ok: robot 4's container SIGKILLed; the spare took over id 4"
dc down -v --remove-orphans --timeout 2 > /dev/null 2>&1

# 3. The same run through a discovery server.
compose_files+=(-f "$SRC/deploy/docker-compose.ds.yml")
rm -rf "$SHOAL_OUT/world.json" "$SHOAL_OUT/world.trace" "$SHOAL_OUT/events" "$SHOAL_OUT/ds"
dc up -d --scale robot=9 > "$WORK/up-ds.log" 2>&1 || fail "docker-compose up (discovery server): $(tail -3 "$WORK/up-ds.log")"
wait_world 120 || fail "discovery server: the world did not finish within 120 s"
logs_of world
code=$("$DOCKER" inspect -f '{{.State.ExitCode}}' "$(dc ps -q world)")
[ "$code" = 0 ] || fail "discovery server: the world exited $code"
cmp "$WORK/inproc.trace" "$SHOAL_OUT/world.trace" || fail "discovery server: poses differ from the in-process run's"
echo "ok: through the discovery server, 9 robot containers: run identical to in-process"

# 3b. Loss inside compose: 20 % of every UDP datagram into and out of each
# robot container dropped (iptables' statistic match in the container's own
# network namespace). Lockstep stays exact, only slower.
dc down -v --remove-orphans --timeout 2 > /dev/null 2>&1
command -v nsenter > /dev/null || fail "no nsenter (util-linux) to reach the containers' network namespaces"
sed 's/minutes: 10$/minutes: 0.25/' "$SC" > "$SHOAL_OUT/fleet-short.txtpb"
grep -q "minutes: 0.25" "$SHOAL_OUT/fleet-short.txtpb" || fail "could not shorten $SC"
"$BUILD/shoal" formation --config "$SHOAL_OUT/fleet-short.txtpb" --network "$NET" --controller network \
  --trace "$WORK/inproc-short.trace" --no-plot -o "$WORK/inproc-short" > "$WORK/inproc-short.log" 2>&1 ||
  fail "in-process short run failed"
rm -rf "$SHOAL_OUT/world.json" "$SHOAL_OUT/world.trace" "$SHOAL_OUT/events" "$SHOAL_OUT/ds"
SHOAL_SCENARIO=/out/fleet-short.txtpb SHOAL_SET="--set 'distributed { resend_s: 0.02 robot_timeout_s: 5 }'" \
  dc up -d --scale robot=9 > "$WORK/up-loss.log" 2>&1 || fail "docker-compose up (loss): $(tail -3 "$WORK/up-loss.log")"
for c in $(dc ps -q robot); do
  pid=$("$DOCKER" inspect -f '{{.State.Pid}}' "$c")
  for chain in INPUT OUTPUT; do
    nsenter -t "$pid" -n iptables -A "$chain" -p udp -m statistic --mode random --probability 0.2 -j DROP ||
      fail "could not add the loss rule in container $c"
  done
done
wait_world 240 || fail "loss: the world did not finish within 240 s"
logs_of world
code=$("$DOCKER" inspect -f '{{.State.ExitCode}}' "$(dc ps -q world)")
[ "$code" = 0 ] || fail "loss: the world exited $code: $(tail -2 "$WORK/world.log")"
[ "$(json "$SHOAL_OUT/world.json" "d['resends'] > 0")" = True ] || fail "loss: no resend: was the loss applied?"
cmp "$WORK/inproc-short.trace" "$SHOAL_OUT/world.trace" || fail "loss: poses differ from the in-process run's"
echo "ok: 20 % loss on every robot container, lockstep: poses identical to in-process; $(json "$SHOAL_OUT/world.json" "f\"{d['ticks_per_second']:.0f} ticks/s, {d['resends']} resends\"")"

# 3c. The fleet secure (docker-compose.secure.yml, multicast): the same
# short run, exact, with each service on its own enclave and the scaled
# robots on robot-claimant; a container without the keystore hears no farm
# worker of the secure fleet.
dc down -v --remove-orphans --timeout 2 > /dev/null 2>&1
"$SRC/tools/make-certs" "$WORK/keys" --robots 0 --farm 2 > "$WORK/make-certs.log" 2>&1 || fail "make-certs failed"
# tools/fleet's own refusals, before it touches the engine.
rc=0
"$FLEET" up 3 --secure "$WORK/no-keys" > "$WORK/fleet-nokeys.log" 2>&1 || rc=$?
[ $rc = 2 ] && grep -q "^fleet: up: --secure $WORK/no-keys: not a keystore" "$WORK/fleet-nokeys.log" ||
  fail "tools/fleet up --secure with no keystore: exit $rc: $(cat "$WORK/fleet-nokeys.log")"
rc=0
"$FLEET" up 3 --secure "$WORK/keys" --ds > "$WORK/fleet-ds.log" 2>&1 || rc=$?
[ $rc = 2 ] && grep -q "the discovery server has no identity" "$WORK/fleet-ds.log" ||
  fail "tools/fleet up --secure --ds: exit $rc: $(cat "$WORK/fleet-ds.log")"
plain_files=("${compose_files[@]}")
compose_files=(-f "$SRC/deploy/docker-compose.yml" -f "$SRC/deploy/docker-compose.secure.yml")
export SHOAL_KEYS=$WORK/keys
rm -rf "$SHOAL_OUT/world.json" "$SHOAL_OUT/world.trace" "$SHOAL_OUT/events" "$SHOAL_OUT/ds"
SHOAL_SCENARIO=/out/fleet-short.txtpb dc up -d --scale robot=9 > "$WORK/up-secure.log" 2>&1 ||
  fail "docker-compose up (secure): $(tail -3 "$WORK/up-secure.log")"
wait_world 180 || fail "secure: the world did not finish within 180 s"
logs_of world
logs_of robot
code=$("$DOCKER" inspect -f '{{.State.ExitCode}}' "$(dc ps -q world)")
[ "$code" = 0 ] || fail "secure: the world exited $code: $(tail -2 "$WORK/world.log")"
cmp "$WORK/inproc-short.trace" "$SHOAL_OUT/world.trace" || fail "secure: poses differ from the in-process run's"
for id in 1 2 3 4 5 6 7 8 9; do
  [ "$(count "$WORK/robot.log" "\[robot $id\] claimed this id")" = 1 ] || fail "secure: robot $id was not claimed once"
done
dc run --rm --no-deps -T -e SHOAL_SECURITY= console shoal farm status --seconds 4 > "$WORK/farm-status-plain.log" 2>&1 || true
grep -q "^0 worker(s) heard" "$WORK/farm-status-plain.log" ||
  fail "secure: a container without the keystore heard the farm: $(head -2 "$WORK/farm-status-plain.log")"
echo "ok: the fleet secure (9 robot containers on robot-claimant): poses identical to in-process; a container without keys hears no farm worker"
dc down -v --remove-orphans --timeout 2 > /dev/null 2>&1
compose_files=("${plain_files[@]}")
unset SHOAL_KEYS

# 4 and 5, in one real-time run through the discovery server (2.5 min):
# the server comes back on a new address, robot 3's container is restarted
# 10 times in a minute, and a robot container scaled up after all that must
# find the fleet through the new server alone.
dc down -v --remove-orphans --timeout 2 > /dev/null 2>&1
rm -rf "$SHOAL_OUT/world.json" "$SHOAL_OUT/world.trace" "$SHOAL_OUT/events" "$SHOAL_OUT/ds"
# Robot 5's left ear is fouled at 20 s and the anytime loop is on: it
# notices, records and asks the farm workers while all the above goes on.
# Exported: every later `up` of this run (ds, the late robot) must see the same configuration.
export SHOAL_CLOCK=real-time
export SHOAL_SET="--set 'formation { minutes: 2.5 events { at_s: 20 robot: 5 left_gain: 0.3 } } anytime { enabled: true record_s: 4 }'"
dc up -d --scale robot=9 > "$WORK/up-rt.log" 2>&1 ||
  fail "docker-compose up (real time, discovery server): $(tail -3 "$WORK/up-rt.log")"
for ((i = 0; i < 120; i++)); do
  logs_of world
  grep -q "running" "$WORK/world.log" && break
  sleep 0.5
done
grep -q "running" "$WORK/world.log" || fail "real time: the world did not start within 60 s: $(tail -2 "$WORK/world.log")"

# 4. The discovery server comes back on a new address.
ds_ip() { "$DOCKER" inspect -f '{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}' "$(dc ps -q ds)"; }
old_ip=$(ds_ip)
net=$("$DOCKER" inspect -f '{{range $k, $v := .NetworkSettings.Networks}}{{$k}}{{end}}' "$(dc ps -q console)")
dc rm -f -s ds > /dev/null 2>&1
# The next address the engine hands out goes to a placeholder, so that the
# server cannot come back where it was.
PLACEHOLDER=$SHOAL_FLEET-placeholder
"$DOCKER" run -d --rm --name "$PLACEHOLDER" --network "$net" --entrypoint sleep "${SHOAL_IMAGE:-shoal:latest}" 600 > /dev/null ||
  fail "could not start the placeholder container"
dc up -d --no-deps ds > "$WORK/up-ds2.log" 2>&1 || fail "could not bring the discovery server back: $(tail -3 "$WORK/up-ds2.log")"
new_ip=$(ds_ip)
[ -n "$new_ip" ] && [ "$new_ip" != "$old_ip" ] || fail "the discovery server came back on the same address ($old_ip)"
moved="discovery server ds:11811 is now at $new_ip (was $old_ip)"
for ((i = 0; i < 20; i++)); do
  logs_of robot
  [ "$(count "$WORK/robot.log" "$moved")" -ge 9 ] && break
  sleep 0.5
done
[ "$(count "$WORK/robot.log" "$moved")" = 9 ] || fail "9 robots should follow ds to $new_ip, $(count "$WORK/robot.log" "$moved") did"
for svc in world console farm-1 farm-2; do
  logs_of $svc
  grep -q -- "$moved" "$WORK/$svc.log" || fail "$svc did not follow ds to $new_ip"
done
echo "ok: ds back on a new address ($old_ip -> $new_ip): the world, the console, both workers and 9 robots followed it"

# 5. Robot 3's container restarted 10 times in a minute.
r3=""
for c in $(dc ps -q robot); do
  # grep -c reads to the end (see above).
  if [ "$("$DOCKER" logs "$c" 2>&1 | grep -c "\\[robot 3\\] claimed this id")" != 0 ]; then r3=$c; fi
done
[ -n "$r3" ] || fail "no container holds robot 3"
claims3() { "$DOCKER" logs "$r3" 2>&1 | grep -c "\\[robot 3\\] claimed this id" || true; }
# The claims of the container's current start only.
claims3_last() {
  "$DOCKER" logs --since "$("$DOCKER" inspect -f '{{.State.StartedAt}}' "$r3")" "$r3" 2>&1 |
    grep -c "\\[robot 3\\] claimed this id" || true
}
# One restart every 6 s, whether or not the last one has claimed yet (a claim
# takes 5 s): a container in a restart loop.
t0=$(date +%s%N)
for k in $(seq 10); do
  before=$(claims3)
  "$DOCKER" restart -t 1 "$r3" > /dev/null || fail "docker restart $k failed"
  while (( $(date +%s%N) - t0 < k * 6000000000 )); do sleep 0.1; done
done
restart_s=$(( ($(date +%s%N) - t0) / 1000000000 ))
for ((i = 0; i < 40; i++)); do
  [ "$(claims3_last)" -ge 1 ] && break
  sleep 0.5
done
[ "$(claims3_last)" = 1 ] || fail "robot 3's container did not claim id 3 (once) after its last restart"
others=$("$DOCKER" logs "$r3" 2>&1 | grep "\\] claimed this id" | grep -vc "\\[robot 3\\]" || true)
[ "$others" = 0 ] || fail "robot 3's container claimed another id $others time(s) while restarting"
for c in $(dc ps -q robot); do
  [ "$c" = "$r3" ] && continue
  n=$("$DOCKER" logs "$c" 2>&1 | grep -c "\\] claimed this id" || true)
  [ "$n" = 1 ] || fail "container $c claimed $n times while robot 3 restarted (expected once); restarts $("$DOCKER" inspect -f '{{.RestartCount}}' "$c"), its log around the claims: $("$DOCKER" logs -t "$c" 2>&1 | grep -B4 -A1 -i 'claimed this id\|error\|giving way\|terminat\|abort\|signal' | tail -30)"
done
echo "ok: robot 3's container restarted 10 times in $restart_s s: $(claims3) claims over 11 starts, all of id 3, the last start's included; no other robot moved"

# A newcomer, knowing only the new server: every id is held, so it stands by.
earlier=$(dc ps -q robot)
dc up -d --no-recreate --scale robot=10 > "$WORK/up-late.log" 2>&1 || fail "scaling up a tenth robot container failed"
late=""
for c in $(dc ps -q robot); do grep -q "$c" <<< "$earlier" || late=$c; done
[ -n "$late" ] || fail "no new robot container after scaling up"
for ((i = 0; i < 30; i++)); do
  [ "$("$DOCKER" logs "$late" 2>&1 | grep -c "standing by as a spare")" -ge 1 ] && break
  sleep 0.5
done
[ "$("$DOCKER" logs "$late" 2>&1 | grep -c "standing by as a spare")" = 1 ] ||
  fail "the container scaled up after the move should see ids 1-9 held and stand by: $("$DOCKER" logs "$late" 2>&1 | tail -3)"
wait_world 150 || fail "real time: the world did not finish"
logs_of world
code=$("$DOCKER" inspect -f '{{.State.ExitCode}}' "$(dc ps -q world)")
[ "$code" = 0 ] || fail "real time: the world exited $code: $(tail -2 "$WORK/world.log")"
[ "$(json "$SHOAL_OUT/world.json" "d['complete']")" = True ] || fail "real time: the run is not complete"
"$BUILD/shoal" history check "$SHOAL_OUT/events" > "$WORK/history5.log" 2>&1 ||
  fail "the real-time run's history breaks an invariant: $(grep -m3 'violation\|error' "$WORK/history5.log")"
# The learning loop in containers: robot 5 asked, a worker acknowledged and
# pushed, and the robot ran what it got.
logs_of robot
logs_of farm-1
logs_of farm-2
grep -q "\[robot 5\] asking the farm: request" "$WORK/robot.log" || fail "robot 5 never asked the farm after its ear was fouled"
grep -q "\[robot 5\] request [0-9]* acknowledged by worker [12]" "$WORK/robot.log" || fail "no worker acknowledged robot 5's request"
grep -Eq "\[robot 5\] controller v([2-9]|[1-9][0-9]+) " "$WORK/robot.log" || fail "robot 5 never ran a controller after v1"
grep -q "request [0-9]* done: v[0-9]* pushed to robot 5" "$WORK/farm-1.log" "$WORK/farm-2.log" ||
  fail "no worker pushed a controller to robot 5"
grep -q "[1-9][0-9]* request(s) acknowledged" "$WORK/history5.log" || fail "the history holds no acknowledged request"
echo "ok: a container scaled up after the move found the fleet through the new server and stood by; robot 5 asked the farm and ran what it pushed; the real-time run completed: $(json "$SHOAL_OUT/world.json" "f\"mean {d['mean_distance_m']:.2f} m, worst {max(p['max'] for p in d['pairs']):.2f} m, lost-leader {d['lost_leader_events']}, missing {d['missing_actions']}, late {d['late_actions']}\""); history: $(head -1 "$WORK/history5.log")"
