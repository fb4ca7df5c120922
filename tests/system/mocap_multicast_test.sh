#!/usr/bin/env bash
# mocap receiving NatNet by multicast (239.255.42.99:1511 joined on a chosen interface), against
# the simulator's NatNet server in multicast mode. Loopback on the host has no multicast, so both
# run in a network namespace of their own whose loopback is made multicast-capable (root needed).
# usage: mocap_multicast_test.sh <sim> <mocap> <roachlab> <qos file>
set -euo pipefail
sim=$1 mocap=$2 roachlab=$3 qos=$4
# shellcheck source=netns_lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/netns_lib.sh"
private_netns roachlab_mc
ip -n "$ns" link set lo multicast on
ip -n "$ns" route add 224.0.0.0/4 dev lo
common=(--transport loopback --domain 61 --qos-file "$qos" --log-level warn)
ip netns exec "$ns" "$sim" "${common[@]}" --radio-link "$work/radio0" --natnet-port 16061 \
  --natnet-multicast --camera-rate 0 >"$work/sim.log" 2>&1 &
sleep 1
ip netns exec "$ns" "$mocap" "${common[@]}" --server 127.0.0.1 --command-port 16061 --multicast \
  --interface 127.0.0.1 >"$work/mocap.log" 2>&1 &
sleep 4
ip netns exec "$ns" "$roachlab" "${common[@]}" status --counters >"$work/status.txt" || true
value() {  # service counter
  awk -v s="$1@" -v c="$2" '$1 ~ "^"s {on=1; next} /^[^ ]/ {on=0} on && $1 == c {print $3}' \
    "$work/status.txt"
}
poses=$(value mocap poses_published)
reordered=$(value mocap out_of_order_frames)
malformed=$(value mocap malformed_packets)
sent=$(value sim mocap_frames_sent)
echo "multicast: sim sent ${sent:-?} frames, mocap published ${poses:-?} poses (${reordered:-?} out of order, ${malformed:-?} malformed)"
if [ -z "$poses" ] || [ "$poses" -lt 300 ] || [ "$reordered" != 0 ] || [ "$malformed" != 0 ]; then
  echo "FAIL"; cat "$work/status.txt" "$work/mocap.log"; exit 1
fi
echo "PASS"
