#!/usr/bin/env bash
# The evaluation suite end to end in its smoke configuration (ctest -L experiments): every
# experiment runs, the report has each section, one CSV row per run, every PNG is written.
set -euo pipefail
roachlab=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$roachlab" experiments --smoke --out "$out" >"$out/log.txt" 2>&1 || {
  cat "$out/log.txt"
  exit 1
}
fail() {
  echo "FAIL: $*"
  cat "$out/log.txt"
  exit 1
}
for section in "Cost versus speed on carpet" "More data (paper Table I)" \
  "Terrain knowledge (paper Table II)" "Methods x terrains (paper Fig. 7)"; do
  grep -qF "$section" "$out/report.md" || fail "report.md lacks '$section'"
done
cells=$("$roachlab" experiments --smoke --list | tail -1 | awk '{print $1}')
rows=$(($(wc -l <"$out/results.csv") - 1))
[ "$rows" -eq $((cells * 2)) ] || fail "results.csv has $rows rows, expected $((cells * 2))"
# No run may report a non-finite cost.
if awk -F, 'NR > 1 && ($7 == "nan" || $7 == "-nan" || $7 == "inf")' "$out/results.csv" | grep -q .; then
  fail "non-finite costs in results.csv"
fi
for png in fig5_cost_vs_speed table1_more_data table2_terrain fig7_carpet fig7_styrofoam \
  fig7_gravel fig7_turf fig7_summary paths_carpet_straight paths_carpet_zigzag; do
  [ -s "$out/$png.png" ] || fail "$png.png missing"
done
echo "smoke suite: $cells cells x 2 runs, report complete"
