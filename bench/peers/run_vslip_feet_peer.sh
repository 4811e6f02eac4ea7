#!/usr/bin/env bash
# Stride against its scipy peer on the V-SLIP with feet closed loop (Visser et al. Sec. IV, the
# paper's reference gait at 1.18 m/s), in one run: builds bench_vslip_feet, exports the model and
# Stride's own results and timings (median of REPEATS, default 200, of one step and of one
# Poincaré map on the lift-off section; CVODE BDF, CVODE Adams and odeint Dormand–Prince 5(4);
# rtol 1e-8, atol 1e-10), runs
# bench/peers/vslip_feet_peer.py on the same step and map (RK45 and DOP853, the same tolerances,
# median of PEER_REPEATS, default 7), checks that both land on the same states, and writes
# bench/results/VSLIP_FEET_PEER.txt with the ms per call and the ratios. Then runs the Google
# Benchmark part of bench_vslip_feet into bench/results/vslip_feet.json.
# Environment: BUILD (default build/), JOBS (default 1), REPEATS, PEER_REPEATS, MIN_TIME.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
results="$root/bench/results"
mkdir -p "$results"
cmake -S "$root" -B "$build" -DSTRIDE_BUILD_BENCH=ON > /dev/null
cmake --build "$build" -j"${JOBS:-1}" --target bench_vslip_feet
input="$results/vslip_feet_peer_input.json"
"$build/bench/bench_vslip_feet" --export-peer "$input" --repeats "${REPEATS:-200}"
peer="$root/bench/peers/vslip_feet_peer.py"
pr="${PEER_REPEATS:-7}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for method in RK45 DOP853; do
  for mode in step poincare; do
    /usr/bin/python3 "$peer" "$input" --mode "$mode" --method "$method" --repeat "$pr" \
      --rtol 1e-8 --atol 1e-10 > "$tmp/$mode-$method.json"
  done
done
/usr/bin/python3 - "$input" "$tmp" > "$results/VSLIP_FEET_PEER.txt" <<'PY'
import json, os, sys
d = json.load(open(sys.argv[1]))
peer = {}
for name in os.listdir(sys.argv[2]):
    mode, method = name[:-5].split("-")
    peer[(mode, method)] = json.load(open(os.path.join(sys.argv[2], name)))
stride = (("bdf", "Stride CVODE BDF       "), ("adams", "Stride CVODE Adams     "),
          ("dopri5", "Stride odeint DoPri5(4)"))
methods = ("RK45", "DOP853")
tol_x, tol_t = 1e-5, 1e-6

print("V-SLIP with feet closed loop (Visser et al. Sec. IV; Table I, reference gait at 1.18 m/s, 16 harmonics)")
print(f"rtol {d['rtol']:g}, atol {d['atol']:g} on both sides. Stride (C++): median of {d['stride_repeats']} calls; "
      f"peer (Python {sys.version.split()[0]}, scipy solve_ivp with events): median of "
      f"{peer[('step', 'RK45')]['repeat']} calls.")
print("Times: thread CPU time per call (wall time in brackets; the machine is shared, so the ratios use CPU time).")
ok_all = True
for mode, key, label in (("step", "step", "One step (single support after a lift-off to the next lift-off, post-reset state)"),
                         ("poincare", "map", "One Poincaré map (lift-off section, pre-lift-off state to the next one)")):
    print()
    print(label)
    for k, name in stride:
        r = d[k]
        print(f"  {name}: {r[key + '_cpu_seconds'] * 1e3:9.4f} ms [{r[key + '_seconds'] * 1e3:9.4f}]  "
              f"({r[key + '_rhs_evaluations']:5d} RHS evaluations)")
    for m in methods:
        r = peer[(mode, m)]
        print(f"  peer scipy {m:6s}      : {r['cpu_time_median'] * 1e3:9.4f} ms [{r['wall_time_median'] * 1e3:9.4f}]  "
              f"({r['rhs_evaluations']:5d} RHS evaluations)")
    print("  ratios peer / Stride (CPU time):")
    for m in methods:
        t = peer[(mode, m)]["cpu_time_median"]
        print(f"    {m:6s}: " + ", ".join(f"{t / d[k][key + '_cpu_seconds']:6.1f}x vs {k}" for k, _ in stride))
    best_peer = min(peer[(mode, m)]["cpu_time_median"] for m in methods)
    best_k = min((k for k, _ in stride), key=lambda k: d[k][key + "_cpu_seconds"])
    print(f"  fastest peer / fastest Stride ({best_k}): {best_peer / d[best_k][key + '_cpu_seconds']:6.1f}x   "
          "(target >= 50x)")
    print("  agreement (max |dx| over the state, |dt| of the return time):")
    for m in methods:
        r = peer[(mode, m)]
        for k, _ in stride:
            dx = max(abs(a - b) for a, b in zip(r["state"], d[k][key + "_state"]))
            dt = abs(r["time"] - d[k][key + "_time"])
            ok = dx < tol_x and dt < tol_t
            ok_all = ok_all and ok
            print(f"    peer {m:6s} vs {k:6s}: {dx:.2e}, {dt:.2e} s  " + ("ok" if ok else "NO"))
print()
print(f"peer agrees with Stride (max |dx| < {tol_x:g}, |dt| < {tol_t:g} s at rtol {d['rtol']:g}): "
      + ("yes" if ok_all else "NO"))
PY
cat "$results/VSLIP_FEET_PEER.txt"
"$build/bench/bench_vslip_feet" --benchmark_min_time="${MIN_TIME:-0.5}" --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_out="$results/vslip_feet.json" --benchmark_out_format=json
