"""Sweeps: many (suite, seed, method, predictor) episodes, run in parallel, logged one per line.

An episode is a pure function of its :class:`EpisodeSpec`: the scene is regenerated from the
seed inside the worker and the runner is seeded with it, so a sweep's records do not depend on
the executor or the number of workers (apart from the wall-clock fields in
:data:`~maapf_mj.bench.metrics.TIMING_FIELDS`). Each finished episode is appended to a JSONL
file at once; a sweep started again on the same file skips the episodes already there, so an
interrupted sweep loses nothing and resumes where it stopped.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal, TextIO

from maapf_mj import loop
from maapf_mj.bench.generate import InfeasibleScenarioError
from maapf_mj.bench.metrics import DEFAULT_SAFETY_DISTANCE, TickRecorder, episode_metrics
from maapf_mj.bench.suites import make_scenario
from maapf_mj.errors import MaapfError
from maapf_mj.methods import method_spec

Executor = Literal["process", "ray", "serial"]
EXECUTORS: tuple[str, ...] = ("process", "ray", "serial")


@dataclass(frozen=True, kw_only=True)
class EpisodeSpec:
    """One episode of a sweep. ``predictor`` is ``"-"`` for methods that predict nothing."""

    suite: str
    difficulty: str
    seed: int
    method: str
    predictor: str
    robot: Literal["point", "mujoco"] = "point"
    data: str | None = None
    """The data directory (not part of the key)."""
    safety_distance: float = DEFAULT_SAFETY_DISTANCE

    @property
    def key(self) -> str:
        return f"{self.suite}/{self.difficulty}/{self.seed}/{self.method}/{self.predictor}/{self.robot}"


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
                        robot=robot, data=data, safety_distance=safety_distance)  # type: ignore[arg-type]
            for k in range(seed, seed + n) for s in suites for m, p in configs]


# --------------------------------------------------------------------------- one episode


def _clean(value: Any) -> Any:
    """JSON-safe: NaN and ±inf become None (strict JSON), tuples lists, numpy scalars floats."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _base_record(spec: EpisodeSpec) -> dict[str, Any]:
    return {"key": spec.key, **{k: v for k, v in asdict(spec).items() if k != "data"}}


def run_episode(spec: EpisodeSpec) -> dict[str, Any]:
    """Generate the scene, run it and measure it; never raises.

    The record has the spec, ``outcome`` (a runner outcome; ``"rejected"`` when the scene could
    not be made feasible, with ``reason``; ``"error"`` when anything crashed, with ``error``)
    and, for a run episode, the metrics and the scene's provenance.
    """
    record = _base_record(spec)
    try:
        gen = make_scenario(spec.suite, spec.difficulty, spec.seed, spec.data)
    except InfeasibleScenarioError as exc:
        return _clean({**record, "outcome": "rejected", "reason": str(exc)})
    except Exception as exc:  # noqa: BLE001 - a crash is a result, the sweep goes on
        return _error(record, exc)
    try:
        scenario = gen.scenario
        ticks = TickRecorder()
        summary = loop.run_episode(scenario, plant=spec.robot, method=spec.method,
                                   predictor=None if spec.predictor == "-" else spec.predictor,
                                   seed=spec.seed, observer=ticks)
        ot = gen.reference_length / scenario.robot.max_speed
        metrics = episode_metrics(summary, ticks, optimal_time=ot,
                                  safety_distance=spec.safety_distance)
        record.update(scenario=scenario.name, attempts=gen.attempts, info=dict(gen.info),
                      reference_length=gen.reference_length, optimal_time=ot,
                      movers=len(scenario.movers), **metrics.as_dict(),
                      collisions=summary.collisions, local_plans=summary.local_plans,
                      failure=None if metrics.success else failure_message(summary),
                      wall_time=summary.wall_time, real_time_factor=summary.real_time_factor)
        return _clean(record)
    except Exception as exc:  # noqa: BLE001
        return _error(record, exc)


def failure_message(summary: Any) -> str | None:
    """What went wrong, from the runner's events: the first collision, else the last two stuck
    or timeout events (the cause, then the verdict)."""
    collisions = [e for e in summary.events if e.kind == "collision"]
    if collisions:
        return f"t = {collisions[0].t:.1f} s: {collisions[0].message}"
    ends = [e for e in summary.events if e.kind in ("stuck", "timeout")][-2:]
    return "; ".join(f"t = {e.t:.1f} s: {e.message}" for e in ends) or None


def _error(record: dict[str, Any], exc: BaseException) -> dict[str, Any]:
    frames = traceback.extract_tb(exc.__traceback__)
    where = f"{Path(frames[-1].filename).name}:{frames[-1].lineno}" if frames else ""
    return _clean({**record, "outcome": "error", "error": f"{type(exc).__name__}: {exc}",
                   "where": where})


# --------------------------------------------------------------------------- the JSONL log


class EpisodeLog:
    """The sweep's ``episodes.jsonl``: one record per line, appended and flushed as they come."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)

    def records(self) -> list[dict[str, Any]]:
        """Every complete record (a torn last line from an interrupted write is ignored); for a
        key written twice, the later record."""
        if not self.path.exists():
            return []
        out: dict[str, dict[str, Any]] = {}
        with self.path.open(encoding="utf-8") as fh:
            for line in fh:
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(rec, dict) and "key" in rec:
                    out[rec["key"]] = rec
        return list(out.values())

    def done_keys(self) -> set[str]:
        return {r["key"] for r in self.records()}

    def open_for_append(self) -> TextIO:
        """Open for appending, first cutting a torn last line so the next record starts clean."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.exists() and self.path.stat().st_size:
            with self.path.open("rb+") as fh:
                data = fh.read()
                if not data.endswith(b"\n"):
                    fh.truncate(data.rfind(b"\n") + 1)
        return self.path.open("a", encoding="utf-8")


# --------------------------------------------------------------------------- executors


def _serial(specs: Sequence[EpisodeSpec], workers: int, address: str | None) -> Iterator[dict]:
    for spec in specs:
        yield run_episode(spec)


SINGLE_THREAD_ENV = {name: "1" for name in (
    "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}
"""Worker environment: one episode per core, so no library spawns threads of its own (an
OpenBLAS pool per worker would oversubscribe the cores). Variables the user set are kept."""


def _worker_env() -> dict[str, str]:
    return {k: v for k, v in SINGLE_THREAD_ENV.items() if k not in os.environ}


def _process_pool(specs: Sequence[EpisodeSpec], workers: int, address: str | None) -> Iterator[dict]:
    import multiprocessing as mp

    env = _worker_env()
    os.environ.update(env)  # spawned workers inherit it; this process has its libraries loaded
    try:
        # spawn: workers start clean (no inherited MuJoCo/numba/thread state), as Ray's do.
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
            pending = {pool.submit(run_episode, s): s for s in specs}
            try:
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        spec = pending.pop(fut)
                        exc = fut.exception()
                        yield run_error(spec, exc) if exc is not None else fut.result()
            finally:
                for fut in pending:
                    fut.cancel()
    finally:
        for k in env:
            os.environ.pop(k, None)


def _ray(specs: Sequence[EpisodeSpec], workers: int, address: str | None) -> Iterator[dict]:
    try:
        import ray
    except ImportError:
        raise MaapfError("--executor ray needs Ray: pip install 'maapf_mj[cluster]'") from None
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else workers,
                 include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": dict(SINGLE_THREAD_ENV)})
    remote = ray.remote(num_cpus=1)(run_episode)
    pending = {remote.remote(s): s for s in specs}
    try:
        while pending:
            finished, _ = ray.wait(list(pending), num_returns=1)
            for ref in finished:
                spec = pending.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - a dead worker is an error record
                    yield run_error(spec, exc)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


_EXECUTORS: dict[str, Callable[[Sequence[EpisodeSpec], int, str | None], Iterator[dict]]] = {
    "serial": _serial, "process": _process_pool, "ray": _ray,
}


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
    if executor not in _EXECUTORS:
        raise MaapfError(f"unknown executor {executor!r} (choose from {', '.join(EXECUTORS)})")
    if workers < 1:
        raise MaapfError(f"--workers must be ≥ 1, got {workers}")
    log = EpisodeLog(Path(out) / "episodes.jsonl")
    done = log.done_keys()
    todo = [s for s in specs if s.key not in done]
    with log.open_for_append() as fh:
        for i, record in enumerate(_EXECUTORS[executor](todo, workers, address), 1):
            fh.write(json.dumps(record, sort_keys=True) + "\n")
            fh.flush()
            if progress is not None:
                progress(i, len(todo), record)
    return SweepResult(len(todo), len(specs) - len(todo), log.path)


class ProgressLine:
    """A one-line progress report on stderr: redrawn in place on a terminal, else every 5 %."""

    def __init__(self, stream: TextIO = sys.stderr) -> None:
        self.stream = stream
        self.t0 = time.perf_counter()
        self.counts: dict[str, int] = {}
        self.last_pct = -5.0

    def __call__(self, done: int, total: int, record: dict) -> None:
        self.counts[record["outcome"]] = self.counts.get(record["outcome"], 0) + 1
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / done * (total - done)
        outcomes = " ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        line = (f"bench {done}/{total} {100 * done / total:5.1f}%  {elapsed:5.0f} s elapsed, "
                f"~{eta:4.0f} s left  [{outcomes}]")
        tty = self.stream.isatty()
        pct = 100 * done / total
        if tty:
            self.stream.write("\r" + line + ("\n" if done == total else ""))
        elif pct - self.last_pct >= 5 or done == total:
            self.stream.write(line + "\n")
            self.last_pct = pct
        self.stream.flush()

