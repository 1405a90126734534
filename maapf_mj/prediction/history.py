"""Validation of the histories every predictor takes: positions ``(W, T, 2)`` in metres, sampled
every ``dt`` seconds, oldest first. All checks raise :class:`PredictionError` with one-line
messages; the models themselves can then assume clean input.
"""

from __future__ import annotations

import numpy as np

from maapf_mj.errors import PredictionError

MIN_POINTS = 2
"""Every predictor needs a velocity, hence at least two observed positions."""


def check_histories(histories: np.ndarray, horizon: int) -> np.ndarray:
    """Return ``histories`` as a float64 ``(W, T, 2)`` array after checking it and ``horizon``."""
    check_horizon(horizon)
    arr = np.asarray(histories, dtype=float)
    if arr.ndim != 3 or arr.shape[2] != 2:
        raise PredictionError(f"histories must have shape (W, T, 2), got {arr.shape}")
    n_points = arr.shape[1]
    if n_points == 0:
        raise PredictionError("empty history: a prediction needs at least 2 observed positions")
    if n_points < MIN_POINTS:
        raise PredictionError("one-point history: a prediction needs at least 2 observed positions")
    finite = np.isfinite(arr).all(axis=(1, 2))
    if not finite.all():
        raise PredictionError(f"history {int(np.argmin(finite))} contains NaN or infinite positions")
    return arr


def check_horizon(horizon: int) -> None:
    """``horizon`` must be a positive integer number of steps."""
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
        raise PredictionError(f"horizon must be a positive number of steps, got {horizon!r}")


def check_dt(dt: float) -> float:
    """``dt`` must be a finite positive period in seconds."""
    if not (isinstance(dt, (int, float, np.floating)) and np.isfinite(dt) and dt > 0):
        raise PredictionError(f"dt must be a positive period in seconds, got {dt!r}")
    return float(dt)
