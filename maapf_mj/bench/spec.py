"""A sweep's episodes: :class:`EpisodeSpec` (one episode, a pure function of its fields) and
:func:`plan_sweep` (the episodes of suites × seeds × methods × predictors)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from maapf_mj.bench.metrics import DEFAULT_SAFETY_DISTANCE
from maapf_mj.errors import MaapfError
from maapf_mj.methods import method_spec


@dataclass(frozen=True, kw_only=True)
class EpisodeSpec:
    """One episode of a sweep. ``predictor`` is ``"-"`` for methods that predict nothing."""

    suite: str
    difficulty: str
    seed: int
    method: str
    predictor: str
    robot: str = "point"
    """A key of :data:`~maapf_mj.plant.PLANTS`."""
    data: str | None = None
    """The data directory (not part of the key)."""
    safety_distance: float = DEFAULT_SAFETY_DISTANCE

    @property
    def key(self) -> str:
        return f"{self.suite}/{self.difficulty}/{self.seed}/{self.method}/{self.predictor}/{self.robot}"

    @classmethod
    def from_key(cls, key: str, *, data: str | None = None,
                 safety_distance: float = DEFAULT_SAFETY_DISTANCE) -> EpisodeSpec:
        """The spec whose :attr:`key` is ``key`` (as written in ``episodes.jsonl``)."""
        parts = key.split("/")
        if len(parts) != 6 or not parts[2].lstrip("-").isdigit():
            raise MaapfError(f"not an episode key: {key!r} (expected "
                             "SUITE/DIFFICULTY/SEED/METHOD/PREDICTOR/ROBOT, as in episodes.jsonl)")
        suite, difficulty, seed, method, predictor, robot = parts
        return cls(suite=suite, difficulty=difficulty, seed=int(seed), method=method,
                   predictor=predictor, robot=robot, data=data, safety_distance=safety_distance)


def plan_sweep(suites: Sequence[str], *, difficulty: str, n: int, seed: int,
               methods: Sequence[str], predictors: Sequence[str], robot: str = "point",
               data: str | None = None,
               safety_distance: float = DEFAULT_SAFETY_DISTANCE) -> list[EpisodeSpec]:
    """The episodes of a sweep: seeds ``seed … seed+n-1`` × suites × configurations, seed by
    seed, so a sweep stopped early has every suite and method at nearly the same number of seeds.

    ``maapf`` runs once per predictor; every other method that predicts runs with the first
    predictor; methods that do not predict run once with predictor ``"-"``.
    """
    if n < 1:
        raise MaapfError(f"--n must be ≥ 1, got {n}")
    if not predictors:
        raise MaapfError("at least one predictor is needed")
    configs: list[tuple[str, str]] = []
    for m in methods:
        spec = method_spec(m)
        if m == "maapf":
            configs += [(m, p) for p in predictors]
        else:
            configs.append((m, predictors[0] if spec.uses_prediction else "-"))
    return [EpisodeSpec(suite=s, difficulty=difficulty, seed=k, method=m, predictor=p,
                        robot=robot, data=data, safety_distance=safety_distance)
            for k in range(seed, seed + n) for s in suites for m, p in configs]
