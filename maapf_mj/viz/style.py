"""Colours and sizes shared by every stream of a recording."""

from __future__ import annotations

import numpy as np

LIFT = 0.05
"""m: lines and markers are drawn this far above the ground so the terrain does not hide them."""
OBSTACLE_HEIGHT = 1.0
"""m: drawn height of the static cylinders (the planner treats them as infinitely tall)."""
PATH_RADIUS = 0.04
"""m: line radius of planned paths."""

COLORS: dict[str, tuple[int, int, int]] = {
    "obstacle": (120, 120, 130),
    "start": (40, 200, 80),
    "goal": (230, 60, 60),
    "global_path": (255, 200, 0),
    "reference_path": (255, 140, 0),
    "robot": (30, 110, 230),
    "mover": (220, 60, 160),
    "local_map": (255, 110, 60),
    "local_goal": (255, 0, 255),
    "local_path": (0, 230, 230),
    "rollout": (0, 230, 230),
    "rollouts": (150, 150, 170),
    "detection": (60, 160, 255),
    "attractive": (40, 200, 80),
    "repulsive": (230, 60, 60),
    "total": (255, 255, 255),
    "truth": (255, 255, 255),
}

PREDICTOR_COLORS: dict[str, tuple[int, int, int]] = {
    "ar": (255, 127, 14),
    "kf": (44, 160, 44),
    "pf": (148, 103, 189),
    "cv": (23, 190, 207),
}


def predictor_color(name: str) -> tuple[int, int, int]:
    return PREDICTOR_COLORS.get(name, (200, 200, 200))


# A perceptually ordered ramp (viridis at 6 stops), interpolated linearly.
_RAMP = np.array([
    (68, 1, 84), (65, 68, 135), (42, 120, 142), (34, 168, 132), (122, 209, 81), (253, 231, 37),
], dtype=np.float64)


def height_colors(z: np.ndarray) -> np.ndarray:
    """RGB ``uint8`` colours ``(N, 3)`` for heights ``z`` (m): low dark blue, high yellow."""
    z = np.asarray(z, dtype=np.float64)
    span = float(np.ptp(z)) if z.size else 0.0
    u = (z - z.min()) / span if span > 0 else np.zeros_like(z)
    pos = u * (len(_RAMP) - 1)
    i = np.minimum(pos.astype(np.intp), len(_RAMP) - 2)
    f = (pos - i)[:, None]
    return ((1 - f) * _RAMP[i] + f * _RAMP[i + 1]).round().astype(np.uint8)
