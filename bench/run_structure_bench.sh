#!/usr/bin/env bash
# One outer evaluation of Bauer2016's structure search (issue 14): the 10 inner trajectory
# optimizations at the start β of ls_ls_lin (n_α = 6, n_θ = 101, the search's resolution), timed
# by `stride bauer-structure --max-evaluations 1` (the result file's start_evaluation_seconds: the
# evaluation alone, without the uncoupled seeds), on
#   1. 1 process x 1 thread,  2. 1 process x 2 threads,  3. mpirun -np 2 x 1 thread per rank,
# interleaved REPEAT times (default 3; the minimum of each is kept), and the c̄_T of each (they
# must be identical). Ratios from this one run -> bench/results/STRUCTURE_SUMMARY.txt
# (target: >= 1.8x for 2 workers on 2 cores).
#
# Environment: BUILD (build directory, default build/), JOBS (default 2), REPEAT (default 3).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
jobs="${JOBS:-2}"
repeat="${REPEAT:-3}"
results="$root/bench/results"
mkdir -p "$results"
cmake -S "$root" -B "$build" > /dev/null
cmake --build "$build" -j"$jobs" --target stride_cli
stride="$build/apps/stride"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
args=(bauer-structure --cases ls_ls_lin --max-evaluations 1 --nlopt none)
have_mpi=0
if command -v mpirun > /dev/null 2>&1; then have_mpi=1; fi
for r in $(seq 1 "$repeat"); do
  echo "=== round $r: 1 thread, 2 threads$([ $have_mpi = 1 ] && echo ', 2 MPI ranks') ==="
  "$stride" "${args[@]}" --threads 1 --out "$work/t1_$r.json" 2> /dev/null
  "$stride" "${args[@]}" --threads 2 --out "$work/t2_$r.json" 2> /dev/null
  if [ $have_mpi = 1 ]; then
    mpirun -np 2 --allow-run-as-root --oversubscribe "$stride" "${args[@]}" --threads 1 \
      --out "$work/m2_$r.json" 2> /dev/null || echo "mpirun failed"
  fi
done
/usr/bin/python3 - "$work" "$repeat" <<'PY' | tee "$results/STRUCTURE_SUMMARY.txt"
import glob, json, os, subprocess, sys
work, repeat = sys.argv[1], int(sys.argv[2])
def runs(tag):
    out = []
    for f in sorted(glob.glob(os.path.join(work, f"{tag}_*.json"))):
        with open(f) as fh:
            case = json.load(fh)["cases"][0]
        out.append((case["start_evaluation_seconds"], case["pattern"]["ct_mean"]))
    return out
t1, t2, m2 = runs("t1"), runs("t2"), runs("m2")
load = os.getloadavg()
print(f"# one outer evaluation (10 inner SLSQP optimizations, ls_ls_lin start beta, n_alpha 6, n_theta 101);"
      f" {os.cpu_count()} CPUs, load {load[0]:.2f}; min of {repeat} interleaved rounds")
base = min(t for t, _ in t1)
print(f"1 thread:    {base:.3f} s")
for name, rs in (("2 threads", t2), ("2 MPI ranks", m2)):
    if not rs:
        print(f"{name}: not measured")
        continue
    best = min(t for t, _ in rs)
    same = all(c == t1[0][1] for _, c in rs)
    print(f"{name}: {best:.3f} s, speed-up {base / best:.3f}x (target >= 1.8x); c_T mean identical to 1 thread: {same}")
PY
