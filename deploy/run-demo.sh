#!/usr/bin/env bash
# The main job: sets up (deploy/setup.sh), then on the simulator
#   1. collects random-policy data on carpet and trains the paper's plain dynamics model
#      (reused from out/ on later runs),
#   2. follows the straight and left paths with the learned-model MPC in the lockstep simulator
#      and with the differential-drive baseline, prints the paper's cost and writes plots of
#      desired vs executed path to out/,
#   3. runs the live stack as separate processes over DDS — sim, radio_gateway, mocap and the
#      planner with the learned model — 80 steps of the straight path (its cost and a plot of
#      desired vs executed path, out/live_straight.png), then every service's health. DDS
#      Security is on: each process has its own identity (deploy/sim-lab.sh, docs/security.md).
# usage: deploy/run-demo.sh [setup.sh options...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
"$here/setup.sh" "$@"
export ROACHLAB_BUILD="$root/build" ROACHLAB_TRANSPORT=loopback ROACHLAB_DOMAIN=${ROACHLAB_DOMAIN:-42}
bin="$root/build/services"
roachlab="$bin/roachlab/roachlab"
out="$root/out"
mkdir -p "$out"

echo
echo "== 1. data and model (carpet, 200 rollouts x 50 steps, plain model, 50 epochs)"
if [ ! -f "$out/carpet_plain.model" ]; then
  "$roachlab" collect --terrain carpet --rollouts 200 --out "$out/carpet200"
  "$roachlab" train --data "$out/carpet200" --model plain --out "$out/carpet_plain.model" |
    awk 'NR % 10 == 0 || /model,/'
else
  echo "reusing $out/carpet_plain.model"
fi

echo
echo "== 2. path following in the lockstep simulator (3 runs each, the live stack's 25 ms command delay)"
for path in straight left; do
  "$roachlab" follow --model "$out/carpet_plain.model" --path "$path" \
    --path-scale 0.5 --runs 3 --max-steps 120 --plot "$out/mpc_$path.png" | tail -1
  "$roachlab" follow --planner diff --path "$path" --path-scale 0.5 --runs 3 --max-steps 120 \
    --plot "$out/diff_$path.png" | tail -1
done
echo "plots: $out/mpc_straight.png $out/mpc_left.png $out/diff_straight.png $out/diff_left.png"

echo
echo "== 3. the live stack over DDS: sim, radio_gateway, mocap, planner (default MPPI, straight path)"
"$here/sim-lab.sh" start
trap '"$here/sim-lab.sh" stop' EXIT
planner_id=$("$here/sim-lab.sh" bundle planner)
monitor_id=$("$here/sim-lab.sh" bundle monitor)
sleep 2
"$bin/planner/planner" --security "$planner_id" --model "$out/carpet_plain.model" --path straight \
  --path-scale 0.5 --max-steps 80 --plot "$out/live_straight.png" >"$out/planner.log" 2>&1 &
planner=$!
sleep 12
"$roachlab" --security "$monitor_id" status --counters || true
kill -TERM "$planner"
wait "$planner" || true
grep -E "the paper's cost|plot:" "$out/planner.log" | sed 's/^.*info: /planner: /' || {
  echo "the planner did not finish its 80 steps (log: $out/planner.log)"
}
