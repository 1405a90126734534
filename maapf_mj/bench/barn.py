"""The ``barn`` suite: BARN obstacle fields (Perille et al., SSRR 2020) with movers added.

``barn/barn_fields_30x30.npz`` holds 300 fields of 30 × 30 cells on a 0.15 m lattice, each
occupied cell a cylinder of radius 0.075 m; the outer columns are walls. The worlds were made
for a Jackal (0.43 m wide). This robot is a disc of radius 0.22 m, so the field is **scaled**
by ``scale`` (lattice and cylinders alike) on a node grid aligned with the cells. A node then
is blocked when an occupied cell lies within ``0.22 / (0.15·scale) + 0.5`` cells, which gives
two regimes:

- ``scale`` in (0.98, 1.6): a node is free iff none of its **8** neighbours is occupied —
  exactly the mask of a Jackal-wide disc (radius 0.215 m) in the unscaled field, so a passage
  needs 3 free cells, as in BARN. The robot's margin in such a gap is ``0.225·scale − 0.22`` m.
- ``scale`` in [1.6, 2.93): only the **4** edge neighbours block; diagonal gaps pass (easier).

The field sits between a start area and a goal area; its side walls run along the whole map,
as in the challenge's corridor. Every generated scene is still checked with the planner.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from maapf_mj.bench.generate import (
    MAX_ATTEMPTS, Generated, check_feasible, crossing_movers, episode_duration, generate,
    path_length_xy, shortest_path,
)
from maapf_mj.errors import DataError
from maapf_mj.scenario import parse_scenario

BARN_FILE = "barn_fields_30x30.npz"
CELL = 0.15
"""m, the BARN lattice spacing (unscaled)."""
CYLINDER_RADIUS = 0.075
"""m, BARN cylinder radius (unscaled)."""
RUN_IN = 14
"""Clear rows between the start and the field (the challenge: 2.25 m ≈ 15 cells)."""
RUN_OUT = 14
"""Clear rows between the field and the map's far edge."""


@dataclass(frozen=True, kw_only=True)
class BarnSuiteParams:
    """One difficulty level of the ``barn`` suite."""

    worlds: tuple[int, int]
    """Half-open range of BARN world indices used; seed ``s`` starts at world ``lo + s mod n``."""
    scale: float
    """Field (lattice and cylinders) scale factor."""
    movers: int
    mover_speed: tuple[float, float]
    mover_radius: float = 0.3
    motion_kinds: tuple[str, ...] = ("back_and_forth", "polynomial")
    time_factor: float = 3.0

    def __post_init__(self) -> None:
        lo, hi = self.worlds
        if not 0 <= lo < hi <= 300:
            raise ValueError(f"worlds must be a range inside [0, 300), got {self.worlds}")
        if not 0.98 < self.scale < 2.93:
            raise ValueError(f"scale must be in (0.98, 2.93) for a 3-cell gap to pass, got {self.scale}")


BARN_LEVELS: dict[str, BarnSuiteParams] = {
    "easy": BarnSuiteParams(worlds=(0, 100), scale=2.0, movers=1, mover_speed=(0.1, 0.3)),
    "medium": BarnSuiteParams(worlds=(100, 200), scale=1.5, movers=2, mover_speed=(0.2, 0.4)),
    "hard": BarnSuiteParams(worlds=(200, 300), scale=1.2, movers=4, mover_speed=(0.3, 0.6)),
}


@functools.lru_cache(maxsize=4)
def load_barn_fields(data: Path) -> np.ndarray:
    """The ``(300, 30, 30)`` bool occupancy of the BARN fields under ``data``/barn."""
    path = Path(data) / "barn" / BARN_FILE
    try:
        with np.load(path) as z:
            field = np.asarray(z["field"], dtype=bool)
    except FileNotFoundError:
        raise DataError(f"BARN fields not found: {path}") from None
    except (OSError, KeyError, ValueError) as exc:
        raise DataError(f"cannot read BARN fields {path}: {exc}") from None
    if field.ndim != 3 or field.shape[1:] != (30, 30):
        raise DataError(f"{path}: expected a (N, 30, 30) array 'field', got {field.shape}")
    return field


def barn_raw(field: np.ndarray, scale: float, name: str) -> dict[str, Any]:
    """A TOML-shaped scenario of one field: cylinders at cell centres, walls, start and goal."""
    rows = RUN_IN + field.shape[0] + RUN_OUT
    cols = field.shape[1]
    spacing = CELL * scale
    occ = np.zeros((rows, cols), dtype=bool)
    occ[RUN_IN:RUN_IN + field.shape[0]] = field
    occ[:, 0] = occ[:, -1] = True
    r, c = np.nonzero(occ)
    x_mid = (cols - 1) / 2 * spacing
    return {
        "name": name,
        "start": [x_mid, spacing],
        "goal": [x_mid, (rows - 2) * spacing],
        "map": {"rows": rows, "cols": cols, "spacing": spacing, "obstacles": {
            "radius": CYLINDER_RADIUS * scale,
            "cylinders": [[float(cc * spacing), float(rr * spacing)] for rr, cc in zip(r, c)]}},
    }


def barn_scenario(seed: int, params: BarnSuiteParams, data: Path, *, name: str = "barn",
                  max_attempts: int = MAX_ATTEMPTS) -> Generated:
    """BARN world ``lo + (seed + k) mod n`` at attempt ``k``, with movers crossing its path."""
    fields = load_barn_fields(Path(data))
    lo, hi = params.worlds
    label = f"{name}-{seed}"

    def attempt(rng: np.random.Generator, k: int):
        world = lo + (seed + k) % (hi - lo)
        raw = barn_raw(fields[world], params.scale, f"{label}.world{world}")
        static = parse_scenario(raw)
        path = shortest_path(static.grid_map, static.start, static.goal, static.name)
        raw["movers"] = crossing_movers(
            rng, path[:, :2], count=params.movers, speed=params.mover_speed,
            kinds=params.motion_kinds, radius=params.mover_radius,
            robot_speed=static.robot.cruise_speed, span=(0.3, 0.75))
        length = path_length_xy(path)
        raw["sim"] = {"duration": episode_duration(length, static.robot.cruise_speed,
                                                   params.time_factor)}
        scenario = parse_scenario(raw)
        min_distance = 0.8 * abs(scenario.goal[1] - scenario.start[1])
        return scenario, check_feasible(scenario, min_distance=min_distance), {"world": world}

    return generate(label, seed, attempt, max_attempts)

