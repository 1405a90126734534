"""Sweeps: many (suite, seed, method, predictor) episodes, run in parallel, logged one per line
(the episodes: :mod:`~maapf_mj.bench.spec`; the log: :mod:`~maapf_mj.bench.log`; how they run:
:mod:`~maapf_mj.bench.executors`; the progress line: :mod:`~maapf_mj.bench.progress`).

An episode is a pure function of its :class:`EpisodeSpec`: the scene is regenerated from the
seed inside the worker and the episode loop is seeded with it, so a sweep's records do not depend on
the executor or the number of workers (apart from the wall-clock fields in
:data:`~maapf_mj.bench.metrics.TIMING_FIELDS`). Each finished episode is appended to a JSONL
file at once; a sweep started again on the same file skips the episodes already there, so an
interrupted sweep loses nothing and resumes where it stopped.
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from maapf_mj import loop
from maapf_mj.bench.executors import EXECUTOR_FUNCTIONS, Executor, check_executor
from maapf_mj.episode import combine
from maapf_mj.bench.generate import InfeasibleScenarioError
from maapf_mj.bench.log import EpisodeLog
from maapf_mj.bench.metrics import TickRecorder, episode_metrics
from maapf_mj.bench.spec import EpisodeSpec
from maapf_mj.bench.suites import make_scenario
from maapf_mj.errors import MaapfError
from maapf_mj.jsonout import dumps, json_safe

# --------------------------------------------------------------------------- one episode


def _base_record(spec: EpisodeSpec) -> dict[str, Any]:
    return {"key": spec.key, **{k: v for k, v in asdict(spec).items() if k != "data"}}


def run_episode(spec: EpisodeSpec, observer: Any = None) -> dict[str, Any]:
    """Generate the scene, run it and measure it; never raises.

    The record has the spec, ``outcome`` (an episode outcome; ``"rejected"`` when the scene could
    not be made feasible, with ``reason``; ``"error"`` when anything crashed, with ``error``)
    and, for a run episode, the metrics and the scene's provenance. ``observer`` also watches
    the episode (``maapf bench replay`` records it to rerun).
    """
    record = _base_record(spec)
    try:
        gen = make_scenario(spec.suite, spec.difficulty, spec.seed, spec.data)
    except InfeasibleScenarioError as exc:
        return json_safe({**record, "outcome": "rejected", "reason": str(exc)})
    except Exception as exc:  # noqa: BLE001 - a crash is a result, the sweep goes on
        return _error(record, exc)
    try:
        scenario = gen.scenario
        ticks = TickRecorder()
        summary = loop.run_episode(scenario, plant=spec.robot, method=spec.method,
                                   predictor=None if spec.predictor == "-" else spec.predictor,
                                   seed=spec.seed, observer=combine(ticks, observer))
        ot = gen.reference_length / scenario.robot.max_speed
        metrics = episode_metrics(summary, ticks, optimal_time=ot,
                                  safety_distance=spec.safety_distance)
        record.update(scenario=scenario.name, attempts=gen.attempts, info=dict(gen.info),
                      reference_length=gen.reference_length, optimal_time=ot,
                      movers=len(scenario.movers), **metrics.as_dict(),
                      collisions=summary.collisions, local_plans=summary.local_plans,
                      collided_with=list(summary.collided_with),
                      collision_faults=[dict(f) for f in summary.collision_faults], end=summary.end,
                      failure=None if metrics.success else failure_message(summary),
                      last_events=None if metrics.success else [
                          f"t = {e.t:.1f} s: {e.kind}: {e.message}" for e in summary.events[-6:]],
                      wall_time=summary.wall_time, real_time_factor=summary.real_time_factor)
        return json_safe(record)
    except Exception as exc:  # noqa: BLE001
        return _error(record, exc)


def failure_message(summary: Any) -> str | None:
    """What went wrong, from the episode's events: the first collision, else the last two stuck
    or timeout events (the cause, then the verdict)."""
    collisions = [e for e in summary.events if e.kind == "collision"]
    if collisions:
        return f"t = {collisions[0].t:.1f} s: {collisions[0].message}"
    ends = [e for e in summary.events if e.kind in ("stuck", "timeout")][-2:]
    return "; ".join(f"t = {e.t:.1f} s: {e.message}" for e in ends) or None


def _error(record: dict[str, Any], exc: BaseException) -> dict[str, Any]:
    frames = traceback.extract_tb(exc.__traceback__)
    where = f"{Path(frames[-1].filename).name}:{frames[-1].lineno}" if frames else ""
    return json_safe({**record, "outcome": "error", "error": f"{type(exc).__name__}: {exc}",
                   "where": where})


def run_error(spec: EpisodeSpec, exc: BaseException) -> dict[str, Any]:
    """The error record of an episode whose worker failed (e.g. died) outside ``run_episode``."""
    return _error(_base_record(spec), exc)


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did: episodes run now, skipped (already in the log), and the log's path."""

    ran: int
    skipped: int
    log: Path


def run_sweep(specs: Sequence[EpisodeSpec], out: str | os.PathLike[str], *,
              executor: Executor = "process", workers: int = 2, address: str | None = None,
              progress: Callable[[int, int, dict], None] | None = None) -> SweepResult:
    """Run the episodes of ``specs`` not yet in ``out``/episodes.jsonl, appending each result.

    ``progress(done, total, record)`` is called after each episode. Interrupting (Ctrl-C)
    keeps every record written so far; running the same sweep again resumes.
    """
    check_executor(executor)  # before the log is created
    if workers < 1:
        raise MaapfError(f"--workers must be ≥ 1, got {workers}")
    log = EpisodeLog(Path(out) / "episodes.jsonl")
    done = log.done_keys()
    todo = [s for s in specs if s.key not in done]
    with log.open_for_append() as fh:
        for i, record in enumerate(EXECUTOR_FUNCTIONS[executor](todo, workers, address, run_episode, run_error), 1):
            fh.write(dumps(record, sort_keys=True) + "\n")
            fh.flush()
            if progress is not None:
                progress(i, len(todo), record)
    return SweepResult(len(todo), len(specs) - len(todo), log.path)


