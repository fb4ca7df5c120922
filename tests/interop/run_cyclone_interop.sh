#!/usr/bin/env bash
# Fast DDS (dds_probe) publishes a MotorCommand stream; Cyclone DDS (cyclone_sub) subscribes.
# Passes when Cyclone received every sample and each one prints exactly as Fast DDS sent it.
# usage: run_cyclone_interop.sh <dds_probe> <cyclone_sub> <qos_file> <cyclone_xml> <domain>
set -euo pipefail
probe=$1 sub=$2 qos=$3 cyclone_xml=$4 domain=$5
count=50
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

CYCLONEDDS_URI="file://$cyclone_xml" "$sub" "$domain" "$count" 30 >"$work/received.txt" &
sub_pid=$!
"$probe" --transport loopback --domain "$domain" --qos-file "$qos" --count "$count" \
  --period-ms 20 --linger-ms 500 --print --log-level warn >"$work/sent.txt"
sub_rc=0
wait "$sub_pid" || sub_rc=$?
echo "sent $(wc -l <"$work/sent.txt") samples, Cyclone received $(wc -l <"$work/received.txt")"
if [ "$sub_rc" -ne 0 ]; then
  echo "FAIL: cyclone_sub exited $sub_rc"
  exit 1
fi
if ! diff -u "$work/sent.txt" "$work/received.txt"; then
  echo "FAIL: Cyclone DDS decoded different values than Fast DDS sent"
  exit 1
fi
head -n 2 "$work/received.txt"
echo "PASS: $count MotorCommand samples intact across Fast DDS -> Cyclone DDS"
