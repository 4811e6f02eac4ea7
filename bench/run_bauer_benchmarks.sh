#!/usr/bin/env bash
# Builds and runs bench_bauer once (the Bauer2016 trajectory optimization), writing
#   bench/results/bauer.json          (Google Benchmark JSON)
#   bench/results/BAUER_SUMMARY.txt   (the ratios below, all from this one run)
# Ratios: exact gradient (objective + all constraint Jacobians) / one objective evaluation;
# forward differences / exact gradient; the warm-started optimization at 1.0 m/s (evaluations,
# time); the 13-speed sweep of one robot on 2 threads / 1 thread (and its c̄_T on both).
# Environment: BUILD (build directory, default build/), JOBS (make parallelism, default 2).
# Takes about 10 minutes (the two sweeps dominate).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
jobs="${JOBS:-2}"
results="$root/bench/results"

cmake -S "$root" -B "$build" -DSTRIDE_BUILD_BENCH=ON > /dev/null
cmake --build "$build" -j"$jobs" --target bench_bauer
mkdir -p "$results"
"$build/bench/bench_bauer" --benchmark_format=console --benchmark_out="$results/bauer.json" \
  --benchmark_out_format=json "$@"
/usr/bin/python3 - "$results/bauer.json" <<'PY' | tee "$results/BAUER_SUMMARY.txt"
import json, sys
runs = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    if b.get("run_type") == "aggregate":
        continue
    runs.setdefault(b["run_name"], []).append(b)
def t(name):  # wall time in ms (first repetition)
    b = runs[name][0]
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    return b["real_time"] * scale
obj, grad, fd = t("BM_BauerObjective"), t("BM_BauerExactGradient"), t("BM_BauerForwardDifferenceGradient")
print(f"objective (c_T and {runs['BM_BauerObjective'][0]['constraints']:.0f} constraints): {obj:.2f} ms")
print(f"exact gradient of all of them ({runs['BM_BauerExactGradient'][0]['parameters']:.0f} parameters): "
      f"{grad:.2f} ms = {grad / obj:.1f} objective evaluations (target <= 5)")
print(f"forward differences: {fd:.1f} ms = {fd / grad:.1f}x the exact gradient")
opt = next(v for k, v in runs.items() if k.startswith("BM_BauerWarmStartedOptimization"))
times = [r["real_time"] * {"ms": 1e-3, "s": 1.0}[r["time_unit"]] for r in opt]
print(f"warm-started optimization at 1.0 m/s (from the 1.2 m/s optimum): {min(times):.2f} s "
      f"(min of {len(times)}), {opt[0]['evaluations']:.0f} evaluations "
      f"({opt[0]['value_only_evaluations']:.0f} without derivatives), "
      f"feasible = {opt[0]['feasible']:.0f}, converged = {opt[0]['converged']:.0f} "
      f"(target <= 0.5 s; Bauer2016 footnote 8: about 10 s in MATLAB)")
s1, s2 = t("BM_BauerSweep/1/iterations:1/real_time") / 1e3, t("BM_BauerSweep/2/iterations:1/real_time") / 1e3
c1 = runs["BM_BauerSweep/1/iterations:1/real_time"][0]["ct_mean"]
c2 = runs["BM_BauerSweep/2/iterations:1/real_time"][0]["ct_mean"]
print(f"13-speed sweep, no coupling: 1 thread {s1:.1f} s, 2 threads {s2:.1f} s (speed-up {s1 / s2:.2f}); "
      f"c̄_T {c1:.6f} vs {c2:.6f} ({'identical' if c1 == c2 else 'DIFFERENT'})")
PY
