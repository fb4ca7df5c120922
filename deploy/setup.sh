#!/usr/bin/env bash
# roachlab set-up: installs the Debian packages in deploy/packages.txt (only those missing; one
# apt-get update at most; nothing from outside Debian's archive), then configures and builds into
# build/ with CMake + Ninja.
#
# usage: deploy/setup.sh [--sanitize] [--build-dir DIR] [--build-type TYPE] [--no-install]
#                        [--no-build] [--jobs N]
#   --sanitize     AddressSanitizer + UndefinedBehaviorSanitizer build (default dir build-asan/;
#                  benchmarks are left out: figures measured under the sanitizers mean nothing)
#   --build-dir    build directory (default build/, or build-asan/ with --sanitize)
#   --build-type   CMake build type (default RelWithDebInfo)
#   --jobs N       parallel compile jobs (default: the number of cores)
#   --no-install   do not touch packages (fail if something is missing)
#   --no-build     only install packages
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build_dir=""
build_type=RelWithDebInfo
sanitize=OFF
install=1
build=1
jobs=$(nproc)

while [ $# -gt 0 ]; do
  case "$1" in
    --sanitize) sanitize=ON ;;
    --build-dir) build_dir=$2; shift ;;
    --build-type) build_type=$2; shift ;;
    --no-install) install=0 ;;
    --no-build) build=0 ;;
    --jobs) jobs=$2; shift ;;
    -h|--help) sed -n '2,/^[^#]/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "$build_dir" ]; then
  if [ "$sanitize" = ON ]; then build_dir="$root/build-asan"; else build_dir="$root/build"; fi
fi

mapfile -t packages < <(grep -v '^\s*#' "$here/packages.txt" | sed 's/\s//g' | grep -v '^$')
missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [ "$status" = "install ok installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$install" = 0 ]; then
    echo "setup.sh: missing Debian packages: ${missing[*]}" >&2
    exit 1
  fi
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup.sh: run as root or install sudo" >&2; exit 1; }
    sudo=sudo
  fi
  echo "setup.sh: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all ${#packages[@]} Debian packages present"
fi

[ "$build" = 1 ] || exit 0

echo "setup.sh: configuring $build_dir ($build_type, sanitizers $sanitize)"
mkdir -p "$build_dir"
launcher=()
# ccache is optional (not in packages.txt): when a developer has it, rebuilds get cheap.
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
benchmarks=ON
[ "$sanitize" = ON ] && benchmarks=OFF
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" \
  -DROACHLAB_SANITIZE="$sanitize" -DROACHLAB_BUILD_BENCHMARKS="$benchmarks" "${launcher[@]}" >"$build_dir/configure.log" 2>&1 || {
  cat "$build_dir/configure.log" >&2
  echo "setup.sh: configure failed (log above)" >&2
  exit 1
}
echo "setup.sh: building with $jobs jobs"
cmake --build "$build_dir" -j "$jobs"
echo "setup.sh: build ready in $build_dir"
