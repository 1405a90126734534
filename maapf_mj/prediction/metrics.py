"""Prediction error metrics (``docs/spec.md`` §3), in metres.

- MSE: the paper's Table 1 figure, the mean over all predicted points of the squared Euclidean
  error (m²);
- ADE: mean Euclidean error over the predicted points (m);
- FDE: Euclidean error at the last predicted point (m).

Each is the mean over windows of the per-window value (all windows have the same horizon, so the
MSE and ADE are also the means over all predicted points).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Scores:
    """Errors of one predictor on one window set, and its compute time."""

    mse: float
    """m², mean squared Euclidean error over predicted points."""
    ade: float
    """m, average displacement error."""
    fde: float
    """m, final displacement error."""
    n_windows: int
    time_per_prediction: float
    """s of compute per window in the batch evaluation (the batch's time / W)."""
    online_time_per_prediction: float = float("nan")
    """s per ``Predictor.predict`` call online (resampling included), on a sample of windows."""

    def as_dict(self) -> dict[str, float | int]:
        return {"mse": self.mse, "ade": self.ade, "fde": self.fde, "n_windows": self.n_windows,
                "time_per_prediction": self.time_per_prediction,
                "online_time_per_prediction": self.online_time_per_prediction}


def displacement(predicted: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Euclidean errors ``(W, H)`` between ``(W, H, 2)`` arrays."""
    return np.linalg.norm(np.asarray(predicted) - np.asarray(truth), axis=-1)


def mse(predicted: np.ndarray, truth: np.ndarray) -> float:
    return float(np.mean(displacement(predicted, truth) ** 2))


def ade(predicted: np.ndarray, truth: np.ndarray) -> float:
    return float(np.mean(displacement(predicted, truth)))


def fde(predicted: np.ndarray, truth: np.ndarray) -> float:
    return float(np.mean(displacement(predicted, truth)[:, -1]))


def score(predicted: np.ndarray, truth: np.ndarray, time_per_prediction: float,
          online_time_per_prediction: float = float("nan")) -> Scores:
    """All metrics of ``predicted`` against ``truth`` (both ``(W, H, 2)``)."""
    return Scores(mse=mse(predicted, truth), ade=ade(predicted, truth),
                  fde=fde(predicted, truth), n_windows=int(np.shape(truth)[0]),
                  time_per_prediction=time_per_prediction,
                  online_time_per_prediction=online_time_per_prediction)
