#!/usr/bin/env bash
# Sets up (deploy/setup.sh: Debian packages + build) and runs the test suite with ctest.
# Long suites (label "long": soak, long fuzz runs, full experiments) are left out; run them with
#   ctest --test-dir build -L long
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
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" -L unit -LE long
ctest --test-dir "$build_dir" --output-on-failure -LE "unit|long"
