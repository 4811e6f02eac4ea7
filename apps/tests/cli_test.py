#!/usr/bin/python3
"""Command-line tests of the `stride` program (standard library only).

Usage: cli_test.py --stride BIN --source SRC --fixtures DIR --work DIR CHECK

CHECK is one of: help, simulate, simulate_odeint, errors, missing, report,
report_without_python. Each check runs the binary with a timeout (a hang is a failure), asserts
exit codes, the exact number of stderr lines for errors, and numbers in the files written,
against analytic values with stated tolerances. Exits 0 on success, 1 with a message otherwise.
"""

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

TIMEOUT_S = 240  # one `stride report` on the reduced scenarios takes ~60 s on 2 shared cores

# Bouncing ball of scenarios/bouncing_ball.toml: h0 = 1 m, v0 = 0, g = 9.81 m/s², e = 0.8.
G, E, H0 = 9.81, 0.8, 1.0
T1 = math.sqrt(2.0 * H0 / G)  # 0.4515236409857309 s: first impact
V1 = G * T1


def impact_time(k, e=E):
    """Analytic time of impact k >= 1: t1 + (2 v1/g) Σ_{j=1}^{k-1} e^j."""
    return T1 + 2.0 * V1 / G * sum(e ** j for j in range(1, k))


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(args, stride, env=None, cwd=None):
    try:
        p = subprocess.run([stride] + args, capture_output=True, text=True, timeout=TIMEOUT_S, env=env, cwd=cwd)
    except subprocess.TimeoutExpired:
        raise Failure(f"stride {' '.join(args)} did not finish within {TIMEOUT_S} s")
    return p


def fresh_dir(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def check_help(o):
    p = run(["--help"], o.stride)
    check(p.returncode == 0, f"--help: exit {p.returncode}")
    for word in ("usage: stride", "simulate", "report"):
        check(word in p.stdout, f"--help output lacks '{word}'")
    p = run(["simulate", "--help"], o.stride)
    check(p.returncode == 0 and "usage: stride simulate" in p.stdout, "simulate --help")
    check("[solver]" in p.stdout and "sample_dt" in p.stdout, "simulate --help documents the scenario format")
    p = run(["report", "--help"], o.stride)
    check(p.returncode == 0 and "usage: stride report" in p.stdout and "claims.json" in p.stdout, "report --help")
    p = run(["models"], o.stride)
    check(p.returncode == 0 and "classic.bouncing_ball" in p.stdout and "restitution = 0.8" in p.stdout,
          "models lists the bouncing ball with its default restitution")
    # Usage errors: exit 2 and one line.
    for args, needle in ((["frobnicate"], "unknown command 'frobnicate'"), ([], "usage: stride")):
        p = run(args, o.stride)
        check(p.returncode == 2, f"stride {args}: exit {p.returncode}, expected 2")
        check(needle in p.stderr, f"stride {args}: stderr lacks '{needle}': {p.stderr!r}")
    p = run(["frobnicate"], o.stride)
    check(len(p.stderr.splitlines()) == 1 and "error" in p.stderr, f"unknown command: {p.stderr!r}")


def simulate(o, backend=None):
    out = fresh_dir(os.path.join(o.work, "out"))
    scenario = os.path.join(o.source, "scenarios", "bouncing_ball.toml")
    args = ["simulate", scenario, "--out", out] + (["--backend", backend] if backend else [])
    p = run(args, o.stride)
    check(p.returncode == 0, f"simulate: exit {p.returncode}, stderr {p.stderr!r}")
    check(p.stderr == "", f"simulate: unexpected stderr {p.stderr!r}")
    lines = p.stdout.splitlines()
    check(len(lines) == 1, f"simulate prints one summary line, got {lines!r}")
    check("end_time" in lines[0] and "11 events" in lines[0] and "final time 3.7 s" in lines[0],
          f"summary line {lines[0]!r}")
    files = {k: os.path.join(out, f"bouncing_ball_{k}") for k in ("trajectory.csv", "events.csv", "events.json")}
    for path in files.values():
        check(os.path.isfile(path), f"{path} missing")
    with open(files["events.json"]) as f:
        doc = json.load(f)
    return doc, files


def check_simulate(o):
    check_simulate_vslip(o)
    doc, files = simulate(o)
    check(doc["status"]["reason"] == "end_time" and doc["status"]["time"] == 3.7, f"status {doc['status']}")
    check(doc["solver"]["backend"] == "cvode" and doc["solver"]["rtol"] == 1e-12, f"solver {doc['solver']}")
    check(doc["counters"]["steps"] > 0 and doc["counters"]["rhs_evaluations"] > 0, "counters are filled in")
    events = doc["events"]
    # 11 impacts before 3.7 s: t11 = 3.676 s < 3.7 s < t12 = 3.753 s.
    check(impact_time(11) < 3.7 < impact_time(12), "test assumption on the analytic impact times")
    check(len(events) == 11 and doc["event_count"] == 11, f"{len(events)} events, expected 11")
    t1 = events[0]["time"]
    check(abs(t1 - 0.4515236409) < 1e-9 and abs(t1 - T1) < 1e-9, f"first impact at {t1!r}, expected {T1} ± 1e-9")
    for k, ev in enumerate(events, start=1):
        check(ev["guard"] == "impact" and ev["mode_before"] == "flight" and ev["mode_after"] == "flight",
              f"event {k}: {ev['guard']} {ev['mode_before']} -> {ev['mode_after']}")
        check(abs(ev["time"] - impact_time(k)) <= 1e-8 * impact_time(k), f"impact {k} at {ev['time']}")
        (h0, v0), (h1, v1) = ev["state_before"], ev["state_after"]
        check(abs(h0) < 1e-9 and h1 == h0, f"impact {k}: height {h0}, {h1}")
        check(v0 < 0 and abs(v1 + E * v0) <= 1e-12 * abs(v0), f"impact {k}: v+ = {v1}, v- = {v0}")
        # Impact speed from energy: v_k = v1 e^(k-1).
        check(abs(-v0 - V1 * E ** (k - 1)) < 1e-8 * V1, f"impact {k}: speed {-v0}")
    header, rows = read_csv(files["trajectory.csv"])
    check(header == ["time", "mode", "at_event", "height", "velocity"], f"trajectory header {header}")
    grid = [r for r in rows if r[2] == "0"]
    marked = [r for r in rows if r[2] == "1"]
    check(len(marked) == 2 * len(events), f"{len(marked)} event rows, expected {2 * len(events)}")
    check(len(grid) == round(3.7 / 0.005) + 1, f"{len(grid)} sample rows, expected {round(3.7 / 0.005) + 1}")
    check(all(r[1] == "flight" for r in rows), "mode column holds the mode name")
    check(float(rows[0][0]) == 0.0 and float(rows[0][3]) == 1.0 and float(rows[-1][0]) == 3.7, "first/last rows")
    for r in grid:  # free fall before the first impact: h = 1 - g t²/2 (dense output)
        t = float(r[0])
        if t < T1:
            check(abs(float(r[3]) - (1.0 - 0.5 * G * t * t)) < 1e-9, f"height at t = {t}: {r[3]}")
    header, erows = read_csv(files["events.csv"])
    check(header[:6] == ["index", "time", "guard", "mode_before", "mode_after", "terminal"], f"events header {header}")
    check("velocity_before" in header and "velocity_after" in header, f"events header {header}")
    check(len(erows) == 11 and float(erows[0][1]) == t1, "events.csv matches events.json")


def slip_energy(x):
    """H of a V-SLIP single-support state (q1, q2, p1, p2, c1, ...), Visser et al. eq. (4), Table I."""
    m, g, k0, l0 = 15.0, 9.81, 2000.0, 1.0
    leg = math.hypot(x[0] - x[4], x[1])
    return (x[2] ** 2 + x[3] ** 2) / (2 * m) + m * g * x[1] + 0.5 * k0 * (l0 - leg) ** 2


def check_simulate_vslip(o):
    """`stride simulate scenarios/visser_vslip.toml`: the V-SLIP walks (touchdowns and lift-offs
    alternate), and at every lift-off the stored energy change equals the port work W_port
    (state 6, ∫⟨u|y⟩dt): the port-Hamiltonian balance, to 1e-6 relative."""
    out = fresh_dir(os.path.join(o.work, "vslip"))
    p = run(["simulate", os.path.join(o.source, "scenarios", "visser_vslip.toml"), "--out", out], o.stride)
    check(p.returncode == 0 and "end_time" in p.stdout, f"simulate visser_vslip: exit {p.returncode}, {p.stdout!r}")
    with open(os.path.join(out, "visser_vslip_events.json")) as f:
        doc = json.load(f)
    header, rows = read_csv(os.path.join(out, "visser_vslip_trajectory.csv"))
    # single support has 7 states; double support adds c2 (the unnamed 8th column)
    check(header[3:10] == ["q1", "q2", "p1", "p2", "c1", "W_port", "W_abs"], f"V-SLIP header {header}")
    x0 = [float(v) for v in rows[0][3:10]]
    h0 = slip_energy(x0)
    liftoffs = [e for e in doc["events"] if e["guard"] == "liftoff"]
    check(len(liftoffs) >= 6, f"{len(liftoffs)} lift-offs in 5 s")
    check(sum(e["guard"] == "touchdown" for e in doc["events"]) >= len(liftoffs), "a touchdown before each lift-off")
    for e in liftoffs:
        x = e["state_after"]
        check(e["mode_after"] == "single" and len(x) == 7, f"lift-off into {e['mode_after']} with {len(x)} states")
        residual = abs(slip_energy(x) - h0 - x[5]) / h0
        check(residual < 1e-6, f"energy audit at t = {e['time']}: residual {residual}")


def check_simulate_odeint(o):
    doc, _ = simulate(o, backend="odeint")
    check(doc["solver"]["backend"] == "odeint", f"--backend odeint not applied: {doc['solver']}")
    t1 = doc["events"][0]["time"]
    check(abs(t1 - T1) < 1e-8, f"odeint first impact at {t1!r}, expected {T1} ± 1e-8")
    p = run(["simulate", os.path.join(o.source, "scenarios", "bouncing_ball.toml"), "--backend", "rk45"], o.stride)
    check(p.returncode == 2 and len(p.stderr.splitlines()) == 1 and "backend" in p.stderr,
          f"--backend rk45: exit {p.returncode}, {p.stderr!r}")


# fixture → (substrings stderr must contain)
FIXTURES = {
    "bad_syntax.toml": ["line 4", "TOML syntax error"],
    "unknown_model.toml": ["line 3", "unknown model 'classic.flying_ball'", "classic.bouncing_ball"],
    "unknown_param.toml": ["line 6", "unknown parameter 'mass'", "restitution"],
    "missing_t_end.toml": ["line 2", "t_end"],
    "wrong_type.toml": ["line 4", "t_end must be a number, got string"],
    "unknown_solver_key.toml": ["line 6", "unknown key 'tolerance' in [solver]"],
    "bad_backend.toml": ["line 6", "backend must be 'cvode' | 'odeint', got 'rk4'"],
    "negative_t_end.toml": ["line 4", "t_end must be > 0"],
    "bad_param_value.toml": ["line 5", "restitution"],
    "unknown_claim.toml": ["line 6", "unknown claim 'classic.bouncing_ball.flight_time'"],
}


def expect_input_error(o, args, needles, label):
    p = run(args, o.stride)
    check(p.returncode == 2, f"{label}: exit {p.returncode}, expected 2 (stderr {p.stderr!r})")
    lines = p.stderr.splitlines()
    check(len(lines) == 1, f"{label}: expected exactly one stderr line, got {lines!r}")
    check(lines[0].startswith("stride: error: "), f"{label}: {lines[0]!r}")
    for needle in needles:
        check(needle in lines[0], f"{label}: stderr lacks {needle!r}: {lines[0]!r}")
    check(p.stdout == "", f"{label}: unexpected stdout {p.stdout!r}")


def check_errors(o):
    out = os.path.join(o.work, "out")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(o.work, exist_ok=True)
    for name, needles in FIXTURES.items():
        path = os.path.join(o.fixtures, name)
        check(os.path.isfile(path), f"fixture {path} missing")
        expect_input_error(o, ["simulate", path, "--out", out], [path + ":"] + needles, name)
    check(not os.path.exists(out), "no output directory is created for an invalid scenario")
    # [study] misuse: unknown study, unknown option, invalid option value, study for another model.
    with open(os.path.join(o.source, "scenarios", "hzd_bauer.toml")) as f:
        hzd = f.read()
    study_cases = {
        "study_unknown.toml": (hzd.replace('name = "hzd"\n', 'name = "nope"\n'), ["unknown study 'nope'"]),
        "study_option.toml": (hzd + "basin_pointz = 3\n", ["unknown key 'basin_pointz' in [study]"]),
        "study_value.toml": (hzd + "basin_points = 1\n", ["[study] hzd: 'basin_points' must be in [3, 100001], got 1"]),
        "study_model.toml": ('[scenario]\nmodel = "classic.rimless_wheel"\nt_end = 1.0\n[study]\nname = "hzd"\n',
                             ["does not apply to model"]),
    }
    for name, (text, needles) in study_cases.items():
        path = os.path.join(o.work, name)
        with open(path, "w") as f:
            f.write(text)
        expect_input_error(o, ["simulate", path, "--out", out], [path + ":"] + needles, name)
    # A malformed scenario in a report directory: the others still run, exit 2.
    scen = fresh_dir(os.path.join(o.work, "scenarios"))
    shutil.copy(os.path.join(o.source, "scenarios", "bouncing_ball.toml"), scen)
    shutil.copy(os.path.join(o.fixtures, "unknown_param.toml"), scen)
    rep = os.path.join(o.work, "report")
    p = run(["report", "--scenarios", scen, "--out", rep], o.stride, env=dict(os.environ, STRIDE_PYTHON="/nonexistent"))
    check(p.returncode == 2, f"report with an invalid scenario: exit {p.returncode}")
    check(sum("stride: error:" in line for line in p.stderr.splitlines()) == 1, f"report stderr {p.stderr!r}")
    with open(os.path.join(rep, "claims.json")) as f:
        claims = json.load(f)
    check([c["verdict"] for c in claims] == ["reproduced", "reproduced"], f"valid scenario still checked: {claims}")


def check_missing(o):
    os.makedirs(o.work, exist_ok=True)
    missing = os.path.join(o.work, "does_not_exist.toml")
    expect_input_error(o, ["simulate", missing], [missing, "no such file"], "missing file")
    expect_input_error(o, ["simulate", o.work], ["directory"], "directory as scenario")
    expect_input_error(o, ["simulate"], ["needs a scenario file"], "no scenario")
    expect_input_error(o, ["simulate", missing, "--frobnicate"], ["unknown option '--frobnicate'"], "unknown option")
    expect_input_error(o, ["simulate", missing, "--out"], ["--out needs a value"], "option without value")
    expect_input_error(o, ["report", "--scenarios", os.path.join(o.work, "nowhere")], ["does not exist"],
                       "missing scenarios directory")


def reduced_scenarios(o):
    """The shipped scenarios, with the Bauer2016 study reduced (degree 6, n_θ = 101, no basin
    scan): the full study takes ~3.5 min of `make report`; here it only has to run through the
    same pipeline (optimization, verification, claims, figure) in seconds."""
    scen = fresh_dir(os.path.join(o.work, "scenarios_reduced"))
    src = os.path.join(o.source, "scenarios")
    for name in os.listdir(src):
        if name.endswith(".toml"):
            shutil.copy(os.path.join(src, name), scen)
    shutil.copytree(os.path.join(src, "results"), os.path.join(scen, "results"))
    path = os.path.join(scen, "bauer_structure.toml")
    with open(path) as f:
        text = f.read()
    text = re.sub(r"(?m)^degree = .*$", "degree = 6", text)
    text = re.sub(r"(?m)^n_theta = .*$", "n_theta = 101", text)
    with open(path, "w") as f:
        f.write(text + "# reduced for the CLI tests (cli_test.py)\npaper_beta = 0\n")
    with open(os.path.join(scen, "bauer2016.toml"), "a") as f:
        f.write("# reduced for the CLI tests (cli_test.py)\ndegree = 6\nn_theta = 101\nbasin = 0\n"
                "slice_resolution = 0\n")
    with open(os.path.join(scen, "farrell.toml"), "a") as f:
        f.write("# reduced for the CLI tests (cli_test.py)\nn_samples = 31\ncase1_grid = 0\nmax_evaluations = 60\n")
    return scen


def report(o, out, env=None):
    out = fresh_dir(out)
    p = run(["report", "--scenarios", reduced_scenarios(o), "--out", out], o.stride, env=env)
    check(p.returncode == 0, f"report: exit {p.returncode}, stderr {p.stderr!r}")
    for name in ("bouncing_ball", "bouncing_ball_zeno", "impact_chain", "rimless_wheel", "visser_feet",
                 "visser_knees", "visser_passive", "visser_vslip"):
        check(f"report: running {name} ... " in p.stderr, f"no progress line for {name}: {p.stderr!r}")
        check(os.path.isfile(os.path.join(out, f"{name}_trajectory.csv")), f"{name}_trajectory.csv missing")
    check("report: stability analysis of rimless_wheel ... stable orbit" in p.stderr,
          f"no stability progress line: {p.stderr!r}")
    with open(os.path.join(out, "claims.json")) as f:
        claims = {c["id"]: c for c in json.load(f)}
    counts = [sum(c["verdict"] == v for c in claims.values()) for v in ("reproduced", "differs", "not-computed")]
    check(f"{len(claims)} claims: {counts[0]} reproduced, {counts[1]} differs, {counts[2]} not-computed" in p.stdout,
          f"verdict summary {p.stdout!r} vs claims.json {counts}")
    md_path = os.path.join(out, "report.md")
    check(os.path.isfile(md_path), "report.md missing")
    with open(md_path) as f:
        md = f.read()
    return claims, md, out, p


def check_report(o):
    claims, md, out, _ = report(o, os.path.join(o.work, "report"))
    expected = {"classic.bouncing_ball.impact_time_1", "classic.bouncing_ball.impact_time_10",
                "classic.bouncing_ball.zeno_time", "classic.impact_chain.energy_decay",
                "classic.impact_chain.impact_energy_loss"}
    stability_claims = {"classic.rimless_wheel.fixed_point", "classic.rimless_wheel.multiplier",
                        "classic.rimless_wheel.multiplier_fd", "classic.rimless_wheel.basin_lo"}
    expected |= stability_claims
    hzd_claims = {f"hzd.{robot}.{q}" for robot in ("bauer", "rabbit") for q in ("delta0_sq", "l1_star", "basin_rel")}
    expected |= hzd_claims
    check(expected <= set(claims), f"claim ids {sorted(claims)}")
    # The Bauer2016 section (reduced study): its claims are computed, its figure data written.
    structure = {cid for cid in claims if cid.startswith(("bauer.table3.", "bauer.damping."))}
    bauer = {cid for cid in claims if cid.startswith("bauer.")} - structure
    check(len(bauer) == 27, f"Bauer2016 claims {sorted(bauer)}")
    check(all(claims[c]["verdict"] != "not-computed" for c in bauer - {"bauer.lsls.basin_min"}),
          f"Bauer2016 claims not computed: {[c for c in bauer if claims[c]['verdict'] == 'not-computed']}")
    check(os.path.isfile(os.path.join(out, "bauer2016_bauer.json")), "bauer2016_bauer.json missing")
    check("#### Bauer2016: optimal gaits" in md, "report.md lacks the Bauer2016 section")
    # The Bauer2016 structure section (reduced re-evaluation of the committed search): every Table 3
    # row, the combination check and joint damping, with the provenance of the result file.
    for row in ("t_lt", "t_ls", "lt_ls", "lt_ls_clutch", "lt_lt_lin", "lt_lt_nlin", "ls_ls_lin", "ls_ls_nlin",
                "lt1_ls2_lin", "lt1_ls2_nlin"):
        for q in ("ct_mean", "saving"):
            check(f"bauer.table3.{row}.{q}" in structure, f"structure claim {row}.{q} missing: {sorted(structure)}")
    for cid in ("bauer.table3.noec.ct_mean", "bauer.table3.combination_gain", "bauer.damping.ct_saving",
                "bauer.damping.estat_saving", "bauer.damping.abs_saving_ratio", "bauer.table3.ls_ls_lin.k"):
        check(cid in structure and claims[cid]["verdict"] != "not-computed", f"structure claim {cid}")
    check("#### Bauer2016 structure" in md and "READ from the committed result file" in md,
          "report.md lacks the Bauer2016 structure section or its provenance")
    check(os.path.isfile(os.path.join(out, "bauer_structure_structure.json")), "bauer_structure_structure.json missing")
    # The Farrell section (reduced study): every claim id is there, its figure data written.
    farrell = {cid for cid in claims if cid.startswith("farrell.")}
    for cid in ("farrell.case2.k0.cw", "farrell.case2.k50_q3p3.cw", "farrell.case3.l15.k", "farrell.qa.v1p25.min",
                "farrell.table2.arithmetic", "farrell.theory.delta_sq", "farrell.stable"):
        check(cid in farrell, f"Farrell claim {cid} missing: {sorted(farrell)}")
    check(claims["farrell.table2.arithmetic"]["verdict"] == "reproduced", "Table II arithmetic")
    check(os.path.isfile(os.path.join(out, "farrell_farrell.json")), "farrell_farrell.json missing")
    check("#### Farrell: RABBIT with ankle springs" in md, "report.md lacks the Farrell section")
    # These must reproduce (analytic references and the closed-form HZD); other claims may differ
    # from their papers, which the report explains.
    for cid in expected:
        check(claims[cid]["verdict"] == "reproduced", f"{cid}: {claims[cid]['verdict']} ({claims[cid]['note']})")
    for c in claims.values():
        for key in ("id", "description", "paper", "stride", "unit", "tolerance", "verdict", "note"):
            check(key in c, f"{c['id']}: key {key} missing")
        check(c["note"], f"{c['id']}: empty note")
    for k in (1, 10):
        c = claims[f"classic.bouncing_ball.impact_time_{k}"]
        check(c["verdict"] == "reproduced", f"impact_time_{k}: {c['verdict']} ({c['note']})")
        check(c["unit"] == "s" and c["tolerance"] == 1e-8, f"impact_time_{k}: unit/tolerance {c}")
        check(abs(c["paper"] - impact_time(k)) < 1e-12, f"impact_time_{k}: reference {c['paper']} vs {impact_time(k)}")
        check(abs(c["stride"] - c["paper"]) <= 1e-8 * c["paper"], f"impact_time_{k}: {c['stride']} vs {c['paper']}")
    z = claims["classic.bouncing_ball.zeno_time"]
    t_zeno = 3.0 * T1  # e = 0.5: t1 + (2 v1/g) e/(1 - e) = 3 t1
    check(abs(z["paper"] - t_zeno) < 1e-12, f"zeno reference {z['paper']} vs {t_zeno}")
    check(z["verdict"] == "reproduced" and z["stride"] < z["paper"] and
          abs(z["stride"] - z["paper"]) <= 1e-3 * z["paper"], f"zeno claim {z}")
    with open(os.path.join(out, "bouncing_ball_zeno_events.json")) as f:
        check(json.load(f)["status"]["reason"] == "zeno", "the Zeno scenario stops with status zeno")
    energy = claims["classic.impact_chain.energy_decay"]
    check(energy["verdict"] == "reproduced" and energy["stride"] <= energy["paper"], f"energy claim {energy}")
    check(energy["paper"] > 0, "initial chain energy is positive")
    loss = claims["classic.impact_chain.impact_energy_loss"]
    check(loss["verdict"] == "reproduced" and loss["paper"] > 0, f"impact loss claim {loss}")
    check(loss["paper"] < energy["paper"], "impacts cannot dissipate more than the initial energy")
    # The stability claims of scenarios/rimless_wheel.toml against the closed form (α = π/10, γ = 0.08).
    alpha, gamma, g_l = math.pi / 10, 0.08, 9.81
    omega_star = math.sqrt(4 * g_l * math.sin(alpha) * math.sin(gamma)) / math.sin(2 * alpha)
    basin_lo = math.sqrt(2 * g_l * (1 - math.cos(gamma - alpha))) / math.cos(2 * alpha)
    for cid, ref, tol, unit in (("classic.rimless_wheel.fixed_point", omega_star, 1e-8, "rad/s"),
                                ("classic.rimless_wheel.multiplier", math.cos(2 * alpha) ** 2, 1e-8, "1"),
                                ("classic.rimless_wheel.multiplier_fd", math.cos(2 * alpha) ** 2, 1e-5, "1"),
                                ("classic.rimless_wheel.basin_lo", basin_lo, 0.01 / basin_lo, "rad/s")):
        c = claims[cid]
        check(c["verdict"] == "reproduced", f"{cid}: {c['verdict']} ({c['note']})")
        check(c["scenario"] == "rimless_wheel" and c["unit"] == unit, f"{cid}: scenario/unit {c}")
        check(abs(c["paper"] - ref) <= 1e-12 * ref, f"{cid}: reference {c['paper']} vs {ref}")
        check(abs(c["tolerance"] - tol) <= 1e-12 * tol, f"{cid}: tolerance {c['tolerance']} vs {tol}")
        check(abs(c["stride"] - c["paper"]) <= tol * c["paper"], f"{cid}: {c['stride']} vs {c['paper']}")
    check("one grid step" in claims["classic.rimless_wheel.basin_lo"]["note"], "basin_lo note states the tolerance")
    # report.md: claims table, a section per scenario, deterministic (no dates), figures.
    check("| id | quantity | reference | Stride | rel. diff | tolerance | verdict | note |" in md, "claims table header")
    for cid in expected:
        check(f"`{cid}`" in md, f"report.md lacks claim {cid}")
    for name in ("bouncing_ball", "bouncing_ball_zeno", "impact_chain"):
        check(f"### {name}\n" in md, f"report.md lacks a section for {name}")
    counts = [sum(c["verdict"] == v for c in claims.values()) for v in ("reproduced", "differs", "not-computed")]
    check(f"**Claims: {counts[0]} reproduced, {counts[1]} differs, {counts[2]} not-computed.**" in md,
          "verdict count in report.md")
    # The HZD cross-check sections (studies/hzd_study.hpp) of both robots.
    for robot in ("bauer", "rabbit"):
        hzd = md.split(f"#### HZD cross-check: {robot} test gait\n", 1)
        check(len(hzd) == 2, f"report.md lacks the HZD cross-check of {robot}")
        for text in ("| Floquet multiplier δ0² (eq. 61) |", "| L1* [kg m²/s] (eq. 60) |", "transverse multipliers",
                     "along one period of the orbit: none"):
            check(text in hzd[-1], f"HZD section of {robot} lacks {text!r}")
        c = claims[f"hzd.{robot}.delta0_sq"]
        check(c["tolerance"] == 1e-6 and abs(c["stride"] - c["paper"]) <= 1e-6 * c["paper"], f"{robot} δ0²: {c}")
        c = claims[f"hzd.{robot}.l1_star"]
        check(c["tolerance"] == 1e-8 and c["paper"] < 0, f"{robot} L1*: {c}")
    # The Visser section (studies/visser_study.hpp): every claim id present with its paper value; the
    # SLIP / V-SLIP ones have a Stride value (they need not reproduce: a claim may honestly differ).
    visser_paper = {"visser.slip.reference_speed": 1.18, "visser.vslip.speed": 1.18, "visser.feet.speed": 1.01,
                    "visser.knees.speed": 0.64, "visser.vslip.cot": 3e-3, "visser.feet.cot": 0.32,
                    "visser.knees.cot": 0.34, "visser.vslip.max_multiplier": None,
                    "visser.feet.max_multiplier": None, "visser.knees.max_multiplier": None}
    for cid, paper in visser_paper.items():
        check(cid in claims, f"claims.json lacks {cid}")
        c = claims[cid]
        check(c["paper"] == paper, f"{cid}: paper {c['paper']} vs {paper}")
        model = cid.split(".")[1]
        scenario = "visser_" + (model if model in ("feet", "knees") else "vslip")
        check(c["scenario"] == scenario, f"{cid}: scenario {c['scenario']}")
        check(f"`{cid}`" in md, f"report.md lacks claim {cid}")
        check(isinstance(c["stride"], float), f"{cid}: no Stride value ({c['note']})")
        check(c["verdict"] in ("reproduced", "differs"), f"{cid}: verdict {c['verdict']}")
    for model in ("vslip", "feet", "knees"):
        check(claims[f"visser.{model}.speed"]["tolerance"] == 0.02, f"{model}: speed tolerance")
        check(claims[f"visser.{model}.cot"]["tolerance"] == 0.5, f"{model}: CoT tolerance")
        m = claims[f"visser.{model}.max_multiplier"]
        check(m["verdict"] == ("reproduced" if m["stride"] < 1 else "differs"), f"one-sided verdict {m}")
    visser = md.split("#### Visser: SLIP and V-SLIP\n", 1)
    check(len(visser) == 2, "report.md lacks the Visser section")
    for text in ("Passive gait family", "(reference)", "**Finding:**", "variational equations + saltation matrices",
                 "central finite differences of P", "Energy audit", "Rough terrain", "Basin slices at mid-stance",
                 "16 harmonics"):
        check(text in visser[-1], f"Visser section lacks {text!r}")
    for title in ("V-SLIP with feet", "V-SLIP with knees"):
        swing = md.split(f"#### Visser: {title}\n", 1)
        check(len(swing) == 2, f"report.md lacks the section {title}")
        for text in ("| average speed [m/s]", "| cost of transport eq. (20) |", "energy audit residual",
                     "variational equations + saltation matrices", "central finite differences of P",
                     "Basin slice on the lift-off section"):
            check(text in swing[-1], f"{title} section lacks {text!r}")
    stability = md.split("### rimless_wheel\n", 1)[-1]
    check("#### Stability\n" in stability, "report.md lacks the Stability subsection of rimless_wheel")
    for text in ("orbit state: theta = ", "period: ", "residual ‖P(z) − z‖∞ per iteration: ",
                 "| variational equations + saltation matrices |", "| central finite differences of P |",
                 "the orbit is **stable**", "basin fraction: 0.773067", "extent along `theta_dot`",
                 "[0.91, 4]", "s_B"):
        check(text in stability, f"Stability subsection lacks {text!r}")
    check("wall" not in md and "samples/s" not in md, "report.md contains timings")
    with open(os.path.join(out, "rimless_wheel_basin.json")) as f:
        basin = json.load(f)
    check("wall_seconds" not in basin and basin["counts"]["converged"] == 310, f"report basin JSON {basin}")
    have_mpl = subprocess.run(["/usr/bin/python3", "-c", "import matplotlib, numpy"],
                              capture_output=True).returncode == 0
    if have_mpl:
        for name in ("bouncing_ball", "bouncing_ball_zeno", "impact_chain", "rimless_wheel", "rimless_wheel_basin",
                     "hzd_bauer_hzd", "hzd_rabbit_hzd", "visser_vslip_visser", "visser_feet_visser",
                     "visser_knees_visser"):
            png = os.path.join(out, f"{name}.png")
            with open(png, "rb") as f:
                check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{png} is not a PNG")
            check(f"]({name}.png)" in md, f"report.md does not embed {name}.png")
    else:
        check("figures were skipped" in md, "report.md notes the skipped figures")
    # Determinism: a second report gives the same report.md and claims.json.
    claims2, md2, _, _ = report(o, os.path.join(o.work, "report2"))
    check(md2 == md, "report.md differs between two runs")
    check(claims2 == claims, "claims.json differs between two runs")


def check_report_without_python(o):
    env = dict(os.environ, STRIDE_PYTHON=os.path.join(o.work, "no", "python3"))
    claims, md, out, p = report(o, os.path.join(o.work, "report"), env=env)
    check("figures were skipped" in md, "report.md lacks the note on skipped figures")
    check("![" not in md, "report.md embeds figures that were not rendered")
    check(not any(n.endswith(".png") for n in os.listdir(out)), "PNG files without Python")
    check("figures skipped" in p.stderr, f"stderr does not mention the skipped figures: {p.stderr!r}")
    check(claims["classic.bouncing_ball.impact_time_1"]["verdict"] == "reproduced", "claims still computed")


CHECKS = {
    "help": check_help,
    "simulate": check_simulate,
    "simulate_odeint": check_simulate_odeint,
    "errors": check_errors,
    "missing": check_missing,
    "report": check_report,
    "report_without_python": check_report_without_python,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stride", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--fixtures", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("check", choices=sorted(CHECKS))
    o = parser.parse_args()
    try:
        CHECKS[o.check](o)
    except Failure as failure:
        print(f"FAIL {o.check}: {failure}", file=sys.stderr)
        return 1
    print(f"ok {o.check}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
