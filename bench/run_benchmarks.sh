#!/usr/bin/env bash
# Builds and runs Stride's benchmark programs once, writing
#   bench/results/events.json, bench/results/klu.json,
#   bench/results/monodromy.json                         (Google Benchmark JSON)
#   bench/results/SUMMARY.txt                            (bench/summarize.py of those three files)
# and printing the console tables. All ratios in SUMMARY.txt come from this one run.
#
# Environment: BUILD (build directory, default build/), JOBS (make parallelism, default 2),
# MIN_TIME (--benchmark_min_time in seconds, default 0.5; the whole run takes about two minutes).
# Extra arguments are passed to every program (e.g. --benchmark_filter=...).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
jobs="${JOBS:-2}"
min_time="${MIN_TIME:-0.5}"
results="$root/bench/results"

cmake -S "$root" -B "$build" -DSTRIDE_BUILD_BENCH=ON > /dev/null
cmake --build "$build" -j"$jobs" --target bench_events bench_klu bench_monodromy

mkdir -p "$results"
for name in events klu monodromy; do
  echo "=== bench_$name ==="
  "$build/bench/bench_$name" --benchmark_min_time="$min_time" --benchmark_format=console \
    --benchmark_out="$results/$name.json" --benchmark_out_format=json "$@"
done

echo "=== summary ==="
/usr/bin/python3 "$root/bench/summarize.py" "$results/events.json" "$results/klu.json" "$results/monodromy.json" \
  | tee "$results/SUMMARY.txt"
