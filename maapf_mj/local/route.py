"""The global route: the A* path the robot follows (:func:`plan_global_path`), the robot's
progress along it (:class:`Route`), and polyline geometry (:func:`project_on_path`,
:func:`advance_along`, :func:`follow`, :func:`followable_start`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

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
    i, frac, dist = _project(np.ascontiguousarray(path, dtype=np.float64), float(p[0]), float(p[1]))
    return i, frac, dist


def advance_along(path: np.ndarray, p: np.ndarray, distance: float,
                  projection: tuple[int, float, float] | None = None) -> np.ndarray:
    """Move ``p`` by at most ``distance`` (m) towards the point ``distance`` ahead of its
    projection on ``path`` — exactly along the path when ``p`` is on it, converging when not.
    ``projection``: ``project_on_path(path, p)`` if the caller has it."""
    if not len(path):
        raise ValueError("advance_along: the path is empty")
    path = np.ascontiguousarray(path, dtype=np.float64)
    x, y = float(p[0]), float(p[1])
    i, frac, _ = (_project(path, x, y) if projection is None else projection) if len(path) > 1 \
        else (0, 0.0, 0.0)
    return _advance(path, x, y, float(distance), int(i), float(frac))


# The kernels: one pass in plain float arithmetic, in the order numpy's vectorised version of
# the same formulas evaluated them (np.maximum/np.minimum's choice on ties and NaN, np.argmin's
# first minimum, np.interp's segment and formula), so that every result is bit for bit that
# version's; tests/test_route_kernels.py compares them on random paths. ``math.hypot`` in a
# numba kernel is the C library's hypot, as np.hypot's (Python's own math.hypot is not).

@njit(cache=True, nogil=True)
def _clip01(f):  # pragma: no cover - compiled
    """``np.minimum(np.maximum(f, 0), 1)`` (which keep the bound on a tie: ``-0.0`` → ``0.0``)."""
    f = f if f > 0.0 or f != f else 0.0
    return f if f < 1.0 or f != f else 1.0


@njit(cache=True, nogil=True)
def _project(path, px, py):  # pragma: no cover - compiled
    """(segment index, fraction, distance) of the closest point of ``path`` to (px, py)."""
    n = path.shape[0]
    if n == 1:
        return 0, 0.0, math.hypot(path[0, 0] - px, path[0, 1] - py)
    best_i, best_f, best_d = 0, 0.0, np.inf
    for k in range(n - 1):
        ax, ay = path[k, 0], path[k, 1]
        abx, aby = path[k + 1, 0] - ax, path[k + 1, 1] - ay
        len2 = abx * abx + aby * aby
        dot = (px - ax) * abx + (py - ay) * aby
        f = _clip01(dot / (len2 if len2 > 0 else 1.0))
        d = math.hypot(ax + f * abx - px, ay + f * aby - py)
        if d != d:
            return k, f, d
        if d < best_d or k == 0:
            best_i, best_f, best_d = k, f, d
    return best_i, best_f, best_d


@njit(cache=True, nogil=True)
def _advance(path, px, py, distance, i, frac):  # pragma: no cover - compiled
    """:func:`advance_along` from the projection (i, frac) of (px, py) on ``path``: the point
    ``distance`` along the path from the projection's foot (np.interp of the arc lengths
    cumulated from the foot), then at most ``distance`` from (px, py) towards it."""
    n = path.shape[0]
    tx, ty = path[0, 0], path[0, 1]
    if n > 1:
        ax, ay = path[i, 0] + frac * (path[i + 1, 0] - path[i, 0]), path[i, 1] + frac * (
            path[i + 1, 1] - path[i, 1])
        arc = 0.0
        tx, ty = path[n - 1, 0], path[n - 1, 1]  # the path's end is within distance
        for k in range(i + 1, n):
            bx, by = path[k, 0], path[k, 1]
            nxt = arc + math.hypot(bx - ax, by - ay)
            if nxt > distance:  # np.interp's segment [arc, nxt): its formula
                if arc == distance:
                    tx, ty = ax, ay
                else:
                    tx = (bx - ax) / (nxt - arc) * (distance - arc) + ax
                    ty = (by - ay) / (nxt - arc) * (distance - arc) + ay
                break
            arc, ax, ay = nxt, bx, by
    out = np.empty(2)
    sx, sy = tx - px, ty - py
    norm = math.hypot(sx, sy)
    if norm == 0:
        out[0], out[1] = px, py
    else:
        f = min(1.0, distance / norm)
        out[0], out[1] = px + sx * f, py + sy * f
    return out


def follow(path: np.ndarray, robot: np.ndarray, step: float, n: int) -> np.ndarray:
    """Positions ``(n + 1, 2)`` of a robot at ``robot`` that follows ``path`` (K, 2) by ``step``
    m at a time as the plants do: ``n`` :func:`advance_along` steps in a row (towards the point
    ``step`` ahead of its projection, converging onto the path when off it), in one kernel."""
    if not len(path):
        raise ValueError("advance_along: the path is empty")
    return _follow(np.ascontiguousarray(path, dtype=np.float64), float(robot[0]),
                   float(robot[1]), float(step), int(n))


@njit(cache=True, nogil=True)
def _follow(path, x, y, step, n):  # pragma: no cover - compiled
    """:func:`follow`: ``n`` times :func:`_project` then :func:`_advance`."""
    out = np.empty((n + 1, 2))
    out[0, 0], out[0, 1] = x, y
    for k in range(n):
        px, py = out[k, 0], out[k, 1]
        i, frac = 0, 0.0
        if path.shape[0] > 1:
            i, frac, _ = _project(path, px, py)
        nxt = _advance(path, px, py, step, i, frac)
        out[k + 1, 0], out[k + 1, 1] = nxt[0], nxt[1]
    return out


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
        self._ahead: np.ndarray | None = None
        self._ahead_from = 0

    def advance(self, robot: np.ndarray) -> None:
        """Update :attr:`progress` and :attr:`left` for the robot at ``robot`` (2,)."""
        self.progress, self.left = _route_advance(self.path, self._arc_left, self.progress,
                                                  self.window, float(robot[0]), float(robot[1]))

    def ahead(self) -> np.ndarray:
        """The path from the progress node on: the same (read-only) view while the progress
        stays, so that a consumer can tell by identity that it has not changed."""
        if self._ahead is None or self._ahead_from != self.progress:
            self._ahead, self._ahead_from = self.path[self.progress:], self.progress
            self._ahead.flags.writeable = False
        return self._ahead


@njit(cache=True, nogil=True)
def _route_advance(path, arc_left, progress, window, x, y):  # pragma: no cover - compiled
    """:meth:`Route.advance`: the new progress (the nearest of the ``window + 1`` nodes from
    ``progress`` on) and the arc length left from the robot's projection on the segments into
    and out of it."""
    n = path.shape[0]
    lo, best = progress, np.inf
    for k in range(lo, min(lo + window + 1, n)):
        d = math.hypot(path[k, 0] - x, path[k, 1] - y)
        if d != d:
            progress = k
            break
        if d < best or k == lo:
            progress, best = k, d
    lo = max(progress - 1, 0)
    hi = min(lo + window + 1, n)
    if hi - lo < 2:
        return progress, 0.0
    best_i, best, best_fx, best_fy = lo, np.inf, 0.0, 0.0
    for k in range(lo, hi - 1):
        ax, ay = path[k, 0], path[k, 1]
        abx, aby = path[k + 1, 0] - ax, path[k + 1, 1] - ay
        len2 = abx * abx + aby * aby
        len2 = len2 if len2 > 1e-12 or len2 != len2 else 1e-12  # np.maximum(len2, 1e-12)
        f = _clip01(((x - ax) * abx + (y - ay) * aby) / len2)
        fx, fy = ax + f * abx, ay + f * aby
        d = math.hypot(fx - x, fy - y)
        if d < best or k == lo or d != d:
            best_i, best, best_fx, best_fy = k, d, fx, fy
            if d != d:
                break
    return progress, arc_left[best_i + 1] + math.hypot(path[best_i + 1, 0] - best_fx,
                                                       path[best_i + 1, 1] - best_fy)
