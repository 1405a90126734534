"""Seeded synthetic obstacle tracks for the paper's protocol (``docs/spec.md`` §3, Table 1).

A 25 × 25 m area, 25-point tracks one ``dt = 1 s`` apart, the first 16 observed and the last 9
predicted. Five families of motion, each drawn from its own seeded generator:

- ``straight``: constant velocity, speed 0.5–0.9 m/s;
- ``arc``: constant speed 0.5–0.9 m/s and turn rate ±(0.05–0.15) rad/s;
- ``bouncing``: back and forth along a line segment of 4–8 m at 0.6–1.0 m/s (the reversal can
  fall in the observed or the predicted part);
- ``sinusoidal``: 0.5–0.8 m/s along a heading with a lateral sine of amplitude 1–2.5 m and
  wavelength 10–20 m;
- ``accelerating``: straight, starting at 0.2–0.4 m/s with 0.02–0.05 m/s² along the heading.

Each track is shifted to a random place where it fits the area (tracks larger than the area are
scaled down to fit). Measurement noise (Gaussian, ``noise`` m per coordinate) is added to the
observed points only; the future stays the true positions the predictions are scored against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maapf_mj.errors import PredictionError
from maapf_mj.prediction.windows import WindowSet

FAMILIES: tuple[str, ...] = ("straight", "arc", "bouncing", "sinusoidal", "accelerating")


@dataclass(frozen=True, kw_only=True)
class PaperProtocol:
    """The paper's Table 1 set-up."""

    area: float = 25.0
    """m, side of the square area."""
    n_points: int = 25
    n_observed: int = 16
    dt: float = 1.0
    """s between track points."""

    @property
    def horizon(self) -> int:
        return self.n_points - self.n_observed


def _along(rng: np.random.Generator, n: int, t: np.ndarray, s: np.ndarray,
           lateral: np.ndarray | None = None) -> np.ndarray:
    """Tracks ``(n, T, 2)`` from arc length ``s`` ``(n, T)`` along a random heading (plus an
    optional lateral offset)."""
    heading = rng.uniform(0, 2 * np.pi, n)[:, None]
    u = np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    v = np.stack([-np.sin(heading), np.cos(heading)], axis=-1)
    out = s[..., None] * u
    if lateral is not None:
        out = out + lateral[..., None] * v
    return out


def _shape(family: str, rng: np.random.Generator, n: int, t: np.ndarray) -> np.ndarray:
    tt = t[None, :]
    if family == "straight":
        return _along(rng, n, t, rng.uniform(0.5, 0.9, (n, 1)) * tt)
    if family == "arc":
        speed = rng.uniform(0.5, 0.9, (n, 1))
        omega = rng.uniform(0.05, 0.15, (n, 1)) * rng.choice([-1.0, 1.0], (n, 1))
        theta = rng.uniform(0, 2 * np.pi, (n, 1)) + omega * tt
        radius = speed / omega
        return np.stack([radius * np.sin(theta), -radius * np.cos(theta)], axis=-1)
    if family == "bouncing":
        length = rng.uniform(4.0, 8.0, (n, 1))
        travel = rng.uniform(0.6, 1.0, (n, 1)) * tt + rng.uniform(0, 2, (n, 1)) * length
        phase = np.mod(travel, 2 * length)
        return _along(rng, n, t, np.where(phase <= length, phase, 2 * length - phase))
    if family == "sinusoidal":
        amp = rng.uniform(1.0, 2.5, (n, 1))
        wavelength = rng.uniform(10.0, 20.0, (n, 1))
        s = rng.uniform(0.5, 0.8, (n, 1)) * tt
        lateral = amp * np.sin(2 * np.pi * s / wavelength + rng.uniform(0, 2 * np.pi, (n, 1)))
        return _along(rng, n, t, s, lateral)
    # accelerating
    v0 = rng.uniform(0.2, 0.4, (n, 1))
    acc = rng.uniform(0.02, 0.05, (n, 1))
    return _along(rng, n, t, v0 * tt + 0.5 * acc * tt**2)


def _place(rng: np.random.Generator, tracks: np.ndarray, area: float) -> np.ndarray:
    """Shift (and if needed shrink) each track to a random position inside ``[0, area]²``."""
    lo, hi = tracks.min(axis=1, keepdims=True), tracks.max(axis=1, keepdims=True)
    extent = (hi - lo).max(axis=2, keepdims=True)
    shrink = np.minimum(1.0, area / np.maximum(extent, 1e-12))
    local = (tracks - lo) * shrink
    room = area - (hi - lo) * shrink
    return local + rng.uniform(0.0, 1.0, room.shape) * room


def synthetic_tracks(family: str, count: int, *, seed: int = 0, noise: float = 0.1,
                     protocol: PaperProtocol = PaperProtocol()) -> WindowSet:
    """``count`` seeded tracks of ``family`` split into observed and true future points.

    The window set is named ``paper-<family>``; the same ``(family, count, seed, noise)``
    always gives the same tracks.
    """
    if family not in FAMILIES:
        raise PredictionError(f"unknown track family {family!r} (choose from {', '.join(FAMILIES)})")
    if not noise >= 0:
        raise PredictionError(f"noise must be ≥ 0 m, got {noise!r}")
    rng = np.random.default_rng([seed, FAMILIES.index(family)])
    t = np.arange(protocol.n_points) * protocol.dt
    truth = _place(rng, _shape(family, rng, count, t), protocol.area)
    observed = truth[:, :protocol.n_observed]
    observed = observed + rng.normal(0.0, noise, observed.shape) if noise > 0 else observed
    return WindowSet(f"paper-{family}", protocol.dt, observed, truth[:, protocol.n_observed:])


def paper_protocol(count: int = 200, *, seed: int = 0, noise: float = 0.1,
                   protocol: PaperProtocol = PaperProtocol()) -> list[WindowSet]:
    """One window set per family, plus ``paper-all`` pooling them."""
    sets = [synthetic_tracks(f, count, seed=seed, noise=noise, protocol=protocol)
            for f in FAMILIES]
    return sets + [WindowSet.concatenate("paper-all", sets)]
