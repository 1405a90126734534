"""Stall handling: the improved A* on the local map, from the robot to the local goal.

When the local field stalls (its path ends trapped), MAAPF as the paper specifies it holds at
the end of the trapped path; ``stall = "astar"`` instead searches the local map — the static
cylinders and the current predicted footprints as blocked cells — with the global planner's own
search (:class:`~maapf_mj.planning.Planner`, the scenario's ``[planner]`` cost and its preset).
A potential field cannot be trusted through BARN's narrow gaps; a grid search is complete there.

The local grid is the square of side ``2 R`` around the robot (clipped to the map), sampled
every ``spacing`` m, with the terrain's heights interpolated onto it, so the slope and
steering terms act as on the global map. A cell is blocked where the robot's footprint would
touch a cylinder (``D_min ≤ robot radius``). When the robot's own cell is blocked (it stands in
a predicted footprint, or closer than one cell to a cylinder) the search starts at the nearest
free cell within ``snap`` m; the same for the goal. No path (or no free cell to start from)
returns ``None``: the navigator then falls back to the paper's behaviour.

``stall_margin`` (:func:`plan_local_astar_clear`) keeps the path that much further from the
static cylinders where the local map allows it, for a tracker that does not follow a path
exactly; the predicted footprints keep their own margins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from maapf_mj.errors import NoPathError
from maapf_mj.gridmap import Cylinder, GridMap
from maapf_mj.local.apf import Bounds, LocalPath
from maapf_mj.planning import CostParams, Planner
from maapf_mj.terrain import Terrain


@dataclass(frozen=True, kw_only=True)
class LocalGrid:
    """The grid the local A* searched: ``grid_map`` in local coordinates, whose node (0, 0) is
    the world point ``origin`` (2,)."""

    grid_map: GridMap
    origin: np.ndarray

    def to_world(self, nodes: np.ndarray) -> np.ndarray:
        """World xy (K, 2) of local nodes (K, 2) ``(row, col)``."""
        n = np.asarray(nodes, dtype=np.float64).reshape(-1, 2)
        return self.origin + n[:, ::-1] * self.grid_map.spacing

    def free_node_near(self, xy, snap: float) -> tuple[int, int] | None:
        """The free node nearest to world point ``xy`` within ``snap`` m, or ``None``."""
        gm = self.grid_map
        rel = (np.asarray(xy, dtype=np.float64) - self.origin) / gm.spacing
        rows, cols = gm.shape
        reach = int(math.ceil(snap / gm.spacing)) + 1
        c0, r0 = int(round(rel[0])), int(round(rel[1]))
        r_lo, r_hi = max(r0 - reach, 0), min(r0 + reach + 1, rows)
        c_lo, c_hi = max(c0 - reach, 0), min(c0 + reach + 1, cols)
        if r_lo >= r_hi or c_lo >= c_hi:
            return None
        rr, cc = np.mgrid[r_lo:r_hi, c_lo:c_hi]
        d = np.hypot(rr - rel[1], cc - rel[0]) * gm.spacing
        ok = ~gm.blocked[rr, cc] & (d <= snap)
        if not ok.any():
            return None
        i = int(np.argmin(np.where(ok, d, np.inf)))
        return int(rr.flat[i]), int(cc.flat[i])


def local_grid(center, radius: float, obstacles: np.ndarray, terrain: Terrain, robot_radius: float,
               *, spacing: float, cutoff: float, bounds: Bounds | None = None) -> LocalGrid:
    """The local map as a grid: the square of half-side ``radius`` around ``center`` (clipped to
    ``bounds``), cylinders ``obstacles`` (K, 3) rasterised as in
    :meth:`~maapf_mj.gridmap.GridMap.from_cylinders` (``D_min`` exact up to ``cutoff``: the
    proximity cost's range), heights from ``terrain``."""
    c = np.asarray(center, dtype=np.float64).reshape(2)
    lo, hi = c - radius, c + radius
    if bounds is not None:
        lo, hi = np.maximum(lo, bounds[0]), np.minimum(hi, bounds[1])
    cols = max(int(math.floor((hi[0] - lo[0]) / spacing)) + 1, 2)
    rows = max(int(math.floor((hi[1] - lo[1]) / spacing)) + 1, 2)
    yy, xx = np.mgrid[0:rows, 0:cols] * spacing
    heights = terrain.height_at(lo[0] + xx, lo[1] + yy)
    obs = np.asarray(obstacles, dtype=np.float64).reshape(-1, 3)
    cylinders = [Cylinder(x - lo[0], y - lo[1], r) for x, y, r in obs]
    gm = GridMap.from_cylinders(Terrain(heights, spacing), cylinders, robot_radius,
                                cutoff=max(cutoff, robot_radius))
    return LocalGrid(grid_map=gm, origin=lo)


def plan_local_astar(start, goal, obstacles: np.ndarray, terrain: Terrain, robot_radius: float,
                     cost: CostParams, *, radius: float, spacing: float = 0.1, snap: float = 0.5,
                     bounds: Bounds | None = None) -> LocalPath | None:
    """The improved A* path (a ``reached`` :class:`~maapf_mj.local.apf.LocalPath` from ``start``
    to ``goal``) on the local grid of half-side ``radius`` around ``start`` among ``obstacles``
    (K, 3), or ``None`` when the local map has no path."""
    start = np.asarray(start, dtype=np.float64).reshape(2)
    goal = np.asarray(goal, dtype=np.float64).reshape(2)
    grid = local_grid(start, max(radius, float(np.hypot(*(goal - start))) + spacing), obstacles,
                      terrain, robot_radius, spacing=spacing, cutoff=cost.influence, bounds=bounds)
    s, g = grid.free_node_near(start, snap), grid.free_node_near(goal, snap)
    if s is None or g is None:
        return None
    try:
        nodes, _, expanded = Planner(grid.grid_map, cost).search(s, g)
    except NoPathError:
        return None
    xy = grid.to_world(nodes)
    # the path leaves from the node nearest to the robot: the nodes before it would make it
    # turn back (a hairpin on the grid's first cells), that node itself is skipped when the
    # robot stands within a cell of it; the exact goal replaces its node
    near = np.hypot(*(xy - start).T)
    k = int(np.argmin(near))
    first = k + 1 if near[k] <= grid.grid_map.spacing else k
    last = len(xy) - 1 if np.hypot(*(xy[-1] - goal)) < 1e-9 else len(xy)
    first = min(first, last)
    return LocalPath(np.vstack([start, xy[first:last], goal]), "reached",
                     f"local A*: {len(nodes)} nodes, {expanded} expanded")


def plan_local_astar_clear(start, goal, static: np.ndarray, predicted: np.ndarray,
                           terrain: Terrain, robot_radius: float, cost: CostParams, *,
                           margin: float, radius: float, spacing: float = 0.1,
                           bounds: Bounds | None = None) -> LocalPath | None:
    """:func:`plan_local_astar` among the ``static`` cylinders (K, 3) grown by ``margin`` m and
    the ``predicted`` footprints (M, 3) as they are; when that leaves no path, among both as
    they are (``margin = 0``: that search alone)."""
    for extra in (margin, 0.0) if margin > 0 else (0.0,):
        found = plan_local_astar(start, goal, np.vstack([static + (0.0, 0.0, extra), predicted]),
                                 terrain, robot_radius, cost, radius=radius, spacing=spacing,
                                 bounds=bounds)
        if found is not None:
            return found
    return None
