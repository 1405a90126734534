"""Artificial potential fields (``MAAPF_SPEC.md`` §4): improved, conventional, escape-force."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class ApfParams:
    """Gains and integration settings of the local planner (lengths in m)."""

    attract_gain: float = 1.0
    """ε (eqs. 17–18)."""
    repulse_gain: float = 1.0
    """η (eqs. 19–20)."""
    influence: float = 1.5
    """Repulsion influence range ``r`` (m)."""
    attract_threshold: float = 2.0
    """``l``: beyond this distance to the goal the attraction is bounded by ``l·ε``."""
    step: float = 0.1
    """λ: integration step (m)."""
    goal_tolerance: float = 0.2
    max_steps: int = 2000

    def __post_init__(self) -> None:
        for name in ("attract_gain", "repulse_gain", "influence", "attract_threshold",
                     "step", "goal_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not self.max_steps > 0:
            raise ValueError(f"max_steps must be > 0, got {self.max_steps}")
