#!/usr/bin/env bash
# Stride against its scipy peer on one closed-loop step of the 5-link walker (Bauer2016 robot,
# shipped test gait), in one run: builds bench_hzd, exports the model and Stride's own timing
# (median of 200 steps), runs bench/peers/walker_peer.py on the same step (median of 5), checks
# that both land on the same impact, and writes bench/results/WALKER_PEER.txt with the ratio.
# Then runs the Google Benchmark part of bench_hzd into bench/results/hzd.json.
# Environment: BUILD (default build/), JOBS (default 2).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
results="$root/bench/results"
mkdir -p "$results"
cmake -S "$root" -B "$build" -DSTRIDE_BUILD_BENCH=ON > /dev/null
cmake --build "$build" -j"${JOBS:-2}" --target bench_hzd
"$build/bench/bench_hzd" --export-peer "$results/walker_peer_input.json" --repeats 200
peer_json="$(/usr/bin/python3 "$root/bench/peers/walker_peer.py" "$results/walker_peer_input.json" --repeats 5)"
/usr/bin/python3 - "$peer_json" > "$results/WALKER_PEER.txt" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
print("One closed-loop step of the 5-link walker (Bauer2016 robot, test gait), impact to impact, rtol 1e-8, atol 1e-10")
print(f"  Stride (CVODE BDF, C++):          {r['stride_seconds_per_step'] * 1e3:10.4f} ms per step")
print(f"  peer ({r['peer']}): {r['seconds_per_step'] * 1e3:10.4f} ms per step ({r['rhs_evaluations']} RHS evaluations)")
print(f"  Stride (CVODE Adams, C++):        {r['stride_adams_seconds_per_step'] * 1e3:10.4f} ms per step")
print(f"  ratio peer / Stride BDF:          {r['ratio_peer_over_stride']:10.1f}x   (target >= 50x)")
print(f"  ratio peer / Stride Adams:        {r['ratio_peer_over_stride_adams']:10.1f}x")
print(f"  agreement: impact time differs by {r['event_time_difference']:.2e} s, pre-impact state by {r['max_state_difference']:.2e} (max abs)")
ok = r["event_time_difference"] < 1e-6 and r["max_state_difference"] < 1e-5
print("  peer agrees with Stride: " + ("yes" if ok else "NO"))
PY
cat "$results/WALKER_PEER.txt"
"$build/bench/bench_hzd" --benchmark_min_time="${MIN_TIME:-0.5}" --benchmark_out="$results/hzd.json" --benchmark_out_format=json
