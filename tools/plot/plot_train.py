#!/usr/bin/python3
"""Plot a shoal "train-sim" report: the growth of a follower network.

Usage: plot_train.py JSON_PATH OUT_PREFIX

Writes OUT_PREFIX + ".png", the counterpart of Fig 3.8 of McDowell (2005),
"distance between leader and best follower in population" against the
generation of the elite genetic algorithm.  Every training session's best
curve is drawn thin and faint, the mean over sessions of the best curve thick,
and the mean over sessions of the population mean dashed.  For the seek task
the y value is the seek cost (mean distance minus the area bonus, in metres)
instead of the follow distance.

Run with Debian's /usr/bin/python3 (it has matplotlib and numpy).  Prints
nothing on success; on failure prints one line on stderr and exits non-zero.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import PlotError, load_json, need, need_list, number, run_main, save  # noqa: E402

PROG = "plot_train.py"












def parse(report):
    """The parts of the report the figure needs, as plain Python values."""
    r = {}
    r["task"] = need(report, "task", "report")
    if r["task"] not in ("follow", "seek"):
        raise PlotError(f"report.task: '{r['task']}', expected 'follow' or 'seek'")
    r["population"] = need(report, "population", "report")
    r["generations"] = need(report, "generations", "report")
    r["mutation_rate"] = number(need(report, "mutation_rate", "report"), "report.mutation_rate")
    r["collisions"] = bool(need(report, "collisions", "report"))
    r["validation"] = number(need(report, "validation", "report"), "report.validation")
    r["chosen_session"] = need(report, "chosen_session", "report")

    sessions = []
    for i, s in enumerate(need_list(report, "sessions", "report")):
        where = f"report.sessions[{i}]"
        hist = need_list(s, "history", where)
        gens, best, mean = [], [], []
        for k, h in enumerate(hist):
            hw = f"{where}.history[{k}]"
            gens.append(number(need(h, "generation", hw), hw + ".generation"))
            best.append(number(need(h, "best", hw), hw + ".best"))
            mean.append(number(need(h, "mean", hw), hw + ".mean"))
        sessions.append({
            "seed": need(s, "seed", where),
            "gen": gens, "best": best, "mean": mean,
            "final_best": number(need(s, "final_best", where), where + ".final_best"),
            "validation": number(need(s, "validation", where), where + ".validation"),
            "stalled": bool(need(s, "stalled", where)),
        })
    if not sessions:
        raise PlotError("report.sessions: empty, nothing to plot")

    curve = {"gen": [], "best": [], "mean": [], "sessions": []}
    for k, c in enumerate(need_list(report, "mean_curve", "report")):
        cw = f"report.mean_curve[{k}]"
        curve["gen"].append(number(need(c, "generation", cw), cw + ".generation"))
        curve["best"].append(number(need(c, "best", cw), cw + ".best"))
        curve["mean"].append(number(need(c, "mean", cw), cw + ".mean"))
        curve["sessions"].append(int(number(need(c, "sessions", cw), cw + ".sessions")))
    if not curve["gen"] and len(sessions) > 1:
        raise PlotError("report.mean_curve: empty, nothing to plot")
    r["sessions"] = sessions
    r["curve"] = curve
    return r




def finite_max(values):
    vals = [v for v in values if math.isfinite(v)]
    return max(vals) if vals else math.nan


def finite_min(values):
    vals = [v for v in values if math.isfinite(v)]
    return min(vals) if vals else math.nan


def plot(r, out_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sessions = r["sessions"]
    n = len(sessions)
    follow = r["task"] == "follow"
    if n == 1:
        s = sessions[0]
        best_x, best_y, mean_y = s["gen"], s["best"], s["mean"]
        best_label = "best follower" if follow else "best seeker"
    else:
        best_x, best_y, mean_y = r["curve"]["gen"], r["curve"]["best"], r["curve"]["mean"]
        who = "follower" if follow else "seeker"
        best_label = f"best {who}, mean of {n} sessions"
    if not best_x:
        raise PlotError("no generations to plot")

    # y range: keep the best curves readable; the population mean may run off
    # the top (it is secondary), which the legend says.
    top_best = finite_max(best_y)
    session_best_max = finite_max([v for s in sessions for v in s["best"]]) if n > 1 else top_best
    if not math.isfinite(top_best):
        raise PlotError("every best value is null or non-finite")
    top = max(1.5 * top_best, 1.05 * session_best_max if math.isfinite(session_best_max) else 0.0)
    low_data = finite_min([v for s in sessions for v in s["best"]] + list(best_y) + list(mean_y))
    bottom = 0.0 if not math.isfinite(low_data) or low_data >= 0 else low_data - 0.05 * (top - low_data)
    if top <= bottom:
        top = bottom + 1.0
    mean_max = finite_max(mean_y)
    mean_clipped = math.isfinite(mean_max) and mean_max > top

    fig, ax = plt.subplots(figsize=(8, 4.5))
    if n > 1:
        for i, s in enumerate(sessions):
            ax.plot(s["gen"], s["best"], color="#4c72b0", alpha=0.28, linewidth=0.8,
                    label="best of each session" if i == 0 else None, zorder=2)
        chosen = r["chosen_session"]
        if isinstance(chosen, int) and not isinstance(chosen, bool) and 0 <= chosen < n:
            c = sessions[chosen]
            ax.plot(c["gen"], c["best"], color="#2a3f6b", alpha=0.9, linewidth=1.0, linestyle="-",
                    label=f"chosen session (seed {c['seed']})", zorder=3)
    mean_label = "population mean" + (f" (clipped above {top:.3g})" if mean_clipped else "")
    ax.plot(best_x, mean_y, color="#dd8452", linestyle="--", linewidth=1.4, alpha=0.85,
            label=mean_label, zorder=2)
    ax.plot(best_x, best_y, color="#1f4e9c", linewidth=2.6, label=best_label, zorder=4)

    counts = r["curve"]["sessions"]
    if n > 1 and counts and min(counts) < max(counts):
        # Stalled sessions stop early; say where the mean starts to rest on fewer.
        for g, k in zip(r["curve"]["gen"], counts):
            if k < max(counts):
                ax.axvline(g, color="0.5", linewidth=0.8, linestyle=":", zorder=1)
                ax.text(g, 0.22, f"{max(counts)} \u2192 {k} sessions ", rotation=90,
                        transform=ax.get_xaxis_transform(), ha="right", va="bottom",
                        fontsize=8, color="0.35")
                break

    ax.set_xlim(min(best_x), max(max(best_x), max((max(s["gen"]) for s in sessions if s["gen"]), default=0)))
    ax.set_ylim(bottom, top)
    ax.set_xlabel("generation")
    ax.set_ylabel("average distance to leader [m]" if follow else "seek cost [m]")
    mutation = r["mutation_rate"] * 100
    what = "follower" if follow else "seeker"
    title = (f"Growing a {what} (population {r['population']}, mutation {mutation:.0f} %, "
             f"{n} session{'s' if n != 1 else ''})")
    unit = " m"  # the seek cost is a distance too (mean distance minus an area bonus)
    note = [f"collisions {'on' if r['collisions'] else 'off'}"]
    if math.isfinite(r["validation"]):
        note.append(f"validation of the chosen network: {r['validation']:.2f}{unit}")
    stalled = sum(1 for s in sessions if s["stalled"])
    if stalled:
        note.append(f"{stalled} of {n} session{'s' if n != 1 else ''} stalled")
    ax.set_title(title + "\n", fontsize=12)
    ax.text(0.5, 1.015, ", ".join(note), transform=ax.transAxes, ha="center", va="bottom",
            fontsize=9, color="0.35")
    ax.grid(True, alpha=0.35)
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: -handles[i].get_zorder())
    ax.legend([handles[i] for i in order], [labels[i] for i in order],
              loc="upper right", fontsize=9, framealpha=0.9)

    fig.tight_layout()
    try:
        save(fig, out_path)
    finally:
        plt.close(fig)


def main(argv):
    if len(argv) != 3:
        raise PlotError("usage: plot_train.py JSON_PATH OUT_PREFIX")
    report = load_json(argv[1], "train-sim", kind_required=False)
    try:
        r = parse(report)
    except PlotError as e:
        raise PlotError(f"{argv[1]}: {e}") from None
    plot(r, argv[2] + ".png")


if __name__ == "__main__":
    run_main(PROG, main)
