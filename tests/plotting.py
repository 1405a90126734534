"""Helpers for the figure tests: open a written image and check it is a real picture."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image


def assert_picture(path: Path, *, min_size: tuple[int, int] = (400, 300)) -> np.ndarray:
    """``path`` opens as an image at least ``min_size`` pixels, and is not blank: it has many
    distinct colours, and coloured (not grey) pixels, which empty axes and text alone lack.
    Returns its RGB array."""
    with Image.open(path) as im:
        im.load()
        assert im.width >= min_size[0] and im.height >= min_size[1], (path, im.size)
        rgb = np.asarray(im.convert("RGB"))
    colours = np.unique(rgb.reshape(-1, 3)[::7], axis=0)
    assert len(colours) > 50, f"{path}: only {len(colours)} colours"
    saturated = (rgb.max(axis=-1).astype(int) - rgb.min(axis=-1)) > 60
    assert saturated.mean() > 0.003, f"{path}: {saturated.mean():.2%} coloured pixels"
    return rgb


def line_data(fig, gid: str) -> np.ndarray:
    """The ``(N, 2)`` data of the figure's one line with ``gid``."""
    lines = [line for ax in fig.axes for line in ax.get_lines() if line.get_gid() == gid]
    assert len(lines) == 1, f"{len(lines)} lines with gid {gid!r}"
    return np.asarray(lines[0].get_xydata())
