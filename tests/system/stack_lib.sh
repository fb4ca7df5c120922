# Sourced by the system-test scripts that run the simulator stack as real processes
# (bag_test.sh, live_view_test.sh): absolute paths, a work folder that is removed with every
# process the script started, pass / fail counting, the tests/js tools check, and the twin stack.
# The script sets ROACHLAB_DOMAIN itself (one domain per test).

abs() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }

work=$(mktemp -d)
pids=()
fails=0
cleanup() {
  for p in "${pids[@]+"${pids[@]}"}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export ROACHLAB_TRANSPORT=loopback

pass() { echo "ok: $*"; }
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# need_js <tests/js dir> <package>...: the npm tools the test set-up installs (npm ci).
need_js() {
  local js=$1
  shift
  for pkg in "$@"; do
    [ -d "$js/node_modules/$pkg" ] ||
      { echo "FAIL: $js/node_modules/$pkg is missing: the test set-up installs it (npm ci --prefix $js)"; exit 1; }
  done
}

# start_twin_stack <sim> <radio_gateway> <mocap> <seed> <arena>: the simulator twin with its
# radio link and NatNet stream, the gateway and mocap on them (logs in the work folder).
start_twin_stack() {
  local port=$((20000 + $$ % 20000))
  "$1" --seed "$4" --radio-link "$work/radio0" --natnet-port "$port" --camera-rate 0 \
    --arena "$5" >"$work/sim.log" 2>&1 &
  pids+=($!)
  sleep 1
  "$2" --device "$work/radio0" >"$work/gateway.log" 2>&1 &
  pids+=($!)
  "$3" --server 127.0.0.1 --command-port "$port" --interface 127.0.0.1 >"$work/mocap.log" 2>&1 &
  pids+=($!)
}

# all_alive: every process started so far still runs (else their logs' tails, and exit 1).
all_alive() {
  for p in "${pids[@]}"; do
    kill -0 "$p" 2>/dev/null || { tail -n 3 "$work"/*.log; echo "FAIL: a process of the stack exited"; exit 1; }
  done
}

# finish <what>: the summary line; exit 1 if any check failed.
finish() {
  if [ "$fails" -eq 0 ]; then echo "all $1 checks passed"; else echo "$fails $1 checks failed"; exit 1; fi
}
