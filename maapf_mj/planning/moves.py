"""The 8 grid moves shared by the search kernels and their Python reference.

Direction ``d`` heads at ``d·45°`` from +x (east, +col) towards +y (north, +row); a heading
change from ``d0`` to ``d`` is ``min(m, 8 − m)·45°`` with ``m = (d − d0) mod 8``.
"""

import math

import numpy as np

DR = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
"""Row step of each direction."""
DC = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
"""Column step of each direction."""
NO_DIR = 8
"""The "none" incoming direction: the start state, or any state when steering is off."""
SUBSTATES = 36
"""States per node: 9 incoming directions × turn-violated flag × slope-violated flag."""
SQRT2M1 = math.sqrt(2.0) - 1.0
