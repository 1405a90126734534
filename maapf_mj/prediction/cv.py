"""Constant-velocity prediction from the last two observations: the baseline of every comparison
(Schöller et al., RA-L 2020, show it is hard to beat on pedestrians)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def extrapolate(last: np.ndarray, step: np.ndarray, horizon: int) -> np.ndarray:
    """``last + h·step`` for ``h = 1..horizon``: ``(W, 2)`` and ``(W, 2)`` → ``(W, H, 2)``."""
    h = np.arange(1, horizon + 1, dtype=float)[None, :, None]
    return last[:, None, :] + h * step[:, None, :]


@dataclass(frozen=True, kw_only=True)
class ConstantVelocity:
    """``x_{T+h} = x_T + h (x_T − x_{T−1})``; needs 2 points; reports no covariance."""

    name = "cv"

    def predict(self, histories: np.ndarray, horizon: int, dt: float,
                rng: np.random.Generator) -> tuple[np.ndarray, None]:
        """Checked ``(W, T, 2)`` histories → ``(W, H, 2)`` positions (``dt`` does not matter)."""
        return extrapolate(histories[:, -1], histories[:, -1] - histories[:, -2], horizon), None
