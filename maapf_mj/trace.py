"""An episode as numpy arrays: the :class:`TraceRecorder` observer keeps what the loop hands it
at every tick, and :meth:`TraceRecorder.trace` freezes it into a :class:`Trace` — the notebook
API's result (:func:`maapf_mj.run_episode`), and what the run figures and videos draw.

Pure data: no mujoco, no rerun, no matplotlib. The recorder copies nothing it can share and
computes nothing the loop already reported.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from maapf_mj.episode import EpisodeStart, EpisodeSummary, Event, TickState


@dataclass(frozen=True)
class LocalPlan:
    """A snapshot of the local map at a tick where a local path was planned (paper Figs. 8–12):
    the robot's position, the local goal (NaN if the plan was dropped), the local path ``(K, 2)``,
    the local map's cylinders (static and predicted footprints, ``(K, 3)`` x, y, radius) and
    every predictor's forecasts then."""

    t: float
    robot_xy: np.ndarray
    goal: np.ndarray
    path: np.ndarray
    obstacles: np.ndarray
    predictions: Mapping[str, Mapping[str, np.ndarray]]


@dataclass(frozen=True)
class Forecasts:
    """One predictor's forecasts over an episode, one row per new forecast: made at tick time
    ``t`` ``(F,)`` for mover ``mover`` ``(F,)``, the positions ``xy`` ``(F, H, 2)`` predicted for
    the absolute times ``times`` ``(F, H)``, the mover's true positions then ``truth``
    ``(F, H, 2)``, and the forecast's ``ade`` / ``fde`` ``(F,)`` (m)."""

    t: np.ndarray
    mover: np.ndarray
    times: np.ndarray
    xy: np.ndarray
    truth: np.ndarray
    ade: np.ndarray
    fde: np.ndarray


@dataclass(frozen=True, eq=False)
class Trace:
    """One episode. Per tick (``T`` ticks): ``t`` s, ``robot_xy`` ``(T, 2)`` and ``robot_z`` m,
    ``robot_yaw`` rad, ``speed`` m/s, ``mode`` (``"global"``/``"local"``), ``clearance`` m and
    ``movers`` (name → ``(T, 2)`` true positions). Per detection (``D``): ``detection_t``,
    ``detection_mover``, ``detection_xy`` ``(D, 2)`` — the noisy positions the predictors saw.
    ``forecasts`` (predictor → :class:`Forecasts`), ``local_plans``, ``events``, the
    ``global_path`` ``(K, 2)`` (empty for a reactive method) and the ``summary``."""

    scenario: Any
    summary: EpisodeSummary | None
    t: np.ndarray
    robot_xy: np.ndarray
    robot_z: np.ndarray
    robot_yaw: np.ndarray
    speed: np.ndarray
    mode: np.ndarray
    clearance: np.ndarray
    movers: Mapping[str, np.ndarray]
    detection_t: np.ndarray
    detection_mover: np.ndarray
    detection_xy: np.ndarray
    forecasts: Mapping[str, Forecasts]
    local_plans: tuple[LocalPlan, ...]
    events: tuple[Event, ...]
    global_path: np.ndarray
    robot: str

    @property
    def path_length(self) -> float:
        """m along the robot's trail (planar)."""
        return float(np.hypot(*np.diff(self.robot_xy, axis=0).T).sum())

    def events_of(self, kind: str) -> tuple[Event, ...]:
        return tuple(e for e in self.events if e.kind == kind)

    def collisions(self) -> np.ndarray:
        """``(C, 2)`` robot positions at the ticks of the collision events."""
        times = [e.t for e in self.events_of("collision")]
        if not times:
            return np.zeros((0, 2))
        return self.robot_xy[np.searchsorted(self.t, times).clip(0, len(self.t) - 1)]


class TraceRecorder:
    """An :class:`~maapf_mj.episode.EpisodeObserver` that keeps every tick; ``trace()`` after the
    episode (also after an interrupted one, whose ``summary`` is ``None``)."""

    def __init__(self) -> None:
        self.start: EpisodeStart | None = None
        self.summary: EpisodeSummary | None = None
        self._ticks: list[TickState] = []

    def on_start(self, start: EpisodeStart) -> None:
        self.start = start

    def on_tick(self, state: TickState) -> None:
        self._ticks.append(state)

    def on_end(self, summary: EpisodeSummary | None) -> None:
        self.summary = summary

    def trace(self) -> Trace:
        if self.start is None:
            raise RuntimeError("trace() before the episode started")
        ticks, scenario = self._ticks, self.start.scenario
        names = [m.name for m in scenario.movers]
        xyz = np.array([s.robot_xyz for s in ticks], dtype=np.float64).reshape(-1, 3)
        det = [(s.t, name, xy) for s in ticks for name, xy in s.detections.items()]
        path = self.start.global_path
        return Trace(
            scenario=scenario, summary=self.summary,
            t=np.array([s.t for s in ticks], dtype=np.float64),
            robot_xy=xyz[:, :2], robot_z=xyz[:, 2],
            robot_yaw=np.array([s.robot_yaw for s in ticks], dtype=np.float64),
            speed=np.array([s.speed for s in ticks], dtype=np.float64),
            mode=np.array([s.nav.mode for s in ticks], dtype=str),
            clearance=np.array([s.clearance for s in ticks], dtype=np.float64),
            movers={n: np.array([s.movers_xy[n] for s in ticks], dtype=np.float64).reshape(-1, 2)
                    for n in names},
            detection_t=np.array([d[0] for d in det], dtype=np.float64),
            detection_mover=np.array([d[1] for d in det], dtype=str),
            detection_xy=np.array([d[2] for d in det], dtype=np.float64).reshape(-1, 2),
            forecasts=_forecasts(ticks), local_plans=_local_plans(ticks),
            events=tuple(e for s in ticks for e in s.events),
            global_path=np.zeros((0, 2)) if path is None else np.asarray(path, dtype=np.float64),
            robot=self.start.plant)


def _forecasts(ticks: list[TickState]) -> dict[str, Forecasts]:
    """The loop's scored predictions (each new forecast once), grouped by predictor."""
    rows: dict[str, list[tuple[float, Any]]] = {}
    for s in ticks:
        for p in s.scored:
            rows.setdefault(p.predictor, []).append((s.t, p))
    out = {}
    for name, r in rows.items():
        horizon = max(len(p.times) for _, p in r)

        def padded(values, width):
            a = np.full((len(r), horizon, *width), np.nan)
            for i, v in enumerate(values):
                a[i, :len(v)] = v
            return a
        out[name] = Forecasts(
            t=np.array([t for t, _ in r]), mover=np.array([p.mover for _, p in r], dtype=str),
            times=padded([p.times for _, p in r], ()), xy=padded([p.positions for _, p in r], (2,)),
            truth=padded([p.truth for _, p in r], (2,)), ade=np.array([p.ade for _, p in r]),
            fde=np.array([p.fde for _, p in r]))
    return out


def _local_plans(ticks: list[TickState]) -> tuple[LocalPlan, ...]:
    """The local map at each tick with a ``local_plan`` event (one per event; a plan the
    navigator dropped at once, following the global path instead, has an empty path)."""
    plans = []
    for s in ticks:
        for _ in range(sum(e.kind == "local_plan" for e in s.events)):
            nav = s.nav
            plans.append(LocalPlan(
                t=s.t, robot_xy=np.asarray(s.robot_xyz[:2], dtype=np.float64),
                goal=np.full(2, np.nan) if nav.local_goal is None
                else np.asarray(nav.local_goal, dtype=np.float64),
                path=_points(nav.local_path, 2), obstacles=_points(nav.local_obstacles, 3),
                predictions={p: dict(m) for p, m in nav.predictions.items()}))
    return tuple(plans)


def _points(a: np.ndarray | None, width: int) -> np.ndarray:
    return np.zeros((0, width)) if a is None else np.asarray(a, dtype=np.float64).reshape(-1, width)
