"""The planning map: terrain, static cylinders, the obstacle distance field and the blocked mask.

``D_min`` (``docs/spec.md`` §1) is the horizontal distance from a point to the nearest
obstacle surface, clipped below at :data:`DMIN_FLOOR` so ``1/D`` stays finite; it is ``inf``
on a map with no obstacles. A node is blocked when ``D_min ≤ robot_radius``.

Distances come from a k-d tree on the cylinder centres (:class:`CylinderIndex`): each point asks
for its nearest centres and stops once no farther centre, even with the largest radius, can have
a nearer surface, so a map costs O(nodes · log cylinders) and the values are exactly those of the
brute-force ``min_k |p - c_k| - r_k``. A query of at most :attr:`CylinderIndex.BRUTE_PAIRS`
(point, centre) pairs computes that brute-force minimum directly: no tree, no scipy import.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass


import numpy as np

from maapf_mj.errors import MapError, PlanningError
from maapf_mj.terrain import Terrain, flat_terrain

DMIN_FLOOR = 1e-3
"""Smallest distance (m) that ``D_min`` reports, so that ``1/D_min`` stays finite."""

MAX_CYLINDERS = 200_000
"""Most static cylinders a scenario may hold (explicit plus random)."""


def check_cylinder_count(count: int) -> None:
    """:class:`MapError` for more than :data:`MAX_CYLINDERS` static cylinders."""
    if count > MAX_CYLINDERS:
        raise MapError(f"{count:,} cylinders asked for; the limit is {MAX_CYLINDERS:,}")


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


class CylinderIndex:
    """Nearest-surface queries on a fixed set of cylinders ``(K, 3)`` of ``x, y, radius``."""

    FIRST_K = 8
    """Centres asked for first; points whose answer is not yet certain ask for twice as many."""
    CHUNK = 1 << 22
    """Most (point, centre) pairs held at once."""

    BRUTE_PAIRS = 1 << 20
    """Up to this many (point, centre) pairs a query checks every centre, without the tree."""

    def __init__(self, cylinders: np.ndarray) -> None:
        self.cylinders = np.asarray(cylinders, dtype=np.float64).reshape(-1, 3)
        self.max_radius = float(self.cylinders[:, 2].max()) if len(self.cylinders) else 0.0

    @functools.cached_property
    def tree(self):
        """A k-d tree of the centres, built (and scipy.spatial imported) on the first large query."""
        from scipy.spatial import cKDTree

        return cKDTree(self.cylinders[:, :2])

    def clearance(self, points_xy: np.ndarray) -> np.ndarray:
        """``D_min`` (m) at points ``(..., 2)``; ``inf`` when there are no cylinders.

        Small queries compare every centre, large ones ask the k-d tree for candidates; both
        take the minimum of the same ``hypot(p − c) − r`` over a set that holds the nearest
        surface, so their answers are equal bit for bit (tested)."""
        p = np.asarray(points_xy, dtype=np.float64)
        flat = p.reshape(-1, 2)
        out = np.full(len(flat), np.inf)
        c = self.cylinders
        if 0 < len(flat) * len(c) <= self.BRUTE_PAIRS:
            out = (np.hypot(flat[:, 0, None] - c[:, 0], flat[:, 1, None] - c[:, 1]) - c[:, 2]).min(axis=1)
        elif len(c):
            for lo in range(0, len(flat), self.CHUNK // self.FIRST_K):
                self._nearest_surface(flat, np.arange(lo, min(lo + self.CHUNK // self.FIRST_K,
                                                                  len(flat))), out)
        return np.maximum(out.reshape(p.shape[:-1]), DMIN_FLOOR)

    def _nearest_surface(self, flat: np.ndarray, todo: np.ndarray, out: np.ndarray) -> None:
        total = len(self.cylinders)
        k = min(self.FIRST_K, total)
        while todo.size:
            step = max(1, self.CHUNK // k)
            unsure = []
            for lo in range(0, len(todo), step):
                idx = todo[lo:lo + step]
                dist, near = self.tree.query(flat[idx], k=k)
                dist, near = dist.reshape(len(idx), k), near.reshape(len(idx), k)
                c = self.cylinders[near]
                surface = np.hypot(flat[idx, 0, None] - c[..., 0],
                                   flat[idx, 1, None] - c[..., 1]) - c[..., 2]
                best = surface.min(axis=1)
                out[idx] = best
                # a centre not returned is at least dist[:, -1] away: its surface at least
                # that minus the largest radius (with a margin for the tree's rounding)
                bound = dist[:, -1] - self.max_radius
                unsure.append(idx[best > bound - 1e-9 * (1.0 + np.abs(bound))])
            if k == total:
                return
            todo = np.concatenate(unsure)
            k = min(2 * k, total)


def clearance(points_xy: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """``D_min`` (m) at points ``(..., 2)`` to cylinders ``(K, 3)``; ``inf`` when ``K == 0``."""
    return CylinderIndex(cylinders).clearance(points_xy)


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
        cls, terrain: Terrain, obstacles: Sequence[Cylinder], robot_radius: float, *,
        cutoff: float | None = None,
    ) -> GridMap:
        """With ``cutoff`` (m), ``dmin`` is exact where it is ≤ ``cutoff`` and ``inf`` beyond
        (each cylinder only touches the nodes within its radius + ``cutoff``): enough for the
        blocked mask and for a proximity cost whose range is ≤ ``cutoff``, and much faster on a
        fine grid (the local A*)."""
        if not robot_radius >= 0:
            raise MapError(f"robot radius must be ≥ 0 m, got {robot_radius}")
        obstacles = tuple(obstacles)
        rows, cols = terrain.shape
        if cutoff is None:
            yy, xx = np.mgrid[0:rows, 0:cols] * terrain.spacing
            dmin = clearance(np.stack([xx, yy], axis=-1), cylinder_array(obstacles))
        else:
            from maapf_mj.gridmap_kernels import clearance_within  # numba: only for this path

            dmin = np.maximum(clearance_within(rows, cols, terrain.spacing,
                                                cylinder_array(obstacles), float(cutoff)), DMIN_FLOOR)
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
            from scipy.ndimage import distance_transform_edt  # 0.15–0.3 s to import: only here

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

    @functools.cached_property
    def cylinder_index(self) -> CylinderIndex:
        """The static cylinders' :class:`CylinderIndex`, built on first use."""
        return CylinderIndex(cylinder_array(self.obstacles))

    def clearance_at(self, points_xy: np.ndarray) -> np.ndarray:
        """``D_min`` (m) to the static cylinders at arbitrary world points ``(..., 2)``."""
        return self.cylinder_index.clearance(points_xy)
