"""Scripted motions of moving obstacles, as pure functions of time.

Every motion maps time ``t`` (s, scalar or array) to positions ``(..., 2)`` (m). Times before 0
give the start; a motion with an end (``Linear`` with a duration, ``Polynomial``) holds its
final position afterwards (``docs/spec.md`` §6: a mover that reaches the end of its track
stops there).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class Motion(Protocol):
    def position(self, t: np.ndarray | float) -> np.ndarray: ...


def _as_time(t: np.ndarray | float) -> np.ndarray:
    return np.maximum(np.asarray(t, dtype=np.float64), 0.0)


def _check_point(name: str, p: tuple[float, ...]) -> None:
    if len(p) != 2 or not all(np.isfinite(p)):
        raise ValueError(f"{name} must be two finite numbers [x, y], got {list(p)}")


@dataclass(frozen=True, kw_only=True)
class Linear:
    """Constant velocity ``velocity`` (m/s) from ``start`` (m) for ``duration`` s (``None``: forever)."""

    start: tuple[float, float]
    velocity: tuple[float, float]
    duration: float | None = None

    def __post_init__(self) -> None:
        _check_point("start", self.start)
        _check_point("velocity", self.velocity)
        if self.duration is not None and not self.duration > 0:
            raise ValueError(f"duration must be > 0 s, got {self.duration}")

    def position(self, t: np.ndarray | float) -> np.ndarray:
        tt = _as_time(t)
        if self.duration is not None:
            tt = np.minimum(tt, self.duration)
        return np.asarray(self.start) + tt[..., None] * np.asarray(self.velocity)


@dataclass(frozen=True, kw_only=True)
class BackAndForth:
    """Shuttles between ``a`` and ``b`` (m) at ``speed`` (m/s), starting at ``a``, forever."""

    a: tuple[float, float]
    b: tuple[float, float]
    speed: float

    def __post_init__(self) -> None:
        _check_point("a", self.a)
        _check_point("b", self.b)
        if not self.speed > 0:
            raise ValueError(f"speed must be > 0 m/s, got {self.speed}")
        if np.allclose(self.a, self.b):
            raise ValueError("a and b must differ")

    def position(self, t: np.ndarray | float) -> np.ndarray:
        a, b = np.asarray(self.a), np.asarray(self.b)
        leg = float(np.linalg.norm(b - a)) / self.speed
        phase = np.mod(_as_time(t), 2 * leg) / leg  # 0..2
        s = np.where(phase <= 1.0, phase, 2.0 - phase)
        return a + s[..., None] * (b - a)


@dataclass(frozen=True, kw_only=True)
class Waypoints:
    """Through ``points`` (m) at constant ``speed`` (m/s) along straight legs; holds the last point.

    With ``loop`` it returns to the first point and starts over.
    """

    points: tuple[tuple[float, float], ...]
    speed: float
    loop: bool = False

    def __post_init__(self) -> None:
        if len(self.points) < 2:
            raise ValueError("points needs at least two [x, y] points")
        for p in self.points:
            _check_point("each waypoint", p)
        if not self.speed > 0:
            raise ValueError(f"speed must be > 0 m/s, got {self.speed}")

    def position(self, t: np.ndarray | float) -> np.ndarray:
        pts = np.asarray(self.points, dtype=np.float64)
        if self.loop:
            pts = np.vstack([pts, pts[:1]])
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        s = _as_time(t) * self.speed
        s = np.mod(s, arc[-1]) if self.loop else np.minimum(s, arc[-1])
        return np.stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])], axis=-1)


@dataclass(frozen=True, kw_only=True)
class Polynomial:
    """``x(t) = Σ x_coeffs[i] tⁱ``, ``y(t)`` likewise (m, t in s), for ``duration`` s, then holds."""

    x_coeffs: tuple[float, ...]
    y_coeffs: tuple[float, ...]
    duration: float

    def __post_init__(self) -> None:
        if not self.x_coeffs or not self.y_coeffs:
            raise ValueError("x_coeffs and y_coeffs need at least one coefficient each")
        if not all(np.isfinite(self.x_coeffs + self.y_coeffs)):
            raise ValueError("coefficients must be finite")
        if not self.duration > 0:
            raise ValueError(f"duration must be > 0 s, got {self.duration}")

    def position(self, t: np.ndarray | float) -> np.ndarray:
        tt = np.minimum(_as_time(t), self.duration)
        x = np.polynomial.polynomial.polyval(tt, self.x_coeffs)
        y = np.polynomial.polynomial.polyval(tt, self.y_coeffs)
        return np.stack([x, y], axis=-1)


@dataclass(frozen=True, kw_only=True)
class Replay:
    """A recorded track: positions ``points`` (m) at strictly increasing ``times`` (s), linear in
    between, holding the ends outside. (``waypoints`` runs at one constant speed, which loses a
    real pedestrian's stops and slow-downs; the ``crowd`` suite replays ETH/UCY tracks with this.)"""

    times: tuple[float, ...]
    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=np.float64)
        p = np.asarray(self.points, dtype=np.float64)
        if t.ndim != 1 or t.size < 2 or p.shape != (t.size, 2):
            raise ValueError(f"a track needs ≥ 2 times and as many [x, y] points, got "
                             f"{t.size} times and {len(self.points)} points")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p))):
            raise ValueError("track times and points must be finite")
        if not np.all(np.diff(t) > 0):
            raise ValueError("track times must increase strictly")

    def position(self, t: np.ndarray | float) -> np.ndarray:
        tt = np.asarray(t, dtype=np.float64)
        ts = np.asarray(self.times)
        p = np.asarray(self.points)
        return np.stack([np.interp(tt, ts, p[:, 0]), np.interp(tt, ts, p[:, 1])], axis=-1)

    @property
    def end(self) -> np.ndarray:
        """Where the track comes to rest (its last point)."""
        return np.asarray(self.points[-1], dtype=np.float64)


MOTION_KINDS: dict[str, type] = {
    "linear": Linear,
    "back_and_forth": BackAndForth,
    "waypoints": Waypoints,
    "polynomial": Polynomial,
    "replay": Replay,
}
"""Scenario ``motion.kind`` → motion class."""


@dataclass(frozen=True)
class Mover:
    """A moving cylinder obstacle: ``name``, ``radius`` (m), ``height`` (m) and its motion."""

    name: str
    radius: float
    motion: Linear | BackAndForth | Waypoints | Polynomial | Replay
    height: float = 1.0

    def position(self, t: np.ndarray | float) -> np.ndarray:
        return self.motion.position(t)


def positions_at(movers, times: np.ndarray) -> np.ndarray:
    """(T, W, 2) the positions (m) of ``movers`` (W) at ``times`` (T,) s."""
    times = np.asarray(times, dtype=np.float64)
    if not movers:
        return np.zeros((len(times), 0, 2))
    return np.stack([m.position(times) for m in movers], axis=1)
