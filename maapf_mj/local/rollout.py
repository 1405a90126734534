"""Unicycle rollouts and what the sampling controllers (:mod:`~maapf_mj.local.dwa`,
:mod:`~maapf_mj.local.mppi`) score them against. Pure numpy: no MuJoCo, no rerun.

A pose is ``(x, y, θ)`` (m, m, rad), a twist ``(v, ω)`` (m/s forward, rad/s counter-clockwise),
held constant over each step ``dt``. Over one step the unicycle ``ẋ = v cos θ, ẏ = v sin θ,
θ̇ = ω`` integrates exactly to

    θ' = θ + ω dt
    x' = x + v dt · sinc(ω dt / 2) · cos(θ + ω dt / 2)
    y' = y + v dt · sinc(ω dt / 2) · sin(θ + ω dt / 2)

with ``sinc(u) = sin u / u`` — the same as ``x + v/ω (sin θ' − sin θ)`` but finite and exact as
``ω → 0`` (the chord of the arc, then the straight line). A rollout of ``T`` steps is a
cumulative sum of such chords, vectorised over any number of samples (:func:`rollout`).

The world a controller sees at one cycle: the static cylinders (the grid map's obstacles) and
the map's bounds (:func:`static_gaps`, :func:`off_map`), the movers at their **predicted** positions at each
rollout time (:class:`MoverForecast`, the configured predictor's forecast, interpolated in
time), and the global path with the robot's progress along it (:class:`PathProgress`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from maapf_mj.control import project
from maapf_mj.local.fieldkernel import pairwise_sum


def unicycle_step(pose: np.ndarray, v, w, dt: float) -> np.ndarray:
    """The pose ``(..., 3)`` after ``dt`` s at twist ``(v, w)`` (broadcast), integrated exactly."""
    pose = np.asarray(pose, dtype=np.float64)
    half = 0.5 * np.asarray(w, dtype=np.float64) * dt
    chord = np.asarray(v, dtype=np.float64) * dt * np.sinc(half / math.pi)
    mid = pose[..., 2] + half
    return np.stack([pose[..., 0] + chord * np.cos(mid), pose[..., 1] + chord * np.sin(mid),
                     pose[..., 2] + 2.0 * half], axis=-1)


def rollout(pose, controls: np.ndarray, dt: float) -> np.ndarray:
    """Poses ``(..., T + 1, 3)`` from ``pose`` (3,) under ``controls`` ``(..., T, 2)`` of
    ``(v, ω)``, each held for ``dt`` s; index 0 is ``pose`` itself."""
    x0, y0, th0 = (float(c) for c in np.asarray(pose, dtype=np.float64).reshape(3))
    u = np.asarray(controls, dtype=np.float64)
    v, w = u[..., 0], u[..., 1]
    half = 0.5 * dt * w
    theta = th0 + np.cumsum(2.0 * half, axis=-1)
    mid = theta - half
    chord = v * dt * np.sinc(half / math.pi)
    out = np.empty(u.shape[:-2] + (u.shape[-2] + 1, 3))
    out[..., 0, :] = (x0, y0, th0)
    out[..., 1:, 0] = x0 + np.cumsum(chord * np.cos(mid), axis=-1)
    out[..., 1:, 1] = y0 + np.cumsum(chord * np.sin(mid), axis=-1)
    out[..., 1:, 2] = theta
    return out


def stop_at_goal(traj: np.ndarray, goal: np.ndarray, tolerance: float) -> np.ndarray:
    """Rollouts ``(..., T + 1, 3)`` that stay where they first come within ``tolerance`` m of
    ``goal`` (2,): the episode ends there, so nothing after it counts."""
    near_goal = np.hypot(traj[..., 0] - goal[0], traj[..., 1] - goal[1]) <= tolerance
    first = np.where(near_goal.any(axis=-1), near_goal.argmax(axis=-1), traj.shape[-2] - 1)
    idx = np.minimum(np.arange(traj.shape[-2]), first[..., None])
    return np.take_along_axis(traj, idx[..., None], axis=-2)


def wrap_angle(a):
    """Angles into [−π, π)."""
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


# --------------------------------------------------------------------------- the world


@dataclass(frozen=True, slots=True)
class MoverForecast:
    """Where the detected movers will be: mover ``i`` (``names[i]``, ``radii[i]`` m) is at
    ``positions[i, j]`` (m) at absolute time ``times[i, j]`` (s, increasing along ``j``) —
    its latest observation followed by its predictor's forecast. :meth:`at` interpolates
    linearly and holds the first and last knots beyond them."""

    names: tuple[str, ...]
    radii: np.ndarray
    times: np.ndarray
    positions: np.ndarray

    @classmethod
    def empty(cls) -> MoverForecast:
        return cls((), np.zeros(0), np.zeros((0, 1)), np.zeros((0, 1, 2)))

    @classmethod
    def from_tracks(cls, tracks: Sequence[tuple[str, float, float, np.ndarray,
                                               np.ndarray | None, np.ndarray | None]]
                    ) -> MoverForecast:
        """From ``(name, radius, t_seen, xy_seen, prediction times (H,) | None, prediction
        positions (H, 2) | None)`` per mover; a mover without a prediction yet stays where it was
        seen. Movers whose knot counts differ are padded by repeating their last knot."""
        if not tracks:
            return cls.empty()
        times, positions = [], []  # each mover's knots as lists: one array call for all at the end
        for _, _, t_seen, xy, pt, pp in tracks:
            t, p = [t_seen], [np.asarray(xy, dtype=np.float64).reshape(2)]
            if pt is not None and len(pt):
                rows = np.asarray(pp, dtype=np.float64).reshape(-1, 2)
                for k, tk in enumerate(np.asarray(pt, dtype=np.float64).tolist()):
                    if tk > t_seen:
                        t.append(tk)
                        p.append(rows[k])
            times.append(t)
            positions.append(p)
        n = max(len(t) for t in times)
        return cls(tuple(tr[0] for tr in tracks), np.array([tr[1] for tr in tracks], dtype=np.float64),
                   np.array([t + t[-1:] * (n - len(t)) for t in times], dtype=np.float64),
                   np.array([p + p[-1:] * (n - len(p)) for p in positions], dtype=np.float64))

    def __len__(self) -> int:
        return len(self.names)

    def at(self, t: np.ndarray) -> np.ndarray:
        """Positions ``(M, len(t), 2)`` of every mover at times ``t`` (s): ``np.interp`` per
        mover and coordinate, in one kernel (numba's ``np.interp`` is numpy's, bit for bit)."""
        return _interp_knots(self.times, self.positions,
                             np.ascontiguousarray(t, dtype=np.float64).reshape(-1))


@njit(cache=True, nogil=True)
def _interp_knots(times, positions, t):  # pragma: no cover - compiled
    out = np.empty((times.shape[0], t.shape[0], 2))
    for i in range(times.shape[0]):
        for k in range(2):
            out[i, :, k] = np.interp(t, times[i], positions[i, :, k])
    return out


def travelled(xy: np.ndarray) -> np.ndarray:
    """Length (m) ``(M,)`` of each polyline ``xy`` ``(M, T, 2)``: ``np.hypot`` of its steps summed
    as ``np.sum`` does (pairwise), in one kernel."""
    return _travelled(np.ascontiguousarray(xy, dtype=np.float64))


@njit(cache=True, nogil=True)
def _travelled(xy):  # pragma: no cover - compiled
    out = np.empty(xy.shape[0])
    steps = np.empty(max(xy.shape[1] - 1, 0))
    for m in range(xy.shape[0]):
        for j in range(steps.shape[0]):
            steps[j] = math.hypot(xy[m, j + 1, 0] - xy[m, j, 0], xy[m, j + 1, 1] - xy[m, j, 1])
        out[m] = pairwise_sum(steps)
    return out


def static_gaps(xy: np.ndarray, cylinders: np.ndarray, robot_radius: float) -> np.ndarray:
    """m between the robot's footprint at points ``(..., 2)`` and the nearest surface of the
    static cylinders ``(K, 3)`` (≤ 0: contact; ``inf`` without cylinders). A plain loop over
    the few cylinders within a horizon's reach (:func:`~maapf_mj.local.localmap.near`) — faster here than the k-d tree
    :func:`~maapf_mj.gridmap.clearance` builds for the whole map."""
    gap = np.full(xy.shape[:-1], np.inf)
    for cx, cy, r in np.asarray(cylinders, dtype=np.float64).reshape(-1, 3):
        np.minimum(gap, np.hypot(xy[..., 0] - cx, xy[..., 1] - cy) - r, out=gap)
    return gap - robot_radius


def off_map(xy: np.ndarray, bounds: tuple[tuple[float, float], tuple[float, float]] | None
            ) -> np.ndarray:
    """Whether points ``(..., 2)`` lie outside ``bounds`` ``((x0, y0), (x1, y1))`` (the robot's
    centre may reach the edge, where goals can lie, but not leave the map)."""
    if bounds is None:
        return np.zeros(xy.shape[:-1], dtype=bool)
    (x0, y0), (x1, y1) = bounds
    return ((xy[..., 0] < x0) | (xy[..., 0] > x1) | (xy[..., 1] < y0) | (xy[..., 1] > y1))


def mover_gaps(xy: np.ndarray, movers_xy: np.ndarray, radii: np.ndarray,
               robot_radius: float) -> np.ndarray:
    """m between the robot's footprint at ``xy`` ``(..., T, 2)`` and the nearest mover at the
    same time step, ``movers_xy`` ``(M, T, 2)`` of radii ``(M,)``; ``inf`` without movers."""
    gap = np.full(xy.shape[:-1], np.inf)
    for m in range(len(radii)):
        d = np.hypot(xy[..., 0] - movers_xy[m, :, 0], xy[..., 1] - movers_xy[m, :, 1])
        np.minimum(gap, d - radii[m] - robot_radius, out=gap)
    return gap


def proximity(gap: np.ndarray, inflation: float) -> np.ndarray:
    """``(1 − gap/inflation)²`` inside the inflation distance, 0 beyond, 1 in contact."""
    return np.square(np.clip(1.0 - gap / inflation, 0.0, 1.0))


class PathProgress:
    """The global path ``(N, 2)`` and the robot's progress along it (arc length, m), which only
    moves forward (:func:`~maapf_mj.control.project` within ``window`` m ahead)."""

    def __init__(self, path: np.ndarray, window: float) -> None:
        self.path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        self.arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(self.path, axis=0).T))])
        self.window = window
        self.s = 0.0

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    def update(self, xy) -> float:
        """Progress (m) of the robot at ``xy``."""
        self.s = project(self.path, xy, s_min=self.s, window=self.window)[0]
        return self.s

    def points(self, s: np.ndarray) -> np.ndarray:
        """Points ``(..., 2)`` at arc lengths ``s`` (clamped to the path's ends)."""
        s = np.clip(s, 0.0, self.length)
        return np.stack([np.interp(s, self.arc, self.path[:, 0]),
                         np.interp(s, self.arc, self.path[:, 1])], axis=-1)

    def ahead(self, length: float) -> tuple[np.ndarray, np.ndarray]:
        """The polyline from the progress on over ``length`` m (less near the end): its
        ``(arc lengths (P,), points (P, 2))``, the path's nodes in between included."""
        end = min(self.s + length, self.length)
        inner = (self.arc > self.s) & (self.arc < end)
        s = np.concatenate([[self.s], self.arc[inner], [end]])
        return s, self.points(s)


def polyline_distance(xy: np.ndarray, arcs: np.ndarray,
                      points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance, arc length of the nearest point) from each of ``xy`` (..., 2) to the polyline
    ``points`` (P, 2) whose vertices lie at arc lengths ``arcs`` (P,)."""
    if len(points) == 1:
        return np.hypot(xy[..., 0] - points[0, 0], xy[..., 1] - points[0, 1]), np.full(
            xy.shape[:-1], arcs[0])
    a, ab = points[:-1], np.diff(points, axis=0)
    seg = np.diff(arcs)
    len2 = np.maximum(np.sum(ab * ab, axis=1), 1e-18)
    qx, qy = xy[..., None, 0] - a[:, 0], xy[..., None, 1] - a[:, 1]
    u = np.clip((qx * ab[:, 0] + qy * ab[:, 1]) / len2, 0.0, 1.0)
    d2 = np.square(qx - u * ab[:, 0]) + np.square(qy - u * ab[:, 1])
    i = np.argmin(d2, axis=-1)[..., None]
    return (np.sqrt(np.take_along_axis(d2, i, axis=-1)[..., 0]),
            arcs[i[..., 0]] + np.take_along_axis(u, i, axis=-1)[..., 0] * seg[i[..., 0]])


@dataclass(frozen=True)
class TwistCommand:
    """One controller decision: the twist to hold until the next one, and how it was chosen.

    ``trajectory`` ``(T + 1, 3)``: the chosen rollout's poses (the plan); ``samples``
    ``(S, T + 1, 3)``: a subset of the evaluated rollouts (for the viewer); ``cost`` of the
    chosen rollout; ``feasible``: it keeps out of contact over the whole horizon."""

    v: float
    omega: float
    trajectory: np.ndarray
    samples: np.ndarray
    cost: float
    feasible: bool
