"""The local map and the local goal (``docs/spec.md`` §5.3–5.4).

The **local map** is the disc of radius ``R_d`` (the detection radius) around the robot: the
static cylinders that reach into it, plus every predicted position of each detected mover as a
static cylinder of that mover's radius. The **local goal** is the first global-path node ahead
of the robot's progress at distance ≥ ``R_d`` from the robot that is not inside a predicted
footprint; when there is none, the global goal.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class LocalMap:
    """Cylinders ``obstacles`` (K, 3) of ``x, y, radius`` (m) in the disc ``center``, ``radius``.

    The first ``n_static`` rows are static obstacles; the others are predicted footprints, row
    ``n_static + i`` belonging to mover ``owners[i]``.
    """

    center: np.ndarray
    radius: float
    obstacles: np.ndarray
    n_static: int
    owners: tuple[str, ...]

    def __post_init__(self) -> None:
        for name in ("center", "obstacles"):
            a = np.array(getattr(self, name), dtype=np.float64)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def predicted(self) -> np.ndarray:
        """The predicted footprints (K_p, 3)."""
        return self.obstacles[self.n_static:]


def near(cylinders: np.ndarray, xy: np.ndarray, reach: float) -> np.ndarray:
    """The cylinders ``(K, 3)`` whose surface is within ``reach`` m of ``xy``."""
    c = np.asarray(cylinders, dtype=np.float64).reshape(-1, 3)
    return c[np.hypot(c[:, 0] - xy[0], c[:, 1] - xy[1]) - c[:, 2] <= reach]


def build_local_map(center, radius: float, static: np.ndarray,
                    predicted: Mapping[str, tuple[np.ndarray, float]]) -> LocalMap:
    """The local map around ``center`` (2,) of ``radius`` (m).

    ``static`` (K, 3) are the static cylinders; ``predicted`` maps a mover's name to its
    positions ``(H, 2)`` (its current one and the predicted ones) and its radius (m). A
    cylinder belongs to the disc when any part of it lies within ``radius`` of ``center``.
    """
    center = np.asarray(center, dtype=np.float64).reshape(2)
    static = np.asarray(static, dtype=np.float64).reshape(-1, 3)
    kept_static = near(static, center, radius)
    footprints, owners = footprint_cylinders(center, radius, predicted)
    return LocalMap(center, float(radius), np.concatenate([kept_static, footprints]), len(kept_static),
                    owners)


def footprint_cylinders(center, radius: float, predicted: Mapping[str, tuple[np.ndarray, float]]
                        ) -> tuple[np.ndarray, tuple[str, ...]]:
    """The predicted footprints of :func:`build_local_map`: cylinders ``(K, 3)`` of the movers'
    positions ``predicted`` (name → (positions (H, 2), radius)) that reach into the disc
    ``center`` (2,), ``radius`` (m), and the mover each row belongs to."""
    rows, owners = [np.empty((0, 3))], []
    for name, (positions, r) in predicted.items():
        pos = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        cyl = np.empty((len(pos), 3))
        cyl[:, :2], cyl[:, 2] = pos, float(r)
        cyl = near(cyl, center, radius)
        rows.append(cyl)
        owners += [name] * len(cyl)
    return np.concatenate(rows), tuple(owners)


def reachable(positions, times, radius: float, robot_xy, *, speed: float, robot_radius: float,
              margin: float) -> np.ndarray:
    """Space-time footprints: which predicted positions ``(H, 2)`` of a mover of ``radius`` at
    ``times`` ``(H,)`` (s from now; negative counts as now) the robot at ``robot_xy`` could be
    near at that time, moving at ≤ ``speed`` (m/s) — a bool mask ``(H,)``.

    Position ``i`` is kept when ``|p_i − robot| ≤ speed·τ_i + robot_radius + radius + margin +
    s_i/2``: the robot's reach by then, grown by both footprints, the ``margin`` (m) for the
    prediction's error, and half the mover's step ``s_i`` to its nearer neighbouring sample
    (between samples it is somewhere on that segment, and a fast mover's samples are far apart).
    A position the robot cannot reach before the mover has left it cannot be collided with, so
    it need not block the local map (the paper's whole chain, ``footprints = "chain"``, keeps
    every one: a shuttling mover's 9 s of future become a wall across the path).
    """
    pos = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 2)
    times = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
    if len(times) != len(pos):
        raise ValueError(f"reachable: {len(pos)} positions but {len(times)} times")
    robot = np.asarray(robot_xy, dtype=np.float64).reshape(2)
    return _reachable(pos, times, float(robot[0]), float(robot[1]), float(speed),
                      float(robot_radius), float(radius), float(margin))


@njit(cache=True, nogil=True)
def _reachable(pos, times, rx, ry, speed, robot_radius, radius, margin):  # pragma: no cover
    """:func:`reachable` in one pass, in the order of its numpy formula (``tests/test_local_map.py``
    keeps that formula and compares them bit for bit)."""
    n = pos.shape[0]
    keep = np.zeros(n, dtype=np.bool_)
    prev = np.inf  # the step to the previous sample
    for i in range(n):
        nxt = math.hypot(pos[i + 1, 0] - pos[i, 0], pos[i + 1, 1] - pos[i, 1]) if i + 1 < n \
            else np.inf
        m = np.nan if prev != prev or nxt != nxt else min(prev, nxt)  # np.minimum
        half = 0.5 * m
        half = half if math.isfinite(half) else 0.0
        t = times[i]
        tau = t if t > 0.0 or t != t else 0.0  # np.maximum(t, 0)
        reach = speed * tau + robot_radius + radius + margin + half
        keep[i] = math.hypot(pos[i, 0] - rx, pos[i, 1] - ry) <= reach
        prev = nxt
    return keep


def comes_within(points, cylinders, margin: float, clearance: float) -> bool:
    """Whether a point of ``points`` (N, 2) comes within ``clearance`` m of a cylinder of
    ``cylinders`` (K, 3) grown by ``margin`` m: ``np.any(np.hypot(px − cx, py − cy) − r −
    margin <= clearance)`` over every pair, in one pass that stops at the first (the same C
    hypot and the same subtractions in the same order: ``tests/test_local_map.py`` keeps the
    numpy formula and compares them)."""
    return _comes_within(np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2),
                         np.ascontiguousarray(cylinders, dtype=np.float64).reshape(-1, 3),
                         float(margin), float(clearance))


@njit(cache=True, nogil=True)
def _comes_within(points, cylinders, margin, clearance):  # pragma: no cover - compiled
    # A pair whose |dx| or |dy| alone is too far is skipped without its hypot: the C hypot is
    # faithful, so hypot(dx, dy) ≥ max(|dx|, |dy|), and rounded subtraction keeps the order:
    # the skipped pairs are exactly ones the full test rejects.
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        for k in range(cylinders.shape[0]):
            dx, dy, r = px - cylinders[k, 0], py - cylinders[k, 1], cylinders[k, 2]
            if abs(dx) - r - margin > clearance or abs(dy) - r - margin > clearance:
                continue
            if math.hypot(dx, dy) - r - margin <= clearance:
                return True
    return False


def local_goal(path_xy: np.ndarray, progress: int, robot_xy, radius: float,
               footprints: np.ndarray, margin: float = 0.0) -> int:
    """Index of the local goal on ``path_xy`` (K, 2).

    The first node ``i ≥ progress`` with ``|path[i] − robot| ≥ radius`` that lies outside every
    footprint (``(K_f, 3)`` cylinders grown by ``margin``, the robot's radius); when none
    qualifies, the last node (the global goal).
    """
    path = np.asarray(path_xy, dtype=np.float64).reshape(-1, 2)
    robot = np.asarray(robot_xy, dtype=np.float64).reshape(2)
    ahead = path[progress:]
    far = np.hypot(*(ahead - robot).T) >= radius
    fp = np.asarray(footprints, dtype=np.float64).reshape(-1, 3)
    if len(fp):
        d = np.hypot(ahead[:, None, 0] - fp[None, :, 0], ahead[:, None, 1] - fp[None, :, 1])
        far &= ~np.any(d < fp[None, :, 2] + margin, axis=1)
    hits = np.flatnonzero(far)
    return int(progress + hits[0]) if len(hits) else len(path) - 1
