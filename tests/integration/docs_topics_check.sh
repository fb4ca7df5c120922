#!/usr/bin/env bash
# docs/topics.md must contain exactly what `roachlab topics --markdown` prints between its
# markers, so the documented QoS cannot drift from the QoS file and the code.
# usage: docs_topics_check.sh <roachlab binary> <docs/topics.md> <qos file>
set -euo pipefail
bin=$1 doc=$2 qos=$3
expected=$("$bin" --qos-file "$qos" topics --markdown)
actual=$(sed -n '/<!-- BEGIN roachlab topics --markdown -->/,/<!-- END roachlab topics --markdown -->/p' "$doc" | sed '1d;$d')
if [ "$expected" != "$actual" ]; then
  echo "docs/topics.md is out of date. Replace the table between the markers with:"
  echo "$expected"
  diff <(echo "$expected") <(echo "$actual") || true
  exit 1
fi
echo "docs/topics.md matches roachlab topics --markdown ($(echo "$expected" | wc -l) lines)"
