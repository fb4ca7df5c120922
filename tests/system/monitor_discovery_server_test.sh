#!/usr/bin/env bash
# `roachlab monitor` through a Fast DDS discovery server: in a private network namespace whose
# loopback has no multicast (so simple discovery finds nobody), sim and mocap run on the udp
# transport as clients of fast-discovery-server (ROS_DISCOVERY_SERVER, which Fast DDS honours),
# and the monitor, a SUPER_CLIENT of the same server, must list both participants and the pose
# stream (90-140 Hz; the sim paces it at 120). Without the variable it must find nobody (the
# control). Root needed.
# usage: monitor_discovery_server_test.sh <sim> <mocap> <roachlab> <qos file>
set -euo pipefail
sim=$1 mocap=$2 roachlab=$3 qos=$4
if ! command -v fast-discovery-server >/dev/null; then
  echo "FAIL: fast-discovery-server not found (Debian package fastdds-tools)"
  exit 1
fi
# shellcheck source=netns_lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/netns_lib.sh"
private_netns roachlab_ds
run() { in_ns "$@"; }
export ROS_DISCOVERY_SERVER=127.0.0.1:11811
common=(--transport udp --domain 94 --qos-file "$qos" --log-level warn --host-name lab3)
run fast-discovery-server -i 0 -l 127.0.0.1 -p 11811 >"$work/server.log" 2>&1 &
sleep 1
run "$sim" "${common[@]}" --radio-link "$work/radio0" --natnet-port 16144 --camera-rate 0 \
  --ground-truth-rate 0 >"$work/sim.log" 2>&1 &
sleep 1
run "$mocap" "${common[@]}" --server 127.0.0.1 --command-port 16144 --interface 127.0.0.1 \
  >"$work/mocap.log" 2>&1 &
sleep 2
run "$roachlab" "${common[@]}" monitor participants --wait 4 | tee "$work/participants.txt"
run "$roachlab" "${common[@]}" monitor rates --window 2 --topic roach/rigid_body_pose --json \
  >"$work/rates.json"
env -u ROS_DISCOVERY_SERVER ip netns exec "$ns" "$roachlab" "${common[@]}" monitor participants \
  --wait 3 --json >"$work/alone.json"
rate=$(/usr/bin/python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).readline())["rate_hz"])' \
  "$work/rates.json")
alone=$(/usr/bin/python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["participants"]))' \
  "$work/alone.json")
echo "through the server: pose at $rate Hz; without it: $alone participant(s) discovered"
fail=0
for p in sim@lab3 mocap@lab3; do
  grep -q "^$p " "$work/participants.txt" || { echo "FAIL: $p not listed"; fail=1; }
done
/usr/bin/python3 -c 'import sys; r=float(sys.argv[1]); sys.exit(0 if 90 <= r <= 140 else 1)' "$rate" ||
  { echo "FAIL: pose rate $rate Hz"; fail=1; }
[ "$alone" = 0 ] || { echo "FAIL: without the server the monitor still found participants"; fail=1; }
if [ "$fail" != 0 ]; then
  tail -5 "$work"/*.log
  exit 1
fi
echo PASS
