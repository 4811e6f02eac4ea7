#!/usr/bin/python3
"""Render the Farrell reproduction (RABBIT with ankle springs at 1.25 m/s) as one PNG.

Usage: /usr/bin/python3 scripts/plot_farrell.py DATA.json OUT.png

DATA.json (written by `stride report`, apps/render_farrell.cpp):
  {"title": str,
   "gaits": [{"id", "label", "foot_limit": number|null, "t": [...], "s": [...], "qa": [...],
              "fri": [...], "torque": [[...] x 4], "full_model": {"t", "qa", "fri"} (optional)}],
   "zeta0": [...], "zeta_closed": [...], "zeta_full": [... or null]}

Panels: the stance-tibia angle q_a over one step (closed form lines, full model dots); the FRI
position l (eq. (6)) against the foot (±l_max, dashed, for Case 3); the four joint torques Γ
(eq. (17)) of each gait; the ζ return map: φ(ζ) = δ²(ζ − V(1)) (eq. (25), line) against the full
model's returns (markers) and the identity.

JSON nulls are missing values (skipped). Needs Debian's python3-numpy and python3-matplotlib
(Agg backend). Exit codes: 0 figure written, 3 numpy/matplotlib missing, 1 bad input.
"""

import json
import sys

MISSING_MODULES = 3
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e")
JOINTS = ("stance hip Γ1", "stance knee Γ2", "swing hip Γ3", "swing knee Γ4")


class BadInput(Exception):
    """A malformed DATA.json; the message is one line."""


def numbers(values, what, allow_null=False):
    if not isinstance(values, list):
        raise BadInput(f"{what}: expected a list")
    out = []
    for v in values:
        if v is None and allow_null:
            out.append(float("nan"))
        elif isinstance(v, bool) or not isinstance(v, (int, float)):
            raise BadInput(f"{what}: expected numbers, got {json.dumps(v)[:40]}")
        else:
            out.append(float(v))
    return out


def validate(data):
    if not isinstance(data, dict):
        raise BadInput("top level: expected an object")
    gaits = data.get("gaits")
    if not isinstance(gaits, list):
        raise BadInput('"gaits": expected a list')
    for i, g in enumerate(gaits):
        if not isinstance(g, dict):
            raise BadInput(f"gaits[{i}]: expected an object")
        n = len(numbers(g.get("t"), f"gaits[{i}].t"))
        for key in ("s", "qa", "fri"):
            if len(numbers(g.get(key), f"gaits[{i}].{key}")) != n:
                raise BadInput(f"gaits[{i}].{key}: expected {n} values")
        tau = g.get("torque")
        if not isinstance(tau, list) or len(tau) != 4:
            raise BadInput(f"gaits[{i}].torque: expected 4 rows")
        for k, row in enumerate(tau):
            if len(numbers(row, f"gaits[{i}].torque[{k}]")) != n:
                raise BadInput(f"gaits[{i}].torque[{k}]: expected {n} values")
    z0 = numbers(data.get("zeta0", []), "zeta0")
    if len(numbers(data.get("zeta_closed", []), "zeta_closed")) != len(z0):
        raise BadInput("zeta_closed: expected as many values as zeta0")
    if len(numbers(data.get("zeta_full", []), "zeta_full", True)) != len(z0):
        raise BadInput("zeta_full: expected as many values as zeta0")
    return gaits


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
        print(f"plot_farrell.py: {e}", file=sys.stderr)
        return MISSING_MODULES
    try:
        with open(argv[1]) as f:
            data = json.load(f)
        gaits = validate(data)
    except (OSError, ValueError, BadInput) as e:
        print(f"plot_farrell.py: cannot read {argv[1]}: {str(e).splitlines()[0]}", file=sys.stderr)
        return 1

    fig, axes = plt.subplots(2, 3, figsize=(16, 9))
    ax_qa, ax_fri, ax_zeta = axes[0]
    torque_axes = axes[1]
    for i, g in enumerate(gaits):
        colour = PALETTE[i % len(PALETTE)]
        t = np.array(g["t"])
        tn = t / t[-1] if t[-1] > 0 else t
        ax_qa.plot(tn, g["qa"], color=colour, label=g.get("label", g.get("id", "")))
        ax_fri.plot(tn, np.array(g["fri"]) * 100, color=colour, label=g.get("label", ""))
        full = g.get("full_model")
        if isinstance(full, dict) and full.get("t"):
            ft = np.array(numbers(full["t"], "full_model.t"))
            ftn = ft / ft[-1] if ft[-1] > 0 else ft
            step = max(1, len(ft) // 25)
            ax_qa.plot(ftn[::step], numbers(full["qa"], "full_model.qa")[::step], "o", color=colour, ms=3)
            ax_fri.plot(ftn[::step], (np.array(numbers(full["fri"], "full_model.fri")) * 100)[::step], "o",
                        color=colour, ms=3)
        if g.get("foot_limit"):
            for sign in (1, -1):
                ax_fri.axhline(sign * 100 * float(g["foot_limit"]), color=colour, ls="--", lw=0.8)
        for k in range(4):
            ax = torque_axes[k] if k < 3 else torque_axes[2]
            ax.plot(tn, g["torque"][k], color=colour, ls="-" if k < 3 else ":",
                    label=(g.get("label", "") if k < 3 else None))
    ax_qa.set(xlabel="t / T", ylabel="q_a [rad]", title="stance-tibia angle (line: closed form, dots: full model)")
    ax_fri.set(xlabel="t / T", ylabel="l [cm]", title="FRI position (eq. (6)); dashed: foot ±l_max")
    for k, ax in enumerate(torque_axes):
        title = JOINTS[k] if k < 2 else JOINTS[2] + " (solid), " + JOINTS[3] + " (dotted)"
        ax.set(xlabel="t / T", ylabel="Γ [N m]", title=title)
    z0 = np.array(numbers(data.get("zeta0", []), "zeta0"))
    if len(z0):
        ax_zeta.plot(z0, numbers(data["zeta_closed"], "zeta_closed"), "-", color="#000000",
                     label="φ(ζ) = δ²(ζ − V(1)), eq. (25)")
        ax_zeta.plot(z0, numbers(data["zeta_full"], "zeta_full", True), "o", color="#d62728",
                     label="full model, one step")
        ax_zeta.plot(z0, z0, ":", color="#7f7f7f", label="identity")
    ax_zeta.set(xlabel="ζ_k(0) [J]", ylabel="ζ_{k+1}(0) [J]", title="ζ return map (Sec. IV)")
    for ax in list(axes.flat):
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle(data.get("title", "Farrell reproduction"), x=0.02, ha="left", fontsize=13)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    try:
        fig.savefig(argv[2], dpi=110)
    except (OSError, ValueError) as e:
        print(f"plot_farrell.py: cannot write {argv[2]}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
