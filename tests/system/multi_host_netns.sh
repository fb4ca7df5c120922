#!/usr/bin/env bash
# The multi-host system test (issue 8): three lab hosts as Linux network namespaces joined by veth
# pairs on a bridge (10.77.0.0/24; the bridge lives in a fourth namespace, nothing touches the
# host's interfaces). deploy/lab starts the lab from deploy/labs/sim-three-netns.toml: host A
# runs sim, radio_gateway and mocap, host B vision_features, host C the planner (learned
# image-conditioned MPC), all over UDP. For each discovery mode (multicast, then a Fast DDS
# discovery server with multicast blocked between the hosts):
#   1. the robot follows the path to its end with no deadline missed (gateway and planner);
#   2. the planner is SIGKILLed while the robot walks: the legs stop within 300 ms (gateway
#      failsafe, measured from the simulator's ground truth stamps) and deploy/lab reports it dead;
#   3. restarting the planner with deploy/lab resumes control: the robot walks again; then the
#      radio gateway is SIGKILLed: deploy/lab's supervisor restarts it, the legs stop, it walks on;
#   4. host B's link goes down: the planner counts stale features (stale_feature_steps) and keeps
#      driving on the last good ones (docs/planner.md); the link comes back.
# The multicast run has DDS Security on (docs/security.md; `deploy/lab security-init` makes the
# lab's CAs and a bundle per service and host): the test's own clients use host C's monitor
# identity, and an uncertified `roachlab drive` / `roachlab status` on C must find nothing. The
# server run is without security (Fast DDS 2.9.1 does not match secured clients through a
# discovery server). --security off runs multicast without it too.
# Figures are printed. Needs root (network namespaces). Label multihost (about 2 minutes):
#   ctest --test-dir build -L multihost --output-on-failure
# usage: multi_host_netns.sh --build DIR --probe BIN --model-tool BIN
#                            [--discovery multicast|server|both] [--security on|off] [--keep]
#        multi_host_netns.sh --setup-only | --teardown SUFFIX   (namespaces for trying by hand)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
lab="$root/deploy/lab"
manifest="$root/deploy/labs/sim-three-netns.toml"
build="$root/build" probe="" model_tool="" modes="multicast server" keep=0 setup_only=0
security=on
teardown=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift ;;
    --probe) probe=$2; shift ;;
    --model-tool) model_tool=$2; shift ;;
    --discovery) case "$2" in both) modes="multicast server" ;; *) modes=$2 ;; esac; shift ;;
    --security) security=$2; shift ;;
    --keep) keep=1 ;;
    --setup-only) setup_only=1 ;;
    --teardown) teardown=$2; shift ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "multi_host_netns.sh: unknown option '$1' (--help)" >&2; exit 2 ;;
  esac
  shift
done

hosts="a b c"
ns_of() { echo "roachlab-mh-$1-$sfx"; }

net_down() {
  for h in $hosts sw; do
    local ns
    ns=$(ns_of "$h")
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}

net_up() {
  local sw i=1 ns
  sw=$(ns_of sw)
  ip netns add "$sw"
  ip -n "$sw" link set lo up
  ip -n "$sw" link add br0 type bridge
  ip -n "$sw" link set br0 type bridge mcast_snooping 0
  ip -n "$sw" link set br0 up
  for h in $hosts; do
    ns=$(ns_of "$h")
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    ip -n "$sw" link add "p$h" type veth peer name lab0 netns "$ns"
    ip -n "$sw" link set "p$h" master br0
    ip -n "$sw" link set "p$h" up
    ip -n "$ns" addr add "10.77.0.$i/24" dev lab0
    ip -n "$ns" link set lab0 up
    i=$((i + 1))
  done
}

# multicast on: a 224.0.0.0/4 route on every host and the bridge floods multicast;
# off: no multicast route and the bridge forwards no multicast frame between hosts.
set_multicast() {
  local sw ns
  sw=$(ns_of sw)
  for h in $hosts; do
    ns=$(ns_of "$h")
    if [ "$1" = on ]; then
      ip -n "$ns" route replace 224.0.0.0/4 dev lab0
      ip -n "$sw" link set "p$h" type bridge_slave mcast_flood on
    else
      ip -n "$ns" route del 224.0.0.0/4 2>/dev/null || true
      ip -n "$sw" link set "p$h" type bridge_slave mcast_flood off
    fi
  done
}

# Namespaces left by runs that were killed (SIGKILL skips the trap): their pid is gone.
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep '^roachlab-mh-' || true); do
  pid=${ns##*-}
  case "$pid" in '' | *[!0-9]*) continue ;; esac
  [ "$pid" = "$$" ] || kill -0 "$pid" 2>/dev/null || ip netns del "$ns" 2>/dev/null || true
done

if [ -n "$teardown" ]; then
  sfx=$teardown
  net_down
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "FAIL: the multi-host test needs root (network namespaces)"
  exit 1
fi
sfx=$$
if [ "$setup_only" = 1 ]; then
  net_up
  set_multicast on
  echo "namespaces $(ns_of a) $(ns_of b) $(ns_of c) (bridge in $(ns_of sw)); use"
  echo "  ROACHLAB_MH_SUFFIX=-$sfx deploy/lab $manifest start|status|stop"
  echo "and remove them with: $0 --teardown $sfx"
  exit 0
fi
[ -x "$probe" ] && [ -x "$model_tool" ] || { echo "FAIL: --probe and --model-tool are needed"; exit 2; }

work=$(mktemp -d /tmp/roachlab-mh-XXXXXX)
export ROACHLAB_MH_SUFFIX=-$sfx ROACHLAB_MH_RUN_DIR=$work/run ROACHLAB_MH_BUILD=$build
export ROACHLAB_MH_FEATURES=$work/model/features.cfg ROACHLAB_MH_MODEL=$work/model/image.model
run_dir=$work/run/sim-three-netns-$sfx
failed=0
cleanup() {
  "$lab" "$manifest" stop >/dev/null 2>&1 || true
  net_down
  if [ "$failed" = 1 ] || [ "$keep" = 1 ]; then
    echo "logs kept in $run_dir"
  else
    rm -rf "$work"
  fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM

fail() {
  failed=1
  echo "FAIL: $*"
  for f in "$run_dir"/*/*.log; do
    [ -f "$f" ] && { echo "--- $f (last 15 lines)"; tail -n 15 "$f"; }
  done
  exit 1
}
check() { # description, condition...
  local what=$1
  shift
  if "$@"; then echo "  ok: $what"; else fail "$what"; fi
}

# Every DDS client of the test (probe, roachlab status) runs on host C like the planner; with
# security on, as C's monitor identity (read only).
dds_env() {
  local e=(env ROACHLAB_DOMAIN=95 ROACHLAB_TRANSPORT=udp ROACHLAB_QOS_FILE="$root/deploy/qos/roachlab_qos.xml")
  [ "$mode" = server ] && e+=(ROS_DISCOVERY_SERVER=10.77.0.1:11811)
  [ -n "${ROACHLAB_MH_SECURITY:-}" ] && e+=(ROACHLAB_SECURITY="$ROACHLAB_MH_SECURITY/identities/monitor@c")
  echo "${e[@]}"
}
on_c() { ip netns exec "$(ns_of c)" $(dds_env) "$@"; }
status_counters() { # -> $work/status.txt
  # A new participant may match a service only late in its 2.5 s window (with security, after a
  # handshake with every participant) and so miss its once-a-second status: ask again, up to
  # three times, until the gateway and the planner are both in it.
  local i
  for i in 1 2 3; do
    on_c "$build/services/roachlab/roachlab" --host-name c-test --log-level warn status \
      --counters --wait-ms 2500 >"$work/status.txt" 2>&1 || true
    grep -q '^radio_gateway@' "$work/status.txt" && grep -q '^planner@' "$work/status.txt" &&
      return 0
  done
}
value() { # service counter (from $work/status.txt)
  awk -v s="$1@" -v c="$2" '$1 ~ "^"s {on=1; next} /^[^ ]/ {on=0} on && $1 == c {print $3}' \
    "$work/status.txt" | tail -n 1
}
ge() { [ -n "$1" ] && [ "$1" -ge "$2" ]; }
le() { [ -n "$1" ] && [ "$1" -le "$2" ]; }
eq() { [ -n "$1" ] && [ "$1" = "$2" ]; }
fle() { awk -v a="$1" -v b="$2" 'BEGIN {exit !(a != "" && a <= b)}'; }
fgt() { awk -v a="$1" -v b="$2" 'BEGIN {exit !(a != "" && a > b)}'; }

max_miss=${ROACHLAB_MH_MAX_MISSES:-0}
t_start=$(date +%s)
echo "== model: texture features fitted on the simulated camera, image-conditioned dynamics model"
mkdir -p "$work/model"
"$model_tool" --out "$work/model" --rollouts 100 || fail "multi_host_model"
"$build/services/roachlab/roachlab" train --data "$work/model/data" --model image --epochs 20 \
  --out "$work/model/image.model" | tail -n 1 || fail "roachlab train"
[ -f "$work/model/image.model" ] || fail "no model written"

net_up
for mode in $modes; do
  export ROACHLAB_MH_DISCOVERY=$mode
  unset ROACHLAB_MH_SECURITY
  if [ "$mode" = multicast ] && [ "$security" = on ]; then
    export ROACHLAB_MH_SECURITY=$work/security
    "$lab" "$manifest" security-init >/dev/null || fail "deploy/lab security-init"
  fi
  echo
  echo "== discovery: $mode, security $([ -n "${ROACHLAB_MH_SECURITY:-}" ] && echo on || echo off)"
  if [ "$mode" = multicast ]; then set_multicast on; else set_multicast off; fi
  "$lab" "$manifest" start || fail "deploy/lab start"

  # 1. The path, followed to its end.
  steps="" t0=$(date +%s)
  while [ $(($(date +%s) - t0)) -lt 90 ]; do
    sleep 2
    status_counters
    steps=$(value planner executed_steps)
    [ -n "$steps" ] && break
  done
  [ -n "$steps" ] || fail "the planner did not finish the path within 90 s"
  # The cost from the planner's log line (its uint64 counter cannot hold a negative cost).
  cost=$(sed -n 's/.*path finished after [0-9]* steps: the paper.s cost \([-0-9.e]*\) per point.*/\1/p' \
    "$run_dir/c/planner.log" | tail -n 1)
  gw_miss=$(value radio_gateway command_deadline_misses)
  pl_miss=$(value planner offered_deadline_misses)
  planned=$(value planner planning_steps)
  feats=$(value vision_features frames)
  echo "path finished after $steps steps ($planned planning steps), the paper's cost" \
    "${cost:-?} per point; command deadline misses:" \
    "gateway ${gw_miss:-?}, planner ${pl_miss:-?}; vision_features on B: ${feats:-?} frames"
  check "path followed to its end ($steps steps)" ge "$steps" 20
  # Every deadline met (the issue's criterion; met on an idle machine in both modes). On a 2-core
  # machine shared with builds (load 6+) a few 120 ms command deadlines slip even at nice -10:
  # ROACHLAB_MH_MAX_MISSES=10 tolerates that; the counts are always printed above.
  check "command deadline misses at the gateway <= ${max_miss}" le "$gw_miss" "$max_miss"
  check "command deadline misses at the planner <= ${max_miss}" le "$pl_miss" "$max_miss"
  check "features from host B reached the planner" ge "$feats" 10

  if [ -n "${ROACHLAB_MH_SECURITY:-}" ]; then
    # Security holds: without a bundle, host C neither drives the robot nor sees a service.
    rc=0
    ip netns exec "$(ns_of c)" env ROACHLAB_DOMAIN=95 ROACHLAB_TRANSPORT=udp \
      ROACHLAB_QOS_FILE="$root/deploy/qos/roachlab_qos.xml" "$build/services/roachlab/roachlab" \
      --host-name c-evil --log-level warn drive --duration 1 --wait-ms 3000 \
      >"$work/evil.txt" 2>&1 || rc=$?
    check "an uncertified roachlab drive on C finds no gateway to command (exit $rc)" \
      test "$rc" = 3
    ip netns exec "$(ns_of c)" env ROACHLAB_DOMAIN=95 ROACHLAB_TRANSPORT=udp \
      ROACHLAB_QOS_FILE="$root/deploy/qos/roachlab_qos.xml" "$build/services/roachlab/roachlab" \
      --host-name c-evil --log-level warn status --wait-ms 2500 >"$work/nosec.txt" 2>&1 || true
    check "an uncertified roachlab status on C sees no service" \
      test "$(grep -c '@[abc] ' "$work/nosec.txt" || true)" = 0
  fi

  if [ "$mode" = server ]; then
    # Multicast is really blocked: a participant that is not a client of the server sees nothing.
    ip netns exec "$(ns_of c)" env ROACHLAB_DOMAIN=95 ROACHLAB_TRANSPORT=udp \
      ROACHLAB_QOS_FILE="$root/deploy/qos/roachlab_qos.xml" "$build/services/roachlab/roachlab" \
      --host-name c-nods --log-level warn status --wait-ms 2500 >"$work/nods.txt" 2>&1 || true
    check "without the server, host C discovers no service (multicast blocked)" \
      test "$(grep -c '@[abc] ' "$work/nods.txt" || true)" = 0
  fi

  # 2. Kill the planner while the robot walks (a new run of the planner starts a new path).
  "$lab" "$manifest" restart --service planner >/dev/null || fail "restart planner"
  on_c "$probe" --host-name c-probe --log-level warn --kill-pid-file "$run_dir/c/planner.pid" \
    >"$work/kill.txt" 2>&1 || { cat "$work/kill.txt"; fail "legs did not stop after the kill"; }
  cat "$work/kill.txt"
  ms=$(awk '$1 == "legs_stopped_ms" {print $2}' "$work/kill.txt")
  check "legs stopped within 300 ms of killing the planner on C ($ms ms)" fle "$ms" 300
  "$lab" "$manifest" status --host c --no-dds >"$work/labstatus.txt" 2>&1 && fail "status ok"
  check "deploy/lab status reports the planner dead" grep -q "c/planner: dead" "$work/labstatus.txt"

  # 3. Restart: control resumes.
  "$lab" "$manifest" start --service planner >/dev/null || fail "start planner"
  on_c "$probe" --host-name c-probe --log-level warn --walk-seconds 3 >"$work/walk.txt" 2>&1 ||
    { cat "$work/walk.txt"; fail "probe"; }
  walked=$(awk '$1 == "walked_m" {print $2}' "$work/walk.txt")
  echo "after the restart the robot walked $walked m in 3 s"
  check "the restarted planner drives the robot again" fgt "$walked" 0.2

  # 3b. Kill the radio gateway on A while the robot walks: deploy/lab's supervisor starts it
  #     again 0.5 s later and a starting gateway stops the motors first (the firmware has no
  #     watchdog: a dead gateway leaves the legs at their last setpoint).
  on_c "$probe" --host-name c-probe --log-level warn \
    --kill-pid-file "$run_dir/a/radio_gateway.child.pid" >"$work/gwkill.txt" 2>&1 ||
    { cat "$work/gwkill.txt"; fail "legs did not stop after the gateway was killed"; }
  ms=$(awk '$1 == "legs_stopped_ms" {print $2}' "$work/gwkill.txt")
  check "a killed gateway is restarted and stops the legs within 1500 ms ($ms ms)" fle "$ms" 1500
  check "the supervisor logged the restart" grep -q "supervise: radio_gateway" \
    "$run_dir/a/radio_gateway.log"
  on_c "$probe" --host-name c-probe --log-level warn --walk-seconds 3 >"$work/walk.txt" 2>&1 ||
    { cat "$work/walk.txt"; fail "probe"; }
  walked=$(awk '$1 == "walked_m" {print $2}' "$work/walk.txt")
  check "the restarted gateway drives the robot again ($walked m in 3 s)" fgt "$walked" 0.2

  # 4. Cut host B's link: stale features, fallback to the last good ones.
  status_counters
  stale0=$(value planner stale_feature_steps)
  ip -n "$(ns_of b)" link set lab0 down
  on_c "$probe" --host-name c-probe --log-level warn --walk-seconds 3 >"$work/walk.txt" 2>&1 ||
    { cat "$work/walk.txt"; fail "probe"; }
  walked=$(awk '$1 == "walked_m" {print $2}' "$work/walk.txt")
  status_counters
  stale1=$(value planner stale_feature_steps)
  state=$(awk '$1 ~ /^planner@/ {print $2}' "$work/status.txt" | tail -n 1)
  ip -n "$(ns_of b)" link set lab0 up
  echo "host B cut: stale_feature_steps ${stale0:-0} -> ${stale1:-?}, planner $state, robot walked" \
    "$walked m in 3 s on the last good features"
  check "the planner counts stale features while B is cut" ge "${stale1:-0}" $((${stale0:-0} + 15))
  check "and keeps driving on the last good features" fgt "$walked" 0.2

  "$lab" "$manifest" stop >/dev/null || fail "deploy/lab stop"
  "$lab" "$manifest" status --no-dds >"$work/labstatus.txt" 2>&1 || true
  check "deploy/lab stop stopped every service" \
    test "$(grep -c ': stopped$' "$work/labstatus.txt")" -ge 5
done
echo
echo "PASS ($(($(date +%s) - t_start)) s)"
