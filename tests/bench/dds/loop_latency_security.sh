#!/usr/bin/env bash
# The control loop's latency with DDS Security off and on (docs/security.md "Cost"): the one-host
# sim lab (deploy/sim-lab.sh) with the learned-model MPPI planner on 80 steps of the straight
# path, off and on alternating, RUNS times; prints the gateway's loop_latency_us p50 / p99 (pose
# stamp to the command arriving at the gateway), its command deadline misses and the path cost.
# usage: loop_latency_security.sh MODEL [RUNS]   (run it in a network namespace with lo up:
#   ip netns add t; ip netns exec t ip link set lo up; ip netns exec t tests/bench/dds/...)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
model=${1:?usage: loop_latency_security.sh MODEL [RUNS]}
runs=${2:-3}
b=${ROACHLAB_BUILD:-$root/build}/services
export ROACHLAB_DOMAIN=${ROACHLAB_DOMAIN:-60} ROACHLAB_TRANSPORT=${ROACHLAB_TRANSPORT:-loopback}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for i in $(seq "$runs"); do
  for s in off on; do
    rd=$work/$s-$i
    bash "$root/deploy/sim-lab.sh" start --run-dir "$rd" --security "$s" >/dev/null
    sp=() mp=()
    if [ "$s" = on ]; then
      sp=(--security "$rd/security/identities/planner@simlab")
      mp=(--security "$rd/security/identities/monitor@simlab")
    fi
    sleep 2
    "$b/planner/planner" "${sp[@]}" --model "$model" --path straight --path-scale 0.5 \
      --max-steps 80 >"$rd/planner.out" 2>&1 &
    p=$!
    sleep 12
    "$b/roachlab/roachlab" "${mp[@]}" status --counters >"$rd/status.txt" 2>&1 || true
    kill -TERM "$p"
    wait "$p" || true
    v() { awk -v k="$1" '$1 == k {print $3}' "$rd/status.txt"; }
    cost=$(sed -n "s/.*the paper's cost \([-0-9.e]*\) per point.*/\1/p" "$rd/planner.out" | tail -n 1)
    echo "run $i security $s: loop_latency p50 $(v loop_latency_us_p50) us p99" \
      "$(v loop_latency_us_p99) us ($(v loop_latency_samples) samples), deadline misses" \
      "$(v command_deadline_misses), cost ${cost:-?}"
    bash "$root/deploy/sim-lab.sh" stop --run-dir "$rd" >/dev/null
  done
done
