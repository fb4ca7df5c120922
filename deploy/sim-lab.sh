#!/usr/bin/env bash
# The single-host simulator lab: starts the services the real lab runs (radio_gateway, mocap) plus
# the simulator twin that stands in for the robot, OptiTrack and the camera; one log per service.
#
# usage: deploy/sim-lab.sh start|stop|status|bundle [--run-dir DIR] [--domain N] [--arena A]
#                          [--seed S] [--security on|off]
#   --run-dir  pid files, logs and the radio link; default $XDG_RUNTIME_DIR/roachlab-simlab (or
#              /tmp/roachlab-simlab-$USER): created mode 700, and refused if it is a symlink, not
#              yours or open to others
#   start   starts sim, radio_gateway and mocap (in that order) in the background
#   stop    SIGTERM to each (the gateway stops the robot), SIGKILL after 5 s
#   status  `roachlab status` of every service on the domain
#   bundle ROLE  print the DDS Security bundle of ROLE (planner, monitor, operator, ...) for tools
#           run by hand: ROACHLAB_SECURITY=$(deploy/sim-lab.sh bundle planner) planner ...
#   --security  on (default): DDS Security with a lab made in RUN_DIR/security by deploy/security
#           (CAs kept across starts, one identity per service; docs/security.md); off: none
# Environment: ROACHLAB_BUILD (default build/), ROACHLAB_TRANSPORT (default loopback).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build=${ROACHLAB_BUILD:-$root/build}
cmd=${1:-}
[ -n "$cmd" ] && shift
run_dir=${XDG_RUNTIME_DIR:+$XDG_RUNTIME_DIR/roachlab-simlab}
run_dir=${run_dir:-/tmp/roachlab-simlab-$(id -un)}
domain=${ROACHLAB_DOMAIN:-42}
arena=carpet
seed=1
security=on
bundle_role=""
[ "$cmd" = bundle ] && { bundle_role=${1:-}; [ $# -gt 0 ] && shift; }
while [ $# -gt 0 ]; do
  case "$1" in
    --run-dir) run_dir=$2; shift ;;
    --domain) domain=$2; shift ;;
    --arena) arena=$2; shift ;;
    --seed) seed=$2; shift ;;
    --security) security=$2; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "sim-lab.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
case "$security" in on|off) ;; *) echo "sim-lab.sh: --security is on or off" >&2; exit 2 ;; esac
export ROACHLAB_DOMAIN=$domain ROACHLAB_TRANSPORT=${ROACHLAB_TRANSPORT:-loopback}
sec_dir=$run_dir/security
bundle() { echo "$sec_dir/identities/$1@simlab"; }
# sec ROLE: SEC=(--security BUNDLE) for that role, or empty with security off
sec() { SEC=(); [ "$security" = off ] || SEC=(--security "$(bundle "$1")"); }
natnet_port=$((15000 + domain))

# The run directory must be ours alone: a name in /tmp can be planted by anyone (a symlink there
# made root overwrite its target). Create it mode 700, or accept an existing one only if it is a
# real directory, owned by us, with no group or other access.
private_run_dir() {  # create: 1 to create it if missing
  if [ -L "$run_dir" ]; then
    echo "sim-lab.sh: $run_dir is a symbolic link; refusing to use it" >&2; exit 1
  fi
  if [ ! -e "$run_dir" ]; then
    [ "$1" = 1 ] || return 1
    mkdir -p -- "$(dirname -- "$run_dir")"
    mkdir -m 700 -- "$run_dir" || { echo "sim-lab.sh: cannot create $run_dir" >&2; exit 1; }
  fi
  if [ ! -d "$run_dir" ] || [ ! -O "$run_dir" ]; then
    echo "sim-lab.sh: $run_dir is not a directory of yours; refusing to use it" >&2; exit 1
  fi
  if [ -n "$(find "$run_dir" -maxdepth 0 -perm /077)" ]; then
    echo "sim-lab.sh: $run_dir is open to other users (mode $(stat -c %a "$run_dir")); refusing to use it (chmod 700 it)" >&2
    exit 1
  fi
}

start_one() {  # name, binary, args...
  local name=$1; shift
  if [ -f "$run_dir/$name.pid" ] && kill -0 "$(cat "$run_dir/$name.pid")" 2>/dev/null; then
    echo "  $name already running (pid $(cat "$run_dir/$name.pid"))"
    return
  fi
  "$@" >"$run_dir/$name.log" 2>&1 &
  echo $! >"$run_dir/$name.pid"
  echo "  $name started (pid $!, log $run_dir/$name.log)"
}

case "$cmd" in
  start)
    for b in sim/sim radio_gateway/radio_gateway mocap/mocap roachlab/roachlab; do
      [ -x "$build/services/$b" ] || { echo "sim-lab.sh: $build/services/$b not built (run deploy/setup.sh)" >&2; exit 1; }
    done
    private_run_dir 1
    echo "sim lab on DDS domain $domain ($ROACHLAB_TRANSPORT), run dir $run_dir, security $security"
    if [ "$security" = on ]; then
      "$here/security" init "$sec_dir" --roachlab "$build/services/roachlab/roachlab" \
        >/dev/null || exit 1
      for r in sim radio_gateway mocap vision_features planner monitor operator; do
        [ -f "$(bundle $r)/key.pem" ] && continue
        "$here/security" issue "$sec_dir" "$r@simlab" --role "$r" \
          --roachlab "$build/services/roachlab/roachlab" >/dev/null || exit 1
      done
    fi
    sec sim
    start_one sim "$build/services/sim/sim" "${SEC[@]}" --arena "$arena" --seed "$seed" \
      --radio-link "$run_dir/radio0" --natnet-port "$natnet_port"
    for _ in $(seq 50); do [ -e "$run_dir/radio0" ] && break; sleep 0.1; done
    [ -e "$run_dir/radio0" ] || { echo "sim-lab.sh: the simulator did not come up, see $run_dir/sim.log" >&2; exit 1; }
    sec radio_gateway
    start_one radio_gateway "$build/services/radio_gateway/radio_gateway" "${SEC[@]}" \
      --device "$run_dir/radio0"
    sec mocap
    start_one mocap "$build/services/mocap/mocap" "${SEC[@]}" --server 127.0.0.1 \
      --command-port "$natnet_port" \
      --interface 127.0.0.1
    ;;
  stop)
    private_run_dir 0 || { echo "  nothing to stop ($run_dir does not exist)"; exit 0; }
    for name in mocap radio_gateway sim; do
      f="$run_dir/$name.pid"
      [ -f "$f" ] || continue
      pid=$(cat "$f")
      if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid"
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -0 "$pid" 2>/dev/null && { kill -KILL "$pid"; echo "  $name killed"; } || echo "  $name stopped"
      fi
      rm -f "$f"
    done
    ;;
  status)
    sec monitor
    "$build/services/roachlab/roachlab" "${SEC[@]}" status
    ;;
  bundle)
    [ -n "$bundle_role" ] || { echo "sim-lab.sh: bundle needs a role (planner, monitor, ...)" >&2; exit 2; }
    [ -f "$(bundle "$bundle_role")/key.pem" ] ||
      { echo "sim-lab.sh: no bundle $(bundle "$bundle_role") (start the lab with --security on)" >&2; exit 1; }
    bundle "$bundle_role"
    ;;
  *)
    echo "usage: deploy/sim-lab.sh start|stop|status|bundle [options] (--help)" >&2
    exit 2
    ;;
esac
