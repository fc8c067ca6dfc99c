# Network namespaces as "hosts", for the tests that need several (after
# lib.sh): netns_setup checks for root and a bridge, or exits 77 (ctest:
# skipped) saying why; lan NAME... puts each name in a namespace $TAG-NAME at
# 10.77.0.N on that bridge; every namespace and its processes go on exit.
# name_ip NAME IP makes every namespace's /etc/hosts say that NAME is IP
# (and localhost; ip netns exec mounts /etc/netns/NS/hosts over /etc/hosts):
# the namespaces' DNS, one name.
skip() { echo "SKIP: $*"; exit 77; }
TAG=s$(( $$ % 10000 ))
BR=br$TAG
NSS=()
netns_cleanup() {
  local ns
  for ns in "${NSS[@]:-}"; do [ -n "$ns" ] && ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null; done
  for ns in "${NSS[@]:-}"; do [ -n "$ns" ] && ip netns del "$ns" 2>/dev/null; done
  ip link del "$BR" 2>/dev/null || true
  rm -rf /etc/netns/"$TAG"-*
  rmdir --ignore-fail-on-non-empty /etc/netns 2> /dev/null || true
  if [ "${BR_ACCEPT:-0}" = 1 ]; then iptables -D FORWARD -i "$BR" -o "$BR" -j ACCEPT 2>/dev/null || true; fi
  cleanup
}
netns_setup() {
  [ "$(id -u)" = 0 ] || skip "creating network namespaces needs root (run as root, e.g. in CI)"
  command -v ip > /dev/null || skip "no 'ip' command (iproute2)"
  trap netns_cleanup EXIT
  ip netns add "probe$TAG" 2>/dev/null || skip "cannot create network namespaces here (ip netns add failed)"
  ip netns del "probe$TAG"
  ip link add "$BR" type bridge 2>/dev/null || skip "cannot create a bridge (no permission for network devices here)"
  ip link set "$BR" up
  # Where bridged frames pass through iptables (br_netfilter, loaded by
  # Docker, which also sets FORWARD's policy to DROP), the bridge's own
  # traffic must be let through, or no namespace hears another.
  if [ "$(cat /proc/sys/net/bridge/bridge-nf-call-iptables 2>/dev/null)" = 1 ] && command -v iptables > /dev/null; then
    if iptables -I FORWARD -i "$BR" -o "$BR" -j ACCEPT; then BR_ACCEPT=1; fi
  fi
}
lan() {
  local n=1 h ns
  for h in "$@"; do
    ns=$TAG-$h
    ip netns add "$ns" || fail "ip netns add $ns"
    NSS+=("$ns")
    ip link add "v$TAG$n" type veth peer name eth0 netns "$ns"
    ip link set "v$TAG$n" master "$BR" up
    ip -n "$ns" addr add "10.77.0.$n/24" dev eth0
    ip -n "$ns" link set lo up
    ip -n "$ns" link set eth0 up
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
    n=$((n + 1))
  done
}
name_ip() {
  local ns
  for ns in "${NSS[@]:-}"; do
    [ -n "$ns" ] || continue
    mkdir -p "/etc/netns/$ns"
    # Rewritten in place: the file is bind-mounted into running processes' view.
    printf '127.0.0.1 localhost\n%s %s\n' "$2" "$1" > "/etc/netns/$ns/hosts"
  done
}
