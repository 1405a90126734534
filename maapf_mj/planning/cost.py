"""The improved A* cost ``F = F1 + … + F5`` (``docs/spec.md`` §2), its parameters and an
independent evaluator of a path's cost.

Per step ``P_{i-1} → P_i`` of a path ``P_0 … P_n`` (``P_n`` the goal):

- F1 (eq. 4): the 3D length ``ρ(P_{i-1}, P_i)``;
- F2 (eqs. 5–6): ``k (1/D_min(P_i) − 1/r)`` where ``D_min(P_i) ≤ r``, else 0;
- F3 (eqs. 7–8): the angle the step subtends at the goal, divided by π (0 for the last step);
- F4 (eqs. 9–12): ``S + (number of sharp turns)`` if the path has any, else 0; a sharp turn is a
  horizontal heading change ``|θ| ≥ max_turn``; the first step has ``θ = 0``;
- F5 (eqs. 13–15): ``S + (number of steep steps)`` if any, else 0; a steep step has slope
  ``β = atan(Δz / horizontal distance) ∉ [slope_min, slope_max]``.

The planner minimises ``w_length·F1 + w_proximity·F2 + … + w_slope·F5``; :class:`CostTerms`
keeps the unweighted terms (what Table 2 reports) and that weighted ``total``.

Boundary cases are decided with a tolerance of :data:`ANGLE_TOL` rad in favour of "no violation"
for a slope exactly at a bound, and "violation" for a turn exactly at ``max_turn`` (the spec's
``≥``), so that the search and this evaluator agree whatever the last bit of ``atan`` is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from maapf_mj.errors import PlanningError

ANGLE_TOL = 1e-9
"""Radians: slack on the turn and slope thresholds (see the module docstring)."""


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
            value = getattr(self, name)
            if not (value >= 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be finite and ≥ 0, got {value}")
        if not (self.influence > 0 and math.isfinite(self.influence)):
            raise ValueError(f"influence must be > 0 m, got {self.influence}")
        if not 0 < self.max_turn_deg <= 180:
            raise ValueError(f"max_turn_deg must be in (0, 180], got {self.max_turn_deg}")
        if not -90 <= self.slope_min_deg < self.slope_max_deg <= 90:
            raise ValueError("slope bounds must satisfy -90 ≤ slope_min_deg < slope_max_deg ≤ 90")
        if not (self.heuristic_weight >= 1 and math.isfinite(self.heuristic_weight)):
            raise ValueError(f"heuristic_weight must be ≥ 1, got {self.heuristic_weight}")

    @property
    def max_turn(self) -> float:
        """``max_turn_deg`` in radians."""
        return math.radians(self.max_turn_deg)

    @property
    def slope_bounds(self) -> tuple[float, float]:
        """``(slope_min, slope_max)`` in radians."""
        return math.radians(self.slope_min_deg), math.radians(self.slope_max_deg)

    @property
    def weights(self) -> tuple[float, float, float, float, float]:
        """``(w1, …, w5)``."""
        return (self.w_length, self.w_proximity, self.w_smoothness, self.w_steering, self.w_slope)

    def proximity(self, dmin: np.ndarray) -> np.ndarray:
        """``f2`` (eq. 6) at points whose obstacle distance is ``dmin`` (m); unweighted."""
        d = np.asarray(dmin, dtype=np.float64)
        with np.errstate(divide="ignore"):
            f2 = self.k * (1.0 / d - 1.0 / self.influence)
        return np.where(d <= self.influence, f2, 0.0)


@dataclass(frozen=True)
class CostTerms:
    """The unweighted terms F1…F5 of one path and the weighted ``total`` the planner minimises."""

    f1: float
    """3D length (m)."""
    f2: float
    f3: float
    f4: float
    f5: float
    total: float
    turn_violations: int
    """Number of sharp turns (``|θ| ≥ max_turn``)."""
    slope_violations: int
    """Number of steps steeper than the slope bounds."""

    def as_dict(self) -> dict[str, float]:
        """``{"F1": …, …, "F5": …}``."""
        return {"F1": self.f1, "F2": self.f2, "F3": self.f3, "F4": self.f4, "F5": self.f5}


def evaluate_path(grid_map, nodes: np.ndarray, goal_node: tuple[int, int],
                  params: CostParams = CostParams()) -> CostTerms:
    """Recompute F1…F5 and the weighted total of a node path ``(K, 2)`` (row, col) on ``grid_map``.

    Written from the spec's formulas on world points, independently of the search kernels.
    The path must be 8-connected (each step to one of the 8 neighbours); it need not be simple.
    """
    nodes = np.asarray(nodes, dtype=np.int64).reshape(-1, 2)
    if len(nodes) == 0:
        raise PlanningError("cannot evaluate an empty path")
    steps = np.diff(nodes, axis=0)
    if len(steps) and (np.abs(steps).max() > 1 or np.any(np.all(steps == 0, axis=1))):
        raise PlanningError("path is not a sequence of 8-neighbour steps")
    p = grid_map.node_xyz(nodes)
    goal = grid_map.node_xyz(np.asarray(goal_node))
    d = np.diff(p, axis=0)
    horizontal = np.hypot(d[:, 0], d[:, 1])
    f1 = float(np.sqrt(horizontal**2 + d[:, 2] ** 2).sum())
    f2 = float(params.proximity(grid_map.dmin[nodes[1:, 0], nodes[1:, 1]]).sum())

    a, b = p[:-1] - goal, p[1:] - goal
    # The angle between a and b (eq. 8's arccos, computed stably); 0 for the step onto the goal.
    angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
    f3 = float(angle.sum() / math.pi)

    heading = np.arctan2(d[:, 1], d[:, 0])
    theta = np.angle(np.exp(1j * np.diff(heading)))  # wrapped to (-π, π]
    turns = int(np.count_nonzero(np.abs(theta) >= params.max_turn - ANGLE_TOL))
    beta = np.arctan(d[:, 2] / horizontal)
    lo, hi = params.slope_bounds
    steep = int(np.count_nonzero((beta < lo - ANGLE_TOL) | (beta > hi + ANGLE_TOL)))
    s = params.sharp_turn_penalty
    f4 = s + turns if turns else 0.0
    f5 = s + steep if steep else 0.0
    w = params.weights
    total = w[0] * f1 + w[1] * f2 + w[2] * f3 + w[3] * f4 + w[4] * f5
    return CostTerms(f1, f2, f3, float(f4), float(f5), float(total), turns, steep)
