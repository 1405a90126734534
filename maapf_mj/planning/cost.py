"""The improved A* cost ``F = F1 + … + F5`` (``MAAPF_SPEC.md`` §2) and its parameters."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class CostParams:
    """Weights and parameters of the five cost terms; defaults follow the spec.

    A weight of 0 switches a term off: traditional A* is ``w_length=1`` and all others 0.
    Angles are in degrees.
    """

    w_length: float = 1.0
    w_proximity: float = 1.0
    w_smoothness: float = 1.0
    w_steering: float = 1.0
    w_slope: float = 1.0
    k: float = 0.5
    """F2 gain (eq. 6)."""
    influence: float = 1.0
    """F2 influence range ``r`` (m)."""
    sharp_turn_penalty: float = 4.0
    """``S``: one-off charge of F4 and of F5 at their first violation."""
    max_turn_deg: float = 90.0
    """A heading change ``|θ| ≥`` this is a steering violation (F4)."""
    slope_min_deg: float = -45.0
    slope_max_deg: float = 45.0
    """A step slope ``β ∉ [slope_min, slope_max]`` is a slope violation (F5)."""
    heuristic_weight: float = 1.0
    """``w`` in ``f = g + w·h``; 1 keeps the search optimal."""

    def __post_init__(self) -> None:
        for name in ("w_length", "w_proximity", "w_smoothness", "w_steering", "w_slope",
                     "k", "sharp_turn_penalty"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be ≥ 0, got {getattr(self, name)}")
        if not self.influence > 0:
            raise ValueError(f"influence must be > 0 m, got {self.influence}")
        if not 0 < self.max_turn_deg <= 180:
            raise ValueError(f"max_turn_deg must be in (0, 180], got {self.max_turn_deg}")
        if not -90 <= self.slope_min_deg < self.slope_max_deg <= 90:
            raise ValueError("slope bounds must satisfy -90 ≤ slope_min_deg < slope_max_deg ≤ 90")
        if not self.heuristic_weight >= 1:
            raise ValueError(f"heuristic_weight must be ≥ 1, got {self.heuristic_weight}")

    @property
    def max_turn(self) -> float:
        return math.radians(self.max_turn_deg)
