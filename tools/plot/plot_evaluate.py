#!/usr/bin/python3
"""Plot a shoal "evaluate" report (the two-lap test of McDowell 2005, §5.6).

Usage: plot_evaluate.py JSON_PATH OUT_PREFIX

  OUT_PREFIX_distance.png  figs 5.12, 5.14, 5.17, 5.19: leader-follower
      distance against time, one panel per controller (first seed), the
      leader's corners as dotted lines.
  OUT_PREFIX_course.png    figs 5.13, 5.15, 5.18, 5.20: course difference
      against time, the oscillation band shaded.
  OUT_PREFIX_paths.png     fig 5.11: the leader's and the follower's paths.
"""

import sys

from plot_common import need_nonempty_list, PlotError, floats, load_json, main, need, save


def run(plt, path, prefix):
    report = load_json(path, "evaluate")
    runs = need_nonempty_list(report, "runs", "report")
    band = float(report.get("oscillation_band_deg", 5))
    parsed = []
    for i, r in enumerate(runs):
        w = f"report.runs[{i}]"
        s = need(r, "series", w)
        t = floats(need(s, "time_s", w + ".series"), w + ".series.time_s")
        d = floats(need(s, "distance_m", w + ".series"), w + ".series.distance_m")
        c = floats(need(s, "course_diff_deg", w + ".series"), w + ".series.course_diff_deg")
        if not (len(t) == len(d) == len(c)) or not t:
            raise PlotError(f"{w}.series: time, distance and course difference differ in length or are empty")
        turns = floats(s.get("turn_starts_s", []), w + ".series.turn_starts_s")
        parsed.append((str(need(r, "controller", w)), t, d, c, turns, s))
    n = len(parsed)
    for name, ylabel, idx in (("distance", "leader-follower distance [m]", 2), ("course", "course difference [deg]", 3)):
        fig, axes = plt.subplots(n, 1, figsize=(9, 2.2 * n + 0.6), sharex=True, squeeze=False)
        for ax, p in zip(axes[:, 0], parsed):
            ax.plot(p[1], p[idx], lw=0.8, color="#2b83ba")
            for ts in p[4]:
                ax.axvline(ts, color="grey", ls=":", lw=0.7)
            if idx == 3:
                ax.axhspan(-band, band, color="#fdae61", alpha=0.3, lw=0)
            ax.set_title(p[0], fontsize=9, loc="left")
            ax.set_ylabel(ylabel, fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        fig.suptitle(f"two-lap test, course '{report.get('course', '?')}', seed {report.get('first_seed', '?')}", fontsize=10)
        fig.tight_layout()
        save(fig, f"{prefix}_{name}.png")
        plt.close(fig)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.6), squeeze=False)
    for ax, p in zip(axes[0], parsed):
        s = p[5]
        for who, colour, lw in (("leader", "#1a9641", 1.6), ("follower", "#d7191c", 0.8)):
            pts = need(s, who, "series")
            ax.plot(floats(pts["x"], who + ".x"), floats(pts["y"], who + ".y"), color=colour, lw=lw, label=who)
        ax.set_aspect("equal")
        ax.set_title(p[0], fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    save(fig, f"{prefix}_paths.png")
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main("plot_evaluate.py", run))
