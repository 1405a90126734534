"""The global route: the A* path the robot follows (:func:`plan_global_path`), the robot's
progress along it (:class:`Route`), and polyline geometry (:func:`project_on_path`,
:func:`advance_along`, :func:`followable_start`)."""

from __future__ import annotations

import math

import numpy as np

from maapf_mj.gridmap import GridMap
from maapf_mj.planning import plan
from maapf_mj.planning.cost import CostParams
from maapf_mj.planning.presets import with_planner


def plan_global_path(grid_map: GridMap, start, goal, cost: CostParams,
                     planner: str = "improved") -> np.ndarray:
    """The ``planner`` (a name of :data:`~maapf_mj.planning.presets.PLANNERS`, with ``cost``'s
    tuning) A* path (K, 2) xy (m) of ``grid_map`` from ``start`` to ``goal``, the exact start
    and goal points at its ends."""
    result = plan(grid_map, grid_map.world_to_node(start), grid_map.world_to_node(goal),
                  with_planner(planner, cost))
    xy = np.array(result.xyz[:, :2], dtype=np.float64)
    start, goal = np.asarray(start), np.asarray(goal)
    if not np.allclose(xy[0], start):
        xy = np.vstack([start, xy])
    if not np.allclose(xy[-1], goal):
        xy = np.vstack([xy, goal])
    return xy


def project_on_path(path: np.ndarray, p: np.ndarray) -> tuple[int, float, float]:
    """Closest point of polyline ``path`` (K, 2) to ``p``: (segment index, fraction, distance)."""
    if len(path) == 1:
        return 0, 0.0, float(np.hypot(*(path[0] - p)))
    # Component by component with ufuncs (no np.sum / np.clip wrappers): the same arithmetic.
    a = path[:-1]
    ab = path[1:] - a
    ax, ay = a[:, 0], a[:, 1]
    abx, aby = ab[:, 0], ab[:, 1]
    len2 = abx * abx + aby * aby
    dot = (p[0] - ax) * abx + (p[1] - ay) * aby
    frac = np.minimum(np.maximum(dot / np.where(len2 > 0, len2, 1.0), 0.0), 1.0)
    dist = np.hypot(ax + frac * abx - p[0], ay + frac * aby - p[1])
    i = int(np.argmin(dist))
    return i, float(frac[i]), float(dist[i])


def advance_along(path: np.ndarray, p: np.ndarray, distance: float,
                  projection: tuple[int, float, float] | None = None) -> np.ndarray:
    """Move ``p`` by at most ``distance`` (m) towards the point ``distance`` ahead of its
    projection on ``path`` — exactly along the path when ``p`` is on it, converging when not.
    ``projection``: ``project_on_path(path, p)`` if the caller has it."""
    target = path[0]
    if len(path) > 1:
        i, frac, _ = project_on_path(path, p) if projection is None else projection
        # The arc lengths from the projection on, 8 segments at a time until one passes
        # ``distance``: np.interp then reads only them, and a cumulative sum's prefix is the
        # prefix of the whole path's sum, so the point is the one the whole path would give.
        foot = path[i] + frac * (path[i + 1] - path[i])
        end = i + 1
        while True:
            end = min(end + 8, len(path))
            rest = np.vstack([foot, path[i + 1:end]])
            arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rest, axis=0).T))])
            if arc[-1] > distance or end == len(path):
                break
        s = min(distance, arc[-1])
        target = np.array([np.interp(s, arc, rest[:, 0]), np.interp(s, arc, rest[:, 1])])
    step = target - p
    n = float(np.hypot(*step))
    return p.copy() if n == 0 else p + step * min(1.0, distance / n)


def followable_start(path: np.ndarray, robot: np.ndarray, yaw: float,
                     distance: float) -> tuple[np.ndarray, float]:
    """A new local path ``path`` (K, 2) cut to start where a robot at ``robot`` (2,) heading
    ``yaw`` (rad) can follow it: the points before the robot's projection dropped and the
    robot's position first — and the signed angle (rad, in (−π, π]) from the heading to the
    point ``distance`` (m) along the cut path, the bearing its first segment asks a tracker to
    turn through (0 when that point is the robot's own position)."""
    i, _, _ = project_on_path(path, robot)
    cut = np.vstack([robot, path[i + 1:] if len(path) > 1 else path])
    aim = advance_along(cut, robot, distance, (0, 0.0, 0.0))
    dx, dy = aim - robot
    if dx == 0.0 and dy == 0.0:
        return cut, 0.0
    return cut, float(math.remainder(math.atan2(dy, dx) - yaw, math.tau))


class Route:
    """The robot's progress along a global path (K, 2): :attr:`progress` is the nearest node
    within ``window`` nodes ahead (it never decreases), :attr:`left` the arc length (m) from the
    robot's projection on the path to its end."""

    def __init__(self, path: np.ndarray, window: int) -> None:
        self.path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        seg = np.hypot(*np.diff(self.path, axis=0).T)
        self._arc_left = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        """Arc length (m) from each node of the path to its end."""
        self.window = window
        self.progress = 0
        self.left = float(self._arc_left[0])

    def advance(self, robot: np.ndarray) -> None:
        """Update :attr:`progress` and :attr:`left` for the robot at ``robot`` (2,)."""
        # Component by component with ufuncs (no np.sum / np.clip wrappers): the same arithmetic.
        x, y = robot[0], robot[1]
        lo = self.progress
        nodes = self.path[lo:lo + self.window + 1]
        self.progress = lo + int(np.argmin(np.hypot(nodes[:, 0] - x, nodes[:, 1] - y)))
        lo = max(self.progress - 1, 0)  # the segments into and out of the progress node on
        nodes = self.path[lo:lo + self.window + 1]
        if len(nodes) < 2:
            self.left = 0.0
            return
        a, b = nodes[:-1], nodes[1:]
        ab = b - a
        ax, ay, abx, aby = a[:, 0], a[:, 1], ab[:, 0], ab[:, 1]
        dot = (x - ax) * abx + (y - ay) * aby
        frac = np.minimum(np.maximum(dot / np.maximum(abx * abx + aby * aby, 1e-12), 0), 1)
        fx, fy = ax + frac * abx, ay + frac * aby
        i = int(np.argmin(np.hypot(fx - x, fy - y)))
        self.left = float(self._arc_left[lo + i + 1] + np.hypot(b[i, 0] - fx[i], b[i, 1] - fy[i]))

    def ahead(self) -> np.ndarray:
        """The path from the progress node on."""
        return self.path[self.progress:]
