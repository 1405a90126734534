"""A recorded track as a mover motion: positions at given times, linear in between.

The scenario schema's ``waypoints`` motion runs at one constant speed, which loses a real
pedestrian's timing (stops, slow-downs); the ``crowd`` suite replays ETH/UCY tracks with this
motion instead, so every mover is exactly where the recording puts it at every recorded time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class Track:
    """Positions ``points`` (m) at strictly increasing ``times`` (s); holds the ends outside."""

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
