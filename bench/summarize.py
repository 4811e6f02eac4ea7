#!/usr/bin/python3
"""Summarizes one run of bench_events, bench_klu and bench_monodromy (their Google Benchmark
JSON output).

Usage: bench/summarize.py bench/results/events.json bench/results/klu.json bench/results/monodromy.json

Prints, from that one run only:
  * linear solvers on the impact chain: wall time per run of every solver and N, the ratio
    dense/KLU per N, the crossover N where KLU becomes faster than dense, and the scaling
    exponent p of time ~ N^p (log-log least squares) of every solver, per run and per step;
  * events: per back end, RHS evaluations, wall time and guard evaluations per event for the
    bouncing ball and the oscillator, and the extra RHS fraction of event location
    (pass-through) and of restarts, relative to the same run without a guard;
  * monodromy (issue #3): per state dimension n, model variant and integrator, the cost of
    (a) finite differences and (b) variational equations in Poincare-map evaluations (CPU-time
    ratios measured interleaved in the same benchmark), against 2(n-1) + 1 for (a) and the
    target <= 3 for (b) at n <= 10, and the (a)-(b) and method-exact Jacobian differences.
Any file may be omitted (each is recognised by its benchmark names).
"""

import json
import math
import sys

import numpy as np

TIME_TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
FIT_MIN_N = 10  # N = 2 and 5 are only there to locate the crossover
CLEAR_MARGIN = 1.2  # dense/klu ratio counted as "clearly faster"


def load(path):
    """Returns (context, iteration rows) of a Google Benchmark JSON file."""
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    rows = [b for b in data["benchmarks"] if "error_occurred" not in b]
    errors = [b["name"] for b in data["benchmarks"] if b.get("error_occurred")]
    for name in errors:
        print(f"warning: {path}: {name} reported an error and is left out")
    return data["context"], rows


def real_ms(row):
    return row["real_time"] * TIME_TO_MS[row["time_unit"]]


def fit_exponent(ns, values):
    """Slope of log(values) against log(ns): values ~ N^slope."""
    if len(ns) < 2:
        return float("nan")
    slope, _ = np.polyfit(np.log(np.asarray(ns, float)), np.log(np.asarray(values, float)), 1)
    return float(slope)


def crossover(ns, ratio, threshold=1.0):
    """Smallest measured N from which on KLU is faster (ratio dense/klu > threshold) at every
    larger N, and the log-log interpolated N where the ratio passes the threshold (None when
    KLU is already faster at the smallest N). Returns (None, None) when it never is."""
    ns = list(ns)
    ratio = list(ratio)
    first = None
    for i in range(len(ns)):
        if all(r > threshold for r in ratio[i:]):
            first = i
            break
    if first is None:
        return None, None
    if first == 0:
        return ns[0], None
    n0, n1, r0, r1 = ns[first - 1], ns[first], ratio[first - 1], ratio[first]
    x0, x1, y0, y1 = math.log(n0), math.log(n1), math.log(r0), math.log(r1)
    return ns[first], math.exp(x0 + (math.log(threshold) - y0) * (x1 - x0) / (y1 - y0))


def summarize_klu(all_rows):
    rows = [r for r in all_rows if r.get("run_type") == "iteration"]
    fits = {r["name"]: r for r in all_rows if r.get("run_type") == "aggregate"}
    by_solver = {}
    for row in rows:
        _, solver, n = row["name"].split("/")
        by_solver.setdefault(solver, {})[int(n)] = row
    order = [s for s in ("dense", "banded", "klu", "banded_dq", "klu_diag") if s in by_solver]
    order += sorted(set(by_solver) - set(order))
    all_n = sorted({n for s in by_solver.values() for n in s})

    print("Impact chain, CVODE BDF, t = 0..2, rtol 1e-8, atol 1e-10: wall time per run [ms]")
    print("  (banded_dq, klu_diag: diagnostic variants, see bench/klu_bench.cpp)")
    print("  " + f"{'N':>5}" + "".join(f"{s:>12}" for s in order) + f"{'dense/klu':>11}{'banded/klu':>11}"
          + f"{'steps':>7}{'events':>7}")
    ratio_n, ratio = [], []
    for n in all_n:
        line = f"  {n:>5}"
        for s in order:
            line += f"{real_ms(by_solver[s][n]):>12.3f}" if n in by_solver[s] else f"{'-':>12}"
        klu = by_solver.get("klu", {}).get(n)
        dense = by_solver.get("dense", {}).get(n)
        banded = by_solver.get("banded", {}).get(n)
        if klu and dense:
            r = real_ms(dense) / real_ms(klu)
            ratio_n.append(n)
            ratio.append(r)
            line += f"{r:>11.2f}"
        else:
            line += f"{'-':>11}"
        line += f"{real_ms(banded) / real_ms(klu):>11.2f}" if klu and banded else f"{'-':>11}"
        any_row = klu or dense or banded
        if any_row:
            line += f"{int(any_row['steps']):>7}{int(any_row['events']):>7}"
        print(line)
    print()

    if ratio:
        # Ratio > 1: the plain crossover; > CLEAR_MARGIN: beyond the run-to-run noise of small
        # runs on a shared machine (about +-10 % at N <= 5).
        for threshold, what in ((1.0, "faster"), (CLEAR_MARGIN, f"clearly faster (ratio > {CLEAR_MARGIN})")):
            first, interpolated = crossover(ratio_n, ratio, threshold)
            if first is None:
                print(f"  crossover: KLU is not {what} than dense at the largest N measured")
            elif interpolated is None:
                print(f"  crossover: KLU is {what} than dense at every N measured (from N = {first})")
            else:
                print(f"  crossover: KLU {what} than dense from N = {first} on "
                      f"(log-log interpolated: N = {interpolated:.1f})")
        print(f"  dense/klu time ratio at the largest common N = {ratio_n[-1]}: {ratio[-1]:.2f}")
    print()

    print(f"  scaling exponent p of time ~ N^p (log-log least squares over N >= {FIT_MIN_N};"
          " 'step': time per accepted step)")
    print(f"  {'solver':>12}{'p (run)':>9}{'p (step)':>10}{'p, N>=100':>11}{'N range':>12}")
    exponents = {}
    for s in order:
        ns = [n for n in sorted(by_solver[s]) if n >= FIT_MIN_N]
        t = [real_ms(by_solver[s][n]) for n in ns]
        per_step = [by_solver[s][n]["us_per_step"] for n in ns]
        big = [n for n in ns if n >= 100]
        p_run = fit_exponent(ns, t)
        p_step = fit_exponent(ns, per_step)
        p_big = fit_exponent(big, [real_ms(by_solver[s][n]) for n in big])
        exponents[s] = p_run
        print(f"  {s:>12}{p_run:>9.2f}{p_step:>10.2f}{p_big:>11.2f}{f'{ns[0]}-{ns[-1]}':>12}")
    print("  Google Benchmark's complexity fit (assumed form, coefficient, RMS of the relative residuals)")
    for s in order:
        big_o = fits.get(f"chain/{s}_BigO")
        rms = fits.get(f"chain/{s}_RMS")
        if big_o and rms:
            coefficient_ms = big_o["real_coefficient"] * TIME_TO_MS[big_o["time_unit"]]
            print(f"  {s:>12}  O({big_o['big_o']}): {coefficient_ms:.4g} ms * {big_o['big_o']},"
                  f" RMS {100 * rms['rms']:.0f} %")
    if "klu" in exponents:
        print(f"  KLU time scaling exponent (N >= {FIT_MIN_N}): {exponents['klu']:.2f}")
    print()


def summarize_events(all_rows):
    rows = [r for r in all_rows if r.get("run_type") == "iteration"]
    table = {}
    for row in rows:
        parts = row["name"].split("/")
        if parts[-1] == "manual_time":
            parts = parts[:-1]
        _, case, backend = parts
        table.setdefault(backend, {})[case] = row
    backends = [b for b in ("cvode_bdf", "cvode_adams", "odeint_dopri5", "odeint_rosenbrock4") if b in table]
    backends += sorted(set(table) - set(backends))

    def cell(row, key, fmt):
        return format(row[key], fmt) if row is not None and key in row else "-"

    print("Events, rtol 1e-10, atol 1e-12 (per event: totals of the run / its events)")
    print("  bouncing ball (e = 0.8, from 1 m, to t = 3.5 s; every event resets and restarts)")
    print(f"  {'back end':>20}{'events':>8}{'rhs/event':>11}{'us/event':>10}{'guard/ev':>10}{'t err [s]':>11}")
    for b in backends:
        r = table[b].get("ball")
        print(f"  {b:>20}{cell(r, 'events', '.0f'):>8}{cell(r, 'rhs_per_event', '.1f'):>11}"
              f"{cell(r, 'us_per_event', '.2f'):>10}{cell(r, 'guard_evals_per_event', '.1f'):>10}"
              f"{cell(r, 'max_event_time_error', '.1e'):>11}")
    print()
    print("  harmonic oscillator x'' = -x to t = 20*pi, guard g = x (either direction):")
    print("  no_guard = (a) no guard; pass_through = (b) no reset, no restart;"
          " restart = (c) explicit identity reset")
    print("  extra_rhs = (rhs - rhs(a)) / rhs(a); extra_time = (time - time(a)) / time(a)"
          " (time: one run, noisy)")
    print("  d_rhs/ev, d_us/ev: marginal cost of an event, (rhs or time - that of (a)) / events")
    print(f"  {'back end':>20}{'variant':>14}{'events':>7}{'rhs':>8}{'rhs/event':>11}{'us/event':>10}"
          f"{'guard/ev':>10}{'extra_rhs':>11}{'extra_time':>11}{'d_rhs/ev':>10}{'d_us/ev':>9}"
          f"{'steps':>7}{'x(T) err':>10}")
    for b in backends:
        base = table[b].get("oscillator_no_guard")
        for variant in ("no_guard", "pass_through", "restart"):
            r = table[b].get("oscillator_" + variant)
            if r is None:
                continue
            marginal = base is not None and variant != "no_guard" and r.get("events", 0) > 0
            extra_time = f"{(real_ms(r) - real_ms(base)) / real_ms(base):.3f}" if marginal else "-"
            d_rhs = f"{(r['rhs_evals'] - base['rhs_evals']) / r['events']:.1f}" if marginal else "-"
            d_us = f"{1e3 * (real_ms(r) - real_ms(base)) / r['events']:.2f}" if marginal else "-"
            print(f"  {b:>20}{variant:>14}{cell(r, 'events', '.0f'):>7}{cell(r, 'rhs_evals', '.0f'):>8}"
                  f"{cell(r, 'rhs_per_event', '.1f'):>11}{cell(r, 'us_per_event', '.2f'):>10}"
                  f"{cell(r, 'guard_evals_per_event', '.1f'):>10}{cell(r, 'extra_rhs_fraction', '.4f'):>11}"
                  f"{extra_time:>11}{d_rhs:>10}{d_us:>9}{cell(r, 'steps', '.0f'):>7}{cell(r, 'final_error', '.1e'):>10}")
    print()
    print("  extra_rhs_fraction, pass-through vs restart:")
    for b in backends:
        pt = table[b].get("oscillator_pass_through", {}).get("extra_rhs_fraction", float("nan"))
        rs = table[b].get("oscillator_restart", {}).get("extra_rhs_fraction", float("nan"))
        print(f"  {b:>20}  pass_through {pt:8.4f}   restart {rs:8.4f}")
    print()


MONODROMY_TARGET = 3.0  # issue #3: (b) at most 3 map evaluations' worth of time for n <= 10
MONODROMY_TARGET_MAX_N = 10


def summarize_monodromy(all_rows):
    rows = [r for r in all_rows if r.get("run_type") == "iteration"]
    table = {}
    for row in rows:
        parts = row["name"].split("/")
        if parts[-1] == "manual_time":
            parts = parts[:-1]
        _, op, variant, integrator, n = parts
        table.setdefault((variant, integrator), {}).setdefault(int(n), {})[op] = row
    variants = [v for v in ("analytic", "numeric_jac") if any(k[0] == v for k in table)]
    variants += sorted({k[0] for k in table} - set(variants))
    integrators = [i for i in ("cvode_bdf", "cvode_adams", "cvode_bdf_band") if any(k[1] == i for k in table)]
    integrators += sorted({k[1] for k in table} - set(integrators))
    keys = [(v, i) for v in variants for i in integrators if (v, i) in table]
    all_n = sorted({n for k in keys for n in table[k]})

    def get(key, n, op, field):
        row = table.get(key, {}).get(n, {}).get(op)
        return row.get(field) if row is not None else None

    def fmt(value, spec):
        return format(value, spec) if value is not None else "-"

    def label(key):
        variant, integrator = key
        return ("numjac" if variant == "numeric_jac" else variant) + "/" + integrator.replace("cvode_", "")

    print("Monodromy (issue #3): oscillator chain of dimension n, rtol 1e-10, atol 1e-12")
    print("  (a) = jacobian_finite_differences, 2(n-1)+1 map evaluations; (b) = jacobian_variational,")
    print("  one run of the n(n+1)-dimensional variational system. a/map, b/map: CPU time of one call")
    print("  over the CPU time of one map.evaluate, measured interleaved (wall-time ratios in brackets).")
    print(f"  Target: b/map <= {MONODROMY_TARGET:g} for n <= {MONODROMY_TARGET_MAX_N}."
          " analytic: Flow::jacobian given; numjac (numeric_jac): none, central differences.")
    print("  cvode_bdf_band: diagnostic, BDF with the banded solver at half-bandwidth n-1 (covers the")
    print("  block-diagonal Newton Jacobian of the variational system; dense for the map).")
    print()
    print("  b/map, (b) in map evaluations:")
    header = "  " + f"{'n':>4}" + "".join(f"{label(k):>22}" for k in keys)
    print(header)
    for n in all_n:
        line = f"  {n:>4}"
        for key in keys:
            b = get(key, n, "variational", "b_in_map_evals")
            bw = get(key, n, "variational", "b_in_map_evals_wall")
            mark = ""
            if b is not None and n <= MONODROMY_TARGET_MAX_N:
                mark = " ok" if b <= MONODROMY_TARGET else " !"
            cell = f"{fmt(b, '.2f')} [{fmt(bw, '.2f')}]{mark}" if b is not None else "-"
            line += f"{cell:>22}"
        print(line)
    print("  (ok / !: meets / misses the target)")
    print()
    print("  a/map, (a) in map evaluations (expected 2(n-1)+1):")
    print("  " + f"{'n':>4}{'2(n-1)+1':>9}" + "".join(f"{label(k):>22}" for k in keys))
    for n in all_n:
        line = f"  {n:>4}{2 * (n - 1) + 1:>9}"
        for key in keys:
            a = get(key, n, "fd", "a_in_map_evals")
            aw = get(key, n, "fd", "a_in_map_evals_wall")
            cell = f"{fmt(a, '.2f')} [{fmt(aw, '.2f')}]" if a is not None else "-"
            line += f"{cell:>22}"
        print(line)
    print()
    print("  per configuration: wall time per call [ms], b/a = (b) time / (a) time, and accuracy of the")
    print("  chart Jacobians (max abs entry difference; |J| ~ 1): (a) vs (b), each vs the closed form")
    print(f"  {'variant':>12}{'integrator':>16}{'n':>4}{'map':>9}{'(a)':>10}{'(b)':>10}{'b/a':>7}"
          f"{'|Ja-Jb|':>10}{'|Ja-J*|':>10}{'|Jb-J*|':>10}")
    for key in keys:
        for n in sorted(table[key]):
            ops = table[key][n]
            t = {op: real_ms(row) for op, row in ops.items()}
            ratio = t["variational"] / t["fd"] if "variational" in t and "fd" in t else None
            print(f"  {key[0]:>12}{key[1]:>16}{n:>4}{fmt(t.get('map'), '.3f'):>9}{fmt(t.get('fd'), '.2f'):>10}"
                  f"{fmt(t.get('variational'), '.2f'):>10}{fmt(ratio, '.2f'):>7}"
                  f"{fmt(get(key, n, 'variational', 'max_abs_diff_ab'), '.1e'):>10}"
                  f"{fmt(get(key, n, 'fd', 'max_abs_err_exact'), '.1e'):>10}"
                  f"{fmt(get(key, n, 'variational', 'max_abs_err_exact'), '.1e'):>10}")
    print()


def main(paths):
    if not paths:
        print(__doc__)
        return 2
    for path in paths:
        context, rows = load(path)
        print(f"# {path}: {context.get('date')}, {context.get('num_cpus')} CPUs at "
              f"{context.get('mhz_per_cpu')} MHz, load {context.get('load_avg')}, "
              f"libbenchmark build {context.get('library_build_type')}")
        if any(r["name"].startswith("chain/") for r in rows):
            summarize_klu([r for r in rows if r["name"].startswith("chain/")])
        if any(r["name"].startswith("events/") for r in rows):
            summarize_events([r for r in rows if r["name"].startswith("events/")])
        if any(r["name"].startswith("monodromy/") for r in rows):
            summarize_monodromy([r for r in rows if r["name"].startswith("monodromy/")])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
