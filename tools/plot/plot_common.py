"""Shared by shoal's plot scripts: one-line errors, JSON loading, fig 5.8's colours."""

import json
import math
import os
import sys
import tempfile


class PlotError(Exception):
    """A problem with the input or the output, reported as one line."""


def load_json(path, kind):
    try:
        with open(path, "r", encoding="utf-8") as f:
            report = json.load(f)
    except FileNotFoundError:
        raise PlotError(f"{path}: no such file") from None
    except json.JSONDecodeError as e:
        raise PlotError(f"{path}: bad JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
    if not isinstance(report, dict) or report.get("kind") != kind:
        raise PlotError(f"{path}: expected a '{kind}' report")
    return report


def need(obj, key, where):
    if not isinstance(obj, dict) or key not in obj:
        raise PlotError(f"{where}: missing key '{key}'")
    return obj[key]


def floats(values, where):
    if not isinstance(values, list):
        raise PlotError(f"{where}: expected a list")
    try:
        return [math.nan if v is None else float(v) for v in values]
    except (TypeError, ValueError):
        raise PlotError(f"{where}: expected a list of numbers") from None


def parts(values, n, where):
    """Fig 5.8's colour index per sample, as the C++ learner cut the memory
    (0 rising, 1 stable, 2 dropping, 3 fluctuating): one rule, not two."""
    try:
        out = [int(v) for v in values]
    except (TypeError, ValueError):
        raise PlotError(f"{where}: expected a list of parts 0-3") from None
    if len(out) != n or any(not 0 <= v <= 3 for v in out):
        raise PlotError(f"{where}: expected {n} parts, each 0-3")
    return out


TREND_COLOURS = ["#1a9641", "#2b83ba", "#d7191c", "#fdae61"]
TREND_NAMES = ["rising", "stable", "dropping", "fluctuating"]


def save(fig, path, dpi=110):
    """Writes atomically: a reader never sees half a PNG."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".plot-", suffix=".png", dir=folder)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def main(prog, run):
    if len(sys.argv) != 3:
        print(f"usage: {prog} INPUT OUT_PREFIX", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        run(plt, sys.argv[1], sys.argv[2])
    except PlotError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 1
    except ImportError as e:
        print(f"{prog}: {e} (install python3-matplotlib)", file=sys.stderr)
        return 1
    return 0
