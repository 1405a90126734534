"""Scenario-level configuration of the obstacle predictors (the ``[prediction]`` section)."""

from __future__ import annotations

import typing
from dataclasses import dataclass
from typing import Any, Literal

PredictorName = Literal["ar", "kf", "pf", "cv"]

PREDICTOR_NAMES: tuple[str, ...] = typing.get_args(PredictorName)
"""The predictors, by name: the ``[prediction] predictor`` choices. Every one runs on every
detected mover (:mod:`maapf_mj.local.tracks`); their models are
:data:`~maapf_mj.prediction.registry.MODELS`."""


MAX_PARTICLES = 1_000_000
"""Most particles a filter may have (each mover's filter holds them all, every prediction)."""

@dataclass(frozen=True, kw_only=True)
class PredictionConfig:
    """Which predictor drives the planner, how far it looks ahead and the models' parameters."""

    predictor: PredictorName = "ar"
    dt: float = 1.0
    """Sampling period (s) of the history handed to the predictors."""
    horizon: int = 9
    """Number of future positions predicted (paper protocol: 9)."""
    history: int = 16
    """Most recent samples kept per mover (paper protocol: 16)."""
    ar_order: int = 2
    """AR model order p (``docs/spec.md`` §3 default)."""
    ar_max_order: int = 0
    """If > 0, choose the AR order per coordinate by AIC in 1 … ar_max_order instead."""
    ar_max_root: float = 1.05
    """AR fits with a characteristic root modulus above this predict constant velocity (a huge
    value such as 1e9 switches the guard off; scenario files accept finite numbers only)."""
    process_noise: float = 0.25
    """Kalman and particle filters: white-acceleration variance, (m/s²)²."""
    measurement_noise: float = 0.1
    """Kalman and particle filters: position measurement standard deviation, m."""
    particles: int = 200
    """Particle filter: number of particles."""

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise ValueError(f"dt must be > 0 s, got {self.dt}")
        if not self.horizon > 0:
            raise ValueError(f"horizon must be > 0, got {self.horizon}")
        if not self.history >= 2:
            raise ValueError(f"history must be ≥ 2, got {self.history}")
        if not self.ar_order >= 1:
            raise ValueError(f"ar_order must be ≥ 1, got {self.ar_order}")
        if not self.ar_max_order >= 0:
            raise ValueError(f"ar_max_order must be ≥ 0 (0: fixed order), got {self.ar_max_order}")
        if not self.ar_max_root >= 1:
            raise ValueError(f"ar_max_root must be ≥ 1, got {self.ar_max_root}")
        if not self.process_noise >= 0:
            raise ValueError(f"process_noise must be ≥ 0, got {self.process_noise}")
        if not self.measurement_noise > 0:
            raise ValueError(f"measurement_noise must be > 0 m, got {self.measurement_noise}")
        if not 2 <= self.particles <= MAX_PARTICLES:
            raise ValueError(f"particles must be between 2 and {MAX_PARTICLES:,}, got {self.particles:,}")

    def model_params(self, name: str) -> dict[str, Any]:
        """Keyword parameters of predictor ``name``'s model (``make_predictor(name, **...)``)."""
        filters = {"process_noise": self.process_noise,
                   "measurement_noise": self.measurement_noise}
        return {
            "ar": {"order": self.ar_order, "max_order": self.ar_max_order,
                   "max_root": self.ar_max_root},
            "kf": filters,
            "pf": {**filters, "particles": self.particles},
            "cv": {},
        }.get(name, {})
