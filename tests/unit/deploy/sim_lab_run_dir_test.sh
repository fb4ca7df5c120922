#!/usr/bin/env bash
# deploy/sim-lab.sh's run directory: a symlink planted at the path, a directory open to others
# or one of another user is refused before anything is written; a fresh one is created mode 700.
# Uses stand-in binaries (an empty build tree), so no service starts: only the directory checks run.
set -uo pipefail
script=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
fake_build=$work/build
for b in sim/sim radio_gateway/radio_gateway mocap/mocap roachlab/roachlab; do
  mkdir -p "$fake_build/services/$(dirname "$b")"
  printf '#!/bin/sh\nexit 0\n' >"$fake_build/services/$b"
  chmod +x "$fake_build/services/$b"
done
export ROACHLAB_BUILD=$fake_build

# 1. A symlink planted at the run directory: refused, its target untouched.
echo "keep" >"$work/target"
ln -s "$work/target" "$work/planted"
out=$(bash "$script" start --run-dir "$work/planted" 2>&1) && fail "symlink accepted: $out"
echo "$out" | grep -q "symbolic link" || fail "no clear message: $out"
[ "$(cat "$work/target")" = keep ] || fail "the link's target was written"
# stop must not follow it either.
out=$(bash "$script" stop --run-dir "$work/planted" 2>&1) && fail "stop used the symlink: $out"

# 2. A directory open to others: refused.
mkdir -m 777 "$work/open"
out=$(bash "$script" start --run-dir "$work/open" 2>&1) && fail "mode 777 accepted: $out"
echo "$out" | grep -q "open to other users" || fail "no clear message: $out"
[ -z "$(ls -A "$work/open")" ] || fail "something was written into the open directory"

# 3. Another user's directory (root only: chown to nobody).
if [ "$(id -u)" = 0 ]; then
  mkdir -m 700 "$work/theirs"
  chown nobody "$work/theirs"
  out=$(bash "$script" start --run-dir "$work/theirs" 2>&1) && fail "another user's dir accepted: $out"
  echo "$out" | grep -q "not a directory of yours" || fail "no clear message: $out"
fi

# 4. A fresh directory is created mode 700 (the stand-in sim creates no radio link, so start
#    stops at "did not come up" after the checks; that is expected here).
bash "$script" start --run-dir "$work/fresh/run" >/dev/null 2>&1
[ -d "$work/fresh/run" ] || fail "not created"
[ "$(stat -c %a "$work/fresh/run")" = 700 ] || fail "mode $(stat -c %a "$work/fresh/run")"
bash "$script" stop --run-dir "$work/fresh/run" >/dev/null 2>&1 || fail "stop failed"
echo "sim-lab.sh run directory checks: ok"
