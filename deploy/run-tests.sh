#!/usr/bin/env bash
# Sets up (deploy/setup.sh: Debian packages + build) and runs the test suite with ctest.
# Long suites are left out: label "long" (60 s soak, lockstep-vs-DDS parity) and "multihost"
# (three hosts as network namespaces, ~2 min); run them with
#   ctest --test-dir build -L long        ctest --test-dir build -L multihost
# The full evaluation suite is deploy/run-experiments.sh (its smoke run, label "experiments", is in).
# usage: deploy/run-tests.sh [setup.sh options...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
"$here/setup.sh" "$@"

build_dir="$root/build"
for arg in "$@"; do [ "$arg" = --sanitize ] && build_dir="$root/build-asan"; done
prev=""
for arg in "$@"; do [ "$prev" = --build-dir ] && build_dir=$arg; prev=$arg; done

# Every DDS participant a test starts stays on loopback / shared memory: no test traffic reaches a
# real network interface, whatever a test forgets to pass.
export ROACHLAB_TRANSPORT=loopback

# Pure library tests in parallel; everything timing-sensitive (DDS deadlines, processes) serially.
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j "$(nproc)" -L unit -LE long
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -LE "unit|long|multihost"
