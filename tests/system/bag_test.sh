#!/usr/bin/env bash
# `roachlab bag record | play | info` against the simulator stack (sim, radio_gateway, mocap as
# real processes on loopback DDS), with the recordings checked by Foxglove's own readers
# (tests/js/mcap_check.mjs: @mcap/core, @foxglove/omgidl-serialization). Asserts:
#   record    a live run (poses, telemetry, statuses, ground truth, and commands from
#             `roachlab drive --left 1.5 --right -2.25`) gives a complete file that @mcap/core
#             reads through its stream and its index alike, every message decodes against the
#             IDL schema in the file and re-encodes to the recorded bytes, and the commands decode
#             to the values driven
#   kill -9   a recorder killed mid-run leaves a file both readers read up to its last chunk:
#             `bag info` says incomplete and counts what @mcap/core reads
#   play      with the stack stopped, the recording played back: the monitor sees the same
#             topics at the same rates as it did live (sensor streams within 15%, the 1 Hz
#             statuses within 35% over the 3 s window), a recorder of the playback
#             gets the same number of poses, with host-clock times moved to the playback's now;
#             motor commands are not played unless named, and are when named
#   errors    an unknown topic, an existing --out, a file that is not MCAP: clear errors
#   dataset   `roachlab record` live while the planner explores, and `roachlab record --from-bag`
#             over a recording of the same run: the rows of both fall on the same 100 ms ticks,
#             and nearly all hold the same state (the rest differ by the one sample that arrived
#             within a tick's wake-up latency)
# usage: bag_test.sh <roachlab> <sim> <radio_gateway> <mocap> <planner> <tests/js dir>
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/stack_lib.sh"
roachlab=$(abs "$1") sim=$(abs "$2") gateway=$(abs "$3") mocap=$(abs "$4") planner=$(abs "$5")
js=$(abs "$6")
cd "$work"
export ROACHLAB_DOMAIN=65
need_js "$js" @mcap/core @foxglove/omgidl-serialization fzstd
check() { node "$js/mcap_check.mjs" "$@"; }
# json <file> <python expression over j>
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }

start_twin_stack "$sim" "$gateway" "$mocap" 3 1x1:6:carpet
sleep 2
all_alive

# ---- record a live run
# The recorder runs until it is stopped (SIGTERM, as Ctrl-C), a second after the drive ended:
# discovery can take a few seconds, so a fixed --duration could end before the last command.
# Commands are VOLATILE: the recorder gets those written after `drive` discovered it, and drive
# starts when it sees a first reader (the gateway), so a slow discovery (the monitor just came
# and went) can cost the first few. The check: no gap, up to the last one.
"$roachlab" bag record --out live.mcap --chunk-age-ms 300 >record.out 2>record.err &
rec=$!
sleep 1.5
"$roachlab" monitor rates --window 3 --json >live_rates.json || true
sleep 1
"$roachlab" drive --left 1.5 --right -2.25 --rate 20 --duration 2 --wait-ms 10000 >drive.out 2>&1 ||
  fail "roachlab drive: $(cat drive.out)"
sleep 1
kill -TERM "$rec"
wait "$rec" || fail "bag record exited $?: $(cat record.err)"
if "$roachlab" bag info live.mcap >info.txt; then
  pass "bag info: $(grep -E '^(state|duration|messages)' info.txt | tr -s ' ' | paste -sd';')"
else
  fail "bag info live.mcap: $(cat info.txt)"
fi
if check live.mcap >live.json 2>check.err; then
  pass "@mcap/core read live.mcap: $(json live.json '"%d messages, %d chunks, indexed %s" % (j["messages"], j["chunks"], j["indexed"])')"
  got=$(json live.json '"%s %s %d %s %s" % (j["topics"]["roach/motor_command"]["first"]["left_rate_hz"], j["topics"]["roach/motor_command"]["first"]["right_rate_hz"], j["topics"]["roach/motor_command"]["count"], j["topics"]["roach/motor_command"]["first"]["sequence_number"], j["topics"]["roach/motor_command"]["last"]["sequence_number"])')
  read -r left right ncmd seq0 seq1 <<<"$got"
  sent=$(sed -n 's/^sent \([0-9]*\) commands.*/\1/p' drive.out)
  if [ "$left" = 1.5 ] && [ "$right" = -2.25 ] && [ "$ncmd" -ge 20 ] &&
    [ $((seq1 - seq0 + 1)) -eq "$ncmd" ] && [ $((seq1 + 1)) -eq "${sent:-0}" ]; then
    pass "commands decode to the driven values: $ncmd x ($left, $right), sequence $seq0..$seq1 of $sent sent, no gap"
  else
    fail "commands decoded as $got"
  fi
  for t in roach/rigid_body_pose roach/robot_telemetry roach/service_status roach/sim/ground_truth; do
    n=$(json live.json "j['topics'].get('$t', {}).get('count', 0)")
    [ "$n" -gt 10 ] && pass "$t: $n messages" || fail "$t: $n messages"
  done
else
  fail "@mcap/core on live.mcap: $(cat check.err)"
fi

# ---- a recorder killed with -9
"$roachlab" bag record --out killed.mcap --chunk-age-ms 200 >/dev/null 2>&1 &
rec=$!
sleep 3
kill -9 "$rec"
wait "$rec" 2>/dev/null || true
rc=0
"$roachlab" bag info killed.mcap >killed_info.txt || rc=$?
n_info=$(sed -n 's/^messages: *\([0-9]*\) .*/\1/p' killed_info.txt)
if [ "$rc" -eq 1 ] && grep -q "incomplete" killed_info.txt && [ "${n_info:-0}" -gt 100 ]; then
  pass "killed recording: $(grep '^state' killed_info.txt | cut -c1-120); $n_info messages"
else
  fail "bag info on the killed recording (exit $rc): $(cat killed_info.txt)"
fi
if check killed.mcap --truncated >killed.json 2>check.err; then
  n_js=$(json killed.json 'j["messages"]')
  [ "$n_js" = "$n_info" ] && pass "@mcap/core reads the same $n_js messages of the killed file" ||
    fail "@mcap/core reads $n_js messages of the killed file, bag info $n_info"
else
  fail "@mcap/core on killed.mcap: $(cat check.err)"
fi

# ---- a dataset live, and the same from a recording of the run
"$planner" --planner explore >explore.log 2>&1 &
explore=$!
"$roachlab" bag record --out explore.mcap --duration 10 \
  --topics roach/rigid_body_pose,roach/robot_telemetry,roach/motor_command >/dev/null 2>&1 &
rec=$!
sleep 1
"$roachlab" record --out live_ds --steps 20 >live_ds.out 2>&1 &
live=$!
sleep 7
kill -TERM "$live"
wait "$live" || fail "roachlab record: $(tail -n 2 live_ds.out)"
wait "$rec" || true
kill -TERM "$explore"
wait "$explore" || true
if "$roachlab" record --from-bag explore.mcap --out bag_ds --steps 20 >bag_ds.out 2>&1; then
  pass "record --from-bag: $(tail -n 1 bag_ds.out)"
else
  fail "record --from-bag: $(tail -n 3 bag_ds.out)"
fi
/usr/bin/python3 - live_ds/steps.npy bag_ds/steps.npy <<'PY' && pass "the same dataset live and from the recording" || fail "the datasets differ"
import sys
import numpy as np
live, rec = np.load(sys.argv[1]), np.load(sys.argv[2])
state = [n for n in live.dtype.names if n.startswith("s_")]
tick = lambda t: np.round(t * 10).astype(np.int64)          # the 100 ms grid
by_tick = {k: i for i, k in enumerate(tick(rec["t"]))}
matched = [(i, by_tick[k]) for i, k in enumerate(tick(live["t"])) if k in by_tick]
same = sum(all(live[i][n] == rec[j][n] for n in state) for i, j in matched)
pos = max((np.hypot(live[i]["s_x"] - rec[j]["s_x"], live[i]["s_y"] - rec[j]["s_y"]) for i, j in matched), default=0)
lag = max(abs(live[i]["t"] - rec[j]["t"]) for i, j in matched) if matched else 0
print(f"  live {len(live)} rows, from the recording {len(rec)}; {len(matched)} on the same ticks "
      f"(latest {lag * 1e3:.2f} ms after the grid), {same} with the same state, position apart at most {pos * 1e3:.1f} mm")
ok = len(live) >= 40 and len(matched) >= 0.9 * len(live) and same >= 0.8 * len(matched) and pos < 0.02
sys.exit(0 if ok else 1)
PY

# ---- play back with the stack stopped
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
wait "${pids[@]}" 2>/dev/null || true
pids=()
sleep 1
"$roachlab" bag record --out replay.mcap >/dev/null 2>replay_rec.err &
rec=$!
sleep 1
"$roachlab" bag play live.mcap >play.out 2>play.err &
play=$!
sleep 3
"$roachlab" monitor rates --window 3 --json >replay_rates.json || true
wait "$play" || fail "bag play exited $?: $(cat play.err)"
sleep 1
kill -TERM "$rec"
wait "$rec" || fail "recording the playback: $(cat replay_rec.err)"
pass "bag play: $(cat play.out)"
python3 - live_rates.json replay_rates.json <<'PY' && pass "monitor: same topics at the same rates live and played back" || fail "monitor rates differ"
import json, sys
def rates(path):
    out = {}
    for line in open(path):
        j = json.loads(line)
        if j.get("rate_hz", 0) > 0:
            out[j["topic"]] = j["rate_hz"]
    return out
live, replay = rates(sys.argv[1]), rates(sys.argv[2])
live.pop("roach/motor_command", None)  # not played by default
ok = set(live) == set(replay) and len(live) >= 4
for t in sorted(set(live) | set(replay)):
    a, b = live.get(t, 0), replay.get(t, 0)
    # A 3 s window holds only a dozen ServiceStatus samples (1 Hz per service plus bursts on state
    # changes): for topics that slow, +-35%; for the sensor streams, +-15%.
    same = a > 0 and abs(b - a) <= (0.15 if a >= 10 else 0.35) * a
    ok = ok and same
    print(f"  {t:28s} live {a:7.2f} Hz  played {b:7.2f} Hz{'' if same else '  <-- differs'}")
sys.exit(0 if ok else 1)
PY
if check replay.mcap >replay.json 2>check.err; then
  live_n=$(json live.json 'j["topics"]["roach/rigid_body_pose"]["count"]')
  replay_n=$(json replay.json 'j["topics"].get("roach/rigid_body_pose", {}).get("count", 0)')
  frames=$(python3 -c "import json,sys; a=json.load(open(sys.argv[1]))['topics']['roach/rigid_body_pose']; b=json.load(open(sys.argv[2]))['topics'].get('roach/rigid_body_pose', {}); f=lambda t, k: t.get(k, {}).get('frame_number'); print('frames %s..%s live, %s..%s played' % (f(a, 'first'), f(a, 'last'), f(b, 'first'), f(b, 'last')))" live.json replay.json)
  [ "$replay_n" -eq "$live_n" ] && pass "the playback's recorder got all $replay_n poses ($frames)" ||
    fail "the playback's recorder got $replay_n poses of $live_n ($frames)"
  shift_s=$(python3 -c "import json,sys; a=json.load(open(sys.argv[1]))['topics']['roach/rigid_body_pose']['first']; b=json.load(open(sys.argv[2]))['topics']['roach/rigid_body_pose']['first']; print((int(b['receive_time_ns']) - int(a['receive_time_ns'])) / 1e9)" live.json replay.json)
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) > 5 else 1)" "$shift_s" &&
    pass "host-clock times moved to the playback's now (+$shift_s s)" ||
    fail "host-clock times moved by $shift_s s"
  ncmd=$(json replay.json 'j["topics"].get("roach/motor_command", {}).get("count", 0)')
  [ "$ncmd" -eq 0 ] && pass "motor commands are not played by default" ||
    fail "$ncmd motor commands were played without being named"
else
  fail "@mcap/core on replay.mcap: $(cat check.err)"
fi
"$roachlab" bag record --out named.mcap --topics roach/motor_command >/dev/null 2>&1 &
rec=$!
sleep 1
"$roachlab" bag play live.mcap --topics roach/motor_command --rate 2 >/dev/null 2>&1 ||
  fail "bag play --topics roach/motor_command"
sleep 1
kill -TERM "$rec"
wait "$rec" || true
n=$("$roachlab" bag info named.mcap | sed -n 's/^messages: *\([0-9]*\) .*/\1/p')
ncmd_live=$(json live.json 'j["topics"]["roach/motor_command"]["count"]')
[ "${n:-0}" -eq "$ncmd_live" ] && pass "named, all $n motor commands are played (at --rate 2)" ||
  fail "named, $n of $ncmd_live motor commands were played"

# ---- errors
expect() {  # expect <exit code> <text> <args...>
  local want=$1 text=$2 rc=0
  shift 2
  "$roachlab" "$@" >out.txt 2>err.txt || rc=$?
  if [ "$rc" -eq "$want" ] && grep -q -- "$text" err.txt; then
    pass "roachlab $* -> $rc: $(head -n1 err.txt | cut -c1-90)"
  else
    fail "roachlab $* -> $rc (want $want, '$text'): $(head -c 300 err.txt)"
  fi
}
expect 2 "not a roachlab topic" bag record --out x.mcap --topics roach/nope
expect 2 "exists" bag record --out live.mcap
echo "not a recording" >junk.mcap
expect 1 "not an MCAP file" bag info junk.mcap
expect 1 "not an MCAP file" bag play junk.mcap

finish bag
