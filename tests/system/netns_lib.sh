# Sourced by the tests that run services in a private network namespace (root needed).
# private_netns PREFIX: creates namespace $ns (PREFIX_<pid>, loopback up) and a work folder
# $work; on exit every process in the namespace is killed and both are removed.
# in_ns CMD...: runs CMD inside the namespace.
private_netns() {
  ns=$1_$$
  work=$(mktemp -d)
  trap _private_netns_cleanup EXIT
  if ! ip netns add "$ns"; then
    echo "FAIL: cannot create a network namespace (needs root and iproute2)"
    exit 1
  fi
  ip -n "$ns" link set lo up
}
_private_netns_cleanup() {
  ip netns pids "$ns" 2>/dev/null | xargs -r kill 2>/dev/null || true
  sleep 0.5
  ip netns del "$ns" 2>/dev/null || true
  rm -rf "$work"
}
in_ns() { ip netns exec "$ns" "$@"; }
