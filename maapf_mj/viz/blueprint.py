"""The viewer layouts sent with a recording, built once per run.

Episode: the 3D scene (trails accumulate from the start to the time cursor) above the event log;
beside it the top-down local map, one top-down view per predictor side by side (its predictions,
the movers' true future, the obstacles), and the time series.
"""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from maapf_mj.prediction.config import PREDICTOR_NAMES
from maapf_mj.viz import entities as E

def _since_start() -> rrb.VisibleTimeRanges:
    """Everything from the beginning up to the time cursor, on both timelines."""
    return rrb.VisibleTimeRanges([
        rrb.VisibleTimeRange(timeline, start=rrb.TimeRangeBoundary.infinite(),
                             end=rrb.TimeRangeBoundary.cursor_relative())
        for timeline in (E.SIM_TIME, E.STEP)
    ])


def episode_blueprint(predictors: Sequence[str] = PREDICTOR_NAMES, *,
                      camera: bool = False) -> rrb.Blueprint:
    """The episode layout; ``camera``: with the MuJoCo camera's frames beside the 3D scene."""
    trails = {E.ROBOT_TRAIL: _since_start(), E.MOVER_TRAILS: _since_start()}
    scene = rrb.Spatial3DView(
        origin="world", name="Scene", overrides=trails,
        eye_controls=rrb.EyeControls3D(tracking_entity=E.ROBOT))
    local_map = rrb.Spatial2DView(
        origin=E.TOP, name="Local map (top view)",
        contents=["$origin/**", f"- {E.TOP_PREDICTIONS}/**"],
        overrides={E.TOP_ROBOT_TRAIL: _since_start()})
    per_predictor = rrb.Horizontal(*[
        rrb.Spatial2DView(origin=E.TOP, name=f"Prediction: {p}", contents=[
            f"+ {E.TOP_OBSTACLES}", f"+ {E.TOP_LOCAL_MAP}", f"+ {E.TOP_MOVERS}",
            f"+ {E.TOP_ROBOT}", f"+ {E.TOP_DETECTIONS}", f"+ {E.prediction(p, top=True)}",
            f"+ {E.TOP_TRUE_FUTURE}/**"])
        for p in predictors
    ])
    plots = rrb.Tabs(
        rrb.TimeSeriesView(origin=E.METRICS, name="Motion",
                           contents=[f"+ {E.SPEED}", f"+ {E.CLEARANCE}", f"+ {E.CROSS_TRACK}"]),
        rrb.TimeSeriesView(origin=E.PLANNER_TIME, name="Planner time (s)"),
        rrb.TimeSeriesView(origin=E.MODE, name="Navigator mode"),
        rrb.TimeSeriesView(origin=E.PREDICTION_ERROR, name="Prediction error (m)"),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Horizontal(scene, rrb.Spatial2DView(origin=E.CAMERA,
                                                                 name="Chase camera"))
                         if camera else scene,
                         rrb.TextLogView(origin=E.EVENTS, name="Events"), row_shares=[3, 1]),
            rrb.Vertical(local_map, per_predictor, plots, row_shares=[2, 1, 1]),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=E.SIM_TIME),
        collapse_panels=False,
    )
