#!/usr/bin/env bash
# One direction of the interop test: <writer> publishes every roachlab topic, <reader> subscribes
# to every one, each printing every sample as "<Type> name=value ..." (all fields; lines from
# gen_samples.py's fill / print code). Passes when the reader printed exactly the lines the writer
# printed: every sample of every topic arrived, each field intact.
# usage: run_interop.sh <fastdds_peer> <cyclone_peer> <qos_file> <cyclone_xml> <domain> <direction>
#   direction: fastdds-to-cyclone or cyclone-to-fastdds
set -euo pipefail
fast=$1 cyclone=$2 qos=$3 cyclone_xml=$4 domain=$5 direction=$6
rounds=20
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$cyclone_xml"
fast_args=(--transport loopback --domain "$domain" --qos-file "$qos" --log-level warn)

case "$direction" in
  fastdds-to-cyclone)
    "$cyclone" read "$domain" "$rounds" 40 >"$work/received.txt" &
    reader=$!
    writer_rc=0
    "$fast" "${fast_args[@]}" --mode write --rounds "$rounds" --period-ms 30 >"$work/sent.txt" ||
      writer_rc=$? ;;
  cyclone-to-fastdds)
    "$fast" "${fast_args[@]}" --mode read --rounds "$rounds" --timeout-s 40 >"$work/received.txt" &
    reader=$!
    writer_rc=0
    "$cyclone" write "$domain" "$rounds" 30 >"$work/sent.txt" || writer_rc=$? ;;
  *) echo "run_interop.sh: unknown direction '$direction'" >&2; exit 2 ;;
esac
[ "$writer_rc" -eq 0 ] || kill "$reader" 2>/dev/null || true
reader_rc=0
wait "$reader" || reader_rc=$?

topics=$(cut -d' ' -f1 "$work/sent.txt" | sort -u | wc -l)
echo "$direction: sent $(wc -l <"$work/sent.txt") samples on $topics topic types," \
  "received $(wc -l <"$work/received.txt")"
if [ "$writer_rc" -ne 0 ] || [ "$reader_rc" -ne 0 ]; then
  echo "FAIL: writer exited $writer_rc, reader exited $reader_rc"
  exit 1
fi
sort "$work/sent.txt" >"$work/sent.sorted"
sort "$work/received.txt" >"$work/received.sorted"
if ! diff "$work/sent.sorted" "$work/received.sorted" >"$work/diff.txt"; then
  echo "FAIL: the reader decoded other values than the writer sent (< sent, > received):"
  head -c 4000 "$work/diff.txt"
  exit 1
fi
cut -d' ' -f1 "$work/sent.txt" | sort | uniq -c
echo "PASS: every sample of every topic intact, $direction"
