"""A run's recording from the command line: the glue between the parsed ``--rrd`` / ``--spawn``
/ ``--connect`` / ``--camera`` options, the stream, the blueprint and the logger.

Importing this module does not import rerun; a run without any recording never does.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from maapf_mj.episode import EpisodeObserver
from maapf_mj.viz.options import check_offscreen_gl, wants_recording


@dataclass(frozen=True)
class Session:
    """What a command hands the episode loop (``observer``, ``None`` without a recording) and the file
    the recording goes to (``path``, ``None`` if it is only streamed or not recorded)."""

    observer: EpisodeObserver | None
    path: Path | None


@contextmanager
def episode_session(args: argparse.Namespace, scenario: Any, *, robot: str, method: str,
                    seed: int) -> Iterator[Session]:
    """Open the recording the options ask for (failing before the run on a bad ``--rrd``),
    yield the observer to run with, and close the file however the run ends."""
    if not wants_recording(args):
        yield Session(None, None)
        return
    camera = getattr(args, "camera", 0.0) or 0.0
    if camera:
        check_offscreen_gl("--camera")
    from maapf_mj.viz.blueprint import episode_blueprint
    from maapf_mj.viz.logger import LoggerConfig, RerunLogger
    from maapf_mj.viz.stream import open_recording

    name = f"{scenario.name} {robot} {method} seed {seed}"
    recording = open_recording(args, name=name,
                               blueprint=episode_blueprint(camera=camera > 0),
                               scenario=scenario.name, robot=robot, method=method, seed=seed)
    config = LoggerConfig(camera_rate=camera)
    with recording:
        try:
            yield Session(RerunLogger(recording.stream, config), recording.path)
        except KeyboardInterrupt:
            if recording.path is not None:
                print(f"maapf: interrupted; the recording so far is in {recording.path}",
                      file=sys.stderr)
            raise


@contextmanager
def comparison_session(args: argparse.Namespace) -> Iterator[Any]:
    """For ``maapf predictors``: yield a recorder with ``log(evaluations)`` (``None`` without a
    recording), opened before the comparison runs so that a bad ``--rrd`` fails first."""
    if not wants_recording(args):
        yield None
        return
    from maapf_mj.viz.predictors import ComparisonRecorder
    from maapf_mj.viz.stream import open_recording

    with open_recording(args, name="predictor comparison") as recording:
        yield ComparisonRecorder(recording)
