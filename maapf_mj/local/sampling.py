"""The navigator's strategy for the sampling controllers ``dwa`` and ``mppi``
(:data:`~maapf_mj.methods.TWIST_CONTROLLERS`): :class:`TwistStrategy`.

Every navigator update it hands the controller (:class:`~maapf_mj.local.dwa.DwaController`,
:class:`~maapf_mj.local.mppi.MppiController`) the robot's pose and what the navigator knows of
the world — the static cylinders of the map and, for every tracked mover, its latest
observation followed by the configured predictor's forecast (falling back on ``cv``;
:class:`~maapf_mj.local.rollout.MoverForecast`) — and passes the controller's twist to the
plant (:attr:`~maapf_mj.local.navigator.NavOutput.twist`), with the chosen rollout and a sample
of the evaluated ones for the viewer. The reference path is the global path's remainder (the
cross-track error is measured against it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from maapf_mj.local.dwa import DwaController
from maapf_mj.local.mppi import MppiController
from maapf_mj.local.rollout import MoverForecast

if TYPE_CHECKING:
    from maapf_mj.local.navigator import Navigator
    from maapf_mj.local.tracks import TrackBank


def forecast(nav: Navigator) -> MoverForecast:
    """The tracked movers as ``nav``'s predictor (or ``cv``) forecasts them (where they were
    last seen if the method does not use predictions)."""
    rows = []
    for name, track in nav.tracks.tracks.items():
        pred = None
        if nav.method.uses_prediction:
            pred = track.predictions.get(nav.predictor) or track.predictions.get("cv")
        rows.append((name, track.radius, track.last_seen, track.xy,
                     None if pred is None else pred.times, None if pred is None else pred.positions))
    return MoverForecast.from_tracks(rows)


def latest_velocity_forecast(tracks: TrackBank, until: float) -> MoverForecast:
    """The tracked movers from their latest observation on at the velocity of their recent
    detections (:meth:`~maapf_mj.local.tracks.TrackBank.velocity`) until time ``until`` (s),
    held there; one seen once stays where it was seen."""
    rows = []
    for name, track in tracks.tracks.items():
        v = tracks.velocity(name)
        rows.append((name, track.radius, track.last_seen, track.xy) + (
            (None, None) if v is None else
            (np.array([until]), (track.xy + v * (until - track.last_seen))[None])))
    return MoverForecast.from_tracks(rows)


class TwistStrategy:
    """``dwa`` or ``mppi`` along the global path among the predicted movers."""

    def __init__(self, nav: Navigator) -> None:
        from maapf_mj.local.navigator import LocalState

        self.nav = nav
        p = nav.params
        args = (p.limits, nav.path, nav.static, nav.margin, nav.bounds)
        tol = nav.apf.goal_tolerance
        self.controller = (DwaController(p.dwa, *args, goal_tolerance=tol)
                           if nav.method.local == "dwa"
                           else MppiController(p.mppi, *args, goal_tolerance=tol, seed=nav.seed))
        self.state = LocalState("global", nav.path)

    def update(self, t, robot, events) -> None:
        nav, st = self.nav, self.state
        pose = np.array([robot[0], robot[1], nav.yaw])
        ctl = self.controller
        cmd = ctl.command(t, pose, forecast(nav)) if ctl.due(t) else ctl.last
        st.twist = (cmd.v, cmd.omega)
        st.rollout, st.rollouts = cmd.trajectory, cmd.samples
        st.reference = nav.route.ahead()
