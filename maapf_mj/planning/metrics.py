"""Path metrics of the paper's Table 2: length, planning time, turning points, route points,
and each cost term."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maapf_mj.planning.astar import PlanResult


def turning_points(nodes: np.ndarray) -> int:
    """Interior nodes of a ``(K, 2)`` node path where the horizontal heading changes."""
    steps = np.diff(np.asarray(nodes, dtype=np.int64).reshape(-1, 2), axis=0)
    if len(steps) < 2:
        return 0
    return int(np.count_nonzero(np.any(steps[1:] != steps[:-1], axis=1)))


@dataclass(frozen=True)
class PathMetrics:
    """Table 2 for one path: ``length`` = F1 (m), ``time_ms`` planning time, ``turning_points``,
    ``route_points`` (nodes on the path), ``cost`` (weighted F) and the unweighted ``terms``."""

    length: float
    time_ms: float
    turning_points: int
    route_points: int
    cost: float
    terms: dict[str, float]
    expanded: int

    def as_dict(self) -> dict[str, float | int]:
        """Flat JSON-ready dict: the fields with ``terms`` spread as ``F1`` … ``F5``."""
        return {"length": self.length, "time_ms": self.time_ms,
                "turning_points": self.turning_points, "route_points": self.route_points,
                "cost": self.cost, **self.terms, "expanded": self.expanded}


def path_metrics(result: PlanResult) -> PathMetrics:
    """The Table 2 metrics of a planned path."""
    return PathMetrics(length=result.terms["F1"], time_ms=1e3 * result.time_s,
                       turning_points=turning_points(result.nodes),
                       route_points=len(result.nodes), cost=result.cost,
                       terms=dict(result.terms), expanded=result.expanded)
