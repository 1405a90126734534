"""The benchmark suites: name → difficulty levels and the generator that draws a scene."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from maapf_mj.bench.barn import BARN_LEVELS, barn_scenario
from maapf_mj.bench.crowd import CROWD_LEVELS, crowd_scenario
from maapf_mj.bench.generate import RANDOM_LEVELS, Generated, random_scenario
from maapf_mj.data import data_dir
from maapf_mj.errors import ScenarioError

DIFFICULTIES: tuple[str, ...] = ("easy", "medium", "hard")


@dataclass(frozen=True)
class Suite:
    """A family of seeded scenes at three difficulty levels."""

    name: str
    description: str
    levels: Mapping[str, Any]
    """Difficulty → that level's parameter dataclass."""
    data_subdir: str | None
    """The folder of the data directory the suite reads (``None``: needs no data)."""
    build: Callable[..., Generated]


SUITES: dict[str, Suite] = {s.name: s for s in (
    Suite("random", "generated hills, random cylinders, movers crossing the path (DynaBARN-style)",
          RANDOM_LEVELS, None, lambda seed, p, data, *, name: random_scenario(seed, p, name=name)),
    Suite("barn", "BARN obstacle fields (scaled), movers added", BARN_LEVELS, "barn", barn_scenario),
    Suite("crowd", "ETH/UCY pedestrian tracks replayed as movers", CROWD_LEVELS, "ethucy",
          crowd_scenario),
)}
"""Suite name → :class:`Suite`."""


def make_scenario(suite: str, difficulty: str, seed: int,
                  data: str | os.PathLike[str] | None = None) -> Generated:
    """The scene of ``suite`` at ``difficulty`` for ``seed`` (``data``: ``--data`` or $MAAPF_DATA).

    Raises :class:`~maapf_mj.bench.generate.InfeasibleScenarioError` (with the reasons) when
    no attempt gives a feasible scene, ScenarioError for an unknown suite or difficulty.
    """
    if suite not in SUITES:
        raise ScenarioError(f"unknown suite {suite!r} (choose from {', '.join(SUITES)})")
    s = SUITES[suite]
    if difficulty not in s.levels:
        raise ScenarioError(f"unknown difficulty {difficulty!r} (choose from {', '.join(s.levels)})")
    root: Path | None = data_dir(data) if s.data_subdir else None
    return s.build(seed, s.levels[difficulty], root, name=f"{suite}-{difficulty}")
