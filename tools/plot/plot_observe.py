#!/usr/bin/python3
"""Plot a run of `shoal observe` (its observe.json).

Usage: plot_observe.py OBSERVE_JSON OUT_PREFIX

  OUT_PREFIX_timeline.png  the surprise rate against its threshold, and the
      graph distance to the goal, over the run; the observer's escapes shaded.
  OUT_PREFIX_graph.png     the cluster graph: each cluster at its mean
      readings (left minus right ear, relative; intensity over the memory's
      loudest), sized by how often the run was located there; edges coloured
      by the action that began them, postulated ones dashed.
"""

import math
import sys

from plot_common import PlotError, floats, load_json, main, need, need_list, number, save

ACTION_COLOURS = {-1: "#2b83ba", 0: "#999999", 1: "#d7191c"}
KIND_STYLE = {
    "experienced": dict(facecolor="#444444", edgecolor="#444444"),
    "confirmed": dict(facecolor="#1a9641", edgecolor="#1a9641"),
    "postulated": dict(facecolor="none", edgecolor="#fdae61"),
    "discarded": dict(facecolor="none", edgecolor="#bbbbbb"),
}


def timeline(plt, report, prefix, where):
    series = need(report, "series", where)
    t = floats(need_list(series, "time_s", f"{where}.series"), f"{where}.series.time_s")
    rate = floats(need_list(series, "surprise_rate", f"{where}.series"), f"{where}.series.surprise_rate")
    progress = floats(need_list(series, "progress", f"{where}.series"), f"{where}.series.progress")
    escaping = floats(need_list(series, "escaping", f"{where}.series"), f"{where}.series.escaping")
    if not (len(t) == len(rate) == len(progress) == len(escaping)) or len(t) < 2:
        raise PlotError(f"{where}.series: expected lists of one length, at least 2")
    threshold = number(need(report, "surprise_threshold", where), f"{where}.surprise_threshold")
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    a1.plot(t, rate, lw=1.0, color="black", label="surprise rate")
    a1.axhline(threshold, color="#d7191c", lw=0.8, ls="--", label=f"threshold {threshold:g}")
    a1.set_ylabel("departing predictions")
    a1.set_ylim(0, max(1e-3, max(rate) * 1.1, threshold * 1.5))
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    a2.plot(t, [math.nan if p < 0 else p for p in progress], lw=0.8, color="#2b83ba")
    a2.set_ylabel("graph distance to goal")
    a2.set_xlabel("time [s]")
    a2.grid(alpha=0.3)
    for ax in (a1, a2):
        start = None
        for k, e in enumerate(escaping + [0]):
            if e and start is None:
                start = t[k]
            elif not e and start is not None:
                ax.axvspan(start, t[min(k, len(t) - 1)], color="#fdae61", alpha=0.3, lw=0)
                start = None
    fig.suptitle(f"{report.get('controller', '?')} with its observer on '{report.get('course', '?')}'", fontsize=9)
    fig.tight_layout()
    save(fig, f"{prefix}_timeline.png")
    plt.close(fig)


def graph(plt, report, prefix, where):
    g = need(report, "graph", where)
    nodes = need_list(g, "nodes", f"{where}.graph")
    edges = need_list(g, "edges", f"{where}.graph")
    if not nodes:
        raise PlotError(f"{where}.graph.nodes: empty")
    xy = []
    for k, n in enumerate(nodes):
        w = f"{where}.graph.nodes[{k}]"
        xy.append((number(need(n, "left", w), w) - number(need(n, "right", w), w), number(need(n, "intensity", w), w)))
    fig, ax = plt.subplots(figsize=(7, 6))
    most = max(1, max(int(need(e, "count", f"{where}.graph.edges")) for e in edges)) if edges else 1
    for k, e in enumerate(edges):
        w = f"{where}.graph.edges[{k}]"
        a, b = int(need(e, "from", w)), int(need(e, "to", w))
        if not (0 <= a < len(nodes) and 0 <= b < len(nodes)):
            raise PlotError(f"{w}: node out of range")
        if a == b:
            continue
        colour = ACTION_COLOURS.get(int(need(e, "action", w)), "black")
        alpha = 0.15 + 0.6 * math.sqrt(int(need(e, "count", w)) / most)
        ax.plot([xy[a][0], xy[b][0]], [xy[a][1], xy[b][1]], color=colour, lw=0.6, alpha=alpha,
                ls="--" if e.get("postulated") else "-")
    visits = [int(n.get("visits", 0)) for n in nodes]
    top = max(1, max(visits))
    for k, n in enumerate(nodes):
        style = KIND_STYLE.get(n.get("kind"), KIND_STYLE["experienced"])
        size = 8 + 120 * math.sqrt(visits[k] / top)
        ax.scatter([xy[k][0]], [xy[k][1]], s=size, linewidths=0.8, zorder=3, **style)
        if n.get("goal"):
            ax.scatter([xy[k][0]], [xy[k][1]], s=220, marker="*", color="#ffd700", edgecolor="black", zorder=4)
    for action, colour in ACTION_COLOURS.items():
        ax.plot([], [], color=colour, label={-1: "left", 0: "straight", 1: "right"}[action])
    for kind, style in KIND_STYLE.items():
        ax.scatter([], [], s=30, label=kind, **style)
    ax.legend(fontsize=7, loc="best")
    ax.set_xlabel("left - right (relative to the louder ear)")
    ax.set_ylabel("intensity (over the memory's loudest)")
    ax.grid(alpha=0.3)
    ax.set_title(f"cluster graph of {report.get('memory', '?')}: size = ticks located there", fontsize=8)
    fig.tight_layout()
    save(fig, f"{prefix}_graph.png")
    plt.close(fig)


def run(plt, path, prefix):
    report = load_json(path, "observe")
    timeline(plt, report, prefix, path)
    graph(plt, report, prefix, path)


if __name__ == "__main__":
    sys.exit(main("plot_observe.py", run))
