#!/usr/bin/env bash
# Does a secured service grow with refused strangers? (docs/security.md "Leaks on refused
# handshakes"): starts the secured one-host sim lab (deploy/sim-lab.sh), makes a second lab's CA
# with a planner identity, and runs `roachlab drive` with that foreign identity N times (each
# handshake is refused); prints the radio_gateway's RSS before, after N/2 and after N.
# usage: refused_handshakes_rss.sh [N]   (in a network namespace with lo up, like the others)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
n=${1:-100}
b=${ROACHLAB_BUILD:-$root/build}/services
export ROACHLAB_DOMAIN=${ROACHLAB_DOMAIN:-62} ROACHLAB_TRANSPORT=${ROACHLAB_TRANSPORT:-loopback}
work=$(mktemp -d)
trap 'bash "$root/deploy/sim-lab.sh" stop --run-dir "$work/run" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
bash "$root/deploy/sim-lab.sh" start --run-dir "$work/run" >/dev/null
bash "$root/deploy/security" init "$work/rogue" --roachlab "$b/roachlab/roachlab" >/dev/null
bash "$root/deploy/security" issue "$work/rogue" planner@x --role planner \
  --roachlab "$b/roachlab/roachlab" >/dev/null
sleep 3
gw=$(cat "$work/run/radio_gateway.pid")
rss() { awk '/VmRSS/ {print $2}' "/proc/$gw/status"; }
echo "radio_gateway RSS before: $(rss) kB"
for i in $(seq "$n"); do
  "$b/roachlab/roachlab" --security "$work/rogue/identities/planner@x" drive --duration 0.1 \
    --wait-ms 400 >/dev/null 2>&1 || true
  [ "$i" = $((n / 2)) ] && echo "after $i refused participants: $(rss) kB"
done
echo "after $n refused participants: $(rss) kB"
