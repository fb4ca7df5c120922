#!/usr/bin/env bash
# The real-time services load few shared libraries: each of the given binaries needs at most
# <limit> (ldd's list). Every library loaded is start-up time, relocations and a way to fail on a
# lab machine (OpenCV's imgcodecs alone brings ~120: GDAL, poppler, HDF5, MariaDB).
# usage: link_count_check.sh <limit> <binary>...
set -euo pipefail
limit=$1
shift
fails=0
for bin in "$@"; do
  n=$(ldd "$bin" | grep -c '=>\|ld-linux' || true)
  if [ "$n" -gt "$limit" ]; then
    echo "FAIL: $(basename "$bin") loads $n shared libraries (limit $limit):"
    ldd "$bin" | awk '{print "  " $1}'
    fails=$((fails + 1))
  else
    echo "ok: $(basename "$bin") loads $n shared libraries (limit $limit)"
  fi
done
[ "$fails" -eq 0 ]
