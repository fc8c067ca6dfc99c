#!/usr/bin/python3
"""Plot the robustness part of a shoal "study" report (shoal study --part robustness).

Usage: plot_robustness.py JSON_PATH OUT_PREFIX

  OUT_PREFIX_courses.png     held followers per learner x course, one panel
      per condition given (the first condition, the baseline, on the left).
  OUT_PREFIX_conditions.png  per learner x condition: the fraction of
      followers holding on the worst course of the set (courses set aside
      apart), and the median turn reversals per minute.
"""

import math
import sys

from plot_common import PlotError, load_json, main, need, need_list, number, save


def cube(report):
    r = need(report, "robustness", "report")
    courses = [str(c) for c in need_list(r, "courses", "robustness")]
    aside = [bool(a) for a in need_list(r, "aside", "robustness")]
    if len(aside) != len(courses) or not courses:
        raise PlotError("robustness: courses and aside differ in length or are empty")
    conditions = [str(need(c, "name", f"robustness.conditions[{i}]"))
                  for i, c in enumerate(need_list(r, "conditions", "robustness"))]
    learners, held, rev = [], [], []
    for i, row in enumerate(need_list(r, "learners", "robustness")):
        w = f"robustness.learners[{i}]"
        learners.append(str(need(row, "learner", w)))
        conds = need_list(row, "conditions", w)
        if len(conds) != len(conditions):
            raise PlotError(f"{w}.conditions: expected {len(conditions)}, got {len(conds)}")
        h, v = [], []
        for ci, c in enumerate(conds):
            cells = need_list(c, "courses", f"{w}.conditions[{ci}]")
            if len(cells) != len(courses):
                raise PlotError(f"{w}.conditions[{ci}].courses: expected {len(courses)}, got {len(cells)}")
            frac, runs = [], []
            for j, cell in enumerate(cells):
                cw = f"{w}.conditions[{ci}].courses[{j}]"
                n = number(need(cell, "followers", cw), cw + ".followers")
                frac.append(number(need(cell, "held", cw), cw + ".held") / n if n > 0 else math.nan)
                if not aside[j]:
                    runs += [number(x, cw) for x in need_list(cell, "turn_reversals_per_min", cw)]
            h.append(frac)
            runs = sorted(x for x in runs if not math.isnan(x))
            mid = len(runs) // 2
            v.append((runs[mid] if len(runs) % 2 else 0.5 * (runs[mid - 1] + runs[mid])) if runs else math.nan)
        held.append(h)
        rev.append(v)
    if not learners or not conditions:
        raise PlotError("robustness: no learners or no conditions")
    return courses, aside, conditions, learners, held, rev


def annotate(ax, values, fmt):
    for y, row in enumerate(values):
        for x, v in enumerate(row):
            if not math.isnan(v):
                ax.text(x, y, fmt(v), ha="center", va="center", fontsize=6,
                        color="white" if v < 0.45 else "black")


def run(plt, path, prefix):
    courses, aside, conditions, learners, held, rev = cube(load_json(path, "study"))
    cmap = plt.get_cmap("RdYlGn")
    labels = [c + (" *" if a else "") for c, a in zip(courses, aside)]
    n = len(conditions)
    cols = min(n, 5)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols + 1, 0.32 * len(learners) * rows + 2.2 * rows),
                             squeeze=False)
    for k in range(rows * cols):
        ax = axes[k // cols][k % cols]
        if k >= n:
            ax.axis("off")
            continue
        grid = [h[k] for h in held]
        ax.imshow(grid, vmin=0, vmax=1, cmap=cmap, aspect="auto")
        annotate(ax, grid, lambda v: f"{v * 10:.0f}" if v * 10 == round(v * 10) else f"{v:.2f}")
        ax.set_title(conditions[k], fontsize=8)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=6)
        ax.set_yticks(range(len(learners)))
        ax.set_yticklabels(learners if k % cols == 0 else [], fontsize=7)
    fig.suptitle("fraction of followers holding, per learner x course (* set aside while tuning)", fontsize=9)
    fig.tight_layout()
    save(fig, f"{prefix}_courses.png")
    plt.close(fig)

    worst = [[min((f for f, a in zip(h[ci], aside) if not a), default=math.nan) for ci in range(n)] for h in held]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(1.2 * n + 6, 0.35 * len(learners) + 2.4))
    a1.imshow(worst, vmin=0, vmax=1, cmap=cmap, aspect="auto")
    annotate(a1, worst, lambda v: f"{v:.1f}")
    a1.set_title("followers holding on the worst course (fraction)", fontsize=8)
    logs = [[math.log10(1 + v) if not math.isnan(v) else math.nan for v in r] for r in rev]
    a2.imshow(logs, vmin=0, vmax=3, cmap=cmap.reversed(), aspect="auto")
    for y, r in enumerate(rev):
        for x, v in enumerate(r):
            if not math.isnan(v):
                a2.text(x, y, f"{v:.0f}" if v >= 10 else f"{v:.1f}", ha="center", va="center", fontsize=6)
    a2.set_title("median turn reversals per minute", fontsize=8)
    for ax in (a1, a2):
        ax.set_xticks(range(n))
        ax.set_xticklabels(conditions, rotation=60, ha="right", fontsize=7)
        ax.set_yticks(range(len(learners)))
    a1.set_yticklabels(learners, fontsize=7)
    a2.set_yticklabels([])
    fig.tight_layout()
    save(fig, f"{prefix}_conditions.png")
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main("plot_robustness.py", run))
