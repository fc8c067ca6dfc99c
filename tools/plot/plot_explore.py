#!/usr/bin/python3
"""Plot a shoal "explore" report (figs 5.2-5.3 of McDowell 2005).

Usage: plot_explore.py JSON_PATH OUT_PREFIX

  OUT_PREFIX_paths.png  one panel per explorer: the robot's path (first seed)
      coloured by the trend of the intensity it heard (green rising, blue
      stable, red dropping, orange fluctuating, as fig 5.8), the source's path
      in black, and the information-rich zone as a dashed circle.
"""

import sys

from plot_common import need_nonempty_list, TREND_COLOURS, TREND_NAMES, PlotError, floats, load_json, main, need, parts, save


def run(plt, path, prefix):
    report = load_json(path, "explore")
    runs = need_nonempty_list(report, "runs", "report")
    radius = float(report.get("info_radius_m", 3))
    n = len(runs)
    fig, axes = plt.subplots(1, n, figsize=(4.4 * n, 4.4), squeeze=False)
    for ax, (i, r) in zip(axes[0], enumerate(runs)):
        w = f"report.runs[{i}].first"
        first = need(r, "first", f"report.runs[{i}]")
        robot = need(first, "robot", w)
        x, y = floats(robot["x"], w + ".robot.x"), floats(robot["y"], w + ".robot.y")
        inten = floats(need(first, "intensity", w), w + ".intensity")
        if not (len(x) == len(y) == len(inten)) or len(x) < 2:
            raise PlotError(f"{w}: robot path and intensity differ in length or are too short")
        cls = parts(need(first, "part", w), len(inten), w + ".part")
        for k in range(len(x) - 1):
            ax.plot(x[k:k + 2], y[k:k + 2], color=TREND_COLOURS[cls[k]], lw=1.0)
        src = need(first, "source", w)
        sx, sy = floats(src["x"], w + ".source.x"), floats(src["y"], w + ".source.y")
        ax.plot(sx, sy, color="black", lw=1.2)
        ax.add_patch(plt.Circle((sx[-1], sy[-1]), radius, fill=False, ls="--", color="grey"))
        ax.plot(sx[-1], sy[-1], "k*", ms=10)
        ax.set_aspect("equal")
        ax.set_title(f"{r.get('explorer', '?')}: {100 * float(r.get('in_zone_median', 0)):.0f} % in zone", fontsize=9)
        ax.grid(alpha=0.3)
    for c, name in zip(TREND_COLOURS, TREND_NAMES):
        axes[0, 0].plot([], [], color=c, label=name)
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save(fig, f"{prefix}_paths.png")
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main("plot_explore.py", run))
