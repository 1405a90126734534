"""Intervals against reference implementations; the BARN score's formula at its edges."""

import math

import numpy as np
import pytest
from scipy import stats
from statsmodels.stats.proportion import proportion_confint

from maapf_mj.bench.stats import barn_score, mean_interval, wilson_interval


@pytest.mark.parametrize("n", [1, 2, 5, 13, 50, 200])
def test_wilson_matches_statsmodels(n):
    for k in range(n + 1):
        e = wilson_interval(k, n)
        lo, hi = proportion_confint(k, n, alpha=0.05, method="wilson")
        assert e.value == k / n and e.n == n
        assert e.low == pytest.approx(lo, abs=1e-12) and e.high == pytest.approx(hi, abs=1e-12)


def test_wilson_interval_contains_the_share():
    # the interval contains p mathematically; rounding put a bound past it at 0 of 7 and 10 of 10
    for n in range(1, 201):
        for k in range(n + 1):
            e = wilson_interval(k, n)
            assert 0.0 <= e.low <= e.value <= e.high <= 1.0, (k, n)


def test_wilson_edges():
    none = wilson_interval(0, 20)
    assert none.low == 0.0 and 0.0 < none.high < 0.2  # not degenerate at 0 successes
    every = wilson_interval(20, 20)
    assert every.high == 1.0 and 0.8 < every.low < 1.0
    empty = wilson_interval(0, 0)
    assert empty.n == 0 and math.isnan(empty.value) and math.isnan(empty.low)
    with pytest.raises(ValueError, match=r"need 0 ≤ successes ≤ n, got 3 of 2"):
        wilson_interval(3, 2)


def test_mean_interval_matches_scipy_t_interval():
    x = np.random.default_rng(1).normal(2.0, 0.5, 37)
    e = mean_interval(list(x) + [math.nan])  # NaN (e.g. no time to goal) is left out
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    assert e.n == 37 and e.value == pytest.approx(x.mean())
    assert e.low == pytest.approx(lo) and e.high == pytest.approx(hi)
    one = mean_interval([3.0])
    assert one.value == 3.0 and math.isnan(one.low) and one.n == 1
    assert mean_interval([]).n == 0


@pytest.mark.parametrize("time, expected", [
    (5.0, 10 / 20),    # faster than 2·OT: clipped up, the best score is 1/2
    (20.0, 10 / 20),   # exactly 2·OT
    (40.0, 10 / 40),   # in between: OT / T
    (80.0, 10 / 80),   # exactly 8·OT
    (500.0, 10 / 80),  # slower than 8·OT: clipped down, a success scores at least 1/8
])
def test_barn_score_clips_time(time, expected):
    assert barn_score(True, time, 10.0) == pytest.approx(expected)


def test_barn_score_failure_and_bad_input():
    assert barn_score(False, 40.0, 10.0) == 0.0
    assert barn_score(False, math.nan, 10.0) == 0.0  # a failed episode needs no time
    with pytest.raises(ValueError, match=r"optimal_time must be > 0 s, got 0.0"):
        barn_score(True, 1.0, 0.0)
