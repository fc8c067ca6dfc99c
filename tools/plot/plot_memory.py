#!/usr/bin/python3
"""Plot a recent memory (CSV from `shoal memory csv`), as figs 5.2, 5.3, 5.8.

Usage: plot_memory.py CSV_PATH OUT_PREFIX

  OUT_PREFIX_intensity.png  intensity against time coloured by trend, and the
      action taken (left / straight / right) beneath it.
  OUT_PREFIX_path.png       the path coloured by trend (only when the memory
      has the simulator's ground-truth poses).
"""

import csv
import sys

from plot_common import TREND_COLOURS, TREND_NAMES, PlotError, main, parts, save


def run(plt, path, prefix):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise PlotError(f"{path}: cannot read: {e}") from None
    if len(rows) < 2:
        raise PlotError(f"{path}: fewer than two pairs")
    try:
        t = [float(r["time"]) for r in rows]
        inten = [float(r["intensity"]) for r in rows]
        act = [int(r["action"]) for r in rows]
        poses = "x" in rows[0]
        x = [float(r["x"]) for r in rows] if poses else []
        y = [float(r["y"]) for r in rows] if poses else []
        cls = parts([r["part"] for r in rows], len(rows), f"{path}: column part")
    except (KeyError, ValueError) as e:
        raise PlotError(f"{path}: bad column: {e}") from None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 4.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for k in range(len(t) - 1):
        a1.plot(t[k:k + 2], inten[k:k + 2], color=TREND_COLOURS[cls[k]], lw=1.0)
    a1.set_ylabel("intensity (mean of ears)")
    a1.grid(alpha=0.3)
    for c, name in zip(TREND_COLOURS, TREND_NAMES):
        a1.plot([], [], color=c, label=name)
    a1.legend(fontsize=7)
    a2.step(t, act, where="post", lw=0.8, color="black")
    a2.set_yticks([-1, 0, 1], ["left", "straight", "right"])
    a2.set_xlabel("time [s]")
    fig.tight_layout()
    save(fig, f"{prefix}_intensity.png")
    plt.close(fig)
    if poses:
        fig, ax = plt.subplots(figsize=(5, 5))
        for k in range(len(x) - 1):
            ax.plot(x[k:k + 2], y[k:k + 2], color=TREND_COLOURS[cls[k]], lw=1.0)
        ax.plot(x[0], y[0], "ko", ms=4)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_title("path coloured by intensity trend", fontsize=9)
        fig.tight_layout()
        save(fig, f"{prefix}_path.png")
        plt.close(fig)


if __name__ == "__main__":
    sys.exit(main("plot_memory.py", run))
