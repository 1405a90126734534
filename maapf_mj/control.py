"""Path tracking for a differential-drive robot: pure pursuit on a polyline, (v, ω) → wheel speeds.

Pure math on numpy arrays (no MuJoCo): the MuJoCo plant calls :func:`pursue` at its control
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

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from maapf_mj.validation import require_non_negative, require_positive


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
        require_positive(self, "wheel_radius", "track_width", "max_wheel_speed")

    def wheel_speeds(self, v: float, omega: float) -> np.ndarray:
        """(left, right) wheel speeds (rad/s) for body speed ``v`` (m/s) and yaw rate ``omega``
        (rad/s); when a wheel would exceed ``max_wheel_speed`` both are scaled down together,
        which keeps the curvature ``ω/v``."""
        return np.array(_wheel_speeds(float(v), float(omega), self._kernel_constants))

    @functools.cached_property
    def _kernel_constants(self) -> np.ndarray:
        """:func:`_wheel_speeds`'s constants: half the track width, the wheel radius, the limit."""
        return np.array([0.5 * self.track_width, self.wheel_radius, self.max_wheel_speed])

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
        require_positive(self, "cruise_speed", "max_yaw_rate", "lookahead", "max_lateral_accel",
                         "turn_in_place", "heading_gain", "decel", "goal_tolerance")
        require_non_negative(self, "lookahead_time", "slope_slowdown")

    @property
    def lookahead_distance(self) -> float:
        return self.lookahead + self.lookahead_time * self.cruise_speed

    @functools.cached_property
    def _kernel_constants(self) -> np.ndarray:
        """:func:`pursue`'s kernel's constants (one array: a cheaper call than nine floats)."""
        return np.array([self.cruise_speed, self.max_yaw_rate, self.lookahead_distance,
                         self.max_lateral_accel, self.turn_in_place, self.heading_gain,
                         self.slope_slowdown, self.decel, self.goal_tolerance])


class TrackCommand(NamedTuple):
    """One tracking decision (a named tuple, as :class:`~maapf_mj.plant.Pose`)."""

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


def _as_path(path: np.ndarray) -> np.ndarray:
    p = np.ascontiguousarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
        raise ValueError(f"path must be a non-empty (K, 2) array, got shape {p.shape}")
    return p


@numba.njit(cache=True, nogil=True)
def _project_kernel(p, qx, qy, s_min, window):  # pragma: no cover - compiled
    """(s, distance, total length) of the nearest point of polyline ``p`` to (qx, qy) with
    ``s_min ≤ s ≤ s_min + window``; the end point when ``s_min`` is past the end."""
    best_d, best_s, s0 = np.inf, 0.0, 0.0
    if p.shape[0] == 1:
        return 0.0, math.hypot(qx - p[0, 0], qy - p[0, 1]), 0.0
    for i in range(p.shape[0] - 1):
        ax, ay = p[i, 0], p[i, 1]
        dx, dy = p[i + 1, 0] - ax, p[i + 1, 1] - ay
        seg = math.hypot(dx, dy)
        s1 = s0 + seg
        if s1 >= s_min and s0 <= s_min + window:
            u = ((qx - ax) * dx + (qy - ay) * dy) / (seg * seg) if seg > 0 else 0.0
            lo = (s_min - s0) / seg if seg > 0 else 0.0
            hi = (s_min + window - s0) / seg if seg > 0 else 1.0
            u = min(max(u, max(lo, 0.0)), min(hi, 1.0))
            d = math.hypot(qx - ax - u * dx, qy - ay - u * dy)
            if d < best_d:
                best_d, best_s = d, s0 + u * seg
        s0 = s1
    if best_d == np.inf:
        n = p.shape[0] - 1
        return s0, math.hypot(qx - p[n, 0], qy - p[n, 1]), s0
    return best_s, best_d, s0


@numba.njit(cache=True, nogil=True)
def _length_kernel(p):  # pragma: no cover - compiled
    total = 0.0
    for i in range(p.shape[0] - 1):
        total += math.hypot(p[i + 1, 0] - p[i, 0], p[i + 1, 1] - p[i, 1])
    return total


@numba.njit(cache=True, nogil=True)
def _point_kernel(p, s):  # pragma: no cover - compiled
    s0 = 0.0
    for i in range(p.shape[0] - 1):
        dx, dy = p[i + 1, 0] - p[i, 0], p[i + 1, 1] - p[i, 1]
        seg = math.hypot(dx, dy)
        if s <= s0 + seg and seg > 0:
            u = max(s - s0, 0.0) / seg
            return p[i, 0] + u * dx, p[i, 1] + u * dy
        s0 += seg
    n = p.shape[0] - 1
    return p[n, 0], p[n, 1]


@numba.njit(cache=True, nogil=True)
def _py_hypot(a, b):  # pragma: no cover - compiled
    """Python's ``math.hypot(a, b)`` (CPython 3.11's ``vector_norm`` in Modules/mathmodule.c:
    power-of-two scaling, Veltkamp–Dekker squares, compensated sums, one correction of the
    square root), not the C library's ``hypot`` that ``math.hypot`` in numba is (they differ in
    ~0.5 % of cases): :func:`pursue` was Python arithmetic, and its kernel keeps every float of
    it (``tests/test_control.py`` compares them on millions of pairs)."""
    x0, x1 = abs(a), abs(b)
    mx = 0.0
    if x0 > mx:
        mx = x0
    if x1 > mx:
        mx = x1
    if math.isinf(mx):
        return mx
    if math.isnan(x0) or math.isnan(x1):
        return math.nan
    if mx == 0.0:
        return mx
    max_e = math.frexp(mx)[1]
    csum, frac1, frac2, frac3 = 1.0, 0.0, 0.0, 0.0
    if max_e < -1023:  # subnormal: ldexp(1, -max_e) would overflow, divide by the largest
        for x in (x0, x1):
            x = x / mx
            x = x * x
            old = csum
            csum += x
            frac1 += (old - csum) + x
        return mx * math.sqrt(csum - 1.0 + frac1)
    t27 = 134217729.0  # 2**27 + 1, the Veltkamp split
    scale = math.ldexp(1.0, -max_e)
    for x in (x0, x1):
        x = x * scale
        t = x * t27
        hi = t - (t - x)
        lo = x - hi
        x = hi * hi
        old = csum
        csum += x
        frac1 += (old - csum) + x
        x = 2.0 * hi * lo
        old = csum
        csum += x
        frac2 += (old - csum) + x
        frac3 += lo * lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
    t = h * t27
    hi = t - (t - h)
    lo = h - hi
    x = -hi * hi
    old = csum
    csum += x
    frac1 += (old - csum) + x
    x = -2.0 * hi * lo
    old = csum
    csum += x
    frac2 += (old - csum) + x
    x = -lo * lo
    old = csum
    csum += x
    frac3 += (old - csum) + x
    x = csum - 1.0 + (frac1 + frac2 + frac3)
    return (h + x / (2.0 * h)) / scale


@numba.njit(cache=True, nogil=True)
def _py_min(a, b):  # pragma: no cover - compiled
    """Python's ``min(a, b)`` of floats (the first on a tie or a NaN)."""
    return b if b < a else a


@numba.njit(cache=True, nogil=True)
def _py_max(a, b):  # pragma: no cover - compiled
    """Python's ``max(a, b)`` of floats (the first on a tie or a NaN)."""
    return b if b > a else a


@numba.njit(cache=True, nogil=True)
def _wheel_speeds(v, omega, k):  # pragma: no cover - compiled
    """:meth:`DiffDrive.wheel_speeds` (``k``: its ``_kernel_constants``) as (left, right), the
    Python float arithmetic it was (``tests/test_control.py`` keeps it and compares them)."""
    half, radius, limit = k[0], k[1], k[2]
    left, right = (v - omega * half) / radius, (v + omega * half) / radius
    peak = _py_max(abs(left), abs(right))
    scale = limit / peak if peak > limit else 1.0
    return left * scale, right * scale


@numba.njit(cache=True, nogil=True)
def _pursue_wheels(p, qx, qy, yaw, s_min, pitch, stop_at_end, k, drive):  # pragma: no cover
    """:meth:`PathTracker.wheel_speeds` in one call: :func:`_pursue_kernel`'s (v, ω) as wheel
    speeds (2,) (``drive``: :attr:`DiffDrive._kernel_constants`), its progress and cross-track
    error."""
    v, omega, _, _, s, xte, _, _ = _pursue_kernel(p, qx, qy, yaw, s_min, pitch, stop_at_end, k)
    wheels = np.empty(2)
    wheels[0], wheels[1] = _wheel_speeds(v, omega, drive)
    return wheels, s, xte


@numba.njit(cache=True, nogil=True)
def _pursue_kernel(p, qx, qy, yaw, s_min, pitch, stop_at_end, k):  # pragma: no cover
    """:func:`pursue` in one call, the Python arithmetic it was in the same order (``k``:
    :attr:`TrackerParams._kernel_constants`): (v, ω, look-ahead x, y, progress, cross-track
    error, remaining, at goal)."""
    look = k[2]
    s, _, total = _project_kernel(p, qx, qy, s_min, 2.0 * look)
    xte = _project_kernel(p, qx, qy, 0.0, np.inf)[1]
    remaining = total - s
    n = p.shape[0] - 1
    to_end = _py_hypot(p[n, 0] - qx, p[n, 1] - qy)
    if stop_at_end and to_end <= k[8] and remaining <= look:
        return 0.0, 0.0, p[n, 0], p[n, 1], s, xte, remaining, True
    tx, ty = _point_kernel(p, s + look)
    c, si = math.cos(yaw), math.sin(yaw)
    x_r, y_r = c * (tx - qx) + si * (ty - qy), -si * (tx - qx) + c * (ty - qy)
    dist = _py_hypot(x_r, y_r)
    alpha = math.atan2(y_r, x_r) if dist > 1e-9 else 0.0
    if abs(alpha) > k[4]:
        omega = _py_max(-k[1], _py_min(k[1], k[5] * alpha))
        return 0.0, omega, tx, ty, s, xte, remaining, False
    kappa = 2.0 * math.sin(alpha) / _py_max(dist, 1e-6)
    v = k[0] * math.cos(alpha)
    if abs(kappa) > 1e-9:
        v = _py_min(_py_min(v, math.sqrt(k[3] / abs(kappa))), k[1] / abs(kappa))
    v /= 1.0 + k[6] * abs(math.tan(pitch))
    if stop_at_end:
        v = _py_min(v, math.sqrt(2.0 * k[7] * _py_max(to_end - 0.5 * k[8], 0.0)))
    return v, v * kappa, tx, ty, s, xte, remaining, False


def project(path: np.ndarray, xy: np.ndarray, s_min: float = 0.0,
            window: float = math.inf) -> tuple[float, float]:
    """(arc length s, distance) of the point of ``path`` nearest to ``xy`` with
    ``s_min ≤ s ≤ s_min + window``."""
    s, d, _ = _project_kernel(_as_path(path), float(xy[0]), float(xy[1]), float(s_min),
                              float(window))
    return s, d


def point_at(path: np.ndarray, s: float) -> np.ndarray:
    """The point (m) at arc length ``s`` along ``path`` (clamped to its ends)."""
    return np.array(_point_kernel(_as_path(path), float(s)))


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
    return _pursue(_as_path(path), xy, yaw, params, s_min, pitch, stop_at_end)


def _pursue(p: np.ndarray, xy, yaw: float, params: TrackerParams, s_min: float, pitch: float,
            stop_at_end: bool) -> TrackCommand:
    """:func:`pursue` of a path ``p`` already checked by ``_as_path``."""
    v, omega, tx, ty, s, xte, remaining, at_goal = _pursue_kernel(
        p, float(xy[0]), float(xy[1]), float(yaw), float(s_min), float(pitch), bool(stop_at_end),
        params._kernel_constants)
    return TrackCommand(v, omega, np.array([tx, ty]), s, xte, remaining, at_goal)


class PathTracker:
    """:func:`pursue` with the progress kept between calls while the path stays the same.

    The plant hands the path to follow at every tick; when it is the same path (equal points)
    or a suffix of the previous one (the remainder of a global path), progress carries over —
    so a path that passes near itself is followed in order; any other path starts from 0.
    """

    def __init__(self, params: TrackerParams = TrackerParams()) -> None:
        self.params = params
        self._path: np.ndarray | None = None
        self._s = 0.0

    def command(self, path: np.ndarray, xy: np.ndarray, yaw: float, *, pitch: float = 0.0,
                stop_at_end: bool = True) -> TrackCommand:
        self._take(path)
        cmd = _pursue(self._path, xy, yaw, self.params, self._s, pitch, stop_at_end)
        self._s = cmd.progress
        return cmd

    def wheel_speeds(self, drive: DiffDrive, path: np.ndarray, xy: np.ndarray, yaw: float, *,
                     pitch: float = 0.0, stop_at_end: bool = True) -> tuple[np.ndarray, float]:
        """:meth:`command`'s ``(v, ω)`` as ``drive``'s wheel speeds (2,) rad/s
        (:meth:`DiffDrive.wheel_speeds`) and its cross-track error (m), in one kernel call: the
        MuJoCo plant's control tick, without the :class:`TrackCommand` it does not read."""
        self._take(path)
        wheels, self._s, xte = _pursue_wheels(
            self._path, float(xy[0]), float(xy[1]), float(yaw), self._s, float(pitch),
            bool(stop_at_end), self.params._kernel_constants, drive._kernel_constants)
        return wheels, xte

    def _take(self, path: np.ndarray) -> None:
        """Follow ``path`` from now on, its progress carried over (see the class docstring)."""
        if path is not self._path:  # the navigator hands the same array on while the path stays
            p = _as_path(path)
            self._s, self._path = self._carried_progress(p), p

    def _carried_progress(self, p: np.ndarray) -> float:
        prev = self._path
        if prev is None or len(p) > len(prev):
            return 0.0
        k = len(prev) - len(p)
        if not (prev[k:] == p).all():
            return 0.0
        return max(0.0, self._s - _length_kernel(prev[:k + 1])) if k else self._s
