"""Terrain heightfields on a regular node grid.

Conventions (``docs/spec.md`` §1): node ``(row, col)`` sits at ``x = col·R``, ``y = row·R``;
``heights[row, col]`` is the ground height there in metres; between nodes the ground is
bilinear. The same array feeds the planner and the MuJoCo heightfield.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from maapf_mj.errors import MapError


MAX_NODES = 4_000_000
"""Largest map (rows × cols) a scenario may ask for, e.g. 2000 × 2000 (``docs/scenario.md``)."""
BYTES_PER_NODE = 600
"""Memory a map needs per node, estimated: improved A*'s 32 search states (9 bytes each), the
MuJoCo heightfield's 16 samples (float32, built from float64) and the distance fields."""


def check_map_size(rows: int, cols: int) -> None:
    """:class:`MapError` for a map of more than :data:`MAX_NODES` nodes, before any allocation."""
    nodes = rows * cols
    if nodes > MAX_NODES:
        raise MapError(f"a {rows}×{cols} map has {nodes:,} nodes (about "
                       f"{_human_bytes(nodes * BYTES_PER_NODE)} to plan and simulate on); "
                       f"the limit is {MAX_NODES:,} nodes")


def _human_bytes(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB"):
        if n < 1000:
            return f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:,.0f} TB"


@dataclass(frozen=True, eq=False)
class Terrain:
    """A heightfield: ``heights`` (N rows × M cols, metres) sampled every ``spacing`` metres."""

    heights: np.ndarray
    spacing: float = 1.0

    def __post_init__(self) -> None:
        z = np.array(self.heights, dtype=np.float64)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise MapError(f"terrain must be a 2D array of at least 2×2 nodes, got shape {z.shape}")
        if not np.all(np.isfinite(z)):
            bad = np.argwhere(~np.isfinite(z))[0]
            raise MapError(f"terrain has a non-finite height at node ({bad[0]}, {bad[1]})")
        if not (np.isfinite(self.spacing) and self.spacing > 0):
            raise MapError(f"terrain spacing must be > 0 m, got {self.spacing}")
        z.setflags(write=False)
        object.__setattr__(self, "heights", z)
        object.__setattr__(self, "spacing", float(self.spacing))

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape  # type: ignore[return-value]

    @property
    def size_xy(self) -> tuple[float, float]:
        """Extent of the node grid in metres along x (columns) and y (rows)."""
        rows, cols = self.shape
        return ((cols - 1) * self.spacing, (rows - 1) * self.spacing)

    def contains(self, x: float, y: float) -> bool:
        """Whether the point (metres) lies on the terrain (inside the node grid's bounds)."""
        sx, sy = self.size_xy
        return bool(0.0 <= x <= sx and 0.0 <= y <= sy)

    def height_at(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Bilinear ground height (m) at world points (m); points off the grid are clamped to its edge."""
        rows, cols = self.shape
        z = self.heights
        if type(x) is float and type(y) is float or np.ndim(x) == 0 and np.ndim(y) == 0:
            # One point (the robot, every control tick): the same clamp, cell and sum in floats
            # and ints, without numpy's per-call cost on 0-d arrays, scalars and fancy indexing.
            u = min(max(float(x) / self.spacing, 0.0), cols - 1.0)
            v = min(max(float(y) / self.spacing, 0.0), rows - 1.0)
            c0, r0 = min(math.floor(u), cols - 2), min(math.floor(v), rows - 2)
            z00, z01, z10, z11 = (z.item(r0, c0), z.item(r0, c0 + 1), z.item(r0 + 1, c0),
                                  z.item(r0 + 1, c0 + 1))
        else:
            u = np.clip(np.asarray(x, dtype=np.float64) / self.spacing, 0.0, cols - 1)
            v = np.clip(np.asarray(y, dtype=np.float64) / self.spacing, 0.0, rows - 1)
            c0 = np.minimum(np.floor(u).astype(np.intp), cols - 2)
            r0 = np.minimum(np.floor(v).astype(np.intp), rows - 2)
            z00, z01, z10, z11 = z[r0, c0], z[r0, c0 + 1], z[r0 + 1, c0], z[r0 + 1, c0 + 1]
        fu, fv = u - c0, v - r0
        h = z00 * (1 - fu) * (1 - fv) + z01 * fu * (1 - fv) + z10 * (1 - fu) * fv + z11 * fu * fv
        return np.float64(h) if type(h) is float else h  # a numpy scalar for one point


def flat_terrain(rows: int, cols: int, spacing: float = 1.0, height: float = 0.0) -> Terrain:
    """A level terrain at ``height`` metres."""
    return Terrain(np.full((rows, cols), float(height)), spacing)


def hills_terrain(
    rows: int, cols: int, spacing: float = 1.0, *, amplitude: float = 2.0,
    length_scale: float = 3.0, seed: int = 0,
) -> Terrain:
    """Smooth seeded hills: Gaussian-filtered white noise rescaled to heights in [0, amplitude] m.

    ``length_scale`` (m) is the filter's standard deviation, i.e. the typical hill radius.
    """
    if amplitude < 0 or length_scale <= 0:
        raise MapError(f"hills need amplitude ≥ 0 and length_scale > 0, got {amplitude}, {length_scale}")
    noise = np.random.default_rng(seed).standard_normal((rows, cols))
    smooth = gaussian_filter(noise, length_scale / spacing)
    span = np.ptp(smooth)
    scaled = (smooth - smooth.min()) / span if span > 0 else np.zeros_like(smooth)
    return Terrain(amplitude * scaled, spacing)


def gaussian_filter(values: np.ndarray, sigma: float) -> np.ndarray:
    """``scipy.ndimage.gaussian_filter(values, sigma, mode="reflect")`` of a 2D array, bit for bit.

    The same kernel (``truncate = 4``), the same reflected edges and the same order of
    operations as scipy's symmetric ``correlate1d``: the centre times its weight, then the
    outermost pair of neighbours inwards, each pair summed before it is weighted (tested
    against scipy). Written out because importing ``scipy.ndimage`` costs 0.15–0.3 s, half of
    what ``maapf plan`` is allowed for the whole process (issue 13).
    """
    out = np.asarray(values, dtype=np.float64)
    sigma = float(sigma)
    if sigma <= 1e-15:
        return out.copy()
    radius = int(4.0 * sigma + 0.5)
    x = np.arange(-radius, radius + 1)
    phi = np.exp(-0.5 / (sigma * sigma) * x ** 2)
    phi = phi / phi.sum()
    for axis in range(out.ndim):
        n = out.shape[axis]
        pad = [(radius, radius) if a == axis else (0, 0) for a in range(out.ndim)]
        ext = np.moveaxis(np.pad(out, pad, mode="symmetric"), axis, 0)
        acc = ext[radius:radius + n] * phi[radius]
        for lag in range(radius, 0, -1):
            acc += (ext[radius - lag:radius - lag + n] + ext[radius + lag:radius + lag + n]) * phi[radius + lag]
        out = np.moveaxis(acc, 0, axis)
    return np.ascontiguousarray(out)


def load_terrain_npy(path: str | Path, spacing: float = 1.0) -> Terrain:
    """A terrain from a 2D ``.npy`` array of heights in metres (row 0 at y = 0)."""
    try:
        heights = np.load(Path(path), allow_pickle=False, mmap_mode="r")  # header only, so far
    except (OSError, ValueError) as exc:
        raise MapError(f"cannot read terrain {path}: {exc}") from None
    if heights.dtype.kind not in "biuf":
        raise MapError(f"terrain {path} holds {heights.dtype} values, not numbers")
    if heights.ndim == 2:
        try:
            check_map_size(*heights.shape)
        except MapError as exc:
            raise MapError(f"terrain {path}: {exc}") from None
    return Terrain(np.array(heights, dtype=np.float64), spacing)
