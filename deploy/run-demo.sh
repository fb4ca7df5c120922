#!/usr/bin/env bash
# The main job: sets up (deploy/setup.sh) and runs the lab stack on the simulator.
#
# Today (see docs/status.md for what each issue has reached) it:
#   1. starts the simulator twin, radio_gateway and mocap as separate processes
#      (deploy/sim-lab.sh), talking over the wire formats of the real lab;
#   2. drives the robot through the DDS control path with `roachlab drive` (straight, then a
#      left turn) and shows every service's health with `roachlab status`;
#   3. stops the stack (the gateway stops the robot first).
# The learned-model MPC following a path replaces step 2 when the planner lands (issue 7).
# usage: deploy/run-demo.sh [setup.sh options...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
"$here/setup.sh" "$@"
export ROACHLAB_BUILD="$root/build" ROACHLAB_TRANSPORT=loopback ROACHLAB_DOMAIN=${ROACHLAB_DOMAIN:-42}
roachlab="$root/build/services/roachlab/roachlab"

echo
echo "== topics and QoS"
"$roachlab" topics --markdown
echo
echo "== starting the simulator lab"
"$here/sim-lab.sh" start
trap '"$here/sim-lab.sh" stop' EXIT
sleep 2
echo
echo "== driving: 3 s straight at 6 rev/s, then 2 s turning left (left 3, right 7 rev/s)"
"$roachlab" drive --left 6 --right 6 --duration 3 --log-level warn
"$roachlab" drive --left 3 --right 7 --duration 2 --log-level warn
sleep 1.2
echo
echo "== service health (counters)"
"$roachlab" status --counters || true
