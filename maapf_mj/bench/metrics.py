"""Per-episode benchmark metrics, computed from the ticks an :class:`EpisodeObserver` collects.

:class:`TickRecorder` is passed to the episode loop as its ``observer`` and keeps the few per-tick
numbers the metrics need (time, speed, heading, clearance, planner time).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from maapf_mj.bench.stats import barn_score
from maapf_mj.episode import EpisodeStart, EpisodeSummary, TickState

DEFAULT_SAFETY_DISTANCE = 0.3
"""m: a tick with the robot's footprint closer than this to an obstacle surface is unsafe."""


class TickRecorder:
    """An :class:`~maapf_mj.episode.EpisodeObserver` that records the metric inputs of each tick."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.speed: list[float] = []
        self.yaw: list[float] = []
        self.clearance: list[float] = []
        self.planner_time: list[float] = []

    def on_start(self, start: EpisodeStart) -> None:
        pass

    def on_tick(self, state: TickState) -> None:
        self.t.append(float(state.t))
        self.speed.append(float(state.speed))
        self.yaw.append(float(state.robot_yaw))
        self.clearance.append(float(state.clearance))
        self.planner_time.append(float(state.planner_time))

    def on_end(self, summary: EpisodeSummary | None) -> None:
        pass


@dataclass(frozen=True)
class EpisodeMetrics:
    """The benchmark's view of one episode (lengths m, times s)."""

    outcome: str
    success: bool
    """Reached the goal without any collision."""
    collided_while_moving: bool
    """A contact began while the robot was moving (:mod:`maapf_mj.faults`)."""
    time: float
    time_to_goal: float
    """``time`` of a success, NaN otherwise."""
    path_length: float
    min_clearance: float
    safety: float
    """Share of ticks (of time) with clearance below the safety distance (MRPB), in [0, 1]."""
    barn_score: float
    mean_abs_accel: float
    """Smoothness: mean |Δv|/Δt over ticks, m/s²."""
    heading_change: float
    """Smoothness: total |Δyaw| over the episode, rad."""
    planner_time_mean: float
    """Wall-clock s spent in the navigator per control cycle (mean over ticks)."""
    planner_time_max: float
    ticks: int

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


TIMING_FIELDS = ("planner_time_mean", "planner_time_max", "wall_time", "real_time_factor")
"""Record fields that measure wall-clock time and so differ between otherwise identical runs."""


def episode_metrics(summary: EpisodeSummary, ticks: TickRecorder, *, optimal_time: float,
                    safety_distance: float = DEFAULT_SAFETY_DISTANCE) -> EpisodeMetrics:
    """The metrics of an episode from its summary and recorded ticks.

    ``optimal_time`` (s) is the BARN ``OT``: the scenario's shortest reference path length over
    the robot's max speed.
    """
    t = np.asarray(ticks.t)
    speed = np.asarray(ticks.speed)
    clear = np.asarray(ticks.clearance)
    plan_t = np.asarray(ticks.planner_time)
    success = summary.outcome == "reached" and summary.collisions == 0
    dt = np.diff(t)
    ok = dt > 0
    accel = np.abs(np.diff(speed))[ok] / dt[ok]
    dyaw = np.angle(np.exp(1j * np.diff(np.asarray(ticks.yaw))))
    min_clear = float(clear.min()) if clear.size else summary.min_clearance
    return EpisodeMetrics(
        outcome=summary.outcome,
        success=success,
        collided_while_moving=summary.collided_while_moving,
        time=float(summary.time),
        time_to_goal=float(summary.time) if success else math.nan,
        path_length=float(summary.path_length),
        min_clearance=min(min_clear, float(summary.min_clearance)),
        safety=float(np.mean(clear < safety_distance)) if clear.size else math.nan,
        barn_score=barn_score(success, float(summary.time), optimal_time),
        mean_abs_accel=float(accel.mean()) if accel.size else math.nan,
        heading_change=float(np.abs(dyaw).sum()),
        planner_time_mean=float(plan_t.mean()) if plan_t.size else math.nan,
        planner_time_max=float(plan_t.max()) if plan_t.size else math.nan,
        ticks=int(t.size),
    )
