#!/usr/bin/env bash
# An independent tool sees the same traffic as `roachlab monitor`: Wireshark's RTPS dissector
# (tshark) on a capture of the loopback of a private network namespace in which sim,
# radio_gateway, mocap and the planner run, must list the project's topics and types, and the
# same topic names as `roachlab monitor topics`. Root needed (network namespace). tshark is part
# of the project's machine (deploy/packages.txt): without it the test fails, it is not skipped.
# usage: monitor_tshark_test.sh <sim> <radio_gateway> <mocap> <planner> <roachlab> <qos file>
set -euo pipefail
sim=$1 gateway=$2 mocap=$3 planner=$4 roachlab=$5 qos=$6
if ! command -v tshark >/dev/null; then
  echo "FAIL: tshark is not installed; deploy/packages.txt lists it (apt-get install tshark," \
    "or deploy/setup.sh)"
  exit 1
fi
# shellcheck source=netns_lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/netns_lib.sh"
private_netns roachlab_tshark
run() { in_ns "$@"; }
common=(--transport loopback --domain 92 --qos-file "$qos" --log-level warn --host-name lab1)
# Capture first, so the discovery announcements (which carry topic and type names) are in it.
run tshark -q -i lo -f udp -a duration:9 -w "$work/rtps.pcapng" >"$work/tshark.log" 2>&1 &
tshark_pid=$!
sleep 1.5
run "$sim" "${common[@]}" --radio-link "$work/radio0" --natnet-port 16142 --camera-rate 0 \
  --ground-truth-rate 0 >"$work/sim.log" 2>&1 &
sleep 1
run "$gateway" "${common[@]}" --device "$work/radio0" >"$work/gateway.log" 2>&1 &
run "$mocap" "${common[@]}" --server 127.0.0.1 --command-port 16142 --interface 127.0.0.1 \
  >"$work/mocap.log" 2>&1 &
sleep 1
run "$planner" "${common[@]}" --planner explore >"$work/planner.log" 2>&1 &
run "$roachlab" "${common[@]}" monitor topics --wait 3 --json >"$work/monitor.json"
wait "$tshark_pid" || { echo "FAIL: tshark capture failed"; cat "$work/tshark.log"; exit 1; }

tshark -r "$work/rtps.pcapng" -Y rtps -T fields -e rtps.param.topicName 2>/dev/null |
  tr ',' '\n' | sed '/^$/d' | sort -u >"$work/topics.txt"
tshark -r "$work/rtps.pcapng" -Y rtps -T fields -e rtps.param.typeName 2>/dev/null |
  tr ',' '\n' | sed '/^$/d' | sort -u >"$work/types.txt"
packets=$(tshark -r "$work/rtps.pcapng" -Y rtps 2>/dev/null | wc -l)
echo "tshark: $packets RTPS packets; topics:"; sed 's/^/  /' "$work/topics.txt"
echo "types:"; sed 's/^/  /' "$work/types.txt"
/usr/bin/python3 - "$work/monitor.json" >"$work/monitor_topics.txt" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
for t in doc["topics"]:
    if t["writers"] or t["readers"]:
        print(t["topic"])
PY
sort -u -o "$work/monitor_topics.txt" "$work/monitor_topics.txt"
fail=0
for t in roach/motor_command roach/robot_telemetry roach/rigid_body_pose roach/planner_status \
  roach/service_status roach/path_spec roach/terrain_features roach/sim/control; do
  grep -qx "$t" "$work/topics.txt" || { echo "FAIL: tshark does not list $t"; fail=1; }
done
for t in roach::MotorCommand roach::RobotTelemetry roach::RigidBodyPose roach::ServiceStatus; do
  grep -qx "$t" "$work/types.txt" || { echo "FAIL: tshark does not list type $t"; fail=1; }
done
if ! diff <(grep '^roach/' "$work/topics.txt") "$work/monitor_topics.txt" >"$work/diff.txt"; then
  echo "FAIL: tshark and roachlab monitor list different topics (< tshark, > monitor):"
  cat "$work/diff.txt"
  fail=1
fi
if [ "$fail" != 0 ]; then
  tail -5 "$work"/*.log
  exit 1
fi
echo "PASS: tshark lists the same $(wc -l <"$work/monitor_topics.txt") topics as roachlab monitor"
