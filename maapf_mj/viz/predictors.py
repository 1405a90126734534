"""The predictor comparison (``maapf predictors --rrd PATH``) as a recording: for every data set
and every window, on the ``window`` timeline, the observed track, the true future and each
predictor's prediction (both drawn from the last observed point), and each predictor's ADE on
that window.

Entities: ``predictors/<dataset>/observed``, ``…/true``, ``…/predicted/<predictor>`` (2D line
strips, metres) and ``…/error/<predictor>`` (scalar, m).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from maapf_mj.viz.stream import Recording
from maapf_mj.viz.style import COLORS, predictor_color

ROOT = "predictors"
WINDOW = "window"
"""Sequence timeline: the window index within its data set."""


def dataset_path(name: str) -> str:
    return f"{ROOT}/{rr.escape_entity_path_part(name)}"


def comparison_blueprint(datasets: Sequence[str]) -> rrb.Blueprint:
    """One tab per data set: the tracks from above beside the per-window errors."""
    tabs = [rrb.Horizontal(
        rrb.Spatial2DView(origin=dataset_path(d), name=f"{d}: tracks",
                          contents=["$origin/**", "- $origin/error/**"]),
        rrb.TimeSeriesView(origin=f"{dataset_path(d)}/error", name=f"{d}: ADE per window (m)"),
        name=d, column_shares=[3, 2]) for d in datasets]
    return rrb.Blueprint(rrb.Tabs(*tabs), rrb.TimePanel(timeline=WINDOW), collapse_panels=False)


def log_evaluation(rec: rr.RecordingStream, evaluation: Any) -> None:
    """One data set's :class:`~maapf_mj.prediction.evaluate.Evaluation`, one row per window."""
    ws = evaluation.windows
    base = dataset_path(ws.name)
    index = [rr.TimeColumn(WINDOW, sequence=np.arange(ws.n_windows))]
    last = ws.observed[:, -1:, :]
    rec.log(f"{base}/observed", rr.LineStrips2D.from_fields(colors=(150, 150, 150)), static=True)
    rec.log(f"{base}/true", rr.LineStrips2D.from_fields(colors=COLORS["truth"]), static=True)
    rec.send_columns(f"{base}/observed", indexes=index,
                     columns=rr.LineStrips2D.columns(strips=np.asarray(ws.observed, dtype=np.float64)))
    rec.send_columns(f"{base}/true", indexes=index, columns=rr.LineStrips2D.columns(
        strips=np.concatenate([last, ws.future], axis=1)))
    for name, predicted in evaluation.predictions.items():
        rec.log(f"{base}/predicted/{name}", rr.LineStrips2D.from_fields(
            colors=predictor_color(name), labels=name), static=True)
        rec.send_columns(f"{base}/predicted/{name}", indexes=index, columns=rr.LineStrips2D.columns(
            strips=np.concatenate([last, predicted], axis=1)))
        ade = np.hypot(*(predicted - ws.future).transpose(2, 0, 1)).mean(axis=1)
        rec.log(f"{base}/error/{name}", rr.SeriesLines(colors=predictor_color(name), names=name),
                static=True)
        rec.send_columns(f"{base}/error/{name}", indexes=index,
                         columns=rr.Scalars.columns(scalars=ade))


class ComparisonRecorder:
    """Writes a list of evaluations (and their blueprint) to an open :class:`Recording`."""

    def __init__(self, recording: Recording) -> None:
        self.recording = recording

    def log(self, evaluations: Sequence[Any]) -> None:
        rec = self.recording.stream
        rec.send_blueprint(comparison_blueprint([ev.windows.name for ev in evaluations]))
        for ev in evaluations:
            log_evaluation(rec, ev)
        rec.flush()
