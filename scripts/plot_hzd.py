#!/usr/bin/python3
"""Render the HZD cross-check of one walker's test gait as a PNG.

Usage: /usr/bin/python3 scripts/plot_hzd.py HZD.json OUT.png

Called by `stride report` (the "hzd" study, studies/hzd_study.hpp) after it has written
<scenario>_hzd.json. Draws two panels:

- left: the zero-dynamics potential V0(θ) (Bauer2016 eq. (56), n_θ = 401 trapezoidal) and the
  angular momentum L1(θ) along the step at the fixed point (eq. (55)), against θ decreasing from
  θ⁺ to θ⁻;
- right: the basin along the pre-impact momentum L1⁻ on the zero-dynamics manifold, as the full
  model classified it (converged, or the failure guard that ended the run), with the closed-form
  bounds L1^min (eqs. (64)-(65)), L1^max (eq. (63)) and the fixed point L1* (eq. (60)).

Needs Debian's python3-numpy and python3-matplotlib (Agg backend). Exit codes: 0 figure
written, 3 numpy/matplotlib missing, 1 bad input.
"""

import json
import sys

MISSING_MODULES = 3

COLOURS = {
    "converged": "#2ca02c",
    "fell: reverse": "#d62728",
    "fell: stance_unilateral": "#9467bd",
    "fell: stance_friction": "#ff7f0e",
    "fell: hip_low": "#8c564b",
    "not converged": "#7f7f7f",
}


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 1
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_hzd.py: {e}", file=sys.stderr)
        return MISSING_MODULES
    try:
        with open(argv[1]) as f:
            data = json.load(f)
        theta, v0, l1 = data["theta"], data["v0"], data["l1_at_star"]
        basin = data["basin"]
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_hzd.py: cannot read {argv[1]}: {e}", file=sys.stderr)
        return 1

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    left.plot(theta, v0, color="#1f77b4", label="V0(θ)")
    left.set_xlabel("θ [rad] (decreasing during the step)")
    left.set_ylabel("V0 [(kg m²/s)²]", color="#1f77b4")
    left.invert_xaxis()
    twin = left.twinx()
    twin.plot(theta, l1, color="#d62728", label="L1(θ) at L1*")
    twin.set_ylabel("L1 [kg m²/s]", color="#d62728")
    left.set_title(f"{data['robot']}: zero dynamics over one step")

    seen = set()
    for s in basin:
        colour = COLOURS.get(s["outcome"], "#000000")
        label = s["outcome"] if s["outcome"] not in seen else None
        seen.add(s["outcome"])
        right.scatter([s["l1"]], [s["steps"]], color=colour, s=18, label=label)
    for value, name, style in ((data.get("l1_min"), "L1^min", "--"), (data.get("l1_max"), "L1^max", "--"),
                               (data.get("l1_star"), "L1*", "-")):
        if value is not None:
            right.axvline(value, color="k", linestyle=style, linewidth=1)
            right.annotate(name, (value, 1.0), xycoords=("data", "axes fraction"), ha="center", va="bottom")
    right.set_xlabel("pre-impact momentum L1⁻ [kg m²/s] (on the zero-dynamics manifold)")
    right.set_ylabel("Poincaré-map steps (to converge or to fail)")
    right.legend(fontsize=7, loc="best")
    right.set_title("basin along L1⁻: full model vs closed-form bounds", pad=14)
    fig.tight_layout()
    try:
        fig.savefig(argv[2], dpi=110)
    except OSError as e:
        print(f"plot_hzd.py: cannot write {argv[2]}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
