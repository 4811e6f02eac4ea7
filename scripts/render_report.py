#!/usr/bin/python3
"""Render the figures of a Stride report.

Usage: /usr/bin/python3 scripts/render_report.py REPORT_DIR

Called by `stride report` after it has written, into REPORT_DIR, the manifest runs.json (one
object per scenario: name, model, completed, status, state_names, trajectory_csv, events_json,
figure, claims), the per-scenario <name>_trajectory.csv / <name>_events.json files and
claims.json. Writes, for every completed run, the PNG named by its "figure" field:

- classic.bouncing_ball: height over time, impacts marked, and for a run feeding the
  zeno_time claim the analytic accumulation time as a vertical line;
- classic.impact_chain: the displacements u_i over time (stacked lines) and as a
  ball-index/time map, with the impacts marked;
- any other model: its first states over time.

Needs Debian's python3-numpy and python3-matplotlib (Agg backend, no display). Exit codes:
0 figures written, 3 numpy/matplotlib missing (stride report then notes that the figures were
skipped), 1 bad input.
"""

import csv
import json
import os
import sys

MISSING_MODULES = 3


def read_trajectory(path):
    """Columns of a <name>_trajectory.csv: {"time": [...], "mode": [...], "at_event": [...], state: [...]}."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        columns = {name: [] for name in header}
        for row in reader:
            for name, cell in zip(header, row):
                columns[name].append(cell)
    out = {"header": header}
    for name, cells in columns.items():
        if name == "mode":
            out[name] = cells
        else:
            out[name] = [float(c) if c not in ("",) else float("nan") for c in cells]
    return out


def claims_by_scenario(report_dir):
    path = os.path.join(report_dir, "claims.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        claims = json.load(f)
    result = {}
    for claim in claims:
        result.setdefault(claim.get("scenario", ""), []).append(claim)
    return result


def bouncing_ball_figure(plt, np, run, traj, events, claims, path):
    t = np.array(traj["time"])
    h = np.array(traj["height"])
    fig, ax = plt.subplots(figsize=(8, 3.6), constrained_layout=True)
    ax.plot(t, h, color="tab:blue", lw=1.2, label="height $h(t)$")
    times = [e["time"] for e in events]
    heights = [e["state_before"][0] if e["state_before"] else 0.0 for e in events]
    if times:
        ax.plot(times, heights, "v", color="tab:red", ms=5, label=f"impacts ({len(times)})")
    t_right = t[-1]
    for claim in claims:
        if claim["id"].endswith(".zeno_time") and claim.get("paper") is not None:
            ax.axvline(claim["paper"], color="0.3", ls="--", lw=1,
                       label=f"analytic Zeno time {claim['paper']:.6f} s")
            t_right = max(t_right, claim["paper"] * 1.03)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("height [m]")
    ax.set_title(f"{run['name']}: {run['model']} ({run['status']})")
    ax.set_xlim(t[0], t_right)
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def impact_chain_figure(plt, np, run, traj, events, path):
    t = np.array(traj["time"])
    names = [n for n in run["state_names"] if n.startswith("u")]
    u = np.array([traj[n] for n in names])  # balls × samples
    # The uniform samples only (event rows duplicate times), for the map.
    grid = np.array(traj["at_event"]) == 0
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), constrained_layout=True, sharex=True)
    spacing = max(float(np.nanmax(np.abs(u))) * 2.2, 1e-12)
    cmap = plt.get_cmap("viridis")
    for i, row in enumerate(u):
        ax1.plot(t, row + i * spacing, color=cmap(i / max(len(u) - 1, 1)), lw=0.9)
    ax1.set_yticks([i * spacing for i in range(0, len(u), max(len(u) // 10, 1))])
    ax1.set_yticklabels([names[i] for i in range(0, len(u), max(len(u) // 10, 1))])
    ax1.set_ylabel(f"displacement $u_i$ (offset {spacing:.3g} m per ball)")
    ax1.set_title(f"{run['name']}: {len(u)} balls, {len(events)} impacts ({run['status']})")
    image = ax2.imshow(u[:, grid], aspect="auto", origin="lower", cmap="RdBu_r",
                       extent=[t[grid][0], t[grid][-1], -0.5, len(u) - 0.5],
                       vmin=-np.nanmax(np.abs(u)), vmax=np.nanmax(np.abs(u)))
    if events:
        contact = [int(e["guard"].split("_")[-1]) + 0.5 if e["guard"].startswith("contact_") else np.nan
                   for e in events]
        ax2.plot([e["time"] for e in events], contact, "k.", ms=4, label="impact between i and i+1")
        ax2.legend(loc="upper right", fontsize=8)
    fig.colorbar(image, ax=ax2, label="$u_i$ [m]")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("ball index $i$")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def generic_figure(plt, np, run, traj, path):
    t = np.array(traj["time"])
    fig, ax = plt.subplots(figsize=(8, 3.6), constrained_layout=True)
    for name in run["state_names"][:8]:
        ax.plot(t, traj[name], lw=1, label=name)
    ax.set_xlabel("time [s]")
    ax.set_title(f"{run['name']}: {run['model']} ({run['status']})")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        print("usage: render_report.py REPORT_DIR", file=sys.stderr)
        return 1
    report_dir = argv[1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as error:
        print(f"render_report: {error}; figures skipped", file=sys.stderr)
        return MISSING_MODULES
    try:
        with open(os.path.join(report_dir, "runs.json")) as f:
            runs = json.load(f)
    except (OSError, ValueError) as error:
        print(f"render_report: cannot read runs.json in {report_dir}: {error}", file=sys.stderr)
        return 1
    claims = claims_by_scenario(report_dir)
    for run in runs:
        if not run.get("completed"):
            print(f"render_report: {run['name']}: no trajectory (run failed), no figure", file=sys.stderr)
            continue
        traj = read_trajectory(os.path.join(report_dir, run["trajectory_csv"]))
        with open(os.path.join(report_dir, run["events_json"])) as f:
            events = json.load(f).get("events", [])
        path = os.path.join(report_dir, run["figure"])
        if run["model"] == "classic.bouncing_ball":
            bouncing_ball_figure(plt, np, run, traj, events, claims.get(run["name"], []), path)
        elif run["model"] == "classic.impact_chain":
            impact_chain_figure(plt, np, run, traj, events, path)
        else:
            generic_figure(plt, np, run, traj, path)
        print(f"render_report: wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
