"""Means with 95 % confidence intervals and the three verdicts a claim can get from them.

A claim over n samples (seeds) is decided by the interval of its mean, not by the mean:
"reproduced" when the whole interval says what the paper says, "not reproduced" when the whole
interval says the opposite, "undecided at this n" otherwise (and always for n < 2, where
there is no interval). Student's t interval: mean ± t(0.975, n - 1) s / sqrt(n), s the sample
standard deviation; it assumes the per-seed values are independent and roughly normal.
"""

from __future__ import annotations

import math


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
