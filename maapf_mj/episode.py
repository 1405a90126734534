"""What an episode reports, shared by every plant (point robot, MuJoCo robot) and every consumer
(CLI summary, rerun logger, benchmark). Pure data: no mujoco, no rerun.

The episode loop (:func:`maapf_mj.loop.run_episode`) calls an :class:`EpisodeObserver`'s
``on_start`` once (:class:`EpisodeStart`), ``on_tick`` once per control tick
(:class:`TickState`) and ``on_end`` once (also when the episode is interrupted), so logging
and metrics plug in without the loop knowing about them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, Protocol

import numpy as np

if TYPE_CHECKING:
    from maapf_mj.local.navigator import NavOutput
    from maapf_mj.methods import MethodSpec

Outcome = Literal["reached", "collided", "timeout", "stuck", "flipped", "error"]
End = Literal["reached", "timeout", "stuck", "flipped", "error"]


@dataclass(frozen=True)
class Event:
    """Something that happened at time ``t`` (s): kind is one of ``detected``, ``local_plan``,
    ``rejoined``, ``collision``, ``stuck``, ``reached``, ``flipped``, ``timeout``, ``error``.
    ``mover`` names the mover detected, or the obstacle (``static{i}``) or mover collided with."""

    t: float
    kind: str
    message: str
    mover: str | None = None


@dataclass(frozen=True)
class ScoredPrediction:
    """A new prediction of one mover by one predictor, against the mover's true future."""

    predictor: str
    mover: str
    times: np.ndarray
    """(H,) absolute times (s) of the predicted positions."""
    positions: np.ndarray
    """(H, 2) predicted positions (m)."""
    truth: np.ndarray
    """(H, 2) the mover's true positions at ``times`` (m)."""
    ade: float
    fde: float


@dataclass(frozen=True)
class EpisodeStart:
    """What an observer learns once, before the first tick."""

    scenario: Any
    """The :class:`~maapf_mj.scenario.Scenario` as the plant runs it (e.g. with the MuJoCo
    robot's footprint radius)."""
    plant: str
    method: MethodSpec
    predictor: str
    seed: int
    global_path: np.ndarray | None
    """(K, 2) xy (m) of the method's global path, ``None`` for a reactive method."""
    world: Mapping[str, Any] = field(default_factory=dict)
    """The plant's static handles for drawing: MuJoCo gives ``model``, ``data``,
    ``robot_geoms``, ``robot_body``, ``camera``; the point plant nothing."""


class TickState(NamedTuple):
    """Everything observable at one control tick. Arrays are (.., 2) xy or (.., 3) xyz, metres.
    (A named tuple, as :class:`~maapf_mj.plant.Pose`.)"""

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
    nav: NavOutput
    """The navigator's latest output (from this tick when ``planner_time`` > 0 or the plant
    updates the navigator every tick, else from the last navigator tick)."""
    clearance: float
    """m, distance from the robot's footprint to the nearest obstacle surface."""
    cross_track_error: float
    """m, distance from the robot to its reference path."""
    planner_time: float
    """s spent in the navigator at this tick (0 on ticks it did not run)."""
    events: tuple[Event, ...] = ()
    """This tick's events (the navigator's on a navigator tick, collisions, the ending)."""
    scored: tuple[ScoredPrediction, ...] = ()
    """The predictions first made at this tick, scored against the movers' true futures."""


@dataclass(frozen=True)
class PredictorError:
    """Online error of one predictor over an episode (m), against the movers' true futures."""

    ade: float
    fde: float
    n: int


@dataclass(frozen=True, kw_only=True)
class EpisodeSummary:
    """The result of one episode; ``as_dict()`` is the ``--json`` form."""

    scenario: str
    robot: str
    method: str
    predictor: str
    seed: int
    outcome: Outcome
    """``collided`` whenever anything was touched, else :attr:`end`."""
    end: End
    """How the episode ended (with or without collisions)."""
    time: float
    """s of simulated time until the outcome."""
    path_length: float
    """m travelled (planar)."""
    collisions: int
    collided_with: tuple[str, ...] = ()
    """Obstacles (``static{i}``) and movers touched, one entry per new contact, in order."""
    first_collision_t: float | None = None
    collision_faults: tuple[Mapping[str, Any], ...] = ()
    """One per entry of ``collided_with``: the circumstances at contact onset
    (:meth:`maapf_mj.faults.ContactFault.as_dict`: ``robot_moving``, ``closer``, …)."""
    min_clearance: float
    local_plans: int
    final_xy: tuple[float, float]
    cruise_speed: float
    """m/s the robot was asked to travel at."""
    predictor_errors: Mapping[str, PredictorError] = field(default_factory=dict)
    wall_time: float = 0.0
    real_time_factor: float = 0.0
    robot_radius: float | None = None
    """m, the footprint radius the plant ran with, where it differs by plant (MuJoCo)."""
    timestep: float | None = None
    """s, the physics step (MuJoCo)."""
    mujoco_warnings: Mapping[str, int] | None = None
    """MuJoCo's warnings by name (MuJoCo; empty when none)."""
    events: tuple[Event, ...] = ()

    @property
    def collided_while_moving(self) -> bool:
        """A contact began while the robot was moving (its own fault, in the sense of passive
        safety: a robot at rest cannot be blamed for being run into)."""
        return any(f["robot_moving"] for f in self.collision_faults)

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
            "end": self.end, "collided_with": list(self.collided_with),
            "first_collision_t": self.first_collision_t, "cruise_speed": self.cruise_speed,
            "collision_faults": [dict(f) for f in self.collision_faults],
            "collided_while_moving": self.collided_while_moving,
        }
        for key in ("robot_radius", "timestep", "mujoco_warnings"):
            value = getattr(self, key)
            if value is not None:
                d[key] = dict(value) if isinstance(value, Mapping) else value
        if include_events:
            d["events"] = [{"t": e.t, "kind": e.kind, "message": e.message, "mover": e.mover}
                           for e in self.events]
        return d


class EpisodeObserver(Protocol):
    """A hook the episode loop calls; the rerun logger and the benchmark's recorder are two."""

    def on_start(self, start: EpisodeStart) -> None: ...

    def on_tick(self, state: TickState) -> None: ...

    def on_end(self, summary: EpisodeSummary | None) -> None: ...


class Observers:
    """Several observers as one: each hears every call, in order."""

    def __init__(self, *observers: EpisodeObserver | None) -> None:
        self.observers = [o for o in observers if o is not None]

    def on_start(self, start: EpisodeStart) -> None:
        for o in self.observers:
            o.on_start(start)

    def on_tick(self, state: TickState) -> None:
        for o in self.observers:
            o.on_tick(state)

    def on_end(self, summary: EpisodeSummary | None) -> None:
        for o in self.observers:
            o.on_end(summary)


def combine(*observers: EpisodeObserver | None) -> EpisodeObserver | None:
    """The given observers as one: ``None`` if there are none, the observer itself if one."""
    present = [o for o in observers if o is not None]
    return None if not present else present[0] if len(present) == 1 else Observers(*present)
