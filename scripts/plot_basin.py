#!/usr/bin/python3
"""Render the classified samples of a Stride basin of attraction as a PNG.

Usage: /usr/bin/python3 scripts/plot_basin.py BASIN.csv BASIN.json OUT.png

Called by `stride basin` after it has written <name>_basin.csv (index,<axes>,class,steps,distance:
one row per sample) and <name>_basin.json (orbit, options, counts, extent). Draws

- one axis (a line through the orbit): the class of every sample along the line and, for the
  converged ones, the number of Poincaré-map steps they needed; the orbit's coordinate and the
  basin's extent [lo, hi] (shaded) with the relative size s_B (Bauer et al. 2016, eq. (62));
- two or more axes: the classified slice over the first two axes — a class map for a grid, a
  scatter plot for random or Halton samples — with the orbit marked.

Needs Debian's python3-numpy and python3-matplotlib (Agg backend, no display). Exit codes:
0 figure written, 3 numpy/matplotlib missing (stride basin then notes that it skipped the
figure), 1 bad input.
"""

import csv
import json
import math
import sys

MISSING_MODULES = 3

# Class → colour, in the order of stride::analysis::SampleClass.
CLASSES = [
    ("converged", "#2ca02c"),
    ("fell", "#d62728"),
    ("no_return", "#ff7f0e"),
    ("zeno", "#9467bd"),
    ("solver_failure", "#000000"),
    ("not_converged", "#7f7f7f"),
    ("off_section", "#c7c7c7"),
]


def read_basin(csv_path):
    with open(csv_path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    if header[0] != "index" or header[-3:] != ["class", "steps", "distance"]:
        raise ValueError(f"{csv_path}: unexpected header {header}")
    axes = header[1:-3]
    coords = [[float(r[1 + a]) for r in rows] for a in range(len(axes))]
    classes = [r[-3] for r in rows]
    steps = [int(r[-2]) for r in rows]
    return axes, coords, classes, steps


def legend_handles(plt, counts):
    from matplotlib.patches import Patch
    return [Patch(color=colour, label=f"{name} ({counts.get(name, 0)})")
            for name, colour in CLASSES if counts.get(name, 0) > 0]


def title_of(summary):
    text = f"{summary['scenario']}: basin of attraction ({summary['samples']} samples, " \
           f"fraction {summary['basin_fraction']:.3g})"
    extent = summary.get("extent", {})
    if extent.get("valid"):
        bound = "" if extent.get("lo_bounded") and extent.get("hi_bounded") else "≥ "
        rel = extent.get("relative_size")
        if rel is not None and not (isinstance(rel, float) and math.isnan(rel)):
            text += f"\n{extent['axis_name']} ∈ [{extent['lo']:.4g}, {extent['hi']:.4g}], $s_B$ {bound}{rel:.3g}"
    return text


def line_figure(plt, np, axes, coords, classes, steps, summary, path):
    x = np.array(coords[0])
    colour = dict(CLASSES)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 4.8), sharex=True, constrained_layout=True,
                                   gridspec_kw={"height_ratios": [1, 3]})
    ax1.scatter(x, np.zeros_like(x), c=[colour.get(c, "#17becf") for c in classes], marker="|", s=400)
    ax1.set_yticks([])
    ax1.set_title(title_of(summary), fontsize=10)
    conv = np.array([c == "converged" for c in classes])
    ax2.plot(x[conv], np.array(steps)[conv], ".", color=colour["converged"], ms=4)
    ax2.set_ylabel("map steps to converge")
    ax2.set_xlabel(axes[0])
    orbit = summary["orbit"]["chart_state"][summary["options"]["axes"][0]]
    extent = summary.get("extent", {})
    for ax in (ax1, ax2):
        ax.axvline(orbit, color="k", ls="--", lw=1)
        if extent.get("valid"):
            ax.axvspan(extent["lo"], extent["hi"], color=colour["converged"], alpha=0.12, lw=0)
    counts = summary.get("counts", {})
    ax1.legend(handles=legend_handles(plt, counts), fontsize=7, ncol=4, loc="upper left",
               bbox_to_anchor=(0, -0.05), frameon=False)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def slice_figure(plt, np, axes, coords, classes, summary, path):
    from matplotlib.colors import ListedColormap
    index = {name: i for i, (name, _) in enumerate(CLASSES)}
    codes = np.array([index.get(c, len(CLASSES) - 1) for c in classes])
    cmap = ListedColormap([colour for _, colour in CLASSES])
    opts = summary["options"]
    fig, ax = plt.subplots(figsize=(7, 5.6), constrained_layout=True)
    x, y = np.array(coords[0]), np.array(coords[1])
    if opts["sampling"] == "grid" and len(axes) == 2:
        nx, ny = opts["resolution"][0], opts["resolution"][1]
        grid = codes.reshape(nx, ny).T  # row-major samples: the second axis varies fastest
        (x0, x1), (y0, y1) = opts["ranges"][0], opts["ranges"][1]
        dx = (x1 - x0) / (nx - 1) / 2
        dy = (y1 - y0) / (ny - 1) / 2
        ax.imshow(grid, origin="lower", cmap=cmap, vmin=-0.5, vmax=len(CLASSES) - 0.5, aspect="auto",
                  extent=(x0 - dx, x1 + dx, y0 - dy, y1 + dy), interpolation="nearest")
    else:
        ax.scatter(x, y, c=codes, cmap=cmap, vmin=-0.5, vmax=len(CLASSES) - 0.5, s=8)
    z = summary["orbit"]["chart_state"]
    ax.plot(z[opts["axes"][0]], z[opts["axes"][1]], marker="*", color="w", mec="k", ms=14, ls="none",
            label="orbit")
    ax.set_xlabel(axes[0])
    ax.set_ylabel(axes[1])
    ax.set_title(title_of(summary), fontsize=10)
    ax.legend(handles=legend_handles(plt, summary.get("counts", {})), fontsize=7, loc="best")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv):
    if len(argv) != 4:
        print("usage: plot_basin.py BASIN.csv BASIN.json OUT.png", file=sys.stderr)
        return 1
    csv_path, json_path, png_path = argv[1:]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as error:
        print(f"plot_basin: {error}; figure skipped", file=sys.stderr)
        return MISSING_MODULES
    try:
        axes, coords, classes, steps = read_basin(csv_path)
        with open(json_path) as f:
            summary = json.load(f)
    except (OSError, ValueError, IndexError) as error:
        print(f"plot_basin: cannot read the basin files: {error}", file=sys.stderr)
        return 1
    if len(axes) == 1:
        line_figure(plt, np, axes, coords, classes, steps, summary, png_path)
    else:
        slice_figure(plt, np, axes, coords, classes, summary, png_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
