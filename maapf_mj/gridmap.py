"""The planning map: terrain, static cylinders, the obstacle distance field and the blocked mask.

``D_min`` (``MAAPF_SPEC.md`` §1) is the horizontal distance from a point to the nearest
obstacle surface, clipped below at :data:`DMIN_FLOOR` so ``1/D`` stays finite; it is ``inf``
on a map with no obstacles. A node is blocked when ``D_min ≤ robot_radius``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from maapf_mj.errors import MapError, PlanningError
from maapf_mj.terrain import Terrain, flat_terrain

DMIN_FLOOR = 1e-3
"""Smallest distance (m) that ``D_min`` reports, so that ``1/D_min`` stays finite."""


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder obstacle: centre ``(x, y)`` and ``radius``, metres."""

    x: float
    y: float
    radius: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.x) and np.isfinite(self.y)):
            raise MapError(f"obstacle centre must be finite, got ({self.x}, {self.y})")
        if not (self.radius > 0):
            raise MapError(f"obstacle radius must be > 0 m, got {self.radius}")


def cylinder_array(cylinders: Sequence[Cylinder]) -> np.ndarray:
    """Cylinders as a ``(K, 3)`` float array of ``x, y, radius``."""
    return np.array([(c.x, c.y, c.radius) for c in cylinders], dtype=np.float64).reshape(-1, 3)


def clearance(points_xy: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """``D_min`` (m) at points ``(..., 2)`` to cylinders ``(K, 3)``; ``inf`` when ``K == 0``."""
    p = np.asarray(points_xy, dtype=np.float64)
    out = np.full(p.shape[:-1], np.inf)
    for cx, cy, r in np.asarray(cylinders, dtype=np.float64).reshape(-1, 3):
        np.minimum(out, np.hypot(p[..., 0] - cx, p[..., 1] - cy) - r, out=out)
    return np.maximum(out, DMIN_FLOOR)


@dataclass(frozen=True, eq=False)
class GridMap:
    """Terrain + static obstacles + robot radius, with the derived ``dmin`` and ``blocked`` grids.

    Build with :meth:`from_cylinders` or :meth:`from_occupancy`; arrays are read-only.
    """

    terrain: Terrain
    obstacles: tuple[Cylinder, ...]
    robot_radius: float
    dmin: np.ndarray
    blocked: np.ndarray

    @classmethod
    def from_cylinders(
        cls, terrain: Terrain, obstacles: Sequence[Cylinder], robot_radius: float
    ) -> GridMap:
        if not robot_radius >= 0:
            raise MapError(f"robot radius must be ≥ 0 m, got {robot_radius}")
        obstacles = tuple(obstacles)
        rows, cols = terrain.shape
        yy, xx = np.mgrid[0:rows, 0:cols] * terrain.spacing
        dmin = clearance(np.stack([xx, yy], axis=-1), cylinder_array(obstacles))
        return cls._frozen(terrain, obstacles, robot_radius, dmin, dmin <= robot_radius)

    @classmethod
    def from_occupancy(cls, occupancy: np.ndarray, terrain: Terrain | None = None) -> GridMap:
        """A map whose blocked nodes are given (e.g. a MovingAI grid); the robot is a point.

        ``dmin`` is the distance to the nearest blocked node minus half a cell, as if each
        blocked node were a square cell of side ``spacing``.
        """
        occ = np.asarray(occupancy, dtype=bool)
        terrain = terrain if terrain is not None else flat_terrain(*occ.shape)
        if terrain.shape != occ.shape:
            raise MapError(f"occupancy {occ.shape} and terrain {terrain.shape} differ in shape")
        if occ.any():
            dist = distance_transform_edt(~occ) * terrain.spacing - 0.5 * terrain.spacing
            dmin = np.maximum(dist, DMIN_FLOOR)
        else:
            dmin = np.full(occ.shape, np.inf)
        return cls._frozen(terrain, (), 0.0, dmin, occ.copy())

    @classmethod
    def _frozen(cls, terrain, obstacles, robot_radius, dmin, blocked) -> GridMap:
        dmin = np.asarray(dmin, dtype=np.float64)
        blocked = np.asarray(blocked, dtype=bool)
        dmin.setflags(write=False)
        blocked.setflags(write=False)
        return cls(terrain, obstacles, float(robot_radius), dmin, blocked)

    @property
    def shape(self) -> tuple[int, int]:
        return self.terrain.shape

    @property
    def spacing(self) -> float:
        return self.terrain.spacing

    def in_bounds(self, node: tuple[int, int]) -> bool:
        rows, cols = self.shape
        return 0 <= node[0] < rows and 0 <= node[1] < cols

    def node_xyz(self, nodes: np.ndarray) -> np.ndarray:
        """World points (m) of nodes ``(..., 2)`` given as ``(row, col)``: ``(..., 3)``."""
        n = np.asarray(nodes)
        rows, cols = n[..., 0], n[..., 1]
        z = self.terrain.heights[rows, cols]
        return np.stack([cols * self.spacing, rows * self.spacing, z], axis=-1).astype(np.float64)

    def world_to_node(self, xy: Sequence[float]) -> tuple[int, int]:
        """Nearest node ``(row, col)`` to a world point (m); :class:`PlanningError` off the map."""
        x, y = float(xy[0]), float(xy[1])
        if not self.terrain.contains(x, y):
            sx, sy = self.terrain.size_xy
            raise PlanningError(f"point ({x:g}, {y:g}) is off the map [0, {sx:g}] × [0, {sy:g}]")
        return (int(round(y / self.spacing)), int(round(x / self.spacing)))

    def clearance_at(self, points_xy: np.ndarray) -> np.ndarray:
        """``D_min`` (m) to the static cylinders at arbitrary world points ``(..., 2)``."""
        return clearance(points_xy, cylinder_array(self.obstacles))
