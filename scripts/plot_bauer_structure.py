#!/usr/bin/python3
"""Render the Bauer2016 structure section (coupling topologies and joint damping) as one PNG.

Usage: /usr/bin/python3 scripts/plot_bauer_structure.py DATA.json OUT.png

Four panels against the mean speed v̄ [m/s] (Bauer, Fidlin & Seemann 2016, Secs. 4.2-4.3):
- c_T of the couplings within each leg (t_lt, t_ls, lt_ls, lt_ls♯) and without (Figs. 19-21);
- c_T of the couplings between the legs (lt_lt, ls_ls, lt1_ls2, lin. and nlin.) (Figs. 19-22);
- the absolute saving Δc_T = c_T0 − c_T of ls_ls without and with joint damping (Fig. 23);
- the relative saving Δc_T / c_T0 without and with joint damping (Fig. 24).
Solid lines: our β (the committed structure search); dotted: Table 3's β in our inner loop.
JSON nulls are missing values (skipped). Needs Debian's python3-numpy and python3-matplotlib
(Agg backend). Exit codes: 0 figure written, 3 numpy/matplotlib missing, 1 bad input.
"""

import json
import sys

MISSING_MODULES = 3
WITHIN = ("t_lt", "t_ls", "lt_ls", "lt_ls_clutch")


def series(values):
    return [float("nan") if v is None else float(v) for v in values]


def savings(base, ct, relative):
    out = []
    for c0, c1 in zip(series(base), series(ct)):
        out.append((c0 - c1) / c0 if relative else c0 - c1)
    return out


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 1
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy  # noqa: F401  (Debian's python3-numpy, needed by matplotlib)
    except ImportError as e:
        print(f"plot_bauer_structure.py: {e}", file=sys.stderr)
        return MISSING_MODULES
    try:
        with open(argv[1]) as f:
            data = json.load(f)
        speeds = [float(v) for v in data["speeds"]]
        baselines = {b["id"]: b["ct"] for b in data["baselines"]}
        rows = data["rows"]
        if "noec" not in baselines or not speeds:
            raise ValueError("no uncoupled baseline")
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"plot_bauer_structure.py: cannot read {argv[1]}: {str(e).splitlines()[0]}", file=sys.stderr)
        return 1
    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    panels = ((axes[0][0], True, "c_T, couplings within each leg (Figs. 19-21)"),
              (axes[0][1], False, "c_T, couplings between the legs (Figs. 19-22)"))
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, within, title in panels:
        ax.plot(speeds, series(baselines["noec"]), "k-o", ms=3, label="without coupling")
        k = 0
        for row in rows:
            if row["joint_damping"] != 0 or (row["id"] in WITHIN) != within:
                continue
            colour = cycle[k % len(cycle)]
            k += 1
            ax.plot(speeds, series(row["ct"]), "-o", ms=3, color=colour, label=row["label"].split(" (")[0])
            if "ct_paper_beta" in row:
                ax.plot(speeds, series(row["ct_paper_beta"]), ":", color=colour)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel("c_T [-]")
        ax.legend(fontsize=7)
    undamped = next((r for r in rows if r["id"] == "ls_ls_lin"), None)
    damped = next((r for r in rows if r["id"].startswith("ls_ls_lin.dJ")), None)
    base_d = next((v for k, v in baselines.items() if k.startswith("noec.dJ")), None)
    for ax, relative, title in ((axes[1][0], False, "absolute saving Δc_T of ls_ls (Fig. 23)"),
                                (axes[1][1], True, "relative saving Δc_T/c_T0 of ls_ls (Fig. 24)")):
        if undamped:
            ax.plot(speeds, savings(baselines["noec"], undamped["ct"], relative), "-o", ms=3, label="d_J = 0")
        if damped and base_d:
            ax.plot(speeds, savings(base_d, damped["ct"], relative), "-s", ms=3,
                    label=f"d_J = {damped['joint_damping']:g} N m s/rad")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=8)
    for row in axes:
        for ax in row:
            ax.set_xlabel("v̄ [m/s]")
            ax.grid(alpha=0.3)
    fig.suptitle(data.get("title", "Bauer2016 structure"), fontsize=11)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
