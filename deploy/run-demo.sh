#!/usr/bin/env bash
# The main job: sets up (deploy/setup.sh) and runs roachlab on the simulator.
#
# What runs today (the planner and the wire-level simulator services are still being built, see
# docs/status.md):
#   1. the topic table with the QoS each topic gets from deploy/qos/roachlab_qos.xml;
#   2. the control path's DDS behaviour between two processes on loopback: a 10 Hz MotorCommand
#      stream that stops, and the reader's deadline and liveliness events firing on time.
# usage: deploy/run-demo.sh [setup.sh options...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
"$here/setup.sh" "$@"
build="$root/build"
export ROACHLAB_TRANSPORT=loopback

echo
echo "== topics and QoS (roachlab topics)"
"$build/services/roachlab/roachlab" topics

echo
echo "== control path over DDS: a command stream that stops, seen by a second process"
"$build/tests/integration/two_process_test" --gtest_brief=0 2>&1 | grep -E "^\[ +(RUN|OK|FAILED) +\]|PASSED|FAILED"
