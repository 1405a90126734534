"""The numba kernel of :meth:`maapf_mj.gridmap.GridMap.from_cylinders` with a cutoff (the
local A*'s fine grid), in a module of its own so that building a map without a cutoff (the
global map, ``maapf plan``) imports no numba."""

import math

import numba
import numpy as np


@numba.njit(cache=True)
def clearance_within(rows: int, cols: int, spacing: float, cylinders: np.ndarray,
                     cutoff: float) -> np.ndarray:
    """``D_min`` on the node grid, exact up to ``cutoff`` (m), ``inf`` beyond (unclipped)."""
    out = np.full((rows, cols), np.inf)
    for k in range(cylinders.shape[0]):
        cx, cy, r = cylinders[k, 0], cylinders[k, 1], cylinders[k, 2]
        reach = r + cutoff
        c0, c1 = max(int(math.floor((cx - reach) / spacing)), 0), min(int(math.ceil((cx + reach) / spacing)) + 1, cols)
        r0, r1 = max(int(math.floor((cy - reach) / spacing)), 0), min(int(math.ceil((cy + reach) / spacing)) + 1, rows)
        for i in range(r0, r1):
            dy = i * spacing - cy
            for j in range(c0, c1):
                dx = j * spacing - cx
                d = math.sqrt(dx * dx + dy * dy) - r
                if d <= cutoff and d < out[i, j]:
                    out[i, j] = d
    return out
