#!/usr/bin/python3
"""Render the Bauer2016 speed sweep (robot with and without elastic coupling) as one PNG.

Usage: /usr/bin/python3 scripts/plot_bauer.py DATA.json OUT.png

Draws a grid of panels against the mean speed v̄ [m/s], one line (with markers) per
configuration of DATA.json (e.g. "without coupling" and "with ls_ls"), with the values the paper
reports (Bauer, Fidlin & Seemann 2016, Secs. 4.1 and 4.4) as black crosses or dashed lines:

- the specific cost of transport c_T (Fig. 18; paper means as horizontal dashed lines);
- the specific energies e_mech⁺, e_mech⁻, e_imp, e_stat (eqs. (76)-(79), Figs. 8 and 17);
- the step length r2x(θ⁻) (Fig. 14), the maximum trunk inclination q5 (Fig. 15);
- the stance-knee angle after the impact q3(θ⁺) and min q3 (Fig. 16);
- the double-step frequency f_DS and the swing-leg eigenfrequency f_SM0 (Fig. 12);
- the Floquet multiplier: closed-form δ0² (line), full model's dominant one (markers) (Fig. 25);
- the relative basin size s_B: closed form (line) and full model (markers) (Fig. 26);
- per configuration the stick figures at the snapshot speeds, 7 frames each (Figs. 7, 13);
- if any configuration has "slices": a row of small panels, one per configuration and slice
  speed, of the full model's two-dimensional basin slice (Sec. 4.4; the closed form gives only the
  line at zero offset): L1⁻/L1* [-] against the swing-hip velocity offset [rad/s], one colour per
  outcome (converged, fell, failed, not converged), the fixed point as a star and the 1-D
  full-model basin edges as dashed lines.

JSON nulls are missing values (skipped). Needs Debian's python3-numpy and python3-matplotlib
(Agg backend). Exit codes: 0 figure written, 3 numpy/matplotlib missing, 1 bad input.
"""

import json
import sys

MISSING_MODULES = 3

SERIES = ("ct", "e_mech_plus", "e_mech_minus", "e_imp", "e_stat", "step_length", "trunk_max_deg",
          "knee_plus_deg", "knee_min_deg", "f_ds", "f_sm0", "delta0_sq", "full_multiplier",
          "basin_closed", "basin_full")
SEGMENTS = (("stance_foot", "stance_knee", "#1f77b4"), ("stance_knee", "hip", "#1f77b4"),
            ("hip", "swing_knee", "#d62728"), ("swing_knee", "swing_foot", "#d62728"),
            ("hip", "head", "#000000"))
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
OUTCOMES = (("converged", "#2ca02c"), ("fell", "#d62728"), ("failed", "#7f7f7f"),
            ("not_converged", "#ff7f0e"))


class BadInput(Exception):
    """A malformed DATA.json; the message is one line."""


def _number(value, what, allow_null=False):
    if value is None and allow_null:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadInput(f"{what}: expected a number, got {json.dumps(value)[:40]}")
    return float(value)


def validate(data):
    """Check the schema (see the module docstring) and return the list of configurations."""
    if not isinstance(data, dict):
        raise BadInput("top level: expected an object")
    configs = data.get("configurations")
    if not isinstance(configs, list) or not configs:
        raise BadInput('"configurations": expected a non-empty list')
    if not isinstance(data.get("title", ""), str) or not isinstance(data.get("paper", {}), dict):
        raise BadInput('"title", "paper": expected a string and an object')
    for ident, block in data.get("paper", {}).items():
        if not isinstance(block, dict):
            raise BadInput(f'"paper.{ident}": expected an object')
        data["paper"][ident] = {k: _number(v, f"paper.{ident}.{k}", True) for k, v in block.items()
                                if v is not None}
    for i, c in enumerate(configs):
        if not isinstance(c, dict):
            raise BadInput(f"configurations[{i}]: expected an object")
        name = f"configuration {c.get('id', i)}"
        if not isinstance(c.get("id", ""), str) or not isinstance(c.get("label", ""), str):
            raise BadInput(f"{name}: id and label must be strings")
        speeds = c.get("speeds")
        if not isinstance(speeds, list) or not speeds:
            raise BadInput(f'{name}: "speeds": expected a non-empty list')
        [_number(s, f"{name}.speeds") for s in speeds]
        for key in SERIES:
            values = c.get(key)
            if values is None:
                continue
            if not isinstance(values, list) or len(values) != len(speeds):
                got = len(values) if isinstance(values, list) else type(values).__name__
                raise BadInput(f'{name}: "{key}": expected a list of {len(speeds)} values, got {got}')
            [_number(v, f"{name}.{key}", allow_null=True) for v in values]
        snapshots = c.get("snapshots", [])
        if not isinstance(snapshots, list):
            raise BadInput(f'{name}: "snapshots": expected a list')
        for j, snap in enumerate(snapshots):
            where = f"{name}.snapshots[{j}]"
            if not isinstance(snap, dict) or not isinstance(snap.get("frames"), list):
                raise BadInput(f'{where}: expected an object with "speed" and "frames"')
            _number(snap.get("speed"), f"{where}.speed")
            for k, frame in enumerate(snap["frames"]):
                if not isinstance(frame, dict) or not isinstance(frame.get("points"), dict):
                    raise BadInput(f'{where}.frames[{k}]: expected an object with "points"')
                for p, xy in frame["points"].items():
                    if not isinstance(xy, list) or len(xy) != 2:
                        raise BadInput(f"{where}.frames[{k}].points.{p}: expected [x, y], got {xy}")
                    [_number(u, f"{where}.frames[{k}].points.{p}") for u in xy]
        slices = c.get("slices", [])
        if not isinstance(slices, list):
            raise BadInput(f'{name}: "slices": expected a list')
        for j, sl in enumerate(slices):
            validate_slice(sl, f"{name}.slices[{j}]")
    return configs


def validate_slice(sl, where):
    """One basin slice: axes, an outcome grid (rows: offsets), optional fixed point and 1-D edges."""
    if not isinstance(sl, dict):
        raise BadInput(f"{where}: expected an object")
    _number(sl.get("speed"), f"{where}.speed")
    for axis in ("l1_factors", "offsets"):
        values = sl.get(axis)
        if not isinstance(values, list) or len(values) < 2:
            raise BadInput(f'{where}: "{axis}": expected a list of at least 2 numbers')
        [_number(v, f"{where}.{axis}") for v in values]
    grid = sl.get("outcomes")
    rows, cols = len(sl["offsets"]), len(sl["l1_factors"])
    if not isinstance(grid, list) or len(grid) != rows:
        raise BadInput(f'{where}: "outcomes": expected {rows} rows (one per offset)')
    names = {name for name, _ in OUTCOMES}
    for r, line in enumerate(grid):
        if not isinstance(line, list) or len(line) != cols:
            raise BadInput(f'{where}.outcomes[{r}]: expected {cols} outcomes (one per L1⁻)')
        for v in line:
            if v not in names:
                raise BadInput(f"{where}.outcomes[{r}]: expected one of {sorted(names)}, got {v!r}")
    if sl.get("fixed_point", "converged") not in names:
        raise BadInput(f'{where}.fixed_point: expected an outcome, got {sl.get("fixed_point")!r}')
    edges = sl.get("basin_1d")
    if edges is not None:
        if not isinstance(edges, list) or len(edges) != 2:
            raise BadInput(f"{where}.basin_1d: expected null or [lo, hi]")
        [_number(v, f"{where}.basin_1d") for v in edges]
    if not isinstance(sl.get("joint", ""), str):
        raise BadInput(f"{where}.joint: expected a string")


def cell_edges(values):
    """Edges of the cells centred on sorted grid values (midpoints, half a step beyond the ends)."""
    mids = [(a + b) / 2 for a, b in zip(values, values[1:])]
    return [2 * values[0] - mids[0]] + mids + [2 * values[-1] - mids[-1]]


def slice_panel(ax, config, sl, colour):
    """One basin slice: outcome per cell, the fixed point (1, 0) as a star, the 1-D edges dashed."""
    from matplotlib.colors import ListedColormap

    code = {name: k for k, (name, _) in enumerate(OUTCOMES)}
    grid = [[code[v] for v in line] for line in sl["outcomes"]]
    ax.pcolormesh(cell_edges(sl["l1_factors"]), cell_edges(sl["offsets"]), grid,
                  cmap=ListedColormap([c for _, c in OUTCOMES]), vmin=-0.5, vmax=len(OUTCOMES) - 0.5,
                  shading="flat")
    if sl.get("basin_1d"):
        for edge in sl["basin_1d"]:
            ax.axvline(edge, color="k", linestyle="--", linewidth=1.0)
    fixed = sl.get("fixed_point", "converged")
    ax.plot([1.0], [0.0], marker="*", color="k" if fixed == "converged" else "#d62728", markersize=11,
            markeredgecolor="w", linestyle="none")
    ax.set_xlabel("L1⁻ / L1* [-]")
    ax.set_ylabel(f"{sl.get('joint', 'joint')} velocity offset [rad/s]", fontsize=8)
    ax.set_title(f"{config.get('id', '?')}, v̄ = {sl['speed']:g} m/s", color=colour, fontsize=9)
    ax.tick_params(labelsize=7)


def series(c, key):
    """Speeds and values of one series, sorted by speed, nulls (and absent series) skipped."""
    values = c.get(key)
    if values is None:
        return [], []
    pairs = sorted((s, v) for s, v in zip(c["speeds"], values) if v is not None)
    return [p[0] for p in pairs], [p[1] for p in pairs]


def draw_lines(ax, configs, colours, key, style="-", marker=True, line=True):
    for i, c in enumerate(configs):
        x, y = series(c, key)
        if x:
            ax.plot(x, y, color=colours[i], linestyle=style if line else "none",
                    marker=MARKERS[i % len(MARKERS)] if marker else None, markersize=4,
                    linewidth=1.4, markerfacecolor="none" if not line else colours[i])


def paper_cross(ax, paper, key, speed):
    """Black crosses at (speed, paper[id][key]) for every configuration id that reports it."""
    values = [block[key] for block in paper.values() if key in block]
    ax.plot([speed] * len(values), values, "kx", markersize=9, markeredgewidth=2)
    return bool(values)


def paper_level(ax, paper, key, colour_of, style):
    """Horizontal lines at paper[id][key], coloured like configuration id (grey if unknown)."""
    for ident, block in paper.items():
        if key in block:
            ax.axhline(block[key], color=colour_of.get(ident, "#777777"), linestyle=style, linewidth=1.2)
    return any(key in block for block in paper.values())


def style_legend(ax, plt, entries, paper_shown=False):
    """A small legend explaining line styles (colour = configuration, see the figure legend)."""
    handles = [plt.Line2D([], [], color="#555555", linestyle=ls, marker=m, markersize=4,
                          markerfacecolor="none") for _, ls, m in entries]
    labels = [e[0] for e in entries]
    if paper_shown:
        handles.append(plt.Line2D([], [], color="k", linestyle="none", marker="x", markersize=8,
                                  markeredgewidth=2))
        labels.append("paper")
    if handles:
        ax.legend(handles, labels, fontsize=7, loc="best", framealpha=0.8)


def label(ax, ylabel, title):
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)


def stick_panel(ax, config, colour):
    """Stick figures (Figs. 7, 13): one row per snapshot speed, seven frames offset in x."""
    snaps = sorted(config.get("snapshots", []), key=lambda s: s["speed"])
    frames_xy = []
    for snap in snaps:
        frames = [f["points"] for f in snap["frames"]]
        frames_xy.append((snap["speed"], frames, [xy[0] for f in frames for xy in f.values()],
                          [xy[1] for f in frames for xy in f.values()]))
    heights = [max(ys) - min(ys) for _, _, _, ys in frames_xy if ys]
    row = 1.35 * max(heights) if heights and max(heights) > 0 else 1.0
    for r, (speed, frames, xs, ys) in enumerate(frames_xy):
        if not xs:
            continue
        x0 = frames[0].get("stance_foot", (min(xs), 0.0))[0]
        width = max(xs) - min(xs)
        spacing = width + 0.15 * row
        y_off = -r * row - min(ys)
        for k, f in enumerate(frames):
            dx = k * spacing - x0
            for a, b, seg_colour in SEGMENTS:
                if a in f and b in f:
                    ax.plot([f[a][0] + dx, f[b][0] + dx], [f[a][1] + y_off, f[b][1] + y_off],
                            color=seg_colour, linewidth=1.6, solid_capstyle="round")
            if "hip" in f:
                ax.plot([f["hip"][0] + dx], [f["hip"][1] + y_off], "o", color="k", markersize=2.5)
        left = min(xs) - x0
        right = (len(frames) - 1) * spacing + max(xs) - x0
        ax.plot([left, right], [y_off, y_off], color="#999999", linewidth=0.8, zorder=0)
        ax.plot([left], [y_off + max(ys) - min(ys) + 0.25 * row], alpha=0)  # room for the label
        ax.annotate(f"v̄ = {speed:g} m/s", (left, y_off + max(ys) - min(ys)), ha="left",
                    va="bottom", fontsize=9, xytext=(0, 4), textcoords="offset points")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_yticks([])
    ax.set_xlabel("x [m] (frame k shifted by k · spacing)")
    name = config.get("label", config.get("id", "?"))
    ax.set_title(f"stick figures: {name} (stance blue, swing red, trunk black)", color=colour,
                 fontsize=10)
    if not frames_xy:
        ax.text(0.5, 0.5, "no snapshots", ha="center", va="center", transform=ax.transAxes)
        ax.set_xticks([])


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
        print(f"plot_bauer.py: {e}", file=sys.stderr)
        return MISSING_MODULES
    try:
        with open(argv[1]) as f:
            data = json.load(f)
        configs = validate(data)
    except (OSError, ValueError, BadInput) as e:
        print(f"plot_bauer.py: cannot read {argv[1]}: {str(e).splitlines()[0]}", file=sys.stderr)
        return 1
    paper = data.get("paper", {})
    colours = [PALETTE[i % len(PALETTE)] for i in range(len(configs))]
    colour_of = {c.get("id"): colours[i] for i, c in enumerate(configs)}

    slices = [(i, sl) for i, c in enumerate(configs) for sl in c.get("slices", [])]
    if slices:
        fig = plt.figure(figsize=(16, 17.5))
        grid = fig.add_gridspec(5, 4, height_ratios=(1, 1, 1.25, 1.25, 0.95))
    else:
        fig = plt.figure(figsize=(16, 14))
        grid = fig.add_gridspec(4, 4, height_ratios=(1, 1, 1.25, 1.25))
    axes = [fig.add_subplot(grid[r, col]) for r in range(2) for col in range(4)]
    for ax in axes:
        ax.set_xlabel("v̄ [m/s]")
        ax.grid(alpha=0.3)

    ax = axes[0]  # c_T, Fig. 18
    draw_lines(ax, configs, colours, "ct")
    means = paper_level(ax, paper, "ct_mean", colour_of, "--")
    style_legend(ax, plt, [("model", "-", "o")] + ([("paper mean c̄_T", "--", None)] if means else []))
    label(ax, "c_T [-]", "specific cost of transport (Fig. 18)")

    ax = axes[1]  # specific energies, Figs. 8, 17
    energies = (("e_mech_plus", "e_mech⁺", "-"), ("e_mech_minus", "e_mech⁻", "--"),
                ("e_imp", "e_imp", ":"), ("e_stat", "e_stat", "-."))
    for key, _, ls in energies:
        draw_lines(ax, configs, colours, key, style=ls, marker=False)
    style_legend(ax, plt, [(name, ls, None) for _, name, ls in energies])
    label(ax, "specific energy [-]", "specific energies (Figs. 8, 17)")

    ax = axes[2]  # step length, Fig. 14
    draw_lines(ax, configs, colours, "step_length")
    style_legend(ax, plt, [], paper_cross(ax, paper, "step_2p3", 2.3))
    label(ax, "r2x(θ⁻) [m]", "step length (Fig. 14)")

    ax = axes[3]  # trunk, Fig. 15
    draw_lines(ax, configs, colours, "trunk_max_deg")
    shown = paper_cross(ax, paper, "trunk_0p3", 0.3)
    style_legend(ax, plt, [], paper_cross(ax, paper, "trunk_2p3", 2.3) or shown)
    label(ax, "max q5 [deg]", "maximum trunk inclination (Fig. 15)")

    ax = axes[4]  # stance knee, Fig. 16
    draw_lines(ax, configs, colours, "knee_plus_deg")
    draw_lines(ax, configs, colours, "knee_min_deg", style="--")
    style_legend(ax, plt, [("q3(θ⁺)", "-", None), ("min q3", "--", None)])
    label(ax, "q3 [deg]", "stance-knee flexion (Fig. 16)")

    ax = axes[5]  # frequencies, Fig. 12
    draw_lines(ax, configs, colours, "f_ds")
    draw_lines(ax, configs, colours, "f_sm0", style="--")
    style_legend(ax, plt, [("f_DS", "-", None), ("f_SM0", "--", None)],
                 paper_cross(ax, paper, "fsm_2p3", 2.3))
    label(ax, "frequency [Hz]", "double-step vs swing-leg eigenfrequency (Fig. 12)")

    ax = axes[6]  # Floquet multiplier, Fig. 25
    draw_lines(ax, configs, colours, "delta0_sq", marker=False)
    draw_lines(ax, configs, colours, "full_multiplier", line=False)
    style_legend(ax, plt, [("closed form δ0²", "-", None), ("full model |λ|max", "none", "o")])
    label(ax, "Floquet multiplier [-]", "stability (Fig. 25)")

    ax = axes[7]  # basin, Fig. 26
    draw_lines(ax, configs, colours, "basin_closed", marker=False)
    draw_lines(ax, configs, colours, "basin_full", line=False)
    mins = paper_level(ax, paper, "basin_min", colour_of, ":")
    style_legend(ax, plt, [("closed form", "-", None), ("full model", "none", "o")]
                 + ([("paper min s_B", ":", None)] if mins else []))
    label(ax, "s_B [-]", "relative basin size (Fig. 26)")

    # Stick figures, Figs. 7 and 13: one panel per configuration in the lower half.
    n = len(configs)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    lower = grid[2:4, :].subgridspec(rows, cols)
    for i, c in enumerate(configs):
        stick_panel(fig.add_subplot(lower[i // cols, i % cols]), c, colours[i])

    # Basin slices (Sec. 4.4): one small panel per configuration and speed in the last row.
    if slices:
        row = grid[4, :].subgridspec(1, len(slices))
        for k, (i, sl) in enumerate(slices):
            slice_panel(fig.add_subplot(row[0, k]), configs[i], sl, colours[i])
        patches = [plt.Rectangle((0, 0), 1, 1, color=c) for _, c in OUTCOMES]
        patches.append(plt.Line2D([], [], marker="*", color="k", linestyle="none", markersize=10))
        patches.append(plt.Line2D([], [], color="k", linestyle="--"))
        fig.legend(patches, [n.replace("_", " ") for n, _ in OUTCOMES] + ["fixed point", "1-D basin edges"],
                   loc="lower center", ncol=len(patches), fontsize=8, frameon=False)

    handles = [plt.Line2D([], [], color=colours[i], marker=MARKERS[i % len(MARKERS)], markersize=5)
               for i in range(n)]
    labels = [c.get("label", c.get("id", f"configuration {i}")) for i, c in enumerate(configs)]
    fig.legend(handles, labels, loc="upper right", ncol=min(n, 4), fontsize=9)
    fig.suptitle(data.get("title", "Bauer2016 reproduction"), x=0.02, ha="left", fontsize=13)
    fig.tight_layout(rect=(0, 0.02 if slices else 0, 1, 0.97))
    try:
        fig.savefig(argv[2], dpi=110)
    except (OSError, ValueError) as e:
        print(f"plot_bauer.py: cannot write {argv[2]}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
