#!/usr/bin/env bash
# Stride against its independent scipy peer (scripts/rabbit_peer.py) on one closed-loop step of
# RABBIT with ankle springs (Farrell Secs. II-III, Stride issue 15), in one run:
#   1. builds farrell_step_bench and runs `farrell_step_bench --write-input INPUT`: it writes the
#      common input (model, Stride's optimized gait q^d(s), law, x0, rtol, atol, t_max, repeat)
#      and prints Stride's own result (t_impact, x_minus, x_plus, rhs_evaluations, steps,
#      seconds_per_step, method) as JSON, saved to bench/results/farrell_peer_stride.json;
#   2. runs the peer on the same input once per solve_ivp method in METHODS;
#   3. runs bench/compare_farrell_peer.py: max state difference and CPU-time ratio peer / Stride,
#      written to bench/results/farrell_peer.json (the console table goes to stdout).
# Environment: BUILD (default build/), JOBS (default 2), NO_BUILD=1 (skip cmake), METHODS
# (default "DOP853"; any of DOP853 LSODA Radau), REPEAT (peer repeats; default: the input's),
# BENCH_ARGS (more arguments of farrell_step_bench, e.g. "--spring --repeat 50"), TAG (a name part
# of the result files: farrell_peer_TAG_input.json, farrell_peer_TAG_stride.json, farrell_peer_TAG.json),
# BUILD_TYPE (CMAKE_BUILD_TYPE of the configure, default Release: timings of an unoptimized build mean nothing).
# Without the C++ driver: INPUT=in.json STRIDE_RESULT=stride.json bench/run_farrell_peer.sh
# compares the peer on INPUT with a given result file instead (e.g. the peer's own Radau run).
# Exit status: that of compare_farrell_peer.py (1 when the peer disagrees with Stride).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
[[ "$build" = /* ]] || build="$root/$build"
results="$root/bench/results"
mkdir -p "$results"
name="farrell_peer${TAG:+_$TAG}"
input="${INPUT:-$results/${name}_input.json}"
peer="$root/scripts/rabbit_peer.py"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

if [[ -n "${STRIDE_RESULT:-}" ]]; then
  stride_json="$STRIDE_RESULT"
else
  stride_json="$results/${name}_stride.json"
  if [[ -z "${NO_BUILD:-}" ]]; then
    cmake -S "$root" -B "$build" -DSTRIDE_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" > /dev/null
    cmake --build "$build" -j"${JOBS:-2}" --target farrell_step_bench
  fi
  # shellcheck disable=SC2086 # BENCH_ARGS is a list of words
  "$build/bench/farrell_step_bench" --write-input "$input" ${BENCH_ARGS:-} > "$stride_json"
fi

peers=()
for method in ${METHODS:-DOP853}; do
  /usr/bin/python3 - "$input" "$tmp/in-$method.json" "$method" "${REPEAT:-}" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["method"] = sys.argv[3]
if sys.argv[4]:
    d["repeat"] = int(sys.argv[4])
json.dump(d, open(sys.argv[2], "w"))
PY
  /usr/bin/python3 "$peer" "$tmp/in-$method.json" "$tmp/peer-$method.json"
  peers+=("$tmp/peer-$method.json")
done

exec /usr/bin/python3 "$root/bench/compare_farrell_peer.py" "$input" "$stride_json" "${peers[@]}" \
  --out "$results/${name}.json"
