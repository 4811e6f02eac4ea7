#!/usr/bin/env bash
# Basin throughput (issue #3), all ratios from this one run:
#   1. bench_basin (Google Benchmark): trajectories/s of analysis::basin_of_attraction with 1 and
#      2 threads -> bench/results/basin.json; ratio threads2/threads1.
#   2. `stride basin scenarios/rimless_wheel.toml` with --threads 1, and the same under
#      `mpirun -np 2 --allow-run-as-root --oversubscribe` (1 thread per rank) when mpirun and a
#      stride built with MPI are there; samples/s from each run's <name>_basin.json (the sampling
#      phase, orbit search excluded); ratio mpi2/serial.
# Writes bench/results/BASIN_SUMMARY.txt.
#
# Environment: BUILD (build directory, default build/), JOBS (make parallelism, default 2),
# MIN_TIME (--benchmark_min_time in seconds, default 2).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
jobs="${JOBS:-2}"
min_time="${MIN_TIME:-2}"
results="$root/bench/results"
mkdir -p "$results"

cmake -S "$root" -B "$build" -DSTRIDE_BUILD_BENCH=ON > /dev/null
cmake --build "$build" -j"$jobs" --target bench_basin stride_cli

echo "=== bench_basin ==="
"$build/bench/bench_basin" --benchmark_min_time="$min_time" --benchmark_format=console \
  --benchmark_out="$results/basin.json" --benchmark_out_format=json

scenario="$root/scenarios/rimless_wheel.toml"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "=== stride basin, 1 process x 1 thread ==="
"$build/apps/stride" basin "$scenario" --out "$work/serial" --threads 1
mpi_json=""
if command -v mpirun > /dev/null 2>&1; then
  echo "=== mpirun -np 2 stride basin, 1 thread per rank ==="
  if mpirun -np 2 --allow-run-as-root --oversubscribe "$build/apps/stride" basin "$scenario" \
       --out "$work/mpi" --threads 1; then
    mpi_json="$work/mpi/rimless_wheel_basin.json"
  fi
else
  echo "mpirun not found: no MPI measurement"
fi

/usr/bin/python3 - "$results/basin.json" "$work/serial/rimless_wheel_basin.json" "$mpi_json" <<'EOF' \
  | tee "$results/BASIN_SUMMARY.txt"
import json, sys
bench, serial, mpi = sys.argv[1], sys.argv[2], sys.argv[3]
with open(bench) as f:
    doc = json.load(f)
ctx = doc["context"]
print(f"# {bench}: {ctx.get('date')}, {ctx.get('num_cpus')} CPUs, load {ctx.get('load_avg')}")
rate = {}
for b in doc["benchmarks"]:
    threads = int(b["name"].split("/")[1])  # BM_BasinThroughput/<threads>/min_time:.../real_time
    rate[threads] = b["trajectories_per_second"]
    print(f"basin_of_attraction, {threads} thread(s): {b['trajectories_per_second']:.1f} trajectories/s, "
          f"{b['map_evaluations_per_second']:.0f} map evaluations/s")
if 1 in rate and 2 in rate:
    print(f"thread speedup (2 vs 1): {rate[2] / rate[1]:.3f}x  (target >= 1.8x on 2 cores)")
with open(serial) as f:
    s = json.load(f)
print(f"stride basin, 1 process x 1 thread: {s['samples_per_second']:.1f} samples/s ({s['samples']} samples)")
if mpi:
    with open(mpi) as f:
        m = json.load(f)
    print(f"stride basin, {m['mpi_ranks']} MPI ranks x 1 thread: {m['samples_per_second']:.1f} samples/s")
    print(f"MPI speedup (2 ranks vs 1 process): {m['samples_per_second'] / s['samples_per_second']:.3f}x")
else:
    print("MPI: not measured (no mpirun, or stride built without MPI)")
EOF
