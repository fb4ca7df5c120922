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
out="$root/docs/results"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift ;;
    -h|--help)
      sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
      if [ -x "$root/build/services/roachlab/roachlab" ]; then
        "$root/build/services/roachlab/roachlab" experiments --help
      fi
      exit 0 ;;
    *) args+=("$1") ;;
  esac
  shift
done
# shellcheck disable=SC2086
"$here/setup.sh" ${ROACHLAB_SETUP_FLAGS:-}
exec "$root/build/services/roachlab/roachlab" experiments --out "$out" "${args[@]}"
