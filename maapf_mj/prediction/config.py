"""Scenario-level configuration of the obstacle predictors."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

PredictorName = Literal["ar", "kf", "pf", "cv"]


@dataclass(frozen=True, kw_only=True)
class PredictionConfig:
    """Which predictor drives the planner and how far it looks ahead."""

    predictor: PredictorName = "ar"
    dt: float = 1.0
    """Sampling period (s) of the history handed to the predictors."""
    horizon: int = 9
    """Number of future positions predicted (paper protocol: 9)."""
    history: int = 16
    """Most recent samples kept per mover (paper protocol: 16)."""

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise ValueError(f"dt must be > 0 s, got {self.dt}")
        if not self.horizon > 0:
            raise ValueError(f"horizon must be > 0, got {self.horizon}")
        if not self.history >= 2:
            raise ValueError(f"history must be ≥ 2, got {self.history}")
