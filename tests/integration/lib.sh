# Shared by the integration tests: real binaries, separate processes, a DDS
# domain of their own (concurrent tests must not hear each other), logs kept
# in $WORK and shown on failure, every process stopped on exit.
set -euo pipefail
BUILD=$(cd "$1" && pwd)
shift
SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
NET=$SRC/tests/data/follower.txtpb
# A domain no other running test holds: one lock file per domain, held (by an
# open descriptor) until this test exits. A domain from the PID alone let two
# concurrent tests meet when their PIDs differed by a multiple of the range:
# "robot 1 is already running" from the other test's robot.
DOMAIN=""
for k in $(seq 0 119); do
  d=$(( 100 + ($$ + k) % 120 ))
  exec {DOMAIN_FD}>"/tmp/shoal-it-domain-$d.lock"
  if flock -n "$DOMAIN_FD"; then DOMAIN=$d; break; fi
  exec {DOMAIN_FD}>&-
done
[ -n "$DOMAIN" ] || { echo "FAIL: every DDS domain 100-219 is held by another test" >&2; exit 1; }
WORK=$(mktemp -d /tmp/shoal-it.XXXXXX)
PIDS=()
export SHOAL_DDS=${SHOAL_DDS:-fastdds}

cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do [ -n "$p" ] && kill -INT "$p" 2>/dev/null || true; done
  sleep 0.3
  for p in "${PIDS[@]:-}"; do [ -n "$p" ] && kill -KILL "$p" 2>/dev/null || true; done
  # Segments of SIGKILLed Fast DDS participants; live ones are left alone.
  fastdds shm clean >/dev/null 2>&1 || true
  if [ "${KEEP:-0}" = 1 ]; then echo "kept $WORK" >&2; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  local f
  for f in "$WORK"/*.log "$WORK"/*/*.log; do
    [ -f "$f" ] && { echo "--- $f (last 15 lines)"; tail -15 "$f"; } >&2
  done
  exit 1
}

# json FILE EXPR: evaluates a Python expression over the parsed file as d.
json() { /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$1" "$2"; }

# A 3-robot lockstep line on the two-lap course, written to $S, and its poses
# in one process in $WORK/inproc.trace, which a distributed run of it must
# equal bit for bit. $1: the world's start timeout, s.
inproc_line() {
  S=$WORK/line.txtpb
  cat > "$S" << SCEN
formation { kind: LINE robots: 3 minutes: 0.5 course: "two_lap" seed: 3 }
distributed { clock: LOCKSTEP start_timeout_s: $1 }
SCEN
  "$BUILD/shoal" formation --config "$S" --network "$NET" --controller network --trace "$WORK/inproc.trace" \
    --no-plot -o "$WORK/inproc" > "$WORK/inproc.log" 2>&1 || fail "in-process run failed"
}

# Waits up to $2 seconds for file $1 to contain the pattern $3.
wait_for_log() {
  local i
  for ((i = 0; i < $2 * 10; i++)); do
    grep -q -- "$3" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}

# The farm tests' kill: OWNER's worker (pid in W1 or W2) is SIGKILLed a
# second into the job that `shoal farm ask` (pid ASK-PID) waits for in OUT;
# OTHER must finish it with one controller. Sets KILL_S: kill to done, s.
kill_owner_mid_job() {  # out ask-pid
  local out=$1 ask=$2 t0 t1
  sleep 1
  t0=$(date +%s.%N)
  kill -KILL "$(eval echo \$W$OWNER)"
  wait "$ask" || fail "the job was not finished after worker $OWNER was killed: $(cat "$out")"
  t1=$(date +%s.%N)
  grep -q "done (worker $OTHER)" "$out" || fail "worker $OTHER did not finish it: $(cat "$out")"
  grep -q "controllers pushed for request .*: 1$" "$out" || fail "not one controller: $(cat "$out")"
  KILL_S=$(echo "$t1 - $t0" | bc)
}

# Fast DDS shared-memory files (segments and their lock files) that no live
# process maps or holds open. Port files, which Fast DDS keeps and reuses, are
# not counted.
orphan_segments() {
  /usr/bin/python3 - <<'PY'
import glob, os
files = {f for f in glob.glob("/dev/shm/fastrtps_*") if "port" not in os.path.basename(f)}
used = set()
for proc in glob.glob("/proc/[0-9]*"):
    try:
        with open(proc + "/maps") as m:
            for line in m:
                if "/dev/shm/fastrtps_" in line:
                    used.add(line.split()[-1])
        for fd in os.listdir(proc + "/fd"):
            try:
                used.add(os.readlink(proc + "/fd/" + fd))
            except OSError:
                pass
    except OSError:
        pass
print(len(files - used))
PY
}

# make_rogue KEYSTORE OUT: a rogue keystore in OUT: the fleet's identity CA
# and robot 2's real identity, but a governance and permissions signed by a
# CA of its own (made in $WORK/rogue-ca) that grant it shoal/controller. Its
# own checks pass; the fleet's peers check its permissions against the
# fleet's permissions CA.
make_rogue() {
  local ks=$1 out=$2 ca=$WORK/rogue-ca
  "$SRC/tools/make-certs" "$ca" --robots 0 --farm 0 > /dev/null 2>&1 || fail "make-certs (rogue) failed"
  mkdir -p "$out/enclaves/robot-2"
  cp "$ks/identity_ca.cert.pem" "$out/"
  cp "$ca/permissions_ca.cert.pem" "$ca/governance.p7s" "$out/"
  cp "$ks/enclaves/robot-2/cert.pem" "$ks/enclaves/robot-2/key.pem" "$out/enclaves/robot-2/"
  sed 's/CN=console,/CN=robot-2,/' "$ca/enclaves/console/permissions.xml" > "$WORK/rogue-permissions.xml"
  grep -q "<topic>shoal/controller</topic>" "$WORK/rogue-permissions.xml" || fail "the rogue's grant lacks controllers"
  openssl smime -sign -text -in "$WORK/rogue-permissions.xml" -out "$out/enclaves/robot-2/permissions.p7s" \
    -signer "$ca/ca/ca.cert.pem" -inkey "$ca/ca/ca.key.pem" 2> /dev/null || fail "cannot sign the rogue's grant"
}
