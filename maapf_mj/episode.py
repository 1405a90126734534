"""What an episode reports, shared by every plant (point robot, MuJoCo robot) and every consumer
(CLI summary, rerun logger, benchmark). Pure data: no mujoco, no rerun.

A runner calls an :class:`EpisodeObserver`'s ``on_start`` once, ``on_tick`` once per control
tick and ``on_end`` once (also when the episode is interrupted), so logging plugs in without the
runner knowing about it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np

Outcome = Literal["reached", "collided", "timeout", "stuck", "flipped", "error"]


@dataclass(frozen=True)
class Event:
    """Something that happened at time ``t`` (s): kind is one of ``detected``, ``local_plan``,
    ``rejoined``, ``collision``, ``stuck``, ``reached``, ``flipped``, ``timeout``."""

    t: float
    kind: str
    message: str
    mover: str | None = None


@dataclass(frozen=True)
class Forces:
    """APF forces at the robot (N-like units of the potential, planar xy)."""

    attractive: np.ndarray
    repulsive: np.ndarray
    total: np.ndarray


@dataclass(frozen=True)
class TickState:
    """Everything observable at one control tick. Arrays are (.., 2) xy or (.., 3) xyz, metres."""

    step: int
    t: float
    robot_xyz: np.ndarray
    robot_yaw: float
    """rad, heading in the xy plane."""
    robot_quat: np.ndarray
    """(w, x, y, z) world orientation of the robot base (point robot: yaw only)."""
    speed: float
    """m/s, planar."""
    movers_xy: Mapping[str, np.ndarray]
    """True positions of every mover."""
    detections: Mapping[str, np.ndarray]
    """Noisy observed positions of the movers the sensor saw at this tick (empty if no scan)."""
    mode: Literal["global", "local"]
    reference_path: np.ndarray
    """(K, 2) the path the controller is tracking now."""
    local_goal: np.ndarray | None
    local_path: np.ndarray | None
    local_obstacles: np.ndarray | None
    """(K, 3) x, y, radius of the local map's cylinders (static + predicted)."""
    forces: Forces | None
    predictions: Mapping[str, Mapping[str, np.ndarray]]
    """predictor name → mover name → (H, 2) predicted positions, for detected movers."""
    clearance: float
    """m, distance from the robot's footprint to the nearest obstacle surface."""
    cross_track_error: float
    """m, distance from the robot to its reference path."""
    planner_time: float
    """s spent in the navigator at this tick."""
    events: tuple[Event, ...] = ()


@dataclass(frozen=True)
class PredictorError:
    """Online error of one predictor over an episode (m), against the movers' true futures."""

    ade: float
    fde: float
    n: int


@dataclass(frozen=True)
class EpisodeSummary:
    """The result of one episode; ``as_dict()`` is the ``--json`` form."""

    scenario: str
    robot: str
    method: str
    predictor: str
    seed: int
    outcome: Outcome
    time: float
    """s of simulated time until the outcome."""
    path_length: float
    """m travelled (planar)."""
    collisions: int
    min_clearance: float
    local_plans: int
    final_xy: tuple[float, float]
    predictor_errors: Mapping[str, PredictorError] = field(default_factory=dict)
    wall_time: float = 0.0
    real_time_factor: float = 0.0
    extra: Mapping[str, Any] = field(default_factory=dict)
    events: tuple[Event, ...] = ()

    def as_dict(self, include_events: bool = False) -> dict[str, Any]:
        d = {
            "scenario": self.scenario, "robot": self.robot, "method": self.method,
            "predictor": self.predictor, "seed": self.seed, "outcome": self.outcome,
            "time": self.time, "path_length": self.path_length, "collisions": self.collisions,
            "min_clearance": self.min_clearance, "local_plans": self.local_plans,
            "final_xy": list(self.final_xy),
            "predictor_errors": {k: {"ade": v.ade, "fde": v.fde, "n": v.n}
                                 for k, v in self.predictor_errors.items()},
            "wall_time": self.wall_time, "real_time_factor": self.real_time_factor,
            **dict(self.extra),
        }
        if include_events:
            d["events"] = [{"t": e.t, "kind": e.kind, "message": e.message, "mover": e.mover}
                           for e in self.events]
        return d


class EpisodeObserver(Protocol):
    """A hook a runner calls; the rerun logger is one. ``world`` is the plant's static info."""

    def on_start(self, scenario: Any, world: Mapping[str, Any]) -> None: ...

    def on_tick(self, state: TickState) -> None: ...

    def on_end(self, summary: EpisodeSummary | None) -> None: ...
