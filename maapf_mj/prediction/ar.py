"""Autoregressive prediction (the paper's predictor, ``docs/spec.md`` §3).

Per coordinate ``x_t = c + Σ_{i=1..p} a_i x_{t−i} + e_t`` is fitted by ordinary least squares on
the history (the regression rows are ``t = p … T−1``, exactly as
``statsmodels.tsa.ar_model.AutoReg(x, lags=p, trend="c")``) and rolled forward ``H`` steps,
feeding predictions back in. All series (windows × 2 coordinates) are fitted at once with a
batched pseudo-inverse.

Numerics: each series is centred and scaled before the fit (the model with a constant is
equivariant under ``x → (x − m)/s``; coefficients are mapped back). Singular directions (an
exactly straight or constant track, where ``[1, x_{t−1}, x_{t−2}]`` is rank deficient) are cut
at :data:`RCOND`; the minimum-norm solution still fits such a track exactly and so extrapolates
it exactly.

Explosive fits: on short noisy histories (8 pedestrian points give 6 regression rows for 3
unknowns) many fits have a characteristic root outside the unit circle and grow geometrically
when rolled forward (ADE of 10^100 m on ETH/UCY). A series whose recursion has spectral radius
above ``max_root`` (default 1.05; unit roots, which extrapolate straight lines and constant
accelerations, stay allowed) is predicted with constant velocity instead; ``max_root=inf``
switches the guard off. ``docs/prediction.md`` shows how the threshold was chosen.

Short histories: an order-``p`` fit needs ``T ≥ 2p + 2`` points (``p + 1`` unknowns and at least
one residual degree of freedom); with fewer points the predictor falls back to constant
velocity (:func:`min_points`). With AIC selection the candidate orders are capped at the
largest feasible one, ``⌊(T − 2)/2⌋`` (3 for the 8 observed pedestrian points).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maapf_mj.errors import PredictionError
from maapf_mj.prediction.cv import ConstantVelocity

RCOND = 1e-10
"""Relative singular-value cut-off of the least-squares fit (on centred, scaled series)."""


def min_points(order: int) -> int:
    """Fewest history points an AR(``order``) fit with a constant accepts."""
    return 2 * order + 2


def _standardise(series: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    mean = series.mean(axis=1, keepdims=True)
    scale = series.std(axis=1, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    return (series - mean) / scale, mean, scale


def _design(z: np.ndarray, order: int, first: int) -> tuple[np.ndarray, np.ndarray]:
    """Regressors ``[1, z_{t−1} … z_{t−order}]`` and targets ``z_t`` for ``t = first … T−1``."""
    n_series, n_points = z.shape
    rows = n_points - first
    cols = [np.ones((n_series, rows))]
    cols += [z[:, first - i:n_points - i] for i in range(1, order + 1)]
    return np.stack(cols, axis=2), z[:, first:]


def _lstsq(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Batched minimum-norm least squares ``(S, n, k), (S, n) → (S, k)``."""
    return np.einsum("skn,sn->sk", np.linalg.pinv(x, rcond=RCOND), y)


def _fit_standardised(z: np.ndarray, order: int, first: int) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients ``(S, order+1)`` on standardised series and the residual sum of squares."""
    x, y = _design(z, order, first)
    coef = _lstsq(x, y)
    resid = y - np.einsum("snk,sk->sn", x, coef)
    return coef, np.einsum("sn,sn->s", resid, resid)


def _check_series(series: np.ndarray, order: int) -> np.ndarray:
    arr = np.atleast_2d(np.asarray(series, dtype=float))
    if arr.ndim != 2:
        raise PredictionError(f"series must have shape (S, T), got {arr.shape}")
    if order < 1:
        raise PredictionError(f"AR order must be ≥ 1, got {order}")
    if arr.shape[1] < min_points(order):
        raise PredictionError(f"AR({order}) needs at least {min_points(order)} points, "
                              f"got {arr.shape[1]}")
    return arr


def fit_ar(series: np.ndarray, order: int) -> np.ndarray:
    """OLS coefficients ``[c, a_1 … a_p]`` of each row of ``series`` ``(S, T)`` → ``(S, p+1)``.

    Equal to ``AutoReg(row, lags=order, trend="c").fit().params`` for full-rank fits.
    """
    arr = _check_series(series, order)
    z, mean, scale = _standardise(arr)
    coef, _ = _fit_standardised(z, order, order)
    return _unstandardise(coef, mean[:, 0], scale[:, 0])


def _unstandardise(coef: np.ndarray, mean: np.ndarray, scale: np.ndarray) -> np.ndarray:
    lags = coef[:, 1:]
    const = mean * (1.0 - lags.sum(axis=1)) + scale * coef[:, 0]
    return np.column_stack([const, lags])


def _aic(rss: np.ndarray, n_obs: int, order: int) -> np.ndarray:
    """statsmodels' AIC ``−2 llf + 2 (p + 1)`` of a Gaussian OLS fit with ``n_obs`` rows."""
    sigma2 = np.maximum(rss / n_obs, np.finfo(float).tiny)
    llf = -0.5 * n_obs * (np.log(2.0 * np.pi * sigma2) + 1.0)
    return -2.0 * llf + 2.0 * (order + 1)


def select_order(series: np.ndarray, max_order: int) -> np.ndarray:
    """AIC-best order in ``1 … max_order`` of each row of ``series`` ``(S, T)`` → ``(S,)`` int.

    As ``statsmodels.tsa.ar_model.ar_select_order(row, max_order, trend="c", ic="aic")``: every
    order is fitted on the same rows ``t = max_order … T−1``; ties go to the lower order. Order 0
    (a constant mean) is not a candidate: a moving obstacle is never predicted as standing at its
    mean position.
    """
    arr = _check_series(series, max_order)
    z, _, _ = _standardise(arr)
    n_obs = arr.shape[1] - max_order
    aics = [_aic(_fit_standardised(z, p, max_order)[1], n_obs, p) for p in range(1, max_order + 1)]
    return np.argmin(np.stack(aics, axis=1), axis=1) + 1


def spectral_radius(coef: np.ndarray) -> np.ndarray:
    """Largest characteristic-root modulus ``(S,)`` of AR coefficients ``(S, 1+P)``."""
    order = coef.shape[1] - 1
    companion = np.zeros((coef.shape[0], order, order))
    companion[:, 0, :] = coef[:, 1:]
    companion[:, np.arange(1, order), np.arange(order - 1)] = 1.0
    return np.abs(np.linalg.eigvals(companion)).max(axis=1)


def _roll(z: np.ndarray, coef: np.ndarray, horizon: int) -> np.ndarray:
    """Roll standardised series ``(S, T)`` forward with coefficients ``(S, 1+P)`` → ``(S, H)``."""
    order = coef.shape[1] - 1
    window = list(z[:, -order:].T)  # oldest first
    out = np.empty((z.shape[0], horizon))
    for h in range(horizon):
        nxt = coef[:, 0] + sum(coef[:, i] * window[-i] for i in range(1, order + 1))
        out[:, h] = nxt
        window = window[1:] + [nxt]
    return out


@dataclass(frozen=True, kw_only=True)
class Autoregressive:
    """AR(``order``) per coordinate; with ``max_order > 0`` the order of every series is chosen
    by AIC in ``1 … max_order`` instead. Falls back to constant velocity on short histories."""

    order: int = 2
    max_order: int = 0
    max_root: float = 1.05
    """Series whose fitted recursion has a root modulus above this use constant velocity."""

    name = "ar"

    def __post_init__(self) -> None:
        if isinstance(self.order, bool) or not isinstance(self.order, int) or self.order < 1:
            raise PredictionError(f"AR order must be an integer ≥ 1, got {self.order!r}")
        if isinstance(self.max_order, bool) or not isinstance(self.max_order, int) \
                or self.max_order < 0:
            raise PredictionError(f"AR max_order must be an integer ≥ 0 (0: fixed order), "
                                  f"got {self.max_order!r}")
        if not (isinstance(self.max_root, (int, float)) and self.max_root >= 1.0):
            raise PredictionError(f"AR max_root must be ≥ 1, got {self.max_root!r}")

    def predict(self, histories: np.ndarray, horizon: int, dt: float,
                rng: np.random.Generator) -> tuple[np.ndarray, None]:
        """Checked ``(W, T, 2)`` histories → ``(W, H, 2)`` positions; no covariance."""
        n_windows, n_points, _ = histories.shape
        top = min(self.max_order, (n_points - 2) // 2) if self.max_order else self.order
        if top < 1 or n_points < min_points(top):
            return ConstantVelocity().predict(histories, horizon, dt, rng)
        series = histories.transpose(0, 2, 1).reshape(2 * n_windows, n_points)
        z, mean, scale = _standardise(series)
        if self.max_order:
            orders = select_order(series, top)
            coef = np.zeros((series.shape[0], top + 1))
            for p in np.unique(orders):
                rows = orders == p
                coef[rows, :p + 1] = _fit_standardised(z[rows], int(p), int(p))[0]
        else:
            coef = _fit_standardised(z, self.order, self.order)[0]
        future = (_roll(z, coef, horizon) * scale + mean).reshape(n_windows, 2, horizon)
        future = future.transpose(0, 2, 1)
        explosive = (spectral_radius(coef) > self.max_root).reshape(n_windows, 2)
        if explosive.any():
            cv = ConstantVelocity().predict(histories, horizon, dt, rng)[0]
            future = np.where(explosive[:, None, :], cv, future)
        return future, None
