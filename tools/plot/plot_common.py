"""Shared by shoal's plot scripts: one-line errors, JSON loading, fig 5.8's colours."""

import json
import math
import os
import sys
import tempfile


class PlotError(Exception):
    """A problem with the input or the output, reported as one line."""


def load_json(path, kind, kind_required=True):
    """The report at `path`, which must say it is of `kind` (or, unless
    kind_required, say nothing of its kind)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            report = json.load(f)
    except FileNotFoundError:
        raise PlotError(f"{path}: no such file") from None
    except json.JSONDecodeError as e:
        raise PlotError(f"{path}: bad JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise PlotError(f"{path}: cannot read: {e}") from None
    if not isinstance(report, dict):
        raise PlotError(f"{path}: expected a JSON object at the top level")
    got = report.get("kind")
    if (got is None and kind_required) or (got is not None and got != kind):
        raise PlotError(f"{path}: kind is '{got}', expected '{kind}'")
    return report


def need(obj, key, where):
    if not isinstance(obj, dict):
        raise PlotError(f"{where}: expected an object, got {type(obj).__name__}")
    if key not in obj:
        raise PlotError(f"{where}: missing key '{key}'")
    return obj[key]


def need_list(obj, key, where):
    value = need(obj, key, where)
    if not isinstance(value, list):
        raise PlotError(f"{where}.{key}: expected a list, got {type(value).__name__}")
    return value


def need_nonempty_list(obj, key, where):
    value = need_list(obj, key, where)
    if not value:
        raise PlotError(f"{where}.{key}: empty")
    return value


def number(value, where):
    """A JSON number as float; null (how the report writes NaN/inf) is NaN."""
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PlotError(f"{where}: expected a number, got {json.dumps(value)[:40]}")
    return float(value)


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
    """Writes the figure to `path` atomically: a failure leaves no half file."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise PlotError(f"{folder}: no such folder for the plots")
    fd, tmp = tempfile.mkstemp(prefix=".plot-", suffix=".png.tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=dpi)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def run_main(prog, main):
    """Runs main(sys.argv) as a script's entry point: warnings off, any
    failure one line on stderr and exit 1."""
    import warnings
    warnings.simplefilter("ignore")
    try:
        main(sys.argv)
    except Exception as e:  # one line, never a traceback
        print(one_line(prog, e), file=sys.stderr)
        sys.exit(1)


def one_line(prog, e):
    """How every script reports a failure: one line on stderr, never a traceback."""
    if isinstance(e, PlotError):
        return f"{prog}: {' '.join(str(e).split())}"
    return f"{prog}: {type(e).__name__}: {' '.join(str(e).split())}"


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
