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
# sequence runs; every round gets its own rows), BLAS_BUILD (optional: a second build directory
# of roachlab whose Eigen products call OpenBLAS, measured as "ours+OpenBLAS" beside the rest:
#   cmake -S . -B build-blas -G Ninja -DROACHLAB_NATIVE=ON -DCMAKE_CXX_FLAGS=-DEIGEN_USE_BLAS \
#     -DCMAKE_CXX_STANDARD_LIBRARIES=/usr/lib/x86_64-linux-gnu/libopenblas.so.0
#   ninja -C build-blas planning_bench
# it runs with OPENBLAS_NUM_THREADS=1 and OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE unset, as the peer).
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
((reps >= 2)) || { echo "compare_torch: REPS must be >= 2 (medians of repetitions)" >&2; exit 1; }

blas_bench=""
if [[ -n "${BLAS_BUILD:-}" ]]; then
  blas_bench="$BLAS_BUILD/tests/bench/planning/planning_bench"
  [[ -x "$blas_bench" ]] || { echo "compare_torch: $blas_bench not built" >&2; exit 1; }
fi
[[ -x "$bench" ]] || { echo "compare_torch: $bench not built (ninja -C $build planning_bench)" >&2; exit 1; }
"$peer_py" -c 'import torch' 2>/dev/null ||
  { echo "compare_torch: $peer_py has no torch (apt-get install python3-torch libopenblas0-pthread)" >&2; exit 1; }

# case id | our benchmarks (exact names without the /real_time suffixes, space separated) | peer args
# The SGEMM cases run ours with glibc's heap trimming off (GLIBC_TUNABLES below): Eigen's GEMM
# allocates its packing buffers per product, and alone in a process glibc hands them back to the
# OS after every product, so the next one page-faults them in again (BM_Sgemm/256 then measures
# 25 GFLOP/s instead of 130). The planner cases are not affected (same times with and without).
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

# run_ours WHO BINARY [PREFIX...]: our benchmarks of the current case (id, ours, round, filter)
run_ours() {
  local who="$1" bin="$2" l
  shift 2
  l="$(load)"
  echo "[$round] $id: $who (load $l)" >&2
  "$@" "$bin" --benchmark_filter="$filter" --benchmark_min_time="$min_time" \
    --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$out/${who}_${id}_$round.json" 2>/dev/null
  "$peer_py" - "$out/${who}_${id}_$round.json" "$id" "$round" "$l" "$who" >>"$results" <<'EOF'
import json, sys
path, case, rnd, load, who = sys.argv[1:6]
doc = json.load(open(path))
for b in doc["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    name = b["run_name"]
    threads = 2 if "threads:2" in name else 1
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    print(json.dumps({"case": case, "round": int(rnd), "who": who, "threads": threads,
                      "name": name, "real_ms": b["real_time"] * scale,
                      "cpu_ms": b["cpu_time"] * scale, "gflops": b.get("GFLOPs", 0),
                      "load": load}))
EOF
}

for ((round = 1; round <= rounds; ++round)); do
  for c in "${cases[@]}"; do
    IFS='|' read -r id ours peer <<<"$c"
    filter="^($(echo "$ours" | sed 's/ /|/g'))(/process_time)?/real_time\$"
    tunables=""
    [[ "$id" != sgemm* ]] ||
      tunables="glibc.malloc.mmap_threshold=8388608:glibc.malloc.trim_threshold=268435456"
    run_ours ours "$bench" env ${tunables:+GLIBC_TUNABLES=$tunables}
    [[ -z "$blas_bench" ]] || run_ours ours_blas "$blas_bench" env -u OPENBLAS_CORETYPE \
      -u OPENBLAS_L2_SIZE ${tunables:+GLIBC_TUNABLES=$tunables} OPENBLAS_NUM_THREADS=1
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
blas = any(r["who"] == "ours_blas" for r in rows)
cores = sorted({r["core"] for r in rows if r["who"] == "peer" and r.get("core")})
print("Times in ms: real / CPU (CPU = all threads of the process), medians of the repetitions'"
      " means; peer step = median of single steps; [load] = 1-min load average before the"
      " command; peer OpenBLAS core: %s." % ", ".join(cores))
print()
who_cols = [("ours", "ours")] + ([("ours_blas", "ours+OpenBLAS")] if blas else []) + [("peer", "peer")]
head = ["round", "case"]
for _, label in who_cols:
    head += ["%s 1 thread" % label, "%s 2 threads" % label]
head += ["peer best / ours 1 thread", "peer best / ours best"]
if blas:
    head += ["peer best / ours+OpenBLAS best"]
head += ["target", "met: ours 1 thread / ours best" + (" / +OpenBLAS best" if blas else "")]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))


def cell(r):
    if r is None:
        return "-"
    s = "%.3f / %.3f" % (r["real_ms"], r["cpu_ms"])
    if "step_median_ms" in r:
        s += " (step %.3f)" % r["step_median_ms"]
    return s + " [%s]" % r["load"].split(",")[0]


for rnd in sorted({r["round"] for r in rows}):
    for case in dict.fromkeys(r["case"] for r in rows):
        sel = [r for r in rows if r["case"] == case and r["round"] == rnd]
        get = lambda who, t: next((r for r in sel if r["who"] == who and r["threads"] == t), None)
        best = lambda who: min((r["real_ms"] for r in sel if r["who"] == who), default=None)
        line = [str(rnd), case]
        for who, _ in who_cols:
            line += [cell(get(who, 1)), cell(get(who, 2))]
        o1 = get("ours", 1)["real_ms"]
        ob, pb, bb = best("ours"), best("peer"), best("ours_blas")
        line += ["%.2fx" % (pb / o1), "%.2fx" % (pb / ob)]
        if blas:
            line += ["%.2fx" % (pb / bb) if bb else "-"]
        kind, value = targets.get(case, ("", None))
        cand = [o1, ob] + ([bb] if blas and bb else [])
        if kind == "ms":
            tgt = "<= %.1f ms" % value
            met = " / ".join("yes" if t <= value else "NO" for t in cand)
        elif kind == "ratio":
            tgt = ">= %.1fx peer" % value
            met = " / ".join("yes" if pb / t >= value else "NO" for t in cand)
        else:
            tgt = met = ""
        line += [tgt, met]
        print("| " + " | ".join(line) + " |")
EOF
echo "results: $out" >&2
