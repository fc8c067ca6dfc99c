#!/usr/bin/env bash
# Network and process faults against a 5-robot line on "hosts" of their own
# (network namespaces on one bridge, Fast DDS over UDP), one run per fault:
# loss of every UDP datagram a robot sends or receives (iptables' statistic
# match: the kernel here has no netem), a delay of each of them
# (shoal-netdelay on NFQUEUE), a partition between the robots and
# the world, or the robots and the farm, healed after 10 s, SIGSTOP/SIGCONT
# and SIGKILL of a robot, the world, the console, a farm worker and the
# discovery server, and a discovery server back on a new address. Each row:
# the formation's mean and worst distance, lost-leader events, ticks per
# second, missing and late actions, resends, the fleet's history (shoal
# history check) and, in lockstep, whether the poses equal the in-process
# run's.
#   fault_matrix.sh BUILD            every row; prints the table (deploy/README.md)
#   fault_matrix.sh BUILD --only P   the rows whose fault name contains P
#   fault_matrix.sh BUILD --quick    lockstep at 40 % loss, real time at 20 % loss
#                                    and at 50 ± 20 ms delay, asserted
#                                    (ctest: integration_faults_netns)
# Needs root (ip netns); exits 77 (ctest: skipped) saying why otherwise.
QUICK=0 ONLY=""
[ "${2:-}" = --quick ] && QUICK=1
[ "${2:-}" = --only ] && ONLY=${3:?--only needs a pattern}
. "$(dirname "$0")/lib.sh" "$1"
. "$(dirname "$0")/netns_lib.sh"
command -v iptables > /dev/null || skip "no iptables (loss is injected with its statistic match)"
[ -x "$BUILD/shoal-netdelay" ] || skip "no shoal-netdelay in $BUILD (built when libnetfilter-queue-dev is installed: tools/install-deps)"
netns_setup
[ $QUICK = 1 ] || command -v fast-discovery-server > /dev/null ||
  skip "no fast-discovery-server for the discovery server's rows (fastdds-tools; tools/install-deps installs it)"
ROBOTS=(robot1 robot2 robot3 robot4)
# world .1, console .2, robots .3-.6, farm .7, ds .8, ds2 .9
lan world console "${ROBOTS[@]}" farm ds ds2
# Real time: 30 s measured after the first 30 s. Lockstep under loss or delay
# runs at ~10 ticks/s: its runs are shorter, compared with an in-process run
# of the same length.
S_rt=$WORK/real-time.txtpb
S_ls=$WORK/lockstep.txtpb
cat > "$S_rt" <<'SCEN'
formation { kind: LINE robots: 5 minutes: 1 course: "two_lap" loop_course: true seed: 5 }
distributed { start_timeout_s: 60 }
SCEN
lockstep_minutes=0.75
[ $QUICK = 1 ] && lockstep_minutes=0.25
# A start under 40 % loss is slow: a reliable transient-local sample may take
# most of a minute (robot 4's assignment once took 59 s), and lockstep must
# wait for every robot; the row is about exactness, not the start.
sed "s/minutes: 1 /minutes: $lockstep_minutes /; s/start_timeout_s: 60/start_timeout_s: 150/" "$S_rt" > "$S_ls"
# The farm's rows: robot 2's left ear fouled at 10 s; it notices, records 4 s
# and asks the farm (a worker in a namespace of its own) while it goes on.
S_farm=$WORK/farm.txtpb
cat > "$S_farm" <<'SCEN'
formation {
  kind: LINE robots: 5 minutes: 1 course: "two_lap" loop_course: true seed: 5
  events { at_s: 10 robot: 2 left_gain: 0.3 }
}
distributed { start_timeout_s: 60 }
anytime { enabled: true record_s: 4 warmup_s: 5 }
SCEN
"$BUILD/shoal" formation --config "$S_ls" --network "$NET" --controller network --trace "$WORK/inproc.trace" \
  --no-plot -o "$WORK/inproc" > "$WORK/inproc.log" 2>&1 || fail "in-process run failed"

# loss NS P: drop a fraction P of the UDP datagrams into and out of namespace NS.
loss() {
  local ns=$TAG-$1 chain
  for chain in INPUT OUTPUT; do
    ip netns exec "$ns" iptables -A "$chain" -p udp -m statistic --mode random --probability "$2" -j DROP
  done
}
# delay NS MS JITTER: hold every UDP datagram into and out of NS for MS ± JITTER
# ms (shoal-netdelay on an NFQUEUE queue of the namespace's own).
DELAYERS=()
delay() {
  local ns=$TAG-$1 chain
  for chain in INPUT OUTPUT; do
    ip netns exec "$ns" iptables -A "$chain" -p udp -j NFQUEUE --queue-num 5 --queue-bypass
  done
  ip netns exec "$ns" "$BUILD/shoal-netdelay" --queue 5 --delay-ms "$2" --jitter-ms "$3" --seed "${#DELAYERS[@]}" \
    > "$WORK/netdelay-$1.log" 2>&1 & DELAYERS+=($!)
}
clear_rules() {
  local h p
  # TERM, not INT: a background job of a script starts with SIGINT ignored.
  for p in "${DELAYERS[@]:-}"; do [ -n "$p" ] && { kill -TERM "$p" 2> /dev/null; wait "$p" 2> /dev/null || true; }; done
  DELAYERS=()
  for h in world console "${ROBOTS[@]}" farm; do
    ip netns exec "$TAG-$h" iptables -F INPUT
    ip netns exec "$TAG-$h" iptables -F OUTPUT
  done
}
# partition ON|OFF [HOST]: HOST's namespace (the world's by default) drops
# everything to and from the robots.
partition() {
  local op=-A i h=${2:-world}
  [ "$1" = off ] && op=-D
  for i in 3 4 5 6; do
    ip netns exec "$TAG-$h" iptables $op INPUT -s "10.77.0.$i" -j DROP
    ip netns exec "$TAG-$h" iptables $op OUTPUT -d "10.77.0.$i" -j DROP
  done
}

# start_ds DIR LOG: the discovery server on ds (.8), id 8 (its address's last
# byte). DS_BACKUP=1: a backup server, which keeps what it has discovered in
# a file in DIR/ds-state and reads it back when it is started there again.
# Backgrounded by the caller; exec, so that $! is the server.
start_ds() {
  local backup=()
  mkdir -p "$1/ds-state"
  cd "$1/ds-state"
  [ "${DS_BACKUP:-0}" = 1 ] && backup=(-b)
  exec ip netns exec "$TAG-ds" fast-discovery-server -i 8 -l 10.77.0.8 -p 11811 "${backup[@]}" > "$1/$2" 2>&1
}

ROWS=()
# run NAME CLOCK [ACTION]: one formation, every process in its namespace;
# ACTION (a function name) runs in the background once the world ticks.
# VIA_DS=1: every process finds the others through a discovery server (ds,
# by name); WITH_FARM=1: the farm's scenario, and a farm worker.
run() {
  local name=$1 clock=$2 action=${3:-} dir="$WORK/${1//\//-} ($2)" w i S=$S_rt
  if [ -n "$ONLY" ] && [[ $name != *"$ONLY"* ]]; then clear_rules; return 0; fi
  [ "$clock" = lockstep ] && S=$S_ls
  [ "${WITH_FARM:-0}" = 1 ] && S=$S_farm
  rm -rf "$dir"
  mkdir -p "$dir/events"
  local common=(--scenario "$S" --domain "$DOMAIN" --dds fastdds --fastdds-transport udp)
  RUN_COMMON=("${common[@]}")  # the fault actions' restarts
  if [ "${VIA_DS:-0}" = 1 ]; then
    name_ip ds 10.77.0.8
    start_ds "$dir" ds.log & DSP=$!
    PIDS+=($DSP)
    export SHOAL_DISCOVERY_SERVER=ds
  fi
  if [ "${WITH_FARM:-0}" = 1 ]; then
    ip netns exec "$TAG-farm" "$BUILD/shoal-farm" --worker 1 --spool "$dir/spool" "${common[@]}" \
      --event-log "$dir/events/farm-1.jsonl" > "$dir/farm.log" 2>&1 & F=$!
    PIDS+=($F)
  fi
  # Under loss in lockstep the world re-sends a tick's readings every tick
  # (not every 0.2 s), and a robot whose statuses come late is not yet gone.
  local world_set=()
  [ "$clock" = lockstep ] && [ "$name" != none ] && world_set=(--set 'distributed { resend_s: 0.02 robot_timeout_s: 5 }')
  # Across a 10 s partition the lockstep world waits longer than the partition lasts.
  [ "$clock" = lockstep ] && [[ $name == partition* ]] && world_set=(--set 'distributed { resend_s: 0.02 robot_timeout_s: 20 }')
  ip netns exec "$TAG-world" "$BUILD/shoal-world" "${common[@]}" "${world_set[@]}" --clock "$clock" --trace "$dir/world.trace" \
    --report "$dir/world.json" --event-log "$dir/events/world.jsonl" > "$dir/world.log" 2>&1 & w=$!
  ip netns exec "$TAG-console" "$BUILD/shoal-console" "${common[@]}" --autopilot --network "$NET" \
    --event-log "$dir/events/console.jsonl" > "$dir/console.log" 2>&1 & C=$!
  PIDS+=($C)
  for i in 1 2 3 4; do
    ip netns exec "$TAG-robot$i" "$BUILD/shoal-robot" --id $i "${common[@]}" \
      --event-log "$dir/events/robot$i.jsonl" > "$dir/robot$i.log" 2>&1 & PIDS+=($!)
    eval "R$i=\$!"
  done
  W=$w
  local a=""
  if [ -n "$action" ]; then
    wait_for_log "$dir/world.log" 60 "running" && { "$action" "$dir" & a=$!; }
  fi
  local rc=0
  wait $w || rc=$?
  # A killed world's replacement runs inside the action: its run is the row's.
  [ "$action" = kill_world ] && [ -n "$a" ] && { wait "$a" || rc=$?; }
  [ -n "$a" ] && { kill "$a" 2> /dev/null || true; wait "$a" 2> /dev/null || true; }
  [ -f "$dir/restarted.pid" ] && PIDS+=($(cat "$dir/restarted.pid"))
  local p
  for p in "${PIDS[@]}"; do kill -CONT "$p" 2> /dev/null || true; kill -INT "$p" 2> /dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2> /dev/null || true; done
  PIDS=()
  clear_rules
  unset SHOAL_DISCOVERY_SERVER
  rm -f "$dir/restarted.pid"
  local verdict exact="-"
  if "$BUILD/shoal" history check "$dir/events" > "$dir/history.txt" 2>&1; then
    verdict=ok
    # The farm's rows: what the loop did, from the history's summary.
    [ "${WITH_FARM:-0}" = 1 ] && verdict="ok: $(head -1 "$dir/history.txt" | sed 's/^[0-9]* event log(s), [0-9]* events: //')"
  else
    verdict="FAILED ($(grep -c '^violation' "$dir/history.txt" || true) violations)"
  fi
  if [ "$clock" = lockstep ]; then
    if cmp -s "$WORK/inproc.trace" "$dir/world.trace"; then exact=yes; else exact=no; fi
  fi
  # What the history cannot say: whether a restarted robot 2 found the
  # others again, and how many processes followed the server to .9.
  # Rejoined: it got its assignment and its controller again; its distance
  # at the end says whether its readings and actions flowed again too.
  if [ -f "$dir/robot2-restarted.log" ]; then
    local d2="?"
    [ -f "$dir/world.json" ] && d2=$(json "$dir/world.json" "'%.1f' % [p['final'] for p in d['pairs'] if p['follower'] == 2][0]")
    local r2=$dir/robot2-restarted.log
    if grep -q "follows robot 1" "$r2" && grep -q "controller v[0-9]* .* active" "$r2"; then
      verdict+="; robot 2 rejoined, $d2 m behind at the end"
    elif grep -q "follows robot 1" "$r2"; then
      verdict+="; robot 2 got its assignment but NO controller, $d2 m behind at the end"
    else
      verdict+="; robot 2 did NOT rejoin"
    fi
  fi
  if [ -f "$dir/ds2.log" ]; then
    verdict+="; $(cat "$dir"/*.log | grep -c "discovery server ds:11811 is now at 10.77.0.9" || true)/6 followed ds to .9"
  fi
  if [ ! -f "$dir/world.json" ]; then
    ROWS+=("| $name | $clock | world exited $rc, no report | | | | | | | $verdict | $exact |")
    return 0
  fi
  ROWS+=("$(/usr/bin/python3 - "$dir/world.json" "$name" "$clock" "$verdict" "$exact" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
name, clock, verdict, exact = sys.argv[2:6]
worst = max(p['max'] for p in d['pairs'])
print(f"| {name} | {clock} | {d['mean_distance_m']:.2f} | {worst:.2f} | {d['lost_leader_events']} | "
      f"{d['ticks_per_second']:.0f} | {d['missing_actions']} | {d['late_actions']} | {d['resends']} | {verdict} | {exact} |")
PY
)")
}

# Fault actions (run once the world ticks; $1 is the run's folder).
# In lockstep the whole run takes about a second: the partition starts at once.
partition_10s() {
  if [[ $1 == *lockstep* ]]; then sleep 0.2; else sleep 10; fi
  partition on
  sleep 10
  partition off
}
# pause_3s AFTER PID: PID stopped AFTER seconds in, continued 3 s later.
pause_3s() { sleep "$1"; kill -STOP "$2"; sleep 3; kill -CONT "$2"; }
# respawn DIR PID HOST LOG CMD...: PID SIGKILLed, and CMD started in HOST's
# namespace 2 s later (output in DIR/LOG, its pid noted for the run's end).
respawn() {
  local dir=$1 pid=$2 host=$3 log=$4
  shift 4
  kill -KILL "$pid"
  sleep 2
  ip netns exec "$TAG-$host" "$@" > "$dir/$log" 2>&1 &
  echo $! >> "$dir/restarted.pid"
}
stop_robot_3s() { pause_3s 10 "$R2"; }
stop_world_3s() { pause_3s 10 "$W"; }
# The world SIGKILLed 10 s in and started again 2 s later: a new world, from
# tick 0, which the running robots and console must take up; the row is its run.
kill_world() {
  sleep 10
  respawn "$1" "$W" world world-restarted.log "$BUILD/shoal-world" "${RUN_COMMON[@]}" --clock real-time \
    --trace "$1/world.trace" --report "$1/world.json" --event-log "$1/events/world.jsonl"
  wait
}
# restart_robot2 DIR: robot 2 SIGKILLed and started again 2 s later.
restart_robot2() {
  respawn "$1" "$R2" robot2 robot2-restarted.log "$BUILD/shoal-robot" --id 2 "${RUN_COMMON[@]}" \
    --event-log "$1/events/robot2.jsonl"
}
kill_robot() { sleep 10; restart_robot2 "$1"; sleep 30; }
stop_console_3s() { pause_3s 10 "$C"; }
kill_console() {
  sleep 10
  respawn "$1" "$C" console console-restarted.log "$BUILD/shoal-console" "${RUN_COMMON[@]}" --autopilot --network "$NET" \
    --event-log "$1/events/console.jsonl"
  sleep 30
}
# The farm's faults: robot 2 notices at ~13 s and asks at ~17 s.
partition_farm_10s() { sleep 12; partition on farm; sleep 10; partition off farm; }
stop_farm_3s() { pause_3s 16 "$F"; }
kill_farm() {
  sleep 16
  respawn "$1" "$F" farm farm-restarted.log "$BUILD/shoal-farm" --worker 1 --spool "$1/spool" "${RUN_COMMON[@]}" \
    --event-log "$1/events/farm-1.jsonl"
  sleep 30
}
# The discovery server's faults; 10 s later robot 2 is restarted, and can
# find the others only through the server as it is then.
stop_ds_3s() { pause_3s 10 "$DSP"; sleep 7; restart_robot2 "$1"; sleep 20; }
kill_ds() {
  sleep 10
  kill -KILL "$DSP"
  sleep 2
  start_ds "$1" ds-restarted.log &
  echo $! >> "$1/restarted.pid"
  sleep 8
  restart_robot2 "$1"
  sleep 20
}
move_ds() {
  sleep 10
  respawn "$1" "$DSP" ds2 ds2.log fast-discovery-server -i 9 -l 10.77.0.9 -p 11811
  name_ip ds 10.77.0.9
  sleep 8
  restart_robot2 "$1"
  sleep 20
}

if [ $QUICK = 1 ]; then
  for h in "${ROBOTS[@]}"; do loss "$h" 0.4; done
  run "loss 40 %" lockstep
  for h in "${ROBOTS[@]}"; do loss "$h" 0.2; done
  run "loss 20 %" real-time
  for h in "${ROBOTS[@]}"; do delay "$h" 50 20; done
  run "delay 50 ± 20 ms" real-time
else
  run "none" lockstep
  run "none" real-time
  for p in 10 20 40; do
    for h in "${ROBOTS[@]}"; do loss "$h" "0.$p"; done
    run "loss $p %" lockstep
    for h in "${ROBOTS[@]}"; do loss "$h" "0.$p"; done
    run "loss $p %" real-time
  done
  for h in "${ROBOTS[@]}"; do delay "$h" 50 20; done
  run "delay 50 ± 20 ms" real-time
  for h in "${ROBOTS[@]}"; do delay "$h" 50 20; done
  run "delay 50 ± 20 ms" lockstep
  run "partition robots / world 10 s" real-time partition_10s
  run "partition robots / world 10 s" lockstep partition_10s
  run "SIGSTOP robot 2 for 3 s" real-time stop_robot_3s
  run "SIGSTOP world for 3 s" real-time stop_world_3s
  run "SIGKILL world, restarted 2 s later" real-time kill_world
  run "SIGKILL robot 2, restarted 2 s later" real-time kill_robot
  run "SIGSTOP console for 3 s" real-time stop_console_3s
  run "SIGKILL console, restarted 2 s later" real-time kill_console
  WITH_FARM=1 run "farm: no fault" real-time
  WITH_FARM=1 run "farm: partition robots / farm 10 s" real-time partition_farm_10s
  WITH_FARM=1 run "farm: SIGSTOP the worker for 3 s" real-time stop_farm_3s
  WITH_FARM=1 run "farm: SIGKILL the worker, restarted 2 s later" real-time kill_farm
  VIA_DS=1 run "ds: no fault" real-time
  VIA_DS=1 run "ds: SIGSTOP for 3 s, robot 2 restarted after" real-time stop_ds_3s
  VIA_DS=1 run "ds: SIGKILL, restarted 2 s later, robot 2 restarted after" real-time kill_ds
  VIA_DS=1 DS_BACKUP=1 run "ds (backup): SIGKILL, restarted 2 s later, robot 2 restarted after" real-time kill_ds
  VIA_DS=1 run "ds: back on a new address, robot 2 restarted after" real-time move_ds
fi

echo "| fault | clock | mean d [m] | worst d [m] | lost-leader | ticks/s | missing actions | late actions | resends | history | poses = in-process |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
printf '%s\n' "${ROWS[@]}"
if [ $QUICK = 1 ]; then
  L40="$WORK/loss 40 % (lockstep)" L20="$WORK/loss 20 % (real-time)" D50="$WORK/delay 50 ± 20 ms (real-time)"
  [ "$(json "$L40/world.json" "d['complete']")" = True ] || fail "lockstep at 40 % loss did not complete"
  cmp -s "$WORK/inproc.trace" "$L40/world.trace" || fail "lockstep at 40 % loss: poses differ from the in-process run"
  [ "$(json "$L40/world.json" "d['resends'] > 0")" = True ] || fail "40 % loss but no resend: was the loss applied?"
  [ "$(json "$L20/world.json" "d['lost_leader_events']")" = 0 ] || fail "real time at 20 % loss: a robot lost its leader"
  [ "$(json "$D50/world.json" "d['lost_leader_events']")" = 0 ] || fail "real time at 50 ms delay: a robot lost its leader"
  grep -q "packets delayed, mean 5[0-9]\.\|packets delayed, mean 4[5-9]\." "$WORK"/netdelay-robot1.log || fail "the delayer did not delay: $(cat "$WORK"/netdelay-robot1.log)"
  for d in "$L40" "$L20" "$D50"; do
    "$BUILD/shoal" history check "$d/events" > /dev/null || fail "$d: the history breaks an invariant: $(cat "$d/history.txt")"
  done
  echo "ok: lockstep exact at 40 % loss; real time at 20 % loss and at 50 ± 20 ms delay, no lost leader; histories hold"
fi
