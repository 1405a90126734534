"""Constant-velocity Kalman filter (the baseline named by the mission, ``docs/spec.md`` §3).

State ``(x, vx, y, vy)`` (m, m/s); ``F`` and ``H`` are built explicitly (filterpy 2.0.0's
``kinematic_kf`` mixes up the 2-D state order), the process noise is
``filterpy.common.Q_discrete_white_noise(2, dt, process_noise, block_size=2)`` (a piecewise
constant white acceleration of variance ``process_noise`` (m/s²)²), the measurement noise
``R = measurement_noise² I`` (m²).

Initialisation is the two-point start of a diffuse prior: position = the second observation,
velocity = the difference of the first two over ``dt``, with their exact covariance under ``R``.
So two points suffice (the filter is then constant velocity) and an exactly straight, noise-free
track is predicted exactly (every later innovation is zero).

Vectorisation: all windows share ``F, H, Q, R`` and the initial covariance, so the covariance
and gain sequence do not depend on the data. :func:`gain_sequence` runs it once on a
``filterpy.kalman.KalmanFilter`` and the state means of all windows are then updated with those
gains in numpy — the same arithmetic as filterpy's ``predict``/``update`` (the tests check this
against a filterpy filter per window).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter

from maapf_mj.errors import PredictionError

POS = np.array([0, 2])
"""Indices of x and y in the state ``(x, vx, y, vy)``."""


def transition(dt: float) -> np.ndarray:
    """``F``: constant velocity over ``dt`` seconds, state ``(x, vx, y, vy)``."""
    block = np.array([[1.0, dt], [0.0, 1.0]])
    return np.kron(np.eye(2), block)


def measurement() -> np.ndarray:
    """``H``: the sensor measures ``(x, y)``."""
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])


def process_noise_matrix(dt: float, variance: float) -> np.ndarray:
    """``Q`` from filterpy for the state order ``(x, vx, y, vy)``."""
    return Q_discrete_white_noise(dim=2, dt=dt, var=variance, block_size=2, order_by_dim=True)


def initial_state(first: np.ndarray, second: np.ndarray, dt: float) -> np.ndarray:
    """Two-point start ``(W, 2), (W, 2) → (W, 4)``: second position and the velocity between."""
    vel = (second - first) / dt
    return np.stack([second[:, 0], vel[:, 0], second[:, 1], vel[:, 1]], axis=1)


def initial_covariance(dt: float, sigma: float) -> np.ndarray:
    """Covariance of :func:`initial_state` for measurements of standard deviation ``sigma`` (m)."""
    r2 = sigma * sigma
    block = np.array([[r2, r2 / dt], [r2 / dt, 2.0 * r2 / dt**2]])
    return np.kron(np.eye(2), block)


def make_filter(dt: float, process_noise: float, measurement_noise: float) -> KalmanFilter:
    """A filterpy ``KalmanFilter`` with this model's ``F, H, Q, R`` and initial ``P``."""
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.F = transition(dt)
    kf.H = measurement()
    kf.Q = process_noise_matrix(dt, process_noise)
    kf.R = np.eye(2) * measurement_noise**2
    kf.P = initial_covariance(dt, measurement_noise)
    return kf


@functools.lru_cache(maxsize=64)
def gain_sequence(n_points: int, horizon: int, dt: float, process_noise: float,
                  measurement_noise: float) -> tuple[np.ndarray, np.ndarray]:
    """Gains ``(T−2, 4, 2)`` of the updates with observations ``2 … T−1`` and the predicted
    position covariances ``(H, 2, 2)`` (m²) after the last update. Data-independent, cached."""
    kf = make_filter(dt, process_noise, measurement_noise)
    gains = np.empty((n_points - 2, 4, 2))
    for k in range(n_points - 2):
        kf.predict()
        kf.update(np.zeros(2))
        gains[k] = kf.K
    cov = np.empty((horizon, 2, 2))
    for h in range(horizon):
        kf.predict()
        cov[h] = kf.P[np.ix_(POS, POS)]
    gains.setflags(write=False)
    cov.setflags(write=False)
    return gains, cov


def check_noise(name: str, value: float, *, positive: bool) -> None:
    """A noise parameter must be a finite number, > 0 (``positive``) or ≥ 0."""
    ok = isinstance(value, (int, float)) and np.isfinite(value) and (value > 0 if positive else value >= 0)
    if not ok:
        raise PredictionError(f"{name} must be {'> 0' if positive else '≥ 0'}, got {value!r}")


@dataclass(frozen=True, kw_only=True)
class Kalman:
    """Constant-velocity Kalman filter; reports the predicted position covariance."""

    process_noise: float = 0.25
    """Variance (m/s²)² of the white acceleration driving the velocity."""
    measurement_noise: float = 0.1
    """Standard deviation (m) of the position measurements."""

    name = "kf"

    def __post_init__(self) -> None:
        check_noise("process_noise", self.process_noise, positive=False)
        check_noise("measurement_noise", self.measurement_noise, positive=True)

    def predict(self, histories: np.ndarray, horizon: int, dt: float,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Checked ``(W, T, 2)`` histories → positions ``(W, H, 2)`` and covariances
        ``(W, H, 2, 2)`` (a read-only broadcast: equal for all windows)."""
        n_windows, n_points, _ = histories.shape
        gains, cov = gain_sequence(n_points, horizon, float(dt), float(self.process_noise),
                                   float(self.measurement_noise))
        # einsum, not @: (W, 4) @ (4, 4) goes to multi-threaded BLAS, 10x slower here.
        f = transition(dt)
        x = initial_state(histories[:, 0], histories[:, 1], dt)
        for k in range(n_points - 2):
            x = np.einsum("ij,wj->wi", f, x)
            x = x + np.einsum("ij,wj->wi", gains[k], histories[:, k + 2] - x[:, POS])
        out = np.empty((n_windows, horizon, 2))
        for step in range(horizon):
            x = np.einsum("ij,wj->wi", f, x)
            out[:, step] = x[:, POS]
        return out, np.broadcast_to(cov, (n_windows, horizon, 2, 2))
