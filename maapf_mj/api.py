"""The notebook API: a few calls that run an episode and hand back numpy arrays.

>>> import maapf_mj
>>> ep = maapf_mj.run_episode("sim/paper_table4.toml", robot="point", method="maapf", seed=0)
>>> ep.summary.outcome, ep.robot_xy[-1], ep.mode[:3]

:func:`run_episode` wraps the one episode loop (:func:`maapf_mj.loop.run_episode`) with a
:class:`~maapf_mj.trace.TraceRecorder` (and, with ``record=PATH``, the rerun logger the CLI
uses); :func:`load_scenario` reads a scenario file, :func:`make_scenario` draws a benchmark scene
and :func:`read_tables` reads a recording back as pyarrow tables. See ``docs/notebook.md``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from maapf_mj.episode import EpisodeObserver, combine
from maapf_mj.scenario import Scenario, load_scenario
from maapf_mj.trace import Trace, TraceRecorder

__all__ = ["Trace", "load_scenario", "make_scenario", "read_tables", "run_episode"]


def as_scenario(scenario_or_path: Scenario | str | os.PathLike[str] | Any) -> Scenario:
    """A :class:`Scenario` from itself, a TOML path, or a benchmark scene (its ``.scenario``)."""
    if isinstance(scenario_or_path, Scenario):
        return scenario_or_path
    if isinstance(getattr(scenario_or_path, "scenario", None), Scenario):
        return scenario_or_path.scenario
    return load_scenario(Path(scenario_or_path))


def run_episode(scenario_or_path: Scenario | str | os.PathLike[str] | Any, *,
                robot: str = "point", method: str = "maapf", predictor: str | None = None,
                seed: int | None = None, record: str | os.PathLike[str] | None = None,
                observer: EpisodeObserver | None = None) -> Trace:
    """Run one episode and return its :class:`~maapf_mj.trace.Trace` (``.summary`` and arrays).

    ``robot`` is the plant (``point`` or ``mujoco``), ``method`` a navigation method,
    ``predictor`` the one that drives the local map (default: the scenario's), ``seed`` the
    sensor-noise and particle-filter seed (default: ``[sim] seed``). ``record``: also write the
    rerun recording ``maapf run --rrd`` would, to this path. ``observer``: one more observer.
    """
    from maapf_mj.loop import run_episode as loop_episode
    from maapf_mj.viz.session import episode_session

    scenario = as_scenario(scenario_or_path)
    seed = scenario.sim.seed if seed is None else int(seed)
    recorder = TraceRecorder()
    options = argparse.Namespace(rrd=None if record is None else str(record), spawn=False,
                                 connect=None, camera=0.0)
    with episode_session(options, scenario, robot=robot, method=method, seed=seed) as session:
        loop_episode(scenario, plant=robot, method=method, predictor=predictor, seed=seed,
                     observer=combine(recorder, session.observer, observer))
    return recorder.trace()


def make_scenario(suite: str, difficulty: str, seed: int,
                  data: str | os.PathLike[str] | None = None) -> Any:
    """The benchmark's scene of ``suite`` (``random``, ``barn``, ``crowd``) at ``difficulty``
    for ``seed``: a :class:`~maapf_mj.bench.generate.Generated` whose ``.scenario`` runs with
    :func:`run_episode` (which also takes the scene itself)."""
    from maapf_mj.bench.suites import make_scenario as make

    return make(suite, difficulty, seed, data)


def read_tables(path: str | os.PathLike[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """A recording as ``(static, temporal)``: entity path → ``pyarrow.Table`` (see
    :func:`maapf_mj.viz.readback.read_tables`)."""
    from maapf_mj.viz.readback import read_tables as read

    return read(Path(path))
