#!/usr/bin/python3
"""Plot a shoal "formation" report: a line or tree of robots following a leader.

Usage: plot_formation.py JSON_PATH OUT_PREFIX

Writes two PNGs, the counterparts of figures in McDowell (2005), §3.3:

  OUT_PREFIX + "_distance.png"  Fig 3.9, "inter-robot distance during
      formation maneuvering": for every run (one panel per controller,
      stacked, sharing the time axis) the distance of the first five followers
      to their own leaders against time, the lost-leader distance as a dotted
      line and, for formations of more than five followers, the median and
      10-90 % band over all followers.
  OUT_PREFIX + "_paths.png"     Fig 3.10, the formation's trajectories: one
      panel per run side by side, the leader's path in green, the followers'
      paths thin and coloured by robot id, the final positions as dots (the
      leader a green square; in a tree every dot carries its robot id), on a
      10 m grid like the dissertation's figure.

Run with Debian's /usr/bin/python3 (it has matplotlib and numpy).  Prints
nothing on success; on failure prints one line on stderr and exits non-zero.
"""

import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import PlotError, load_json, need, need_list, number, run_main, save  # noqa: E402

PROG = "plot_formation.py"
DPI = 110
SHOWN_FOLLOWERS = 5
MAX_PATH_POINTS = 1500   # per robot in the paths figure
LEADER_GREEN = "#1a9641"










def series(np, values, where):
    """A list of numbers (nulls allowed) as a float array."""
    if not isinstance(values, list):
        raise PlotError(f"{where}: expected a list, got {type(values).__name__}")
    try:
        return np.array([math.nan if v is None else v for v in values], dtype=float)
    except (TypeError, ValueError):
        raise PlotError(f"{where}: expected a list of numbers") from None




def default_leader(formation, follower):
    return follower - 1 if formation == "line" else follower // 2


def parse(np, report):
    """The parts of the report the figures need, checked, as arrays."""
    r = {}
    r["formation"] = need(report, "formation", "report")
    if r["formation"] not in ("line", "tree"):
        raise PlotError(f"report.formation: '{r['formation']}', expected 'line' or 'tree'")
    robots = need(report, "robots", "report")
    if isinstance(robots, bool) or not isinstance(robots, int) or robots < 2:
        raise PlotError(f"report.robots: {json.dumps(robots)[:40]}, expected an integer >= 2")
    r["robots"] = robots
    r["minutes"] = number(need(report, "minutes", "report"), "report.minutes")
    r["leader"] = str(need(report, "leader", "report"))
    r["lost"] = number(need(report, "lost_leader_distance_m", "report"), "report.lost_leader_distance_m")
    settle = report.get("settle_s")
    r["settle"] = number(settle, "report.settle_s") if settle is not None else math.nan

    runs = []
    for i, run in enumerate(need_list(report, "runs", "report")):
        w = f"report.runs[{i}]"
        out = {
            "controller": str(need(run, "controller", w)),
            "mean": number(need(run, "mean_distance", w), w + ".mean_distance"),
            "max": number(need(run, "max_distance", w), w + ".max_distance"),
            "lost_events": need(run, "lost_leader_events", w),
            "collisions": need(run, "collisions", w),
            "sibling": run.get("sibling_min_separation"),
        }
        leader_of = {}
        for k, p in enumerate(need_list(run, "pairs", w)):
            pw = f"{w}.pairs[{k}]"
            for key in ("follower", "leader", "mean", "sd", "min", "max", "final", "lost_events"):
                need(p, key, pw)
            leader_of[p["follower"]] = p["leader"]
        out["leader_of"] = leader_of

        t = series(np, need(run, "time", w), w + ".time")
        dist = need_list(run, "distance", w)
        if len(dist) != robots - 1:
            raise PlotError(f"{w}.distance: {len(dist)} series, expected robots - 1 = {robots - 1}")
        d = [series(np, s, f"{w}.distance[{f}]") for f, s in enumerate(dist)]
        n = min([len(t)] + [len(s) for s in d])
        if n == 0:
            raise PlotError(f"{w}: empty time series")
        out["time"] = t[:n]
        out["distance"] = np.vstack([s[:n] for s in d])

        traj = need_list(run, "trajectory", w)
        if len(traj) != robots:
            raise PlotError(f"{w}.trajectory: {len(traj)} robots, expected {robots}")
        paths = []
        for k, p in enumerate(traj):
            pw = f"{w}.trajectory[{k}]"
            x = series(np, need(p, "x", pw), pw + ".x")
            y = series(np, need(p, "y", pw), pw + ".y")
            m = min(len(x), len(y))
            paths.append((x[:m], y[:m]))
        out["paths"] = paths
        runs.append(out)
    if not runs:
        raise PlotError("report.runs: empty, nothing to plot")
    r["runs"] = runs
    return r




def pair_label(leader, follower):
    if 0 <= leader < 10 and 0 <= follower < 10:
        return f"dist{leader}{follower}"
    return f"dist{leader}-{follower}"


def describe(r):
    what = f"{r['formation']} of {r['robots']} robots"
    if math.isfinite(r["minutes"]):
        what += f", {r['minutes']:g} min"
    return what + f", leader: {r['leader']}"


def plot_distance(np, plt, r, out_path):
    runs = r["runs"]
    nruns = len(runs)
    followers = r["robots"] - 1
    shown = min(SHOWN_FOLLOWERS, followers)
    lost = r["lost"]

    # One y range for all panels so the controllers compare at a glance; a
    # follower that wanders far off is clipped at 3 x the lost-leader distance.
    peak = 0.0
    for run in runs:
        d = run["distance"][:shown]
        if np.isfinite(d).any():
            peak = max(peak, float(np.nanmax(d)))
    top = 1.05 * peak if peak > 0 else 1.0
    if math.isfinite(lost) and lost > 0:
        top = max(1.2 * lost, min(top, 3.0 * lost))

    height = max(4.5, 1.3 + 2.5 * nruns)
    fig, axes = plt.subplots(nruns, 1, figsize=(8, height), sharex=True, sharey=True, squeeze=False)
    axes = axes[:, 0]
    colors = plt.get_cmap("tab10").colors
    for ax, run in zip(axes, runs):
        t = run["time"]
        d = run["distance"]
        if math.isfinite(r["settle"]) and r["settle"] > 0:
            ax.axvspan(t[0], min(r["settle"], t[-1]), facecolor="none", edgecolor="0.82", hatch="///",
                       linewidth=0, label="settling (not in the statistics)")
        if followers > shown:
            finite = np.isfinite(d).any(axis=0)
            lo = np.full(d.shape[1], np.nan)
            med = np.full(d.shape[1], np.nan)
            hi = np.full(d.shape[1], np.nan)
            if finite.any():
                lo[finite], med[finite], hi[finite] = np.nanpercentile(d[:, finite], [10, 50, 90], axis=0)
            ax.fill_between(t, lo, hi, color="0.55", alpha=0.18, linewidth=0,
                            label=f"10\u201390 % of all {followers} followers")
            ax.plot(t, med, color="0.35", linewidth=1.2, label=f"median of all {followers}")
        for f in range(1, shown + 1):
            lead = run["leader_of"].get(f, default_leader(r["formation"], f))
            ax.plot(t, d[f - 1], color=colors[(f - 1) % len(colors)], linewidth=0.9,
                    label=pair_label(lead, f))
        if math.isfinite(lost):
            ax.axhline(lost, color="#c0392b", linestyle=":", linewidth=1.6, label="lost leader")
        title = (f"{run['controller']}: mean {run['mean']:.2f} m, max {run['max']:.2f} m, "
                 f"{run['lost_events']} lost-leader events")
        if r["formation"] == "tree" and isinstance(run["sibling"], (int, float)) \
                and not isinstance(run["sibling"], bool):
            title += f", closest siblings {run['sibling']:.2f} m"
        ax.set_title(title, fontsize=10)
        ax.set_ylabel("distance to leader [m]")
        ax.grid(True, alpha=0.35)
        ax.set_xlim(t[0], t[-1])
        ax.set_ylim(0, top)
        shown_d = d[:shown]
        if np.isfinite(shown_d).any() and float(np.nanmax(shown_d)) > top:
            ax.text(0.995, 0.97, f"off scale above {top:.0f} m (peak {float(np.nanmax(shown_d)):.0f} m)",
                    transform=ax.transAxes, ha="right", va="top", fontsize=8, color="0.3",
                    bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor="0.8", alpha=0.9))
    axes[-1].set_xlabel("time [s]")
    handles, labels = axes[0].get_legend_handles_labels()
    def legend_rank(label):
        if label.startswith("dist"):
            return 0
        return {"lost leader": 1}.get(label, 2)
    order = sorted(range(len(labels)), key=lambda i: (legend_rank(labels[i]), i))
    handles = [handles[i] for i in order]
    labels = [labels[i] for i in order]
    legend_rows = math.ceil(len(handles) / 5)
    fig.legend(handles, labels, loc="lower center", ncol=min(5, len(handles)), fontsize=8.5,
               frameon=False, columnspacing=1.4, handlelength=2.2)
    fig.suptitle(f"Inter-robot distance during formation maneuvering\n"
                 f"{describe(r)}", fontsize=11.5)
    fig.tight_layout(rect=(0, (0.05 + 0.2 * legend_rows) / height, 1, 1))
    try:
        save(fig, out_path, DPI)
    finally:
        plt.close(fig)


def nice_grid_step(span):
    """10 m like the dissertation's figure, coarser (a multiple of 10) for big areas."""
    step = 10.0
    for s in (10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000):
        step = float(s)
        if span / step <= 14:
            break
    return step


def thin(np, x, y):
    n = len(x)
    if n <= MAX_PATH_POINTS:
        return x, y
    idx = np.unique(np.append(np.linspace(0, n - 1, MAX_PATH_POINTS).astype(int), n - 1))
    return x[idx], y[idx]


def last_finite(np, x, y):
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return None
    k = int(np.flatnonzero(ok)[-1])
    return float(x[k]), float(y[k])


def plot_paths(np, plt, r, out_path):
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MultipleLocator

    runs = r["runs"]
    nruns = len(runs)
    robots = r["robots"]
    tree = r["formation"] == "tree"

    # Same limits in every panel, framed on the leaders' paths: a follower that
    # lost its leader and drove off would otherwise shrink the formation to a dot.
    # Such followers are counted in the panel title instead.
    xs = np.concatenate([run["paths"][0][0] for run in runs] + [np.array([np.nan])])
    ys = np.concatenate([run["paths"][0][1] for run in runs] + [np.array([np.nan])])
    if not (np.isfinite(xs).any() and np.isfinite(ys).any()):
        raise PlotError("no finite trajectory points to plot")
    x0, x1 = float(np.nanmin(xs)), float(np.nanmax(xs))
    y0, y1 = float(np.nanmin(ys)), float(np.nanmax(ys))
    span = max(x1 - x0, y1 - y0, 1.0)
    margin = max(0.05 * span, float(r.get("lost_leader_distance_m", 10.0)))
    step = nice_grid_step(span + 2 * margin)

    # Size the figure to the data's aspect so equal axes do not leave wide gaps.
    width = max(8.0, 4.2 * nruns)
    aspect = (y1 - y0 + 2 * margin) / (x1 - x0 + 2 * margin)
    panel = (width - 0.9) / nruns - 0.35
    height = min(7.0, max(3.8, panel * aspect + 1.7))
    fig, axes = plt.subplots(1, nruns, figsize=(width, height), sharex=True, sharey=True, squeeze=False)
    axes = axes[0]
    cmap = plt.get_cmap("plasma")
    def follower_color(i):
        return cmap(0.05 + 0.8 * (i - 1) / max(1, robots - 2))
    for ax, run in zip(axes, runs):
        for i in range(robots - 1, 0, -1):
            x, y = thin(np, *run["paths"][i])
            ax.plot(x, y, color=follower_color(i), linewidth=0.6, alpha=0.75, zorder=2)
        x, y = thin(np, *run["paths"][0])
        ax.plot(x, y, color=LEADER_GREEN, linewidth=2.0, zorder=3)
        for i in range(robots - 1, -1, -1):
            end = last_finite(np, *run["paths"][i])
            if end is None:
                continue
            if i == 0:
                ax.plot(*end, marker="s", markersize=8, color=LEADER_GREEN, markeredgecolor="black",
                        markeredgewidth=0.7, zorder=6, linestyle="none")
            else:
                ax.plot(*end, marker="o", markersize=5, color=follower_color(i), markeredgecolor="black",
                        markeredgewidth=0.5, zorder=5, linestyle="none")
        gone = 0
        for i in range(1, robots):
            end = last_finite(np, *run["paths"][i])
            if end is not None and not (x0 - margin <= end[0] <= x1 + margin and y0 - margin <= end[1] <= y1 + margin):
                gone += 1
        title = f"{run['controller']}: mean {run['mean']:.2f} m, {run['collisions']} collisions"
        if gone:
            title += f"\n{gone} follower(s) drove out of view"
        ax.set_title(title, fontsize=10)
        ax.set_aspect("equal", adjustable="box")
        ax.xaxis.set_major_locator(MultipleLocator(step))
        ax.yaxis.set_major_locator(MultipleLocator(step))
        ax.grid(True, alpha=0.4)
        ax.set_xlabel("x [m]")
    axes[0].set_xlim(x0 - margin, x1 + margin)
    axes[0].set_ylim(y0 - margin, y1 + margin)
    axes[0].set_ylabel("y [m]")

    last = robots - 1
    handles = [
        Line2D([], [], color=LEADER_GREEN, linewidth=2.0, label="leader (robot 0)"),
        Line2D([], [], color=follower_color(1), linewidth=1.0,
               label="follower 1" if last == 1 else f"followers 1\u2013{last} (colour by id)"),
        Line2D([], [], marker="s", color=LEADER_GREEN, markeredgecolor="black", linestyle="none",
               label="leader at the end"),
        Line2D([], [], marker="o", color=follower_color(last), markeredgecolor="black",
               linestyle="none", markersize=5, label="followers at the end"),
    ]
    if last > 1:
        handles.insert(2, Line2D([], [], color=follower_color(last), linewidth=1.0, label=f"follower {last}"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8.5, frameon=False,
               columnspacing=1.2, handlelength=1.8)
    fig.suptitle(f"Formation trajectories: {describe(r)}", fontsize=11.5)
    fig.tight_layout(rect=(0, 0.35 / height, 1, 1))
    if tree:
        fig.canvas.draw()  # settle the equal-aspect boxes before placing labels in screen space
        for ax, run in zip(axes, runs):
            label_final_positions(np, ax, run["paths"])
    try:
        save(fig, out_path, DPI)
    finally:
        plt.close(fig)


def label_final_positions(np, ax, paths):
    """Robot ids beside the final dots, nudged so that close robots stay legible."""
    ends = [last_finite(np, *p) for p in paths]
    to_px = ax.transData.transform
    px_per_pt = ax.figure.dpi / 72.0
    dots = [to_px(e) if e is not None else None for e in ends]
    taken = [(d[0] - 4 * px_per_pt, d[1] - 4 * px_per_pt, d[0] + 4 * px_per_pt, d[1] + 4 * px_per_pt)
             for d in dots if d is not None]
    angles = [math.radians(a) for a in (45, 135, -45, -135, 90, -90, 0, 180, 22, 158, -22, -158, 68, 112, -68, -112)]
    def free(box):
        return all(box[2] <= b[0] or box[0] >= b[2] or box[3] <= b[1] or box[1] >= b[3] for b in taken)
    for i, (end, dot) in enumerate(zip(ends, dots)):
        if end is None:
            continue
        w = (5 * len(str(i)) + 3) * px_per_pt
        h = 9 * px_per_pt
        choice = None
        for radius in (8, 14, 21, 30, 40):
            for a in angles:
                cx = dot[0] + radius * px_per_pt * math.cos(a)
                cy = dot[1] + radius * px_per_pt * math.sin(a)
                box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
                if free(box):
                    choice = (radius, a, box)
                    break
            if choice:
                break
        if choice is None:
            choice = (8, angles[0], None)
        radius, a, box = choice
        if box is not None:
            taken.append(box)
        offset = (radius * math.cos(a), radius * math.sin(a))
        arrow = dict(arrowstyle="-", color="0.4", linewidth=0.5, shrinkA=0, shrinkB=2.5) if radius > 8 else None
        ax.annotate(str(i), end, xytext=offset, textcoords="offset points", fontsize=8, ha="center",
                    va="center", zorder=7, arrowprops=arrow,
                    bbox=dict(boxstyle="round,pad=0.12", facecolor="white", edgecolor="none", alpha=0.75))


def main(argv):
    if len(argv) != 3:
        raise PlotError("usage: plot_formation.py JSON_PATH OUT_PREFIX")
    report = load_json(argv[1], "formation", kind_required=False)
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    try:
        r = parse(np, report)
    except PlotError as e:
        raise PlotError(f"{argv[1]}: {e}") from None
    prefix = argv[2]
    plot_distance(np, plt, r, prefix + "_distance.png")
    plot_paths(np, plt, r, prefix + "_paths.png")


if __name__ == "__main__":
    run_main(PROG, main)
