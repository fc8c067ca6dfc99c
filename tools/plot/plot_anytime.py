#!/usr/bin/env python3
"""The changing-environment experiment's table and timeline, from the runs of
tools/changing-environment: per arm OUT/ARM/{world.trace, robot-*.log,
memory-robot*.pb via shoal memory csv}. One-line errors, exit 2.

usage: plot_anytime.py OUT ROBOT LEADER FAULT_S ARM...
"""

import csv
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import PlotError  # noqa: E402

DT = 0.02
LOST_M = 10.0
SETTLE_S = 30.0


def distances(trace, robot, leader):
    pos = {}
    out = []
    with open(trace, encoding="utf-8") as f:
        for line in f:
            t, i, x, y = line.split()[:4]
            t, i = int(t), int(i)
            if i in (robot, leader):
                pos[i] = (float(x), float(y))
                if i == max(robot, leader) and robot in pos and leader in pos:
                    (ax, ay), (bx, by) = pos[robot], pos[leader]
                    out.append((t * DT, math.hypot(ax - bx, ay - by)))
    if not out:
        raise PlotError(f"{trace}: no poses of robots {robot} and {leader}")
    return out


def line_mean(trace, fault_tick):
    """Mean distance of every follower to the robot ahead of it in the line
    (robot i follows i - 1), over the ticks from the fault on: what a
    recovery costs the others, beside what it gains the robot."""
    pos, total, n, tick = {}, 0.0, 0, None

    def close():
        nonlocal total, n
        if tick is not None and tick >= fault_tick and len(pos) > 1:
            ids = sorted(pos)
            for i in ids[1:]:
                if i - 1 in pos:
                    (ax, ay), (bx, by) = pos[i], pos[i - 1]
                    total += math.hypot(ax - bx, ay - by)
                    n += 1

    with open(trace, encoding="utf-8") as f:
        for line in f:
            t, i, x, y = line.split()[:4]
            if int(t) != tick:
                close()
                tick, pos = int(t), {}
            pos[int(i)] = (float(x), float(y))
    close()
    return total / n if n else None


def stats(series, lo, hi):
    d = [v for t, v in series if lo <= t < hi]
    lost, was = 0, False
    for v in d:
        if v > LOST_M and not was:
            lost += 1
        was = v > LOST_M
    return {"mean_m": sum(d) / len(d) if d else None, "lost_events": lost}


def events(log, fault_tick):
    ev = []
    pat = re.compile(r"\] (noticed goal failure at tick (\d+)|controller v(\d+) \((.*)\) active at tick (\d+)|"
                     r"rolled back v\d+ at tick (\d+).*as v(\d+)|kept v(\d+) at tick (\d+))")
    with open(log, encoding="utf-8") as f:
        for line in f:
            m = pat.search(line)
            if not m:
                continue
            if m.group(2):
                ev.append(("noticed", int(m.group(2)), None))
            elif m.group(3):
                ev.append(("active", int(m.group(5)), int(m.group(3))))
            elif m.group(6):
                ev.append(("rolled back", int(m.group(6)), int(m.group(7))))
            else:
                ev.append(("kept", int(m.group(9)), int(m.group(8))))
    noticed = [t for k, t, _ in ev if k == "noticed" and t >= fault_tick]
    runs = [t for k, t, _ in ev if k == "active" and t >= fault_tick]
    return ev, (noticed[0] - fault_tick) * DT if noticed else None, (runs[0] - fault_tick) * DT if runs else None


def worst_pair(world_json):
    with open(world_json, encoding="utf-8") as f:
        w = json.load(f)
    p = max(w["pairs"], key=lambda p: p["mean"])
    return p["follower"], p["mean"]


def goal_metric(memory_csv):
    level, out = None, []
    a = 1 - math.exp(-DT / 1.0)
    with open(memory_csv, encoding="utf-8") as f:
        for r in csv.DictReader(f):
            x = float(r["intensity"])
            level = x if level is None else level + a * (x - level)
            out.append((float(r["time"]), level))
    return out


def main(argv):
    if len(argv) < 6:
        raise PlotError(__doc__.strip().splitlines()[-1])
    out, robot, leader, fault_s, arms = argv[1], int(argv[2]), int(argv[3]), float(argv[4]), argv[5:]
    fault_tick = round(fault_s / DT)
    rows = []
    timelines = {}
    for arm in arms:
        d = os.path.join(out, arm)
        series = distances(os.path.join(d, "world.trace"), robot, leader)
        end = series[-1][0] + DT
        ev, noticed, running = events(os.path.join(d, f"robot-{robot}.log"), fault_tick)
        wf, wm = worst_pair(os.path.join(d, "world.json"))
        before, after = stats(series, SETTLE_S, fault_s), stats(series, fault_s, end)
        rows.append({"arm": arm, "noticed_after_s": noticed, "new_controller_after_s": running,
                     "before": before, "after": after, "worst_pair": {"follower": wf, "mean_m": wm},
                     "line_mean_after_m": line_mean(os.path.join(d, "world.trace"), fault_tick),
                     "controllers_run": sum(1 for k, *_ in ev if k == "active") - 1,
                     "rollbacks": sum(1 for k, *_ in ev if k == "rolled back")})
        mem = os.path.join(d, f"memory-robot{robot}.csv")
        timelines[arm] = (series, goal_metric(mem) if os.path.exists(mem) else [], ev)
    with open(os.path.join(out, "anytime.json"), "w", encoding="utf-8") as f:
        json.dump({"kind": "anytime", "robot": robot, "fault_s": fault_s, "arms": rows}, f, indent=1)
    fmt = lambda v, p="%.2f": "-" if v is None else p % v  # noqa: E731
    print("| arm | noticed after [s] | new controller after [s] | robot %d mean d before / after [m] | lost-leader before / after | controllers run | rollbacks | worst pair (follower: mean m) | every follower after [m] |" % robot)
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['arm']} | {fmt(r['noticed_after_s'], '%.1f')} | {fmt(r['new_controller_after_s'], '%.1f')} | "
              f"{fmt(r['before']['mean_m'])} / {fmt(r['after']['mean_m'])} | {r['before']['lost_events']} / "
              f"{r['after']['lost_events']} | {r['controllers_run']} | {r['rollbacks']} | "
              f"{r['worst_pair']['follower']}: {r['worst_pair']['mean_m']:.2f} | {fmt(r['line_mean_after_m'])} |")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(no matplotlib: no timeline plot)")
        return 0
    fig, axes = plt.subplots(len(arms), 1, figsize=(10, 2.6 * len(arms)), sharex=True, squeeze=False)
    for ax, arm in zip(axes[:, 0], arms):
        series, goal, ev = timelines[arm]
        ax.plot([t for t, _ in series], [v for _, v in series], color="0.6", lw=0.8, label=f"distance to robot {leader} [m]")
        ax.set_ylabel("m")
        ax.axvline(fault_s, color="k", ls="--", lw=0.8)
        ax2 = ax.twinx()
        if goal:
            ax2.semilogy([t for t, _ in goal], [max(v, 1e-4) for _, v in goal], color="tab:blue", lw=0.8,
                         label="goal metric (level)")
        for k, t, v in ev:
            c = {"noticed": "tab:orange", "active": "tab:green", "rolled back": "tab:red", "kept": "tab:purple"}[k]
            ax.axvline(t * DT, color=c, lw=0.8, alpha=0.8)
            if v is not None:
                ax.text(t * DT, ax.get_ylim()[1] * 0.9, f"v{v}", color=c, fontsize=7, rotation=90)
        ax.set_title(f"{arm}: robot {robot} (orange noticed, green new controller, red rolled back, purple kept)",
                     fontsize=9)
    axes[-1, 0].set_xlabel("simulated time [s]")
    fig.tight_layout()
    png = os.path.join(out, "anytime_timeline.png")
    fig.savefig(png, dpi=110)
    print(f"timeline: {png}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except (PlotError, OSError, ValueError, KeyError) as e:
        print(f"plot_anytime: {e}", file=sys.stderr)
        sys.exit(2)
