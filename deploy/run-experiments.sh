#!/usr/bin/env bash
# The paper's evaluation in the simulator: sets up (deploy/setup.sh), then runs
# `roachlab experiments` (collect per terrain, train the paper's models, Fig. 5, Table I,
# Table II, Fig. 7 with 10 runs per cell, both cores) and writes the report to docs/results/
# (report.md, results.csv, PNG charts). docs/results/README.md discusses the findings.
# usage: deploy/run-experiments.sh [--smoke] [--out DIR] [other `roachlab experiments` flags]
#        (setup.sh options go in ROACHLAB_SETUP_FLAGS, e.g. ROACHLAB_SETUP_FLAGS=--no-install)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
# shellcheck disable=SC2086
"$here/setup.sh" ${ROACHLAB_SETUP_FLAGS:-}
out="$root/docs/results"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift ;;
    -h|--help) exec "$root/build/services/roachlab/roachlab" experiments --help ;;
    *) args+=("$1") ;;
  esac
  shift
done
exec "$root/build/services/roachlab/roachlab" experiments --out "$out" "${args[@]}"
