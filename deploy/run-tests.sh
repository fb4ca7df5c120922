#!/usr/bin/env bash
# Sets up (deploy/setup.sh: Debian packages + build) and runs every test stage CI runs, printing
# each stage's time:
#   build       deploy/setup.sh into build/, then the test-only verification tools: from Debian
#               Node.js and npm (if npm is missing), Chromium and curl; and tests/js's pinned
#               packages (npm ci from tests/js/package-lock.json: Foxglove's MCAP reader, IDL
#               decoder and WebSocket client, puppeteer-core)
#   unit        ctest -L unit, in parallel
#   default     integration, interop, system, calibration, tshark and the experiments smoke,
#               serially (DDS deadlines and processes are timing-sensitive)
#   long        the 60 s MPC soak over DDS (label long) and the
#               three-host network-namespace test (label multihost)
#   fuzz        the libFuzzer targets built with clang in build-fuzz/, a fixed-count smoke each
#               from the seed corpora and the real NatNet captures (label fuzz-smoke)
#   sanitize    an AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/, its unit
#               and integration tiers
# Not run: the lockstep-vs-DDS parity suite (~8 min: ctest --test-dir build -L parity) and the
# full evaluation suite (deploy/run-experiments.sh).
#
# usage: deploy/run-tests.sh [--stages LIST] [setup.sh options...]
#   --stages LIST  comma-separated subset, e.g. --stages build,unit,default (default: all)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)

stages=build,unit,default,long,fuzz,sanitize
setup_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --stages) stages=$2; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) setup_args+=("$1") ;;
  esac
  shift
done
for s in ${stages//,/ }; do
  case "$s" in
    build|unit|default|long|fuzz|sanitize) ;;
    *) echo "run-tests.sh: unknown stage '$s' (build, unit, default, long, fuzz, sanitize)" >&2
       exit 2 ;;
  esac
done
want() { [[ ",$stages," == *",$1,"* ]]; }

build_dir="$root/build"
prev=""
for arg in "${setup_args[@]+"${setup_args[@]}"}"; do
  [ "$arg" = --sanitize ] && build_dir="$root/build-asan"
  [ "$prev" = --build-dir ] && build_dir=$arg
  prev=$arg
done

# Every DDS participant a test starts stays on loopback / shared memory: no test traffic reaches a
# real network interface, whatever a test forgets to pass.
export ROACHLAB_TRANSPORT=loopback

timings=()
started=$SECONDS
stage() {  # stage <name> <command...>: runs it, records its time, stops at the first failure
  local name=$1 t0=$SECONDS rc=0
  shift
  echo "==== stage $name"
  "$@" || rc=$?
  local dt=$((SECONDS - t0))
  timings+=("$(printf '%-9s %4d s  %s' "$name" "$dt" "$([ $rc -eq 0 ] && echo ok || echo FAILED)")")
  if [ $rc -ne 0 ]; then
    print_timings
    echo "run-tests.sh: stage $name failed (exit $rc)" >&2
    exit "$rc"
  fi
}
print_timings() {
  echo "==== stage times"
  printf '  %s\n' "${timings[@]}"
  echo "  total     $((SECONDS - started)) s"
}

ctest_() { ctest --output-on-failure --no-tests=error "$@"; }
jobs=$(nproc)

test_tools() {
  local want=() sudo=""
  command -v npm >/dev/null || want+=(nodejs npm)
  [ -x /usr/bin/chromium ] || want+=(chromium)
  command -v curl >/dev/null || want+=(curl)
  if [ ${#want[@]} -gt 0 ]; then
    [ "$(id -u)" -ne 0 ] && sudo=sudo
    echo "run-tests.sh: installing the test tools ${want[*]} from Debian"
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${want[@]}"
  fi
  npm ci --prefix "$root/tests/js" --no-audit --no-fund --loglevel=error
}
if want build; then
  build_stage() { "$here/setup.sh" "${setup_args[@]+"${setup_args[@]}"}" && test_tools; }
  stage build build_stage
fi
if want unit; then
  stage unit ctest_ --test-dir "$build_dir" -j "$jobs" -L unit -LE long
fi
if want default; then
  stage default ctest_ --test-dir "$build_dir" -LE "unit|long|multihost|parity"
fi
if want long; then
  stage long ctest_ --test-dir "$build_dir" -L "long|multihost" -LE parity
fi
if want fuzz; then
  fuzz_stage() {
    local dir="$root/build-fuzz"
    mkdir -p "$dir"
    CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DROACHLAB_BUILD_FUZZERS=ON -DROACHLAB_BUILD_BENCHMARKS=OFF \
      $(command -v ccache >/dev/null && echo -DCMAKE_C_COMPILER_LAUNCHER=ccache \
        -DCMAKE_CXX_COMPILER_LAUNCHER=ccache) >"$dir/configure.log" 2>&1 ||
      { cat "$dir/configure.log" >&2; return 1; }
    cmake --build "$dir" -j "$jobs" --target fuzz_xbee_deframer fuzz_robot_payload fuzz_natnet \
      fuzz_mcap_reader
    ctest_ --test-dir "$dir" -j "$jobs" -L fuzz-smoke
  }
  stage fuzz fuzz_stage
fi
if want sanitize; then
  sanitize_stage() {
    "$here/setup.sh" --sanitize --no-install
    # Leaks are reported at exit; UB stops the test at the first report. The integration tier
    # creates DDS participants, and Debian's Fast DDS 2.9.1 deletes its statistics readers
    # through a base class of another size (new-delete-type-mismatch inside libfastrtps, in
    # RTPSReader::~RTPSReader on participant teardown): that one check is off there, every
    # other ASan and UBSan check stays on.
    local asan=detect_leaks=1:abort_on_error=1:strict_string_checks=1
    local ubsan=print_stacktrace=1:halt_on_error=1
    ASAN_OPTIONS=$asan UBSAN_OPTIONS=$ubsan \
      ctest_ --test-dir "$root/build-asan" -j "$jobs" -L unit -LE long &&
      ASAN_OPTIONS=$asan:new_delete_type_mismatch=0 UBSAN_OPTIONS=$ubsan \
        ctest_ --test-dir "$root/build-asan" -L integration
  }
  stage sanitize sanitize_stage
fi
print_timings
