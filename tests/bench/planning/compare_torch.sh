#!/usr/bin/env bash
# planning_bench beside its PyTorch peer (torch_peer.py), interleaved in one run, one table with
# the ratios and the issue-15 targets (docs/planner.md, "Measured figures").
#
#   tests/bench/planning/compare_torch.sh [BUILD_DIR]        (default: build)
#
# Needs: planning_bench built (ninja -C BUILD_DIR planning_bench) and the packages of
# deploy/packages-bench.txt (python3-torch, libopenblas0-pthread: without the latter Debian's
# torch runs on the reference BLAS).
#
# Environment: REPS (repetitions per figure, default 5), MIN_TIME (seconds per repetition,
# default 1), PEER_PY (Python with torch, default /usr/bin/python3), OUT (result directory,
# default a new /tmp/compare_torch.XXXX), ROUNDS (default 1: how often the whole interleaved
# sequence runs; every round gets its own rows).
#
# Per case: ours (google-benchmark, REPS repetitions, medians), then the peer with
# OPENBLAS_NUM_THREADS = torch threads = 1, then both = 2. The peer runs with OPENBLAS_CORETYPE
# and OPENBLAS_L2_SIZE unset for its command only, so OpenBLAS picks its kernel for this CPU.
# `uptime` is recorded before every command.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="${1:-build}"
[[ "$build" = /* ]] || build="$root/$build"
bench="$build/tests/bench/planning/planning_bench"
reps="${REPS:-5}"
min_time="${MIN_TIME:-1}"
rounds="${ROUNDS:-1}"
peer_py="${PEER_PY:-/usr/bin/python3}"
out="${OUT:-$(mktemp -d /tmp/compare_torch.XXXX)}"
mkdir -p "$out"

[[ -x "$bench" ]] || { echo "compare_torch: $bench not built (ninja -C $build planning_bench)" >&2; exit 1; }
"$peer_py" -c 'import torch' 2>/dev/null ||
  { echo "compare_torch: $peer_py has no torch (apt-get install python3-torch libopenblas0-pthread)" >&2; exit 1; }

# case id | our benchmarks (exact names without the /real_time suffixes, space separated) | peer args
cases=(
  "cem_image_h10|BM_Planner/planner:1/plain:0/H:10/rollouts:500/threads:1 BM_Planner/planner:1/plain:0/H:10/rollouts:500/threads:2|--model image --planner cem --iterations 4 --horizon 10"
  "mppi_image_h10|BM_Planner/planner:2/plain:0/H:10/rollouts:500/threads:1 BM_Planner/planner:2/plain:0/H:10/rollouts:500/threads:2|--model image --planner mppi --iterations 2 --horizon 10"
  "rs_image_h5|BM_Planner/planner:0/plain:0/H:5/rollouts:500/threads:1 BM_Planner/planner:0/plain:0/H:5/rollouts:500/threads:2|--model image --planner rs --horizon 5"
  "rs_image_h5_legacy|BM_PlanStep/N:500/folded:1/fix_first:1|--model image --planner rs --horizon 4"
  "rs_plain_h5|BM_Planner/planner:0/plain:1/H:5/rollouts:500/threads:1 BM_Planner/planner:0/plain:1/H:5/rollouts:500/threads:2|--model plain --planner rs --horizon 5"
  "sgemm_500x500x500|BM_SgemmShape/m:500/k:500/n:500|--sgemm 500,500,500"
  "sgemm_200x200x500|BM_SgemmShape/m:200/k:200/n:500|--sgemm 200,200,500"
  "sgemm_256^3|BM_Sgemm/256|--sgemm 256,256,256"
)

load() { uptime | sed 's/.*load average: //'; }
results="$out/results.jsonl"
: >"$results"
{
  echo "date $(date -u +%FT%TZ)"
  echo "cpu $(lscpu | sed -n 's/^Model name: *//p') nproc $(nproc)"
  echo "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo ?)"
} | tee "$out/machine.txt"

for ((round = 1; round <= rounds; ++round)); do
  for c in "${cases[@]}"; do
    IFS='|' read -r id ours peer <<<"$c"
    filter="^($(echo "$ours" | sed 's/ /|/g'))(/process_time)?/real_time\$"
    l="$(load)"
    echo "[$round] $id: ours (load $l)" >&2
    "$bench" --benchmark_filter="$filter" --benchmark_min_time="$min_time" \
      --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
      --benchmark_format=json >"$out/ours_${id}_$round.json" 2>/dev/null
    "$peer_py" - "$out/ours_${id}_$round.json" "$id" "$round" "$l" >>"$results" <<'EOF'
import json, sys
path, case, rnd, load = sys.argv[1:5]
doc = json.load(open(path))
for b in doc["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    name = b["run_name"]
    threads = 2 if "threads:2" in name else 1
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    print(json.dumps({"case": case, "round": int(rnd), "who": "ours", "threads": threads,
                      "name": name, "real_ms": b["real_time"] * scale,
                      "cpu_ms": b["cpu_time"] * scale, "gflops": b.get("GFLOPs", 0),
                      "load": load}))
EOF
    for t in 1 2; do
      l="$(load)"
      echo "[$round] $id: peer threads $t (load $l)" >&2
      # shellcheck disable=SC2086
      env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=$t OMP_NUM_THREADS=$t \
        "$peer_py" "$here/torch_peer.py" $peer --threads "$t" --repetitions "$reps" \
        --min-time "$min_time" --label "$id" >"$out/peer_${id}_${t}_$round.json"
      "$peer_py" - "$out/peer_${id}_${t}_$round.json" "$id" "$round" "$l" >>"$results" <<'EOF'
import json, sys
path, case, rnd, load = sys.argv[1:5]
p = json.load(open(path))
print(json.dumps({"case": case, "round": int(rnd), "who": "peer", "threads": p["threads"],
                  "real_ms": p["rep_mean_ms_median"], "step_median_ms": p["wall_ms_median"],
                  "cpu_ms": p["cpu_ms_median"], "gflops": p["gflops_median"],
                  "core": p["openblas"].get("core"), "load": load}))
EOF
    done
  done
done

"$peer_py" - "$results" <<'EOF' | tee "$out/table.md"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
targets = {  # case: (kind, value) -- issue 15, "Done when"
    "cem_image_h10": ("ms", 6.0), "mppi_image_h10": ("ms", 6.0),
    "rs_image_h5": ("ms", 1.5), "rs_image_h5_legacy": ("ms", 1.5), "rs_plain_h5": ("ratio", 1.5),
}
cores = sorted({r["core"] for r in rows if r["who"] == "peer" and r.get("core")})
print("peer OpenBLAS core: %s; times in ms, medians of the repetitions' means (real / CPU);"
      " peer 'step' = median single step" % ", ".join(cores))
print()
print("| round | case | ours 1 thread | ours 2 threads | peer 1 thread (step) | peer 2 threads (step)"
      " | peer best / ours best | peer best / ours 1 thread | target | met (ours 1 thread / best) |")
print("|---|---|---|---|---|---|---|---|---|---|")
def cell(r):
    if r is None:
        return "-"
    s = "%.3f / %.3f" % (r["real_ms"], r["cpu_ms"])
    if "step_median_ms" in r:
        s += " (%.3f)" % r["step_median_ms"]
    return s + " [load %s]" % r["load"].split(",")[0]
for rnd in sorted({r["round"] for r in rows}):
    for case in dict.fromkeys(r["case"] for r in rows):
        sel = [r for r in rows if r["case"] == case and r["round"] == rnd]
        get = lambda who, t: next((r for r in sel if r["who"] == who and r["threads"] == t), None)
        o1, o2, p1, p2 = get("ours", 1), get("ours", 2), get("peer", 1), get("peer", 2)
        ours_best = min(r["real_ms"] for r in (o1, o2) if r)
        peer_best = min(r["real_ms"] for r in (p1, p2) if r)
        ratio, ratio1 = peer_best / ours_best, peer_best / o1["real_ms"]
        kind, value = targets.get(case, ("", None))
        if kind == "ms":
            tgt = "<= %.1f ms" % value
            met = "%s / %s" % ("yes" if o1["real_ms"] <= value else "NO",
                               "yes" if ours_best <= value else "NO")
        elif kind == "ratio":
            tgt = ">= %.1fx peer" % value
            met = "%s / %s" % ("yes" if ratio1 >= value else "NO", "yes" if ratio >= value else "NO")
        else:
            tgt, met = "", ""
        print("| %d | %s | %s | %s | %s | %s | %.2fx | %.2fx | %s | %s |" % (
            rnd, case, cell(o1), cell(o2), cell(p1), cell(p2), ratio, ratio1, tgt, met))
EOF
echo "results: $out" >&2
