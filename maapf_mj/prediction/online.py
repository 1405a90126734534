"""The online predictor: timestamped observations in, the next ``H`` positions out.

A simulator feeds one obstacle's observations one at a time (:meth:`Predictor.observe`), with
irregular timestamps, gaps and noise, and asks for a prediction at any time
(:meth:`Predictor.predict`). The predictor resamples what it has seen onto its own ``dt`` grid
and hands that history to the same batch model as :func:`maapf_mj.prediction.predict_batch`
(a batch of one), so online and offline results are the same computation.

Resampling (:func:`resample`): the grid ends at the latest observation,
``t_k = t_last − k·dt`` for ``k = n−1 … 0``, with ``n = ⌊(t_last − t_first)/dt⌋ + 1`` capped at
``history`` points; each grid position is the linear interpolation between the two observations
around ``t_k`` (so a gap is bridged by a straight segment). When all observations span less
than one ``dt`` (just detected) the grid has the two points ``t_last − dt`` and ``t_last``,
the earlier one extrapolated back along the line through the first and the latest observation —
a constant-velocity estimate, so a prediction is available from the second observation on.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from maapf_mj.errors import PredictionError
from maapf_mj.prediction.history import MIN_POINTS, check_dt, check_horizon

TIME_EPS = 1e-9
"""Seconds: observations closer than this in time are the same instant (the later replaces)."""


@dataclass(frozen=True, slots=True)
class Prediction:
    """Predicted positions of one obstacle.

    ``times`` ``(H,)`` absolute s (``t_last + dt … t_last + H·dt``), ``positions`` ``(H, 2)`` m,
    ``cov`` ``(H, 2, 2)`` m² position covariance (Kalman and particle filters) or ``None``.
    """

    times: np.ndarray
    positions: np.ndarray
    cov: np.ndarray | None = None


def resample(times: np.ndarray, xy: np.ndarray, dt: float, history: int) -> np.ndarray:
    """Observations ``times`` ``(N,)`` increasing, ``xy`` ``(N, 2)`` → positions ``(n, 2)`` on the
    ``dt`` grid ending at ``times[-1]`` (see the module docstring). Needs ``N ≥ 2``."""
    span = times[-1] - times[0]
    n = min(history, max(MIN_POINTS, int(math.floor(span / dt + TIME_EPS)) + 1))
    grid = times[-1] - dt * np.arange(n - 1, -1, -1)
    lo = np.clip(np.searchsorted(times, grid, side="right") - 1, 0, len(times) - 2)
    hi = lo + 1
    before = grid < times[0]
    hi[before] = len(times) - 1  # extrapolate along the first-to-latest line
    frac = ((grid - times[lo]) / (times[hi] - times[lo]))[:, None]
    return xy[lo] + frac * (xy[hi] - xy[lo])


class Observations:
    """One obstacle's timestamped positions, as far back as a ``history``-point grid of step
    ``dt`` reaches (plus one before it to interpolate from), and that grid's resampled history
    (:func:`resample`), computed once per observation however often it is asked for. Several
    predictors of one obstacle may share one (:class:`Predictor`'s ``observations``: the
    tracker's four per mover do), each observation then recorded once for all of them."""

    def __init__(self, *, dt: float, history: int = 16) -> None:
        if isinstance(history, bool) or not isinstance(history, int) or history < MIN_POINTS:
            raise PredictionError(f"history must be an integer ≥ {MIN_POINTS}, got {history!r}")
        self.dt = check_dt(dt)
        self.history = history
        self._times: deque[float] = deque()
        self._xy: deque[np.ndarray] = deque()
        self._count = 0
        self._resampled: np.ndarray | None = None
        """:meth:`resampled_history` (read-only) until the next observation."""

    @property
    def count(self) -> int:
        """Observations received since construction or the last :meth:`reset`."""
        return self._count

    @property
    def last_time(self) -> float:
        """s, the time of the latest observation."""
        return self._times[-1]

    def reset(self) -> None:
        """Forget every observation."""
        self._times.clear()
        self._xy.clear()
        self._count = 0
        self._resampled = None

    def observe(self, t: float, xy) -> None:
        """Record position ``xy`` (m) observed at time ``t`` (s); times must not decrease."""
        point = np.asarray(xy, dtype=float)
        if point.shape != (2,):
            raise PredictionError(f"observation must be an (x, y) pair, got shape {point.shape}")
        if not (math.isfinite(t) and np.isfinite(point).all()):
            raise PredictionError(f"observation at t={t} s is not finite: {point.tolist()}")
        if self._times and t < self._times[-1] - TIME_EPS:
            raise PredictionError(f"observation at t={t} s is earlier than the previous one "
                                  f"at t={self._times[-1]} s")
        if self._times and t <= self._times[-1] + TIME_EPS:
            self._times.pop()
            self._xy.pop()
        self._times.append(float(t))
        self._xy.append(point)
        self._count += 1
        self._resampled = None
        # Keep the observations the grid can reach, plus one before them to interpolate from.
        oldest = t - (self.history - 1) * self.dt
        while len(self._times) > 2 and self._times[1] <= oldest + TIME_EPS:
            self._times.popleft()
            self._xy.popleft()

    def resampled_history(self) -> np.ndarray:
        """The history ``(n, 2)`` a model sees now, read-only (raises before two distinct
        observations)."""
        if self._resampled is None:
            if len(self._times) < MIN_POINTS:
                which = "no observations" if not self._times else "one observation"
                raise PredictionError(f"cannot predict from {which}: a prediction needs at "
                                      f"least 2 observed positions")
            self._resampled = resample(np.array(self._times), np.array(self._xy), self.dt,
                                       self.history)
            self._resampled.setflags(write=False)
        return self._resampled


class Predictor:
    """One obstacle's online predictor around a batch model (built by ``make_predictor``).
    ``observations``: an :class:`Observations` of the same ``dt`` and ``history`` shared with
    other predictors of the obstacle (an observation recorded by any of them is every one's);
    default: its own."""

    def __init__(self, model, *, dt: float, seed: int = 0, history: int = 16,
                 observations: Observations | None = None) -> None:
        self.model = model
        self.seed = seed
        if observations is None:
            observations = Observations(dt=dt, history=history)
        elif (observations.dt, observations.history) != (check_dt(dt), history):
            raise PredictionError(f"shared observations are on a grid of {observations.history} "
                                  f"points {observations.dt:g} s apart, not {history!r} points "
                                  f"{dt!r} s apart")
        self.observations = observations
        self.dt, self.history = observations.dt, observations.history

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def n_observations(self) -> int:
        """Observations received since construction or the last :meth:`reset`."""
        return self.observations.count

    def reset(self) -> None:
        """Forget every observation (e.g. the obstacle left the sensor range)."""
        self.observations.reset()

    def observe(self, t: float, xy) -> None:
        """Record position ``xy`` (m) observed at time ``t`` (s); times must not decrease."""
        self.observations.observe(t, xy)

    def resampled_history(self) -> np.ndarray:
        """The history ``(n, 2)`` the model sees now (raises before two distinct observations)."""
        return self.observations.resampled_history()

    def predict(self, horizon: int) -> Prediction:
        """The next ``horizon`` positions, ``dt`` apart, after the latest observation."""
        check_horizon(horizon)
        hist = self.resampled_history()[None]
        positions, cov = self.model.predict(hist, horizon, self.dt,
                                            np.random.default_rng(self.seed))
        times = self.observations.last_time + self.dt * np.arange(1, horizon + 1)
        return Prediction(times=times, positions=positions[0],
                          cov=None if cov is None else np.array(cov[0]))
