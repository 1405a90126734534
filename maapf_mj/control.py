"""Path tracking for a differential-drive robot: pure pursuit on a polyline, (v, ω) → wheel speeds.

Pure math on numpy arrays (no MuJoCo): the MuJoCo runner calls :func:`pursue` at its control
rate with the robot's planar pose and sends :meth:`DiffDrive.wheel_speeds` to the wheel
actuators. Units: metres, seconds, radians; ``v`` m/s forward, ``ω`` rad/s counter-clockwise.

Pure pursuit (Coulter 1992): aim at the point one look-ahead distance ``L`` further along the
path than the robot's progress; the arc through it has curvature ``κ = 2 sin α / d`` (α: bearing
of the point in the robot frame, d: its distance). Speed is the cruise speed limited by the turn
(``v ≤ √(a_lat/|κ|)``, ``v·|κ| ≤ ω_max``, ``v ∝ cos α``), by the slope
(``v / (1 + k_slope·|tan pitch|)``) and, on a path that ends at the goal, by the stopping
distance (``v ≤ √(2·a·d_remaining)``). A bearing beyond ``turn_in_place`` turns on the spot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class DiffDrive:
    """Wheel geometry and limits of a differential drive."""

    wheel_radius: float = 0.07
    """m."""
    track_width: float = 0.30
    """m, distance between the wheels' contact points."""
    max_wheel_speed: float = 12.0
    """rad/s, the actuators' ctrlrange."""

    def __post_init__(self) -> None:
        for name in ("wheel_radius", "track_width", "max_wheel_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")

    def wheel_speeds(self, v: float, omega: float) -> np.ndarray:
        """(left, right) wheel speeds (rad/s) for body speed ``v`` (m/s) and yaw rate ``omega``
        (rad/s); when a wheel would exceed ``max_wheel_speed`` both are scaled down together,
        which keeps the curvature ``ω/v``."""
        half = 0.5 * self.track_width
        w = np.array([v - omega * half, v + omega * half]) / self.wheel_radius
        peak = float(np.max(np.abs(w)))
        return w * (self.max_wheel_speed / peak) if peak > self.max_wheel_speed else w

    def body_velocity(self, left: float, right: float) -> tuple[float, float]:
        """(v m/s, ω rad/s) of wheel speeds (rad/s)."""
        r = self.wheel_radius
        return 0.5 * r * (left + right), r * (right - left) / self.track_width


@dataclass(frozen=True, kw_only=True)
class TrackerParams:
    """Pure-pursuit gains and limits."""

    cruise_speed: float = 0.5
    """m/s."""
    max_yaw_rate: float = 2.0
    """rad/s."""
    lookahead: float = 0.5
    """m, look-ahead distance at standstill."""
    lookahead_time: float = 0.6
    """s, look-ahead grows by this times the cruise speed."""
    max_lateral_accel: float = 0.6
    """m/s², bounds speed in turns: ``v²·|κ| ≤ a_lat``."""
    turn_in_place: float = 1.0
    """rad, a bearing to the look-ahead point beyond this stops and turns on the spot."""
    heading_gain: float = 2.5
    """1/s, yaw rate per rad of bearing when turning on the spot."""
    slope_slowdown: float = 1.0
    """Speed divided by ``1 + slope_slowdown·|tan pitch|``."""
    decel: float = 0.4
    """m/s², braking used to stop at the goal."""
    goal_tolerance: float = 0.15
    """m, the goal counts as reached inside this distance."""

    def __post_init__(self) -> None:
        for name in ("cruise_speed", "max_yaw_rate", "lookahead", "max_lateral_accel",
                     "turn_in_place", "heading_gain", "decel", "goal_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("lookahead_time", "slope_slowdown"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be ≥ 0, got {getattr(self, name)}")

    @property
    def lookahead_distance(self) -> float:
        return self.lookahead + self.lookahead_time * self.cruise_speed


@dataclass(frozen=True)
class TrackCommand:
    """One tracking decision."""

    v: float
    """m/s forward."""
    omega: float
    """rad/s."""
    target: np.ndarray
    """(2,) the look-ahead point (m)."""
    progress: float
    """m of arc length along the path of the robot's projection; pass back as ``s_min``."""
    cross_track_error: float
    """m, distance from the robot to the path near its progress."""
    remaining: float
    """m of path left after the projection."""
    at_goal: bool
    """The path ends at the goal and the robot is within ``goal_tolerance`` of its end."""


def _arc(path: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])


def _as_path(path: np.ndarray) -> np.ndarray:
    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
        raise ValueError(f"path must be a non-empty (K, 2) array, got shape {p.shape}")
    return p


def project(path: np.ndarray, xy: np.ndarray, s_min: float = 0.0,
            window: float = math.inf) -> tuple[float, float]:
    """(arc length s, distance) of the point of ``path`` nearest to ``xy`` with
    ``s_min ≤ s ≤ s_min + window``."""
    p = _as_path(path)
    q = np.asarray(xy, dtype=np.float64)
    if len(p) == 1:
        return 0.0, float(np.hypot(*(q - p[0])))
    arc = _arc(p)
    a, b = p[:-1], p[1:]
    seg = b - a
    seg_len2 = np.einsum("ij,ij->i", seg, seg)
    u = np.einsum("ij,ij->i", q - a, seg) / np.where(seg_len2 > 0, seg_len2, 1.0)
    seg_len = np.sqrt(seg_len2)
    lo = np.clip((s_min - arc[:-1]) / np.where(seg_len > 0, seg_len, 1.0), 0.0, 1.0)
    hi = np.clip((s_min + window - arc[:-1]) / np.where(seg_len > 0, seg_len, 1.0), 0.0, 1.0)
    ok = hi >= lo
    ok &= arc[1:] >= s_min
    ok &= arc[:-1] <= s_min + window
    if not ok.any():  # s_min past the end: the end point
        return float(arc[-1]), float(np.hypot(*(q - p[-1])))
    u = np.clip(u, lo, hi)
    foot = a + u[:, None] * seg
    dist = np.where(ok, np.hypot(*(q - foot).T), np.inf)
    i = int(np.argmin(dist))
    return float(arc[i] + u[i] * seg_len[i]), float(dist[i])


def point_at(path: np.ndarray, s: float) -> np.ndarray:
    """The point (m) at arc length ``s`` along ``path`` (clamped to its ends)."""
    p = _as_path(path)
    arc = _arc(p)
    s = float(np.clip(s, 0.0, arc[-1]))
    return np.array([np.interp(s, arc, p[:, 0]), np.interp(s, arc, p[:, 1])])


def cross_track_error(path: np.ndarray, xy: np.ndarray) -> float:
    """m, distance from ``xy`` to the polyline ``path``."""
    return project(path, xy)[1]


def pursue(path: np.ndarray, xy: np.ndarray, yaw: float, params: TrackerParams = TrackerParams(),
           *, s_min: float = 0.0, pitch: float = 0.0, stop_at_end: bool = True) -> TrackCommand:
    """Pure-pursuit command to follow ``path`` (K, 2) from pose (``xy`` m, ``yaw`` rad).

    ``s_min`` (m) is the progress of the previous call on the same path (the projection only
    looks forward from it, within two look-ahead distances, so a path that doubles back is
    followed in order). ``pitch`` (rad) is the robot's pitch for slowing on slopes.
    ``stop_at_end``: the path ends at the goal: brake to stop there.
    """
    p = _as_path(path)
    q = np.asarray(xy, dtype=np.float64)
    look = params.lookahead_distance
    s, _ = project(p, q, s_min, window=2.0 * look)
    xte = cross_track_error(p, q)
    total = float(_arc(p)[-1])
    remaining = total - s
    to_end = float(np.hypot(*(p[-1] - q)))
    if stop_at_end and to_end <= params.goal_tolerance and remaining <= look:
        return TrackCommand(0.0, 0.0, p[-1].copy(), s, xte, remaining, True)

    target = point_at(p, s + look)
    d = target - q
    c, si = math.cos(yaw), math.sin(yaw)
    x_r, y_r = c * d[0] + si * d[1], -si * d[0] + c * d[1]
    dist = math.hypot(x_r, y_r)
    alpha = math.atan2(y_r, x_r) if dist > 1e-9 else 0.0
    if abs(alpha) > params.turn_in_place:
        omega = float(np.clip(params.heading_gain * alpha, -params.max_yaw_rate, params.max_yaw_rate))
        return TrackCommand(0.0, omega, target, s, xte, remaining, False)

    kappa = 2.0 * math.sin(alpha) / max(dist, 1e-6)
    v = params.cruise_speed * math.cos(alpha)
    if abs(kappa) > 1e-9:
        v = min(v, math.sqrt(params.max_lateral_accel / abs(kappa)), params.max_yaw_rate / abs(kappa))
    v /= 1.0 + params.slope_slowdown * abs(math.tan(pitch))
    if stop_at_end:
        v = min(v, math.sqrt(2.0 * params.decel * max(to_end - 0.5 * params.goal_tolerance, 0.0)))
    return TrackCommand(v, v * kappa, target, s, xte, remaining, False)
