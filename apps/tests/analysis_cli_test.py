#!/usr/bin/python3
"""Command-line tests of `stride orbit|floquet|basin|continue` (standard library only).

Usage: analysis_cli_test.py --stride BIN --source SRC --work DIR [--mpi ON|OFF] CHECK

CHECK is one of: help, orbit, floquet, basin, checkpoint, progress, mpi, errors, continue.
Each runs the binary on scenarios/rimless_wheel.toml (or copies of it with one line changed)
with a timeout, and checks exit codes, the one-line diagnostics and the numbers written
against the rimless wheel's closed form. Exit 0 on success, 1 with a message otherwise, 77 when
the check does not apply here (mpi without mpirun or without MPI support in the build).
"""

import argparse
import csv
import json
import math
import os
import pty
import re
import select
import shutil
import signal
import subprocess
import sys
import time

TIMEOUT_S = 120
SKIP = 77

# scenarios/rimless_wheel.toml: 10 spokes, slope 0.08, g = 9.81 m/s², l = 1 m.
G, L, N, GAMMA = 9.81, 1.0, 10, 0.08
ALPHA = math.pi / N


def fixed_point(gamma=GAMMA):
    """ω* = sqrt(4 (g/l) sin α sin γ) / sin 2α (Coleman, Chatterjee & Ruina 1997)."""
    return math.sqrt(4 * G / L * math.sin(ALPHA) * math.sin(gamma)) / math.sin(2 * ALPHA)


MULTIPLIER = math.cos(2 * ALPHA) ** 2
# The wheel gets over the top after the impact iff cos(2α) ω⁻ > sqrt(2 (g/l)(1 − cos(γ − α))).
LO = math.sqrt(2 * G / L * (1 - math.cos(GAMMA - ALPHA))) / math.cos(2 * ALPHA)


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(o, args, env=None, timeout=TIMEOUT_S, prefix=None):
    cmd = (prefix or []) + [o.stride] + args
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        raise Failure(f"{' '.join(cmd)} did not finish within {timeout} s")


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def scenario(o):
    return os.path.join(o.source, "scenarios", "rimless_wheel.toml")


def variant(o, name, old, new):
    """A copy of the shipped scenario with `old` replaced by `new`; returns (path, line of the change)."""
    with open(scenario(o)) as f:
        text = f.read()
    check(old in text, f"test assumption: {old!r} in rimless_wheel.toml")
    line = text[: text.index(old)].count("\n") + 1
    os.makedirs(o.work, exist_ok=True)
    path = os.path.join(o.work, name + ".toml")
    with open(path, "w") as f:
        f.write(text.replace(old, new, 1))
    return path, line


def load_json(path):
    with open(path) as f:
        return json.load(f)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def ok_run(o, args, what, **kw):
    p = run(o, args, **kw)
    check(p.returncode == 0, f"{what}: exit {p.returncode}, stderr {p.stderr!r}")
    check(p.stderr == "", f"{what}: unexpected stderr {p.stderr!r} (stderr is not a terminal: no progress bar)")
    lines = p.stdout.splitlines()
    check(len(lines) == 1, f"{what}: expected one summary line, got {lines!r}")
    return lines[0]


def check_help(o):
    p = run(o, ["--help"])
    for cmd in ("orbit", "floquet", "basin", "continue"):
        check(f"{cmd} SCENARIO.toml" in p.stdout, f"stride --help does not list {cmd}")
        q = run(o, [cmd, "--help"])
        check(q.returncode == 0 and f"usage: stride {cmd}" in q.stdout, f"stride {cmd} --help: {q.returncode}")
        check("[analysis]" in q.stdout and "section_guard" in q.stdout, f"{cmd} --help documents [analysis]")
    q = run(o, ["basin", "--help"])
    for word in ("--threads", "--checkpoint", "mpirun", "Bauer", "_basin.csv", "_basin.png"):
        check(word in q.stdout, f"basin --help lacks {word!r}")


def orbit_checks(doc, floquet):
    check(doc["converged"] and doc["verdict"] == "stable", f"orbit {doc['converged']} {doc['verdict']}")
    w = doc["state"][1]
    # rtol = 1e-10 in the scenario: the orbit to 1e-8 (tests/analysis/orbit_test.cpp checks 1e-9 at rtol 1e-12).
    check(abs(w - fixed_point()) < 1e-8 * fixed_point(), f"ω* = {w!r}, closed form {fixed_point()!r}")
    check(abs(doc["state"][0] - (GAMMA + ALPHA)) < 1e-12, f"θ⁻ = {doc['state'][0]}")
    check(doc["chart_state"] == [w] and doc["chart_names"] == ["theta_dot"], "chart: θ̇ (θ dropped)")
    (re_, im_), = doc["multipliers"]
    check(abs(re_ - MULTIPLIER) < 1e-8 and im_ == 0, f"multiplier {re_} vs cos²(2α) = {MULTIPLIER}")
    check(abs(doc["spectral_radius"] - MULTIPLIER) < 1e-8, "spectral radius")
    check(doc["jacobian"] == "variational", "the scenario's jacobian")
    other = doc["monodromy_other"]
    check(other["method"] == "finite_differences" and other["relative_difference"] < 1e-6,
          f"(a) vs (b): {other}")
    h = doc["residual_history"]
    check(len(h) >= 2 and h[-1] < 1e-10 and h[-1] < h[0], f"residual history {h}")
    check(doc["period"] > 0, "period")
    if floquet:
        full = sorted(abs(complex(*m)) for m in doc["full_multipliers"])
        check(abs(full[0]) < 1e-8 and abs(full[1] - MULTIPLIER) < 1e-8, f"full-state multipliers {full}")
        check(abs(complex(*doc["full_multipliers"][doc["trivial_index"]])) < 1e-8, "trivial multiplier identified")
        check(abs(doc["digits_per_step"] + math.log10(MULTIPLIER)) < 1e-6, "digits per step")


def check_orbit(o):
    out = fresh(os.path.join(o.work, "out"))
    line = ok_run(o, ["orbit", scenario(o), "--out", out], "orbit")
    check("converged" in line and "stable" in line, f"summary {line!r}")
    orbit_checks(load_json(os.path.join(out, "rimless_wheel_orbit.json")), False)
    # A guess that falls: not converged, exit 1, one line, the JSON still written.
    path, _ = variant(o, "slow_guess", "guess = [0.394159, 1.5]", "guess = [0.394159, 0.5]")
    p = run(o, ["orbit", path, "--out", out])
    check(p.returncode == 1 and len(p.stderr.splitlines()) == 1, f"falling guess: {p.returncode} {p.stderr!r}")
    check("no periodic orbit" in p.stderr and "roll_back" in p.stderr, p.stderr)
    doc = load_json(os.path.join(out, "rimless_wheel_orbit.json"))
    check(not doc["converged"] and doc["verdict"] == "unknown", "not converged in the JSON")


def check_floquet(o):
    out = fresh(os.path.join(o.work, "out"))
    ok_run(o, ["floquet", scenario(o), "--out", out], "floquet")
    orbit_checks(load_json(os.path.join(out, "rimless_wheel_floquet.json")), True)
    # With the finite-difference Jacobian as the primary method.
    path, _ = variant(o, "fd", 'jacobian = "variational"', 'jacobian = "finite_differences"')
    ok_run(o, ["floquet", path, "--out", out], "floquet fd")
    doc = load_json(os.path.join(out, "rimless_wheel_floquet.json"))
    check(doc["monodromy_other"]["method"] == "variational", "other method of fd is variational")


def basin_checks(o, out, name="rimless_wheel", resolution=401, upper=4.0):
    header, rows = read_csv(os.path.join(out, f"{name}_basin.csv"))
    check(header == ["index", "theta_dot", "class", "steps", "distance"], f"CSV header {header}")
    check(len(rows) == resolution, f"{len(rows)} rows")
    h = upper / (resolution - 1)
    for i, r in enumerate(rows):
        w = float(r[1])
        check(int(r[0]) == i and abs(w - i * h) < 1e-12, f"row {i}: {r}")
        expected = "converged" if w > LO else "fell"
        check(r[2] == expected, f"ω⁻ = {w}: {r[2]}, analytic {expected} (lo = {LO})")
    doc = load_json(os.path.join(out, f"{name}_basin.json"))
    e = doc["extent"]
    check(e["valid"] and e["axis_name"] == "theta_dot", f"extent {e}")
    check(LO <= e["lo"] < LO + h + 1e-12 and e["lo_outer"] < LO, f"lo = {e['lo']}, analytic {LO}, h = {h}")
    check(e["hi"] == upper and e["hi_outer"] is None and not e["hi_bounded"], f"no upper limit: {e}")
    w_star = doc["orbit"]["chart_state"][0]
    check(abs(w_star - fixed_point()) < 1e-8 * w_star, f"orbit {w_star}")
    check(abs(e["relative_size"] - (upper - e["lo"]) / w_star) < 1e-12, "s_B = (hi − lo)/ω*")
    below = sum(1 for i in range(resolution) if i * h < LO)
    check(doc["counts"]["fell"] == below and doc["counts"]["converged"] == resolution - below, f"{doc['counts']}")
    check(abs(doc["basin_fraction"] - (resolution - below) / resolution) < 1e-12, "basin fraction")
    return doc


def is_png(path):
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"


def check_basin(o):
    out1 = fresh(os.path.join(o.work, "t1"))
    out2 = fresh(os.path.join(o.work, "t3"))
    line = ok_run(o, ["basin", scenario(o), "--out", out1, "--threads", "1"], "basin")
    check("converged 310, fell 91" in line and "1 thread" in line, f"summary {line!r}")
    ok_run(o, ["basin", scenario(o), "--out", out2, "--threads", "3"], "basin --threads 3")
    doc = basin_checks(o, out1)
    check(doc["threads"] == 1 and doc["computed"] == 401 and doc["resumed"] == 0, "counters")
    with open(os.path.join(out1, "rimless_wheel_basin.csv"), "rb") as a, \
            open(os.path.join(out2, "rimless_wheel_basin.csv"), "rb") as b:
        check(a.read() == b.read(), "the CSV differs between 1 and 3 threads")
    have_mpl = subprocess.run(["/usr/bin/python3", "-c", "import matplotlib, numpy"],
                              capture_output=True).returncode == 0
    if have_mpl:
        check(is_png(os.path.join(out1, "rimless_wheel_basin.png")), "basin PNG")
    # Without Python: the data is complete, the summary notes the skipped figure, exit 0.
    env = dict(os.environ, STRIDE_PYTHON=os.path.join(o.work, "no", "python3"))
    out3 = fresh(os.path.join(o.work, "nopy"))
    path, _ = variant(o, "small", "resolution = [401]", "resolution = [41]")
    line = ok_run(o, ["basin", path, "--out", out3], "basin without python", env=env)
    check("figure skipped" in line, f"summary {line!r}")
    check(not os.path.exists(os.path.join(out3, "rimless_wheel_basin.png")), "no PNG without Python")


def wait_for_lines(path, n, proc, timeout=60):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if proc.poll() is not None:
            raise Failure(f"the basin run ended (exit {proc.returncode}) before it could be interrupted")
        if os.path.exists(path):
            with open(path) as f:
                if sum(1 for _ in f) >= n:
                    return
        time.sleep(0.005)
    raise Failure(f"{path} did not reach {n} lines")


def count_lines(path):
    with open(path) as f:
        return sum(1 for _ in f)


def check_checkpoint(o):
    path, _ = variant(o, "ckpt", "resolution = [401]", "resolution = [801]")
    ref = fresh(os.path.join(o.work, "ref"))
    ok_run(o, ["basin", path, "--out", ref, "--threads", "2"], "reference run")
    out = fresh(os.path.join(o.work, "out"))
    ckpt = os.path.join(o.work, "basin.ckpt")
    finished = 0
    for sig, lines in ((signal.SIGINT, 40), (signal.SIGKILL, 120)):
        proc = subprocess.Popen([o.stride, "basin", path, "--out", out, "--threads", "1", "--checkpoint", ckpt],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        wait_for_lines(ckpt, lines, proc)
        proc.send_signal(sig)
        proc.communicate(timeout=TIMEOUT_S)
        check(proc.returncode == -sig, f"killed run: exit {proc.returncode}, expected -{sig}")
        now = count_lines(ckpt) - 1
        check(finished < now < 801, f"{now} samples in the checkpoint after {sig.name}")
        finished = now
    line = ok_run(o, ["basin", path, "--out", out, "--threads", "2", "--checkpoint", ckpt], "resumed run")
    check(f"({801 - finished} computed, {finished} from the checkpoint)" in line, f"summary {line!r}")
    with open(os.path.join(ref, "rimless_wheel_basin.csv"), "rb") as a, \
            open(os.path.join(out, "rimless_wheel_basin.csv"), "rb") as b:
        check(a.read() == b.read(), "the resumed basin differs from the uninterrupted one")
    with open(ckpt) as f:
        indices = [int(l.split()[0]) for l in f.readlines()[1:]]
    check(sorted(indices) == list(range(801)), "every sample exactly once in the checkpoint")
    # The same checkpoint with other options (tolerance) or another scenario: refused.
    other, _ = variant(o, "ckpt_tolerance", "tolerance = 1e-6", "tolerance = 1e-7")
    with open(other) as f:
        text = f.read()
    with open(other, "w") as f:
        f.write(text.replace("resolution = [401]", "resolution = [801]"))
    p = run(o, ["basin", other, "--out", out, "--checkpoint", ckpt])
    check(p.returncode == 1 and len(p.stderr.splitlines()) == 1, f"other options: exit {p.returncode} {p.stderr!r}")
    check("belongs to a different basin run" in p.stderr and ckpt in p.stderr, p.stderr)
    check(count_lines(ckpt) == 802, "a refused checkpoint is left alone")
    slope, _ = variant(o, "ckpt_slope", "slope = 0.08", "slope = 0.09")
    with open(slope) as f:
        text = f.read()
    with open(slope, "w") as f:
        f.write(text.replace("resolution = [401]", "resolution = [801]").replace("guess = [0.394159", "guess = [0.404159"))
    p = run(o, ["basin", slope, "--out", out, "--checkpoint", ckpt])
    check(p.returncode == 1 and "belongs to a different basin run" in p.stderr, f"other slope: {p.stderr!r}")
    p = run(o, ["basin", path, "--out", out, "--checkpoint", os.path.join(out, "rimless_wheel_basin.csv")])
    check(p.returncode == 1 and "is not a stride basin checkpoint" in p.stderr, f"a CSV as checkpoint: {p.stderr!r}")


def check_progress(o):
    """With stderr on a terminal the progress bar is drawn; without (every other check) it is not."""
    path, _ = variant(o, "tty", "resolution = [401]", "resolution = [201]")
    out = fresh(os.path.join(o.work, "out"))
    master, slave = pty.openpty()
    proc = subprocess.Popen([o.stride, "basin", path, "--out", out, "--threads", "1"],
                            stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    chunks = []
    deadline = time.time() + TIMEOUT_S
    while time.time() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                data = os.read(master, 4096)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
        elif proc.poll() is not None:
            break
    proc.wait(timeout=TIMEOUT_S)
    os.close(master)
    text = b"".join(chunks).decode("utf-8", "replace")
    check(proc.returncode == 0, f"basin on a terminal: exit {proc.returncode}")
    check("\r" in text and "201/201 samples" in text and "elapsed" in text, f"progress bar {text!r}")
    check(re.search(r"\d+(\.\d+)?/s", text), f"rate in the progress bar: {text!r}")


def check_mpi(o):
    mpirun = shutil.which("mpirun")
    if not mpirun:
        print("skip mpi: mpirun not found")
        return SKIP
    if o.mpi != "ON":
        print("skip mpi: this stride was built without MPI support")
        return SKIP
    serial = fresh(os.path.join(o.work, "serial"))
    ok_run(o, ["basin", scenario(o), "--out", serial, "--threads", "1"], "serial run")
    out = fresh(os.path.join(o.work, "mpi"))
    prefix = [mpirun, "-np", "2", "--allow-run-as-root", "--oversubscribe"]
    env = dict(os.environ, OMPI_MCA_btl_vader_single_copy_mechanism="none")
    p = run(o, ["basin", scenario(o), "--out", out, "--threads", "1"], prefix=prefix, env=env)
    check(p.returncode == 0, f"mpirun: exit {p.returncode}, stderr {p.stderr!r}")
    lines = [l for l in p.stdout.splitlines() if l.startswith("rimless_wheel:")]
    check(len(lines) == 1 and "2 MPI ranks" in lines[0], f"one summary line from rank 0: {p.stdout!r}")
    with open(os.path.join(serial, "rimless_wheel_basin.csv"), "rb") as a, \
            open(os.path.join(out, "rimless_wheel_basin.csv"), "rb") as b:
        check(a.read() == b.read(), "the MPI basin differs from the serial one")
    check(load_json(os.path.join(out, "rimless_wheel_basin.json"))["mpi_ranks"] == 2, "mpi_ranks in the JSON")
    # With a checkpoint: one file per rank; a second run takes everything from them.
    ckpt = os.path.join(o.work, "mpi.ckpt")
    for expect in ("(401 computed, 0 from the checkpoint)", "(0 computed, 401 from the checkpoint)"):
        p = run(o, ["basin", scenario(o), "--out", out, "--checkpoint", ckpt], prefix=prefix, env=env)
        check(p.returncode == 0 and expect in p.stdout, f"mpirun with checkpoint: {p.returncode} {p.stdout!r}")
    check(os.path.exists(ckpt + ".rank0") and os.path.exists(ckpt + ".rank1"), "per-rank checkpoint files")
    with open(os.path.join(serial, "rimless_wheel_basin.csv"), "rb") as a, \
            open(os.path.join(out, "rimless_wheel_basin.csv"), "rb") as b:
        check(a.read() == b.read(), "the resumed MPI basin differs from the serial one")
    # Bad input under MPI: one line, exit 2.
    path, line = variant(o, "mpi_bad", 'section_guard = "impact"', 'section_guard = "touchdown"')
    p = run(o, ["basin", path, "--out", out], prefix=prefix, env=env)
    errors = [l for l in p.stderr.splitlines() if l.startswith("stride: error:")]
    check(p.returncode == 2 and len(errors) == 1 and f"line {line}" in errors[0], f"{p.returncode} {p.stderr!r}")
    return 0


def check_errors(o):
    out = os.path.join(o.work, "out")
    cases = [
        ("unknown_guard", 'section_guard = "impact"', 'section_guard = "touchdown"',
         ["mode 'stance' has no guard 'touchdown'", "'impact', 'roll_back'"]),
        ("guess_dim", "guess = [0.394159, 1.5]", "guess = [0.394159, 1.5, 0.0]",
         ["guess needs 2 numbers", "theta, theta_dot", "got 3"]),
        ("unknown_mode", 'section_mode = "stance"', 'section_mode = "flight"', ["has no mode 'flight'"]),
        ("failure_guard", 'failure_guards = ["roll_back"]', 'failure_guards = ["slip"]', ["no guard 'slip'"]),
        ("axis", 'axes = ["theta_dot"]', "axes = [1]", ["chart coordinate 1", "theta_dot"]),
        ("axis_name", 'axes = ["theta_dot"]', 'axes = ["theta"]', ["'theta'", "not a chart coordinate"]),
        ("basin_key", "steps = 60", "stepz = 60", ["unknown key 'stepz' in [basin]"]),
        ("range", "ranges = [[0.0, 4.0]]", "ranges = [[4.0, 0.0]]", ["lower < upper"]),
        ("resolution", "resolution = [401]", "resolution = [401, 3]", ["one value per axis"]),
        ("jacobian", 'jacobian = "variational"', 'jacobian = "magic"', ["'variational' | 'finite_differences'"]),
        ("parameter", 'parameter = "slope"', 'parameter = "mass"', ["'mass' is not a parameter"]),
        ("stop", "stop = 0.2", "stop = 0.5", ["stop = 0.5 is rejected", "slope"]),
    ]
    for name, old, new, needles in cases:
        path, line = variant(o, name, old, new)
        for cmd in ("basin", "continue", "orbit"):
            p = run(o, [cmd, path, "--out", out])
            lines = p.stderr.splitlines()
            check(p.returncode == 2, f"{name} ({cmd}): exit {p.returncode}, expected 2: {p.stderr!r}")
            check(len(lines) == 1 and lines[0].startswith("stride: error: " + path + ": line " + str(line) + ":"),
                  f"{name} ({cmd}): {lines!r} (expected line {line})")
            for needle in needles:
                check(needle in lines[0], f"{name}: {needle!r} not in {lines[0]!r}")
            check(p.stdout == "", f"{name}: stdout {p.stdout!r}")
    check(not os.path.exists(out), "no output directory for invalid input")
    bb = os.path.join(o.source, "scenarios", "bouncing_ball.toml")
    for cmd in ("orbit", "floquet", "basin", "continue"):
        p = run(o, [cmd, bb])
        check(p.returncode == 2 and len(p.stderr.splitlines()) == 1 and "missing table [analysis]" in p.stderr,
              f"{cmd} without [analysis]: {p.returncode} {p.stderr!r}")
    for args, needle in ((["basin", scenario(o), "--threads", "two"], "--threads must be an integer"),
                         (["orbit"], "orbit needs a scenario file"),
                         (["basin", scenario(o), "--frobnicate"], "unknown option '--frobnicate'")):
        p = run(o, args)
        check(p.returncode == 2 and len(p.stderr.splitlines()) == 1 and needle in p.stderr, f"{args}: {p.stderr!r}")


def check_continue(o):
    out = fresh(os.path.join(o.work, "out"))
    line = ok_run(o, ["continue", scenario(o), "--out", out], "continue")
    check("17 orbits" in line and "no bifurcation" in line, f"summary {line!r}")
    doc = load_json(os.path.join(out, "rimless_wheel_continuation.json"))
    check(doc["completed"] and doc["parameter"] == "slope" and len(doc["points"]) == 17, "17 points")
    for k, pt in enumerate(doc["points"]):
        gamma = 0.04 + (0.2 - 0.04) * k / 16
        check(abs(pt["parameter"] - gamma) < 1e-15, f"point {k}: parameter {pt['parameter']}")
        check(pt["converged"] and pt["stable"] and pt["bifurcation"] == "none", f"point {k}: {pt}")
        check(abs(pt["state"][0] - (gamma + ALPHA)) < 1e-12, f"point {k}: θ⁻ = {pt['state'][0]}")
        check(abs(pt["state"][1] - fixed_point(gamma)) < 1e-8 * fixed_point(gamma),
              f"slope {gamma}: ω* = {pt['state'][1]}, closed form {fixed_point(gamma)}")
        (re_, im_), = pt["multipliers"]
        check(abs(re_ - MULTIPLIER) < 1e-7 and im_ == 0, f"slope {gamma}: multiplier {re_}")
    header, rows = read_csv(os.path.join(out, "rimless_wheel_continuation.csv"))
    check(header[:3] == ["slope", "theta", "theta_dot"] and len(rows) == 17, f"CSV {header} {len(rows)}")


CHECKS = {
    "help": check_help,
    "orbit": check_orbit,
    "floquet": check_floquet,
    "basin": check_basin,
    "checkpoint": check_checkpoint,
    "progress": check_progress,
    "mpi": check_mpi,
    "errors": check_errors,
    "continue": check_continue,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stride", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--mpi", default="OFF")
    parser.add_argument("check", choices=sorted(CHECKS))
    o = parser.parse_args()
    shutil.rmtree(o.work, ignore_errors=True)
    try:
        code = CHECKS[o.check](o) or 0
    except Failure as failure:
        print(f"FAIL {o.check}: {failure}", file=sys.stderr)
        return 1
    if code == SKIP:
        return SKIP
    print(f"ok {o.check}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
