#!/usr/bin/env bash
# The long soak (issue 18): all five services as separate processes on loopback DDS -- sim (the
# twin, camera on), vision_features, radio_gateway, mocap and the planner with the default MPC
# (mppi) and a model trained in the simulator -- driving laps of a circuit for --duration seconds.
# Every --sample seconds it reads each service's resident memory (VmRSS); at the end it reads the
# services' counters (`roachlab status --counters`). The planner's PlannerStatus and every
# ServiceStatus are recorded meanwhile (planner.mcap, `roachlab bag info` / `play` to review).
#
# Passes when, per service, resident memory at the end is within 5% of what it was when the
# warm-up ended (--warmup, default a tenth of the run), the planner reports 0 offered deadline
# misses and was driving at the end, and the gateway reports 0 command deadline misses. The 5%
# and 0 hold on an idle machine: run nothing else meanwhile.
#
# Not part of ctest (an hour); the 60 s version is `ctest -L long -R PlannerSoak`.
#
# usage: tests/soak/stack_soak.sh [--duration S] [--sample S] [--warmup S] [--out DIR]
#                                 [--build DIR] [--domain N]
#   --duration  seconds of driving (default 3600)
#   --sample    seconds between memory readings (default 10)
#   --out       folder for rss.csv, status.txt, planner.mcap and the logs (default: a new
#               temporary folder, printed)
#   --build     build folder (default build/)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
duration=3600 sample=10 warmup="" out="" build="$root/build" domain=66
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration=$2; shift ;;
    --sample) sample=$2; shift ;;
    --warmup) warmup=$2; shift ;;
    --out) out=$2; shift ;;
    --build) build=$2; shift ;;
    --domain) domain=$2; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "stack_soak.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
warmup=${warmup:-$((duration / 10))}
[ -n "$out" ] || out=$(mktemp -d /tmp/roachlab-soak.XXXXXX)
mkdir -p "$out"
bin=$build/services
roachlab=$bin/roachlab/roachlab
export ROACHLAB_DOMAIN=$domain ROACHLAB_TRANSPORT=loopback
pids=()
cleanup() {
  for p in "${pids[@]+"${pids[@]}"}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
echo "stack_soak: $duration s, output in $out"

# A model of the twin's dynamics, as the demo trains one.
if [ ! -f "$out/plain.model" ]; then
  "$roachlab" collect --terrain carpet --rollouts 150 --out "$out/data" >"$out/collect.log"
  "$roachlab" train --data "$out/data" --model plain --epochs 30 --out "$out/plain.model" \
    >"$out/train.log"
fi
# Laps of a 3 m x 2 m rounded circuit (relative to the start pose), enough for the whole run.
python3 - "$out/circuit.txt" "$duration" <<'PY'
import math, sys
laps = max(3, int(float(sys.argv[2]) * 0.35 / 9.0) + 3)   # ~0.35 m/s at most, 9 m per lap
pts = []
for lap in range(laps):
    for k in range(24):
        a = 2 * math.pi * k / 24
        pts.append((1.5 * math.sin(a), 1.0 - 1.0 * math.cos(a)))
pts.append(pts[0])
with open(sys.argv[1], "w") as f:
    for x, y in pts:
        f.write(f"{x:.4f} {y:.4f}\n")
PY

photos=${ROACHLAB_SHARED_DIR:-$root/../shared}/data/velociroach-lab/images
port=$((20000 + $$ % 20000))
start() {  # start <name> <argv...>
  local name=$1
  shift
  "$@" >"$out/$name.log" 2>&1 &
  pids+=($!)
  eval "pid_$name=$!"
}
start sim "$bin/sim/sim" --seed 6 --radio-link "$out/radio0" --natnet-port "$port" \
  --arena 1x1:40:carpet --camera-rate 10
sleep 1
start radio_gateway "$bin/radio_gateway/radio_gateway" --device "$out/radio0"
start mocap "$bin/mocap/mocap" --server 127.0.0.1 --command-port "$port" --interface 127.0.0.1
start vision_features "$bin/vision_features/vision_features" --fit-images "$photos"
sleep 3
"$roachlab" bag record --out "$out/planner.mcap" --topics roach/planner_status,roach/service_status \
  --duration $((duration + 15)) >"$out/bag.log" 2>&1 &
bag=$!
sleep 1
start planner "$bin/planner/planner" --planner mppi --model "$out/plain.model" \
  --waypoints "$out/circuit.txt" --arena-half-size 30

services=(sim radio_gateway mocap vision_features planner)
echo "t_s,$(IFS=,; echo "${services[*]}")" >"$out/rss.csv"
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
t0=$SECONDS
while [ $((SECONDS - t0)) -lt "$duration" ]; do
  row="$((SECONDS - t0))"
  for s in "${services[@]}"; do
    p=pid_$s
    kill -0 "${!p}" 2>/dev/null || { echo "stack_soak: $s exited early (log: $out/$s.log)" >&2; exit 1; }
    row+=",$(rss_kb "${!p}")"
  done
  echo "$row" >>"$out/rss.csv"
  sleep "$sample"
done
"$roachlab" status --counters --wait-ms 2500 >"$out/status.txt" || true
kill -TERM "$pid_planner"
wait "$pid_planner" || true
sleep 1
kill -TERM "$bag" 2>/dev/null || true
wait "$bag" || true
"$roachlab" bag info "$out/planner.mcap" | sed -n '/^topics:/,$p'

python3 - "$out" "$warmup" <<'PY'
import csv, re, sys
out, warmup = sys.argv[1], float(sys.argv[2])
rows = list(csv.DictReader(open(f"{out}/rss.csv")))
ok = True
print(f"resident memory (MiB) at the end of the warm-up ({warmup:.0f} s) and at the end:")
for s in [k for k in rows[0] if k != "t_s"]:
    base = next(float(r[s]) for r in rows if float(r["t_s"]) >= warmup)
    tail = rows[-max(1, len(rows) // 20):]          # the last 5% of the readings
    end = sum(float(r[s]) for r in tail) / len(tail)
    peak = max(float(r[s]) for r in rows)
    growth = (end - base) / base * 100
    good = growth < 5.0
    ok &= good
    print(f"  {s:16s} {base/1024:8.1f} -> {end/1024:8.1f}  ({growth:+.2f}%, peak {peak/1024:.1f})"
          f"{'' if good else '  <-- over 5%'}")
text = open(f"{out}/status.txt").read()
def counter(service, name):
    block = re.search(rf"^{service}@\S+.*?(?=^\S|\Z)", text, re.S | re.M)
    m = block and re.search(rf"^\s+{name} = (\d+)", block.group(0), re.M)
    return int(m.group(1)) if m else None
for service, name in [("planner", "offered_deadline_misses"),
                      ("radio_gateway", "command_deadline_misses")]:
    v = counter(service, name)
    good = v == 0
    ok &= good
    print(f"  {service} {name} = {v}{'' if good else '  <-- must be 0'}")
for service, name in [("planner", "planning_steps"), ("radio_gateway", "commands_received"),
                      ("vision_features", "frames"), ("mocap", "poses_published")]:
    print(f"  {service} {name} = {counter(service, name)}")
driving = re.search(r"^planner@\S+\s+running", text, re.M) is not None
ok &= driving
print(f"  planner running at the end: {driving}")
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
