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
#      same poses.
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
compose_cleanup() {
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
rm -rf "$SHOAL_OUT/world.json" "$SHOAL_OUT/world.trace" "$SHOAL_OUT/events"
dc up -d --scale robot=9 > "$WORK/up-ds.log" 2>&1 || fail "docker-compose up (discovery server): $(tail -3 "$WORK/up-ds.log")"
wait_world 120 || fail "discovery server: the world did not finish within 120 s"
logs_of world
code=$("$DOCKER" inspect -f '{{.State.ExitCode}}' "$(dc ps -q world)")
[ "$code" = 0 ] || fail "discovery server: the world exited $code"
cmp "$WORK/inproc.trace" "$SHOAL_OUT/world.trace" || fail "discovery server: poses differ from the in-process run's"
echo "ok: through the discovery server, 9 robot containers: run identical to in-process"
