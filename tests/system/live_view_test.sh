#!/usr/bin/env bash
# `roachlab foxglove` (the Foxglove WebSocket bridge and the live page) against the simulator
# stack: sim, radio_gateway, mocap and the planner (mppi with a model trained here) following the
# straight path, as real processes on loopback DDS. Asserts:
#   protocol  Foxglove's own client (@foxglove/ws-protocol, tests/js/ws_check.mjs) connects,
#             lists every roachlab topic and the views, decodes 10 poses against the advertised
#             IDL schema (frames increasing), gets the robot, desired-path and status views, and
#             unsubscribing stops the poses
#   page      headless Chromium (Debian's, driven by puppeteer-core: tests/js/page_check.mjs)
#             opens the live page: the robot marker moves along the desired path (within 0.5 m),
#             trail, prediction, command plot and service table are drawn, no console error;
#             a screenshot is written (docs/images/live-view.png comes from this test)
#   http      only the page's files are served: another path is 404; a plain WebSocket without
#             the subprotocol is refused
# usage: live_view_test.sh <roachlab> <sim> <radio_gateway> <mocap> <planner> <tests/js dir>
#                          [screenshot.png]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/stack_lib.sh"
roachlab=$(abs "$1") sim=$(abs "$2") gateway=$(abs "$3") mocap=$(abs "$4") planner=$(abs "$5")
js=$(abs "$6")
shot=${7:+$(abs "$7")}
cd "$work"
export ROACHLAB_DOMAIN=67
need_js "$js" @foxglove/ws-protocol @foxglove/omgidl-serialization ws puppeteer-core
chromium=${CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || { echo "FAIL: $chromium is missing: the test set-up installs Debian's chromium"; exit 1; }

"$roachlab" collect --terrain carpet --rollouts 150 --out data >collect.log
"$roachlab" train --data data --model plain --epochs 30 --out plain.model >train.log

start_twin_stack "$sim" "$gateway" "$mocap" 5 1x1:10:carpet
"$roachlab" foxglove --port 0 >bridge.log 2>&1 &
pids+=($!)
sleep 2
"$planner" --planner mppi --model plain.model --path straight --arena-half-size 5 >planner.log 2>&1 &
pids+=($!)
all_alive
bport=$(sed -n 's|^roachlab foxglove: ws://[0-9.]*:\([0-9]*\) .*|\1|p' bridge.log)
[ -n "$bport" ] || { cat bridge.log; echo "FAIL: the bridge did not print its port"; exit 1; }
pass "bridge on port $bport"
sleep 3

if node "$js/ws_check.mjs" "ws://127.0.0.1:$bport" >ws.json 2>ws.err; then
  pass "Foxglove client: $(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%d channels, %d poses decoded (frames %s..%s), views %s" % (j["channels"], len(j["poses"]), j["poses"][0]["frame"], j["poses"][-1]["frame"], ",".join(sorted(j["views"]))))' ws.json)"
  n=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["channels"])' ws.json)
  want=$(( $("$roachlab" topics | grep -c '^roach/') + 6 ))
  [ "$n" -eq "$want" ] && pass "every topic and view advertised ($n)" || fail "$n channels advertised, expected $want"
else
  fail "ws_check: $(cat ws.err)"
fi

if node "$js/page_check.mjs" "http://127.0.0.1:$bport/" --seconds 6 ${shot:+--screenshot "$shot"} \
  >page.json 2>page.err; then
  pass "live page in Chromium: $(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print("robot moved %.2f m, at most %.2f m from the path; %d trail points, %d services, %d messages" % (j["moved_m"], j["farthest_from_path_m"], j["trail"], j["rows"], j["messages"]))' page.json)"
else
  fail "page_check: $(cat page.err)"
fi

code=$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$bport/../../etc/passwd" || true)
code2=$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$bport/CMakeLists.txt" || true)
[ "$code" = 404 ] && [ "$code2" = 404 ] && pass "other paths are 404" || fail "other paths gave $code / $code2"
code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Connection: Upgrade' -H 'Upgrade: websocket' \
  -H 'Sec-WebSocket-Version: 13' -H 'Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==' \
  "http://127.0.0.1:$bport/" || true)
[ "$code" = 400 ] && pass "a WebSocket without the subprotocol is refused (400)" ||
  fail "a WebSocket without the subprotocol got $code"

kill -TERM "${pids[3]}"
wait "${pids[3]}" && pass "bridge stopped on SIGTERM: $(tail -n 1 bridge.log)" || fail "bridge exit: $(tail -n 3 bridge.log)"
finish live-view
