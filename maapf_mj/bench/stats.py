"""Interval estimates and the BARN score: the arithmetic of the benchmark tables. Pure numpy/scipy."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

Z95 = float(stats.norm.ppf(0.975))
"""Two-sided 95 % normal quantile (1.959963…)."""


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its 95 % interval ``[low, high]`` and the sample size ``n``.

    With ``n == 0`` every field but ``n`` is NaN.
    """

    value: float
    low: float
    high: float
    n: int


def wilson_interval(successes: int, n: int, z: float = Z95) -> Estimate:
    """The share ``successes / n`` with its Wilson score interval (Wilson 1927).

    Unlike the normal (Wald) interval it stays inside [0, 1] and is not degenerate at 0 or n
    successes; it equals ``statsmodels.stats.proportion.proportion_confint(method="wilson")``.
    """
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 ≤ successes ≤ n, got {successes} of {n}")
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # The interval contains p exactly; rounding can put a bound a few ulps past it (0 of 7,
    # 10 of 10), which matplotlib rejects as a negative error bar.
    return Estimate(p, min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)), n)


def mean_interval(values: Sequence[float], confidence: float = 0.95) -> Estimate:
    """The mean of the finite ``values`` with its Student-t interval; NaNs are left out.

    A single value has no spread to estimate: it reports ``low = high = NaN``.
    """
    x = np.asarray(values, dtype=np.float64)
    x = x[np.isfinite(x)]
    n = int(x.size)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    m = float(x.mean())
    if n == 1:
        return Estimate(m, math.nan, math.nan, 1)
    half = float(stats.t.ppf(0.5 + confidence / 2, n - 1)) * float(x.std(ddof=1)) / math.sqrt(n)
    return Estimate(m, m - half, m + half, n)


def barn_score(success: bool, time: float, optimal_time: float) -> float:
    """BARN challenge score ``success · OT / clip(T, 2·OT, 8·OT)`` (Perille et al. 2020).

    ``time`` (s) is the traversal time ``T``, ``optimal_time`` (s) the optimal time ``OT``
    (reference path length / max speed). A success scores between 1/8 and 1/2; a failure 0.
    """
    if not optimal_time > 0:
        raise ValueError(f"optimal_time must be > 0 s, got {optimal_time}")
    if not success:
        return 0.0
    if not time >= 0:
        raise ValueError(f"time must be ≥ 0 s for a success, got {time}")
    return optimal_time / min(max(time, 2 * optimal_time), 8 * optimal_time)
