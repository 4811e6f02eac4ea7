#!/usr/bin/python3
"""Render the Visser SLIP / V-SLIP study as one PNG.

Usage: /usr/bin/python3 scripts/plot_visser.py VISSER.json OUT.png

Called by `stride report` (the "visser" study, studies/visser_study.hpp) after it has written
<scenario>_visser.json. Draws nine panels (Visser, Stramigioli & Carloni, figures in brackets):

- the error functions h1 = q2*(q1) − q2 and h2 = q̇1*(q1) − q̇1 over time from the perturbed start
  (Fig. 4), h1 on a log scale too;
- the hip trajectory q2 versus q1 with the reference q2*(q1) (Fig. 11);
- the leg stiffnesses k_i(t) = k0 + u_i (Fig. 12; k2 only in double support);
- the energy balance: the change of the stored energy H(t) − H(0) against the port work
  ∫⟨u|y⟩dt (Figs. 13-14), and their difference;
- the passive gait family: speed and max nontrivial |λ| versus the system energy, with the
  reference gait and the stability boundary;
- the basin slices at mid-stance (hip height × forward speed) of the passive SLIP and the V-SLIP.

For the swing-leg models (JSON "kind": "swing", the V-SLIP with feet or with knees) six panels:
the error functions h1..h4 (Figs. 7, 10; h3, h4 are zero in double support), on a log scale too,
the hip trajectory, the stiffness, the energy balance (stored energy change against port work −
foot energy lost at touchdown + energy given at lift-off) and the basin slice at lift-off; with
the sweeps of the data (issue 9) a third row: speed and cost of transport against T_swing and
against the swing leg's velocity just after lift-off.

Needs Debian's python3-numpy and python3-matplotlib (Agg backend). Exit codes: 0 figure
written, 3 numpy/matplotlib missing, 1 bad input.
"""

import json
import sys

MISSING_MODULES = 3

COLOURS = {
    "converged": "#2ca02c",
    "fell": "#d62728",
    "not_converged": "#1f77b4",
    "no_return": "#ff7f0e",
    "zeno": "#9467bd",
    "solver_failure": "#000000",
    "off_section": "#7f7f7f",
}


def values(data, key):
    return [float("nan") if v is None else v for v in data[key]]


def basin_panel(ax, slice_, title):
    seen = set()
    for h, v, o in zip(slice_["height"], slice_["speed"], slice_["outcome"]):
        label = o if o not in seen else None
        seen.add(o)
        ax.scatter([v], [h], color=COLOURS.get(o, "#000000"), s=14, marker="s", label=label)
    ax.plot([slice_["speed_star"]], [slice_["height_star"]], "k*", markersize=10, label="orbit")
    ax.set_xlabel("forward speed q̇1 at mid-stance [m/s]")
    ax.set_ylabel("hip height q2 at mid-stance [m]")
    ax.set_title(title)
    ax.legend(fontsize=6, loc="best")


def run_panels(axes, np, run, text):
    """The five panels every model shares: error functions (linear and log), hip path, leg
    stiffness and energy balance, on axes[0][0..2], axes[1][0..1]. `run` holds t, hs (list of
    (name, unit, values)), q1, q2, q2ref, k1, k2, dh, wp; `text` the model-specific labels."""
    t = run["t"]
    ax = axes[0][0]
    for name, unit, h in run["hs"]:
        ax.plot(t, h, label=f"{name} [{unit}]")
    ax.axhline(0.0, color="k", linewidth=0.5)
    ax.set_xlabel("t [s]")
    ax.set_title(text["errors"])
    ax.legend(fontsize=7)
    ax = axes[0][1]
    for name, unit, h in run["hs"]:
        ax.semilogy(t, np.abs(h) + 1e-16, label=f"|{name}| [{unit}]")
    ax.set_xlabel("t [s]")
    ax.set_title("error functions, log scale")
    ax.legend(fontsize=7)
    ax = axes[0][2]
    ax.plot(run["q1"], run["q2"], label="q2 (hip)")
    ax.plot(run["q1"], run["q2ref"], "--", label="q2*(q1) (reference)")
    ax.set_xlabel(text["q1"])
    ax.set_ylabel("q2 [m]")
    ax.set_title("hip trajectory (Fig. 11)")
    ax.legend(fontsize=7)
    ax = axes[1][0]
    ax.plot(t, run["k1"], label=text["k1"])
    ax.plot(t, run["k2"], label=text["k2"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("k [N/m]")
    ax.set_title(text["stiffness"])
    ax.legend(fontsize=7)
    ax = axes[1][1]
    ax.plot(t, run["dh"], label="H(t) − H(0)")
    ax.plot(t, run["wp"], "--", label=text["work"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[J]")
    twin = ax.twinx()
    twin.plot(t, run["dh"] - run["wp"], color="#7f7f7f", linewidth=0.8)
    twin.set_ylabel("difference [J]", color="#7f7f7f")
    ax.set_title("energy balance (Figs. 13-14)")
    ax.legend(fontsize=7, loc="upper left")


def read_run(data, np, error_keys):
    """The time series of a run (see run_panels); error_keys: (key, name, unit) per error."""
    arr = lambda key: np.array(values(data, key))  # noqa: E731
    run = {k: arr(k) for k in ("t", "q1", "q2", "k1", "k2")}
    run["q2ref"], run["dh"], run["wp"] = arr("q2_ref"), arr("energy_change"), arr("port_work")
    run["hs"] = [(name, unit, arr(key)) for key, name, unit in error_keys]
    run["hs"] = [h for h in run["hs"] if np.isfinite(h[2]).any()]
    return run


def save(fig, out):
    fig.tight_layout()
    try:
        fig.savefig(out, dpi=100)
    except OSError as e:
        print(f"plot_visser.py: cannot write {out}: {e}", file=sys.stderr)
        return 1
    return 0


def plot_swing(data, out, plt, np):
    try:
        run = read_run(data, np, [(f"h{i}", f"h{i}", u) for i, u in zip(range(1, 5), ["m", "m/s", "rad", "m"])])
    except (ValueError, KeyError) as e:
        print(f"plot_visser.py: bad swing-model data: {e}", file=sys.stderr)
        return 1
    sweeps = [k for k in ("sweep_swing_time", "sweep_liftoff_velocity") if data.get(k)]
    fig, axes = plt.subplots(3 if sweeps else 2, 3, figsize=(15, 12 if sweeps else 8))
    run_panels(axes, np, run, {"errors": f"{data['title']}: error functions", "q1": "q1 [m] (absolute)",
                               "k1": "k1 (stance / rear)", "k2": "k2 (front, double support)",
                               "stiffness": "leg stiffness (Fig. 12)", "work": "∫⟨u|y⟩dt − E_td + E_lo"})
    if "basin" in data:
        basin_panel(axes[1][2], data["basin"], "basin slice at lift-off")
        axes[1][2].set_xlabel("forward speed q̇1 at lift-off [m/s]")
        axes[1][2].set_ylabel("hip height q2 at lift-off [m]")
    else:
        axes[1][2].set_axis_off()
    if sweeps:
        sweep_panels(axes[2], np, data)
    return save(fig, out)


def sweep_panels(axes, np, data):
    """Speed and cost of transport against T_swing and against the lift-off swing velocity."""
    labels = {"sweep_swing_time": "T_swing [s]", "sweep_liftoff_velocity": "q̇3 just after lift-off [rad/s]"}
    for ax, key in zip(axes[:2], ("sweep_swing_time", "sweep_liftoff_velocity")):
        rows = data.get(key) or []
        if not rows:
            ax.set_axis_off()
            continue
        x = np.array([r["setting"] if key == "sweep_swing_time" else (r["swing_velocity"] if r["swing_velocity"]
                      is not None else np.nan) for r in rows], dtype=float)
        speed = np.array([np.nan if r["speed"] is None else r["speed"] for r in rows], dtype=float)
        cot = np.array([np.nan if r["cot"] is None else r["cot"] for r in rows], dtype=float)
        order = np.argsort(x)
        ax.plot(x[order], speed[order], "o-", color="tab:blue", label="speed")
        ax.set_xlabel(labels[key])
        ax.set_ylabel("average speed [m/s]", color="tab:blue")
        twin = ax.twinx()
        twin.plot(x[order], cot[order], "s--", color="tab:red", label="CoT eq. (20)")
        twin.set_ylabel("cost of transport", color="tab:red")
        ax.set_title("sweep over " + labels[key].split(" [")[0])
        ax.grid(True, alpha=0.3)
    axes[2].set_axis_off()


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 1
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        print(f"plot_visser.py: {e}", file=sys.stderr)
        return MISSING_MODULES
    try:
        with open(argv[1]) as f:
            data = json.load(f)
        if data.get("kind") == "swing":
            return plot_swing(data, argv[2], plt, np)
        run = read_run(data, np, [("h1", "h1", "m"), ("h2", "h2", "m/s")])
        fe, fv, fr = (np.array(values(data, k)) for k in ("family_energy", "family_speed", "family_radius"))
        bp, bv = data["basin_passive"], data["basin_vslip"]
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_visser.py: cannot read {argv[1]}: {e}", file=sys.stderr)
        return 1

    fig, axes = plt.subplots(3, 3, figsize=(15, 12))
    run_panels(axes, np, run, {"errors": "error functions (Fig. 4)", "q1": "q1 [m]",
                               "k1": "k1 (stance / trailing)", "k2": "k2 (leading, double support)",
                               "stiffness": "leg stiffness k_i = k0 + u_i (Fig. 12)", "work": "∫⟨u|y⟩dt"})
    ax = axes[1][2]
    ax.plot(fe, fv, "o-")
    ax.axvline(data["reference_energy"], color="k", linestyle="--", linewidth=1)
    ax.annotate("reference", (data["reference_energy"], data["reference_speed"]), fontsize=7)
    ax.set_xlabel("system energy E [J]")
    ax.set_ylabel("speed D/T [m/s]")
    ax.set_title("passive gait family: speed")
    ax = axes[2][0]
    ax.plot(fe, fr, "o-")
    ax.axhline(1.0, color="k", linewidth=0.8)
    ax.axvline(data["reference_energy"], color="k", linestyle="--", linewidth=1)
    if data.get("stability_boundary") is not None:
        ax.axvline(data["stability_boundary"], color="#2ca02c", linestyle=":", linewidth=1.2,
                   label="stability boundary")
        ax.legend(fontsize=7)
    ax.set_xlabel("system energy E [J]")
    ax.set_ylabel("max nontrivial |λ|")
    ax.set_title("passive gait family: multipliers")
    basin_panel(axes[2][1], bp, "basin slice: passive SLIP")
    basin_panel(axes[2][2], bv, "basin slice: V-SLIP")
    return save(fig, argv[2])

if __name__ == "__main__":
    sys.exit(main(sys.argv))
