"""Means with 95 % confidence intervals and the three verdicts a claim can get from them.

A claim over n samples (seeds) is decided by the interval of its mean, not by the mean:
"reproduced" when the whole interval says what the paper says, "not reproduced" when the whole
interval says the opposite, "undecided at this n" otherwise (and always for n < 2, where
there is no interval). study_claims turns a stored study's table into the report's claim rows
this way, for the shear study (shear.py) and the compaction study (compaction.py) alike.
Student's t interval: mean ± t(0.975, n - 1) s / sqrt(n), s the sample
standard deviation; it assumes the per-seed values are independent and roughly normal.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import common as c


def _t_cdf(x: float, df: int) -> float:
    """P(T <= x) for Student's t with df degrees of freedom, x >= 0, by Simpson's rule on the
    density (enough for the 95 % quantile to 1e-6)."""
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)
    f = lambda t: c * (1 + t * t / df) ** (-(df + 1) / 2)  # noqa: E731
    n = 2000
    h = x / n
    s = f(0) + f(x) + sum((4 if k % 2 else 2) * f(k * h) for k in range(1, n))
    return 0.5 + s * h / 3


def t_quantile(p: float, df: int) -> float:
    """The p quantile (p in (0.5, 1)) of Student's t, by bisection on its distribution."""
    lo, hi = 0.0, 1.0
    while _t_cdf(hi, df) < p:
        hi *= 2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _t_cdf(mid, df) < p else (lo, mid)
    return 0.5 * (lo + hi)


def mean_interval(values) -> tuple[int, float, float, float]:
    """(n, mean, low, high) of the finite values: the 95 % interval of the mean (low = high =
    NaN for n < 2)."""
    v = [float(x) for x in values if x is not None and math.isfinite(float(x))]
    n = len(v)
    if n == 0:
        return 0, math.nan, math.nan, math.nan
    mean = sum(v) / n
    if n < 2:
        return n, mean, math.nan, math.nan
    s = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1))
    half = t_quantile(0.975, n - 1) * s / math.sqrt(n)
    return n, mean, mean - half, mean + half


def decide_above(low: float, high: float, limit: float):
    """The claim "the mean is above limit": True, False or None (undecided)."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return None
    return True if low > limit else False if high < limit else None


def decide_below(low: float, high: float, limit: float):
    """The claim "the mean is below limit": True, False or None (undecided)."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return None
    return True if high < limit else False if low > limit else None


def decide_within(low: float, high: float, lo: float, hi: float):
    """The claim "the mean lies in [lo, hi]": True when the interval does, False when the
    interval lies wholly outside it, None otherwise."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return None
    if lo <= low and high <= hi:
        return True
    if high < lo or low > hi:
        return False
    return None


VERDICT_WORDS = {True: "reproduced", False: "not reproduced", None: "undecided at this n"}


def study_source(path, table: str, column: str | None = None) -> str:
    """Where a study's table comes from, from the JSON beside it (seed_study.write,
    compaction_study.write): stored in the repository (experiments/paper/results/TABLE), or
    made by this run's `dembond paper --full` (study/TABLE). With `column`: if that column was
    added to the table later from other runs (seed_study.add_runs, the JSON's "added"), those
    runs' date and version too."""
    try:
        p = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return table
    when = str(p.get("started", "?"))[:10]
    # columns added later from other runs (seed_study.add_runs): named with their own date and version
    added = "".join(f"; {column} from later runs, {str(a.get('started', '?'))[:10]}, {a.get('version', '?')}"
                    for a in p.get("added", ()) if column is not None and column in a.get("columns", ()))
    if p.get("stored"):
        return f"stored study, {when}, {p.get('version', '?')}: experiments/paper/results/{table}{added}"
    return f"this run's study (dembond paper --full), {when}: study/{table}{added}"


def largest_size(table: dict):
    """The largest sample (the `disks` column) of a study's table, None without one."""
    sizes = np.asarray(table.get("disks", []), dtype=float)
    sizes = sizes[np.isfinite(sizes)]
    return float(np.max(sizes)) if len(sizes) else None


def study_claims(table: dict, specs, source: str | None, prefix: str = "", counted: bool = True,
                 deciding: float | None = None) -> list:
    """The claim rows of a study's table ({column: array}, as common.read_csv gives it): for
    each sample size on its own (the `disks` column; sizes are not pooled) and each spec
    (column, quantity, paper, decide) whose column the table has, n, the mean, its 95 %
    interval and the verdict decide(low, high) gives (True, False or None: reproduced, not
    reproduced, undecided at this n). decide = None: the number is shown, with no verdict.
    source (None: left out) names the table in each quantity; prefix goes before it; with
    counted = False the verdicts are given in words but not counted in the experiment's; with
    `deciding` (a number of disks) only that size's are counted, the others' given in words
    with the size that decides named."""
    first = next(iter(table.values()), np.zeros(0))
    sizes = np.asarray(table["disks"], dtype=float) if "disks" in table else np.full(len(first), np.nan)
    groups = [(None, np.full(len(sizes), True))] if not np.any(np.isfinite(sizes)) else \
        [(n, sizes == n) for n in sorted(set(sizes[np.isfinite(sizes)].tolist()))]
    out = []
    for disks, rows in groups:
        for column, quantity, paper, decide in specs:
            if column not in table:
                continue
            n, mean, lo, hi = mean_interval(np.asarray(table[column], dtype=float)[rows])
            if n == 0:
                continue
            interval = f"95 % interval {c.fmt(lo)} to {c.fmt(hi)}" if n > 1 else "no interval from one seed"
            size = "" if disks is None else f" at {disks:g} disks"
            where = "" if source is None else f" ({source})"
            short = f"{prefix}{quantity}, {n} seed{'s' if n != 1 else ''}{size}"
            if decide is None:
                out.append(c.claim(short + where, f"mean {c.fmt(mean)}, {interval}", paper, None, short=short))
                continue
            holds = decide(lo, hi)
            aside = deciding is not None and disks != deciding
            if aside:
                where += f", outside the verdict: the study at {deciding:g} disks decides"
            count = counted and not aside
            out.append(c.claim(short + where, f"mean {c.fmt(mean)}, {interval}: {VERDICT_WORDS[holds]}", paper,
                               holds if count else None, short=short, undecided=count))
    return out
