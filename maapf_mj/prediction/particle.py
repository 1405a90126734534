"""Constant-velocity particle filter (the paper's third predictor, ``docs/spec.md`` §3).

Same motion and sensor model as :mod:`~maapf_mj.prediction.kalman` (``F``, filterpy's ``Q``,
``R``, the two-point start), but inferred by sampling: particles ``(x, vx, y, vy)`` drawn from
the start distribution, propagated with process noise, weighted by the Gaussian likelihood of
each observation and resampled with systematic resampling whenever the effective sample size
falls below ``resample_threshold · particles``. The prediction is the exact predictive
distribution of the weighted particles under the linear model: the weighted mean of the particles
moved ``H`` steps at constant velocity, and their weighted spread plus the accumulated process
noise ``Σ_k F^k Q F^kᵀ`` as covariance (propagating the particles with sampled noise instead
would only add Monte-Carlo error to the mean).

Reproducibility: all randomness comes from the ``np.random.Generator`` handed to
:meth:`ParticleFilter.predict` (the registry seeds it), never from the global ``np.random``
state. :func:`systematic_resample` is filterpy's ``systematic_resample`` over windows, in a
numba kernel, with the uniform offset passed in explicitly (the tests check it index for index
against filterpy, which draws the offset from the global state).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numba import njit

from maapf_mj.errors import PredictionError
from maapf_mj.prediction.kalman import (POS, check_noise, initial_covariance, initial_state,
                                        process_noise_matrix, transition)

_TINY = np.finfo(float).tiny
CHUNK_PARTICLES = 1 << 15
"""Windows are filtered in chunks of about this many particles in total, so that one state
plane (256 KiB) stays in cache: 2.7x faster than 2^19 on ETH/UCY (benchmarks/bench_predictors)."""


def systematic_resample(weights: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Indices ``(W, N)`` chosen by systematic resampling of each row of ``weights`` ``(W, N)``
    with uniform offsets ``offsets`` ``(W,)`` in ``[0, 1)``; index for index filterpy's
    ``systematic_resample`` when its ``random()`` returns the same offset.

    filterpy walks the positions ``(u + i)/N`` and the cumulative weights ``c_j`` (``np.cumsum``,
    a sequential sum) in a Python loop, giving position ``i`` the first ``j`` with
    ``(u + i)/N < c_j``; the kernel walks them the same way, over every window, except that the
    positions left when the weights sum to just under 1 go to the last index (where filterpy
    runs off the end). ``tests/test_prediction_models.py`` compares it with filterpy and with the
    vectorised closed form it replaced.
    """
    return _systematic_resample(np.ascontiguousarray(weights, dtype=np.float64),
                                np.ascontiguousarray(offsets, dtype=np.float64))


@njit(cache=True, nogil=True)
def _systematic_resample(weights, offsets):  # pragma: no cover - compiled
    n_windows, n = weights.shape
    out = np.empty((n_windows, n), dtype=np.intp)
    for w in range(n_windows):
        u, c, i = offsets[w], 0.0, 0
        for j in range(n):
            c += weights[w, j]
            while i < n and (j == n - 1 or (u + i) / n < c):
                out[w, i] = j
                i += 1
    return out


def _sqrt_psd(matrix: np.ndarray) -> np.ndarray:
    """A factor ``L`` ``(n, rank)`` with ``L Lᵀ = matrix`` for a symmetric PSD matrix (filterpy's
    ``Q`` has rank 2 of 4, so only 2 normal draws per particle and step are needed)."""
    vals, vecs = np.linalg.eigh(matrix)
    keep = vals > 1e-12 * max(vals.max(), np.finfo(float).tiny)
    return vecs[:, keep] * np.sqrt(vals[keep])


@functools.lru_cache(maxsize=32)
def _model(dt: float, process_noise: float, measurement_noise: float) -> tuple[np.ndarray, ...]:
    """``Q``, its factor, the start covariance's factor and ``F`` of the model, read-only: the
    same for every prediction of a predictor, so computed once (filterpy's ``Q`` and two
    eigendecompositions were a third of an online prediction's time)."""
    noise = process_noise_matrix(dt, process_noise)
    model = (noise, _sqrt_psd(noise), _sqrt_psd(initial_covariance(dt, measurement_noise)),
             transition(dt))
    for a in model:
        a.setflags(write=False)
    return model


@functools.lru_cache(maxsize=32)
def _noise_sums(dt: float, process_noise: float, measurement_noise: float,
                horizon: int) -> np.ndarray:
    """``(H, 2, 2)`` read-only: the position block of ``Σ_{k<h} F^k Q F^kᵀ`` for ``h = 1 … H``
    (``q_sum ← F q_sum Fᵀ + Q``), the same for every prediction, so computed once."""
    noise, _, _, f = _model(dt, process_noise, measurement_noise)
    q_sum, out = np.zeros((4, 4)), np.empty((horizon, 2, 2))
    for h in range(horizon):
        q_sum = f @ q_sum @ f.T + noise
        out[h] = q_sum[np.ix_(POS, POS)]
    out.setflags(write=False)
    return out


@dataclass(frozen=True, kw_only=True)
class ParticleFilter:
    """Bootstrap particle filter with constant-velocity particles; reports the covariance."""

    particles: int = 200
    process_noise: float = 0.25
    """Variance (m/s²)² of the white acceleration (as the Kalman filter)."""
    measurement_noise: float = 0.1
    """Standard deviation (m) of the position measurements (as the Kalman filter)."""
    resample_threshold: float = 0.5
    """Resample when the effective sample size drops below this fraction of ``particles``."""

    name = "pf"

    def __post_init__(self) -> None:
        if isinstance(self.particles, bool) or not isinstance(self.particles, int) \
                or self.particles < 2:
            raise PredictionError(f"particles must be an integer ≥ 2, got {self.particles!r}")
        check_noise("process_noise", self.process_noise, positive=False)
        check_noise("measurement_noise", self.measurement_noise, positive=True)
        if not 0.0 <= self.resample_threshold <= 1.0:
            raise PredictionError(f"resample_threshold must be in [0, 1], "
                                  f"got {self.resample_threshold!r}")

    def predict(self, histories: np.ndarray, horizon: int, dt: float,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Checked ``(W, T, 2)`` histories → positions ``(W, H, 2)``, covariances ``(W, H, 2, 2)``."""
        n_windows = histories.shape[0]
        pos = np.empty((n_windows, horizon, 2))
        cov = np.empty((n_windows, horizon, 2, 2))
        chunk = max(1, CHUNK_PARTICLES // self.particles)
        for lo in range(0, n_windows, chunk):
            hi = min(lo + chunk, n_windows)
            pos[lo:hi], cov[lo:hi] = self._filter(histories[lo:hi], horizon, dt, rng)
        return pos, cov

    def _filter(self, hist: np.ndarray, horizon: int, dt: float,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        # State as components (4, W, N): every operation is elementwise on (W, N) planes.
        n_windows, n_points, _ = hist.shape
        n = self.particles
        _, q, p0, _ = _model(dt, self.process_noise, self.measurement_noise)
        x = initial_state(hist[:, 0], hist[:, 1], dt).T[:, :, None] \
            + _correlated(rng, p0, n_windows, n)
        logw = np.zeros((n_windows, n))
        inv_r2 = 1.0 / self.measurement_noise**2
        for k in range(2, n_points):
            _move(x, dt)
            if q.shape[1]:
                x += _correlated(rng, q, n_windows, n)
            dx = x[0] - hist[:, k, 0, None]
            dy = x[2] - hist[:, k, 1, None]
            logw = logw - 0.5 * inv_r2 * (dx * dx + dy * dy)
            logw -= logw.max(axis=1, keepdims=True)
            w = np.exp(logw)
            w /= w.sum(axis=1, keepdims=True)
            ess = 1.0 / np.einsum("wn,wn->w", w, w)
            redo = np.flatnonzero(ess < self.resample_threshold * n)
            if redo.size:
                index = systematic_resample(w[redo], rng.random(redo.size))
                x[:, redo] = x[:, redo[:, None], index]
                w[redo] = 1.0 / n
            logw = np.log(np.maximum(w, _TINY))
        w = np.exp(logw)
        w /= w.sum(axis=1, keepdims=True)
        # The predictive distribution of the weighted particles under the linear model, exactly:
        # mean Σ w F^h x, covariance (spread of F^h x) + Σ_{k<h} F^k Q F^kᵀ — no sampling noise.
        q_pos = _noise_sums(dt, self.process_noise, self.measurement_noise, horizon)
        pos = np.empty((n_windows, horizon, 2))
        cov = np.empty((n_windows, horizon, 2, 2))
        for h in range(horizon):
            _move(x, dt)
            xy = x[POS]  # (2, W, N)
            mean = np.einsum("wn,dwn->wd", w, xy)
            dev = xy - mean.T[:, :, None]
            pos[:, h] = mean
            cov[:, h] = np.einsum("wn,dwn,ewn->wde", w, dev, dev) + q_pos[h]
        return pos, cov


def _correlated(rng: np.random.Generator, factor: np.ndarray, n_windows: int,
                n: int) -> np.ndarray:
    """Zero-mean draws ``(4, W, N)`` with covariance ``factor factorᵀ``."""
    e = rng.standard_normal((factor.shape[1], n_windows * n))
    return (factor @ e).reshape(factor.shape[0], n_windows, n)


def _move(x: np.ndarray, dt: float) -> None:
    """``x ← F x`` (constant velocity over ``dt``) in place on states ``(4, W, N)``."""
    x[0] += dt * x[1]
    x[2] += dt * x[3]
