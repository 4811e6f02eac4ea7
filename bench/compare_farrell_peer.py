#!/usr/bin/python3
"""Compares Stride's closed-loop RABBIT step (Farrell, issue 15) with its scipy peer.

Usage:
  /usr/bin/python3 bench/compare_farrell_peer.py INPUT.json STRIDE.json PEER.json [PEER2.json ...]
      [--out bench/results/farrell_peer.json] [--state-tolerance 1e-5] [--time-tolerance 1e-6]

INPUT.json is the common input (written by `farrell_step_bench --write-input`), STRIDE.json the
result Stride printed, PEER*.json the results of scripts/rabbit_peer.py (one per solve_ivp
method). All results have the keys t_impact, x_minus (12), x_plus (12), rhs_evaluations, steps,
seconds_per_step, method. Prints, per peer, the impact-time difference, the max absolute
difference of the pre- and post-impact states x = [q, qdot, s, sdot] and the CPU-time ratio
peer / Stride; writes all of it to --out. Exits 1 when a peer disagrees with Stride beyond the
tolerances (the file is written anyway), 2 on malformed files.
"""

import argparse
import json
import math
import sys

KEYS = ("t_impact", "x_minus", "x_plus", "rhs_evaluations", "steps", "seconds_per_step", "method")


def load_result(path):
    """A result object; tolerates text around it (e.g. a log line before Stride's JSON)."""
    with open(path) as f:
        text = f.read()
    try:
        d = json.loads(text)
    except json.JSONDecodeError:
        start, end = text.find("{"), text.rfind("}")
        if start < 0 or end < start:
            raise ValueError(f"{path}: expected a JSON object, got {text[:80]!r}")
        d = json.loads(text[start:end + 1])
    missing = [k for k in KEYS if k not in d]
    if missing:
        raise ValueError(f"{path}: expected the keys {', '.join(KEYS)}, got no {', '.join(missing)}")
    for k in ("x_minus", "x_plus"):
        if not isinstance(d[k], list) or len(d[k]) != 12:
            raise ValueError(f"{path} '{k}': expected 12 numbers, got {d[k]!r}")
    if not d["seconds_per_step"] > 0:
        raise ValueError(f"{path} 'seconds_per_step': expected > 0, got {d['seconds_per_step']!r}")
    return d


def compare(stride, peer):
    """Differences and the time ratio of one peer result against Stride's."""
    dm = [abs(a - b) for a, b in zip(peer["x_minus"], stride["x_minus"])]
    dp = [abs(a - b) for a, b in zip(peer["x_plus"], stride["x_plus"])]
    worst = max(range(12), key=lambda i: max(dm[i], dp[i]))
    return {"method": peer["method"], "t_impact": peer["t_impact"],
            "t_impact_difference": abs(peer["t_impact"] - stride["t_impact"]),
            "max_x_minus_difference": max(dm), "max_x_plus_difference": max(dp),
            "max_state_difference": max(max(dm), max(dp)), "worst_state_index": worst,
            "seconds_per_step": peer["seconds_per_step"], "rhs_evaluations": peer["rhs_evaluations"],
            "steps": peer["steps"], "ratio_peer_over_stride": peer["seconds_per_step"] / stride["seconds_per_step"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("input")
    ap.add_argument("stride")
    ap.add_argument("peers", nargs="+")
    ap.add_argument("--out", default=None)
    ap.add_argument("--state-tolerance", type=float, default=1e-5)
    ap.add_argument("--time-tolerance", type=float, default=1e-6)
    a = ap.parse_args()
    try:
        with open(a.input) as f:
            inp = json.load(f)
        stride = load_result(a.stride)
        peers = [compare(stride, load_result(p)) for p in a.peers]
    except (OSError, ValueError) as e:
        print(f"compare_farrell_peer.py: {e}", file=sys.stderr)
        return 2
    names = ["q1", "q2", "q3", "q4", "q5", "dq1", "dq2", "dq3", "dq4", "dq5", "s", "ds"]
    law = inp.get("law", {}).get("kind", "?")
    print(f"One closed-loop step of RABBIT with ankle springs (Farrell Secs. II-III; K = "
          f"{inp['model']['stiffness']:g} N m/rad, q0 = {inp['model']['offset']:g} rad, law {law}), "
          f"rtol {inp['rtol']:g}, atol {inp['atol']:g}")
    print(f"  Stride ({stride['method']}): {stride['seconds_per_step'] * 1e3:10.4f} ms per step "
          f"({stride['rhs_evaluations']} RHS evaluations, {stride['steps']} steps), impact at "
          f"t = {stride['t_impact']:.10f} s")
    ok = True
    for r in peers:
        agree = r["max_state_difference"] < a.state_tolerance and r["t_impact_difference"] < a.time_tolerance
        r["agrees"] = agree
        ok = ok and agree
        print(f"  peer scipy {r['method']:6s}: {r['seconds_per_step'] * 1e3:10.4f} ms per step "
              f"({r['rhs_evaluations']} RHS evaluations, {r['steps']} steps), ratio peer / Stride "
              f"{r['ratio_peer_over_stride']:8.1f}x")
        print(f"    impact time differs by {r['t_impact_difference']:.2e} s; max state difference "
              f"{r['max_state_difference']:.2e} (pre-impact {r['max_x_minus_difference']:.2e}, post-impact "
              f"{r['max_x_plus_difference']:.2e}, worst {names[r['worst_state_index']]}): "
              + ("agrees" if agree else "DISAGREES"))
    out = {"input": a.input, "rtol": inp["rtol"], "atol": inp["atol"], "law": law,
           "stiffness": inp["model"]["stiffness"], "offset": inp["model"]["offset"],
           "state_tolerance": a.state_tolerance, "time_tolerance": a.time_tolerance,
           "stride": {k: stride[k] for k in KEYS}, "peers": peers, "agree": ok,
           "max_state_difference": max(r["max_state_difference"] for r in peers),
           "ratio_peer_over_stride": min(r["ratio_peer_over_stride"] for r in peers)}
    if not all(math.isfinite(r["max_state_difference"]) for r in peers):
        out["agree"] = ok = False
    if a.out:
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1)
    print("  peer agrees with Stride: " + ("yes" if ok else "NO"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
