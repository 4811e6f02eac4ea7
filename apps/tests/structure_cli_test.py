#!/usr/bin/python3
"""Command-line tests of `stride bauer-structure` (Bauer2016's structure search, issue 14).

Checks (one per invocation): `kill` — a search killed with SIGKILL and rerun with the same
checkpoint ends at the same optimum, bit for bit, as an uninterrupted one, and its result file
carries the provenance; `mpi` — under `mpirun -np 2` the result equals the 1-process result
(exit 77 = skipped without mpirun or MPI support); `errors` — bad arguments give one error line
and exit 2. A short search: lt_lt_lin, n_alpha 6, n_theta 101, mesh 0.4 -> 0.1.
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

TIMEOUT_S = 600
SHORT = ["bauer-structure", "--cases", "lt_lt_lin", "--inner-evaluations", "150", "--max-evaluations", "9",
         "--initial-step", "0.4", "--mesh-tolerance", "0.1", "--nlopt", "none"]


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(o, args):
    try:
        return subprocess.run([o.stride] + args, capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise Failure(f"stride {' '.join(args)} did not finish within {TIMEOUT_S} s")


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def load(path):
    with open(path) as f:
        return json.load(f)


def same_search(a, b, label):
    pa, pb = a["cases"][0]["pattern"], b["cases"][0]["pattern"]
    check(pa["beta"] == pb["beta"], f"{label}: beta {pa['beta']} vs {pb['beta']}")
    check(pa["ct_mean"] == pb["ct_mean"], f"{label}: c_T mean {pa['ct_mean']!r} vs {pb['ct_mean']!r}")
    check(pa["history"] == pb["history"], f"{label}: the search histories differ")


def check_kill(o):
    work = fresh(o.work)
    p = run(o, SHORT + ["--threads", "1", "--checkpoint", os.path.join(work, "a.ckpt"), "--out",
                        os.path.join(work, "a.json")])
    check(p.returncode == 0, f"uninterrupted search: exit {p.returncode}, {p.stderr[-500:]!r}")
    a = load(os.path.join(work, "a.json"))
    prov = a["provenance"]
    check("bauer-structure" in prov["command"] and prov["commit"] and prov["date"].endswith("Z"),
          f"provenance {prov}")
    check(a["cases"][0]["pattern"]["evaluations"] >= 5, "the short search stopped too early")
    # The same search, killed with SIGKILL once three evaluations are in its checkpoint.
    ckpt = os.path.join(work, "b.ckpt")
    args = [o.stride] + SHORT + ["--threads", "1", "--checkpoint", ckpt, "--out", os.path.join(work, "b.json")]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + TIMEOUT_S
    lines = 0
    while time.time() < deadline and proc.poll() is None:
        if os.path.exists(ckpt):
            with open(ckpt) as f:
                lines = sum(1 for _ in f)
        if lines >= 4:  # header and three evaluations
            break
        time.sleep(0.2)
    check(proc.poll() is None, "the search ended before it could be killed")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    check(not os.path.exists(os.path.join(work, "b.json")), "a killed search left a result file")
    p = run(o, SHORT + ["--threads", "1", "--checkpoint", ckpt, "--out", os.path.join(work, "b.json")])
    check(p.returncode == 0, f"resumed search: exit {p.returncode}, {p.stderr[-500:]!r}")
    check("from checkpoint" in p.stderr, "the resumed search did not read its checkpoint")
    b = load(os.path.join(work, "b.json"))
    check(b["cases"][0]["resumed_evaluations"] >= 3, f"resumed {b['cases'][0]['resumed_evaluations']} evaluations")
    same_search(a, b, "killed and resumed")
    # Two threads: the same search.
    p = run(o, SHORT + ["--threads", "2", "--out", os.path.join(work, "c.json")])
    check(p.returncode == 0, f"2 threads: exit {p.returncode}")
    same_search(a, load(os.path.join(work, "c.json")), "2 threads")


def check_mpi(o):
    if o.mpi != "ON" or shutil.which("mpirun") is None:
        print("skipped: no MPI support or no mpirun")
        sys.exit(77)
    work = fresh(o.work)
    p = run(o, SHORT + ["--threads", "1", "--out", os.path.join(work, "serial.json")])
    check(p.returncode == 0, f"serial: exit {p.returncode}")
    cmd = ["mpirun", "-np", "2", "--allow-run-as-root", "--oversubscribe", o.stride] + SHORT + [
        "--out", os.path.join(work, "mpi.json")]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise Failure("mpirun did not finish")
    check(p.returncode == 0, f"mpirun: exit {p.returncode}, {p.stderr[-800:]!r}")
    m = load(os.path.join(work, "mpi.json"))
    check(m["provenance"]["mpi_ranks"] == 2, f"mpi_ranks {m['provenance']}")
    same_search(load(os.path.join(work, "serial.json")), m, "2 MPI ranks")


def expect_error(o, args, needle):
    p = run(o, args)
    check(p.returncode == 2, f"{args}: exit {p.returncode}, expected 2 ({p.stderr!r})")
    lines = p.stderr.splitlines()
    check(len(lines) == 1 and lines[0].startswith("stride: error: ") and needle in lines[0],
          f"{args}: stderr {p.stderr!r} lacks {needle!r}")


def check_errors(o):
    work = fresh(o.work)
    expect_error(o, ["bauer-structure", "--cases", "ls_ls"], "unknown Table 3 topology 'ls_ls'")
    expect_error(o, ["bauer-structure", "--cases", "ls_ls_lin.dJx"], "expected <row>.dJ<damping>")
    expect_error(o, ["bauer-structure", "--degree", "two"], "--degree must be an integer")
    expect_error(o, ["bauer-structure", "--mesh-tolerance", "-1"], "--mesh-tolerance must be a positive number")
    expect_error(o, ["bauer-structure", "--nlopt-method", "cobyla"], "--nlopt-method must be sbplx or bobyqa")
    expect_error(o, ["bauer-structure", "--initial-step", "0.01", "--mesh-tolerance", "0.1"],
                 "mesh_tolerance must be positive and at most initial_step")
    expect_error(o, ["bauer-structure", "--out", os.path.join(work, "missing", "r.json")], "does not exist")
    bad = os.path.join(work, "bad.ckpt")
    with open(bad, "w") as f:
        f.write("not a checkpoint\n")
    p = run(o, SHORT + ["--checkpoint", bad, "--out", os.path.join(work, "r.json")])
    check(p.returncode == 1 and "is not a stride structure checkpoint" in p.stderr,
          f"foreign checkpoint: exit {p.returncode}, {p.stderr!r}")


CHECKS = {"kill": check_kill, "mpi": check_mpi, "errors": check_errors}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stride", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--mpi", default="OFF")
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
