"""The rerun logger: an :class:`~maapf_mj.episode.EpisodeObserver` that maps an episode onto
the entities of :mod:`maapf_mj.viz.entities`, on the timelines ``step`` and ``sim_time``
(``docs/inspecting.md`` lists them all).

What is logged when:

* ``on_start``: the static scene (terrain, obstacles, start/goal, the method's global path as
  the loop planned it), the robot's shape (its MuJoCo geoms, or the point robot's footprint),
  the movers' bodies and the detection circle.
* every tick: the robot pose, the movers, one new segment of each trail (the blueprint
  accumulates them, so no trail is ever re-sent), the robot in the top view, and the scalars
  speed, clearance, cross-track error, planner time; the force arrows while there are forces.
* when it changes (a row on the tick it changes, an empty row when it goes away): the
  reference path, the local map, the local goal, the local path and every predictor's
  predictions of the detected movers.
* once known: each mover's true future over the horizon of each of its predictions, logged at
  the tick of that prediction, and each predictor's error against it (ADE, m) at the tick it
  became known — both as the loop scored them (:attr:`~maapf_mj.episode.TickState.scored`).
* events as a text log (and a summary line in ``on_end``); camera frames if asked for.

``on_tick`` only holds the tick (a :class:`~maapf_mj.episode.TickState` is frozen data: the loop
hands over fresh arrays each tick and never mutates them afterwards). A flush turns the held
ticks into rows in one pass and sends each entity's rows as columns, one ``send_columns`` per
entity: every ``flush_interval`` s of wall time (a live viewer is at most that far behind, a
killed run loses at most that much), after ``max_held`` ticks (bounded memory) and in
``on_end`` (which the loop calls in a ``finally``, so an interrupted run keeps every tick it
ran). Change detection keeps references to the last logged values and compares by identity
first.
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from operator import attrgetter, is_not
from typing import Any

import numpy as np
import rerun as rr

from maapf_mj.episode import EpisodeStart, EpisodeSummary, Event, ScoredPrediction, TickState
from maapf_mj.viz import entities as E
from maapf_mj.viz.columns import ColumnBuffer, send_rows
from maapf_mj.viz.robot import base_body, log_point_robot, log_robot_shapes, robot_shapes
from maapf_mj.viz.scene import log_endpoints, log_obstacles, log_path, log_terrain
from maapf_mj.viz.stream import hold_interrupts
from maapf_mj.viz.style import COLORS, LIFT, PATH_RADIUS, predictor_color

LOCAL_OBSTACLE_HEIGHT = 0.6
"""m: drawn height of the local map's cylinders (lower than the static ones, translucent)."""
FORCE_HEIGHT = 0.3
"""m above the robot's origin where the force arrows start."""

EVENT_LEVELS = {
    "collision": rr.TextLogLevel.ERROR, "flipped": rr.TextLogLevel.ERROR,
    "stuck": rr.TextLogLevel.WARN, "timeout": rr.TextLogLevel.WARN,
}
"""TextLog level of each event kind; the others are INFO."""


@dataclass(frozen=True, kw_only=True)
class LoggerConfig:
    """What the :class:`RerunLogger` records besides the always-on streams."""

    flush_interval: float = 1.0
    """s of wall time between flushes: how far a live viewer is behind at most, and how much a
    run killed outright loses (a flush costs some 0.1 ms per entity whatever its size)."""
    max_held: int = 10_000
    """Ticks held at most before a flush (200 simulated s at 50 Hz, some 20 MB)."""
    force_scale: float = 0.5
    """m of arrow per unit of APF force."""
    camera_rate: float = 0.0
    """Hz of camera frames (MuJoCo runs only); 0 turns the camera off."""
    camera_size: tuple[int, int] = (320, 240)

    def __post_init__(self) -> None:
        if self.flush_interval < 0:
            raise ValueError(f"flush_interval must be ≥ 0 s, got {self.flush_interval}")
        if self.max_held < 1:
            raise ValueError(f"max_held must be ≥ 1, got {self.max_held}")
        if self.camera_rate < 0:
            raise ValueError(f"camera_rate must be ≥ 0 Hz, got {self.camera_rate}")


@dataclass(order=True)
class _Pending:
    """One mover's new predictions, waiting for its true future (ordered by when it is known)."""

    known_at: float
    step: int = field(compare=False)
    t: float = field(compare=False)
    mover: str = field(compare=False)
    scored: tuple[ScoredPrediction, ...] = field(compare=False)
    """Every predictor's prediction of ``mover`` made at ``step``, with its true future."""


class RerunLogger:
    """Logs one episode to ``rec`` (an explicit ``rr.RecordingStream``)."""

    def __init__(self, rec: rr.RecordingStream, config: LoggerConfig = LoggerConfig()) -> None:
        self.rec = rec
        self.config = config
        self._buffers: dict[str, ColumnBuffer] = {}
        self._trail_end: dict[str, np.ndarray] = {}
        self._held: list[TickState] = []
        self._flushed = time.perf_counter()
        """When the last flush began (``time.perf_counter``)."""
        self._nav: Any = None
        """The navigator output the last held tick carried (ticks hand the same one on)."""
        self._had_forces = False
        self._detected: bool | None = None
        """Whether the last detections row showed any (``None`` before the first row)."""
        self._pending: list[_Pending] = []
        self._predictors: set[str] = set()
        self._step = 0
        self._nav_parts = (
            ("reference_path", self._log_reference_path), ("local_goal", self._log_local_goal),
            ("local_path", self._log_local_path), ("local_obstacles", self._log_local_obstacles),
            ("rollout", self._log_rollout), ("rollouts", self._log_rollouts),
            ("predictions", self._log_predictions))
        """The parts of the navigator's output logged on change, each with its rows."""
        self._nav_values = attrgetter(*(attr for attr, _ in self._nav_parts))
        self._nav_logged: tuple = (_UNSET,) * len(self._nav_parts)
        """The parts of the last navigator output seen (``_UNSET`` before the first)."""
        self._camera = None
        self._terrain = None
        self._flat_z: float | None = None

    # ------------------------------------------------------------------ observer

    def on_start(self, start: EpisodeStart) -> None:
        rec, scenario, world = self.rec, start.scenario, start.world
        self._terrain = scenario.terrain
        heights = scenario.terrain.heights
        self._flat_z = float(heights.flat[0]) if np.ptp(heights) == 0 else None
        self._mover_names = [m.name for m in scenario.movers]
        self._mover_half_heights = np.array([m.height / 2 for m in scenario.movers])
        rec.set_time(E.STEP, sequence=0)
        rec.set_time(E.SIM_TIME, duration=0.0)
        log_terrain(rec, scenario.terrain)
        log_obstacles(rec, scenario.terrain, scenario.obstacles)
        log_endpoints(rec, scenario.terrain, scenario.start, scenario.goal)
        if start.global_path is not None:
            xy = np.asarray(start.global_path, dtype=np.float64)
            log_path(rec, E.GLOBAL_PATH, self._ground(xy) - [0.0, 0.0, LIFT],
                     label=f"{start.method.global_planner} A*", color="global_path")
            rec.log(E.TOP_GLOBAL_PATH, rr.LineStrips2D([xy], colors=COLORS["global_path"],
                                                       labels=f"{start.method.global_planner} A*"),
                    static=True)
        for path, xy, color in ((E.TOP_START, scenario.start, "start"),
                                (E.TOP_GOAL, scenario.goal, "goal")):
            rec.log(path, rr.Points2D([xy], radii=0.25, colors=COLORS[color],
                                      labels=path.rsplit("/", 1)[1]), static=True)
        self._log_robot_shape(scenario, world)
        self._log_static_styles(scenario)
        if self.config.camera_rate > 0:
            from maapf_mj.viz.camera import CameraRecorder
            self._camera = CameraRecorder(world, rate=self.config.camera_rate,
                                          size=self.config.camera_size)

    def on_tick(self, state: TickState) -> None:
        self._held.append(state)  # frozen data: turned into rows at the next flush
        if self._camera is not None:  # renders the plant's state now, so not deferred
            self._camera.maybe_log(self.rec, state.step, state.t)
        if (len(self._held) >= self.config.max_held
                or time.perf_counter() >= self._flushed + self.config.flush_interval):
            self.flush()

    def on_end(self, summary: EpisodeSummary | None) -> None:
        self.flush()
        if summary is not None:
            rec = self.rec
            rec.set_time(E.STEP, sequence=self._step)
            rec.set_time(E.SIM_TIME, duration=summary.time)
            text = (f"{summary.outcome} after {summary.time:.2f} s: path {summary.path_length:.2f} m, "
                    f"{summary.collisions} collisions, min clearance {summary.min_clearance:.3f} m, "
                    f"{summary.local_plans} local plans")
            rec.log(E.EVENTS, rr.TextLog(f"[summary] {text}", level=rr.TextLogLevel.INFO))
        if self._camera is not None:
            self._camera.close()
        self.rec.flush()

    def flush(self) -> None:
        """Turn the ticks held since the last flush into rows and send every buffered row."""
        with hold_interrupts():  # a stop midway would leave some entities rows short
            self._flushed = time.perf_counter()
            ticks, self._held = self._held, []
            if ticks:
                self._step = ticks[-1].step
                self._send_every_tick(ticks)
                self._log_changes(ticks)
            for buf in self._buffers.values():
                buf.send(self.rec)

    # ------------------------------------------------------------------ static

    def _log_robot_shape(self, scenario: Any, world: Mapping[str, Any]) -> None:
        model = world.get("model")
        geoms = world.get("robot_geoms")
        if model is not None and geoms:
            log_robot_shapes(self.rec, robot_shapes(model, geoms, world.get("robot_body",
                                                                            base_body(model, geoms))))
        else:
            log_point_robot(self.rec, scenario.robot.radius)

    def _log_static_styles(self, scenario: Any) -> None:
        rec, R = self.rec, scenario.sensor.detection_radius
        ring = np.linspace(0, 2 * np.pi, 73)
        circle = np.column_stack([R * np.cos(ring), R * np.sin(ring), np.full_like(ring, LIFT)])
        rec.log(E.DETECTION_RADIUS, rr.LineStrips3D([circle], radii=0.015,
                                                    colors=COLORS["detection"]), static=True)
        rec.log(E.TOP_DETECTION, rr.Ellipses2D.from_fields(half_sizes=[[R, R]],
                                                           colors=COLORS["detection"]), static=True)
        rec.log(E.TOP_ROBOT, rr.Points2D.from_fields(radii=scenario.robot.radius,
                                                     colors=COLORS["robot"]), static=True)
        rec.log(E.ROBOT_TRAIL, rr.LineStrips3D.from_fields(radii=0.03, colors=COLORS["robot"]),
                static=True)
        rec.log(E.TOP_ROBOT_TRAIL, rr.LineStrips2D.from_fields(colors=COLORS["robot"]),
                static=True)
        rec.log(E.DETECTIONS, rr.Points3D.from_fields(radii=0.08, colors=COLORS["detection"]),
                static=True)
        rec.log(E.TOP_DETECTIONS, rr.Points2D.from_fields(radii=0.08, colors=COLORS["detection"]),
                static=True)
        rec.log(E.MODE, rr.SeriesLines(names="navigator mode (0 global, 1 local)"), static=True)
        movers = scenario.movers
        if movers:
            names = [m.name for m in movers]
            rec.log(E.MOVERS, rr.Cylinders3D.from_fields(
                radii=[m.radius for m in movers], lengths=[m.height for m in movers],
                labels=names, colors=COLORS["mover"], fill_mode="solid"), static=True)
            rec.log(E.MOVER_TRAILS, rr.LineStrips3D.from_fields(radii=0.02, colors=COLORS["mover"]),
                    static=True)
            rec.log(E.TOP_MOVERS, rr.Ellipses2D.from_fields(
                half_sizes=[[m.radius, m.radius] for m in movers], labels=names,
                colors=COLORS["mover"]), static=True)
        for m in movers:
            rec.log(E.true_future(m.name), rr.LineStrips3D.from_fields(
                radii=0.025, colors=COLORS["truth"], labels=f"{m.name} (true)"), static=True)
            rec.log(E.true_future(m.name, top=True), rr.LineStrips2D.from_fields(
                colors=COLORS["truth"], labels=f"{m.name} (true)"), static=True)
        styles = {
            E.REFERENCE_PATH: rr.LineStrips3D.from_fields(radii=PATH_RADIUS, colors=COLORS["reference_path"]),
            E.LOCAL_PATH: rr.LineStrips3D.from_fields(radii=PATH_RADIUS, colors=COLORS["local_path"]),
            E.LOCAL_GOAL: rr.Points3D.from_fields(radii=0.15, colors=COLORS["local_goal"]),
            E.LOCAL_OBSTACLES: rr.Cylinders3D.from_fields(colors=(*COLORS["local_map"], 90)),
            E.TOP_LOCAL_MAP: rr.Ellipses2D.from_fields(colors=COLORS["local_map"]),
            E.TOP_LOCAL_PATH: rr.LineStrips2D.from_fields(colors=COLORS["local_path"]),
            E.TOP_LOCAL_GOAL: rr.Points2D.from_fields(radii=0.15, colors=COLORS["local_goal"]),
            E.ROLLOUT: rr.LineStrips3D.from_fields(radii=PATH_RADIUS, colors=COLORS["rollout"]),
            E.TOP_ROLLOUT: rr.LineStrips2D.from_fields(colors=COLORS["rollout"]),
            E.TOP_ROLLOUTS: rr.LineStrips2D.from_fields(colors=COLORS["rollouts"]),
        }
        styles[E.FORCES] = rr.Arrows3D.from_fields(
            colors=[COLORS[k] for k in E.FORCE_KINDS], labels=list(E.FORCE_KINDS), radii=0.03)
        for path, style in styles.items():
            rec.log(path, style, static=True)

    # ------------------------------------------------------------------ per tick

    def _buffer(self, path: str, archetype: type, *, ground: str | None = None,
                offset: float | np.ndarray = 0.0) -> ColumnBuffer:
        """The buffer of ``path``; its component ``ground`` (if any) holds planar points that are
        put on the terrain (plus ``offset`` m, per instance if an array) when the rows are sent."""
        buf = self._buffers.get(path)
        if buf is None:
            lift = None if ground is None else {ground: lambda xy: self._ground(xy, offset)}
            buf = self._buffers[path] = ColumnBuffer(path, archetype, lift)
        return buf

    def _ground(self, xy: np.ndarray, offset: float | np.ndarray = 0.0) -> np.ndarray:
        """Points ``(n, 2)`` → ``(n, 3)`` just above the terrain (``LIFT`` + ``offset`` m); an
        array ``offset`` is per instance and repeats over the rows."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.empty((len(xy), 3))
        out[:, :2] = xy
        out[:, 2] = (self._flat_z if self._flat_z is not None
                     else self._terrain.height_at(xy[:, 0], xy[:, 1])) + LIFT
        if np.ndim(offset):
            out[:, 2] += np.tile(offset, len(xy) // max(len(offset), 1))
        else:
            out[:, 2] += offset
        return out

    def _send_every_tick(self, ticks: list[TickState]) -> None:
        """What every tick logs, as columns: the robot's pose in both views and its trail, the
        scalars, the force arrows, the movers and their trails."""
        rec, n = self.rec, len(ticks)
        steps = np.fromiter([s.step for s in ticks], dtype=np.int64, count=n)
        times = np.fromiter([s.t for s in ticks], dtype=np.float64, count=n)
        xyz = np.array([s.robot_xyz for s in ticks], dtype=np.float64).reshape(-1, 3)
        quat = np.array([s.robot_quat for s in ticks], dtype=np.float64).reshape(-1, 4)[:, [1, 2, 3, 0]]
        send_rows(rec, E.ROBOT, rr.Transform3D, steps, times, None,
                  {"translation": xyz, "quaternion": quat})
        send_rows(rec, E.TOP_ROBOT, rr.Points2D, steps, times, None, {"positions": xyz[:, :2]})
        send_rows(rec, E.TOP_DETECTION, rr.Ellipses2D, steps, times, None, {"centers": xyz[:, :2]})
        send_rows(rec, E.ROBOT_TRAIL, rr.LineStrips3D, steps, times, None,
                  {"strips": self._segments(E.ROBOT_TRAIL, (xyz + [0.0, 0.0, LIFT])[:, None])})
        send_rows(rec, E.TOP_ROBOT_TRAIL, rr.LineStrips2D, steps, times, None,
                  {"strips": self._segments(E.TOP_ROBOT_TRAIL, xyz[:, None, :2])})
        values = np.array(list(map(_SCALARS, ticks)), dtype=np.float64).reshape(n, -1)
        for i, path in enumerate((E.SPEED, E.CLEARANCE, E.CROSS_TRACK, E.PLANNER_TIME)):
            send_rows(rec, path, rr.Scalars, steps, times, None, {"scalars": values[:, i]})
        send_rows(rec, E.MODE, rr.Scalars, steps, times, None, {"scalars": np.fromiter(
            [s.nav.mode == "local" for s in ticks], dtype=np.float64, count=n)})
        self._send_forces([s.nav.forces for s in ticks], steps, times, xyz)
        if not self._mover_names:
            return
        k = len(self._mover_names)
        xy = np.array([s.movers_xy[name] for s in ticks for name in self._mover_names],
                      dtype=np.float64).reshape(n, k, 2)
        lengths = [k] * n
        flat = xy.reshape(-1, 2)
        send_rows(rec, E.MOVERS, rr.Cylinders3D, steps, times, lengths,
                  {"centers": self._ground(flat, self._mover_half_heights - LIFT)})
        segments = self._segments(E.MOVER_TRAILS, xy)
        send_rows(rec, E.MOVER_TRAILS, rr.LineStrips3D, steps, times, lengths,
                  {"strips": self._ground(segments.reshape(-1, 2)).reshape(-1, 2, 3)})
        send_rows(rec, E.TOP_MOVERS, rr.Ellipses2D, steps, times, lengths, {"centers": flat})

    def _send_forces(self, forces: list[Any], steps: np.ndarray, times: np.ndarray,
                     xyz: np.ndarray) -> None:
        """The three force arrows at the robot on every tick that has forces, and an empty row on
        the tick they stop."""
        has = np.fromiter([f is not None for f in forces], dtype=bool, count=len(forces))
        rows = has | np.concatenate([[self._had_forces], has[:-1]])
        self._had_forces = bool(has[-1])
        if not rows.any():
            return
        planar = np.array([_FORCES(f) for f in forces if f is not None],
                          dtype=np.float64).reshape(-1, 2)
        vectors = np.zeros((len(planar), 3))
        vectors[:, :2] = planar * self.config.force_scale
        origins = np.repeat(xyz[has] + [0.0, 0.0, FORCE_HEIGHT], len(E.FORCE_KINDS), axis=0)
        send_rows(self.rec, E.FORCES, rr.Arrows3D, steps[rows], times[rows],
                  np.where(has, len(E.FORCE_KINDS), 0)[rows], {"origins": origins, "vectors": vectors})

    def _log_changes(self, ticks: list[TickState]) -> None:
        """One pass over the held ticks for what is logged on change or once known: the
        navigator's plans and predictions, the detections, the true futures, the events."""
        nav, parts = self._nav, self._nav_logged
        nav_parts = self._nav_values
        for s in ticks:
            if s.nav is not nav:  # a navigator tick: which of its parts are new objects?
                nav = s.nav
                new = nav_parts(nav)
                if any(map(is_not, new, parts)):
                    self._log_navigation(s.step, s.t, new, parts)
                    parts = new
            if s.detections or self._detected is not False:  # (None: the first tick)
                self._log_detections(s)
            if s.scored:
                self._queue_truth(s)
            if self._pending and self._pending[0].known_at <= s.t + 1e-9:
                self._resolve_truth(s.step, s.t)
            if s.events:
                self._log_events(s.step, s.t, s.events)
        self._nav, self._nav_logged = nav, parts

    def _log_navigation(self, step: int, t: float, parts: tuple, before: tuple) -> None:
        """A row for each part of the navigator's output that differs from what was logged
        (the navigator hands the same arrays on while they stay, so most are the same object)."""
        for (_, log), value, last in zip(self._nav_parts, parts, before):
            if value is not last and (last is _UNSET or not _same(last, value)):
                log(step, t, value)

    def _segments(self, path: str, points: np.ndarray) -> np.ndarray:
        """Trail segments ``(T·n, 2, d)`` of the points ``(T, n, d)`` of ``T`` ticks: each from
        where its trail ended (the first tick's: from the point itself) to the point."""
        segments = np.empty((*points.shape[:2], 2, points.shape[2]))
        segments[:, :, 1] = points
        segments[0, :, 0] = self._trail_end.get(path, points[0])
        segments[1:, :, 0] = points[:-1]
        self._trail_end[path] = points[-1]
        return segments.reshape(-1, 2, points.shape[2])

    def _log_detections(self, s: TickState) -> None:
        """The sensor's noisy positions of the movers it saw (the predictors' input), on each scan
        tick that saw any; the next tick without any clears them."""
        names = sorted(s.detections)
        xy = np.array([s.detections[n] for n in names], dtype=np.float64).reshape(-1, 2)
        self._buffer(E.TOP_DETECTIONS, rr.Points2D).add(s.step, s.t, positions=xy, labels=names)
        self._buffer(E.DETECTIONS, rr.Points3D, ground="positions").add(s.step, s.t, positions=xy)
        self._detected = bool(names)

    def _log_reference_path(self, step: int, t: float, path: Any) -> None:
        ref = _xy(path)
        self._buffer(E.REFERENCE_PATH, rr.LineStrips3D, ground="strips").add(
            step, t, strips=[ref] if len(ref) else [])

    def _log_local_goal(self, step: int, t: float, goal: Any) -> None:
        goal = _xy(goal)
        self._buffer(E.LOCAL_GOAL, rr.Points3D, ground="positions").add(step, t, positions=goal)
        self._buffer(E.TOP_LOCAL_GOAL, rr.Points2D).add(step, t, positions=goal)

    def _log_local_path(self, step: int, t: float, path: Any) -> None:
        lpath = _xy(path)
        strips = [lpath] if len(lpath) else []
        self._buffer(E.LOCAL_PATH, rr.LineStrips3D, ground="strips").add(step, t, strips=strips)
        self._buffer(E.TOP_LOCAL_PATH, rr.LineStrips2D).add(step, t, strips=strips)

    def _log_local_obstacles(self, step: int, t: float, obstacles: Any) -> None:
        obs = (np.empty((0, 3)) if obstacles is None
               else np.asarray(obstacles, dtype=np.float64).reshape(-1, 3))
        self._buffer(E.LOCAL_OBSTACLES, rr.Cylinders3D, ground="centers",
                     offset=LOCAL_OBSTACLE_HEIGHT / 2 - LIFT).add(
            step, t, centers=obs[:, :2], radii=obs[:, 2],
            lengths=np.full(len(obs), LOCAL_OBSTACLE_HEIGHT))
        self._buffer(E.TOP_LOCAL_MAP, rr.Ellipses2D).add(
            step, t, centers=obs[:, :2], half_sizes=np.repeat(obs[:, 2:3], 2, axis=1))

    def _log_rollout(self, step: int, t: float, rollout: Any) -> None:
        """The twist controller's plan, in both views."""
        strips = [] if rollout is None else [np.asarray(rollout)[:, :2]]
        self._buffer(E.ROLLOUT, rr.LineStrips3D, ground="strips").add(step, t, strips=strips)
        self._buffer(E.TOP_ROLLOUT, rr.LineStrips2D).add(step, t, strips=strips)

    def _log_rollouts(self, step: int, t: float, rollouts: Any) -> None:
        """What the twist controller weighed, in the local view."""
        strips = [] if rollouts is None else list(np.asarray(rollouts)[..., :2])
        self._buffer(E.TOP_ROLLOUTS, rr.LineStrips2D).add(step, t, strips=strips)

    def _log_predictions(self, step: int, t: float, predictions: Any) -> None:
        preds = {p: {m: np.asarray(xy, dtype=np.float64).reshape(-1, 2) for m, xy in by_mover.items()}
                 for p, by_mover in predictions.items()}
        for predictor in preds.keys() - self._predictors:
            self._predictors.add(predictor)
            color = predictor_color(predictor)
            self.rec.log(E.prediction(predictor), rr.LineStrips3D.from_fields(
                radii=0.025, colors=color), static=True)
            self.rec.log(E.prediction(predictor, top=True), rr.LineStrips2D.from_fields(
                colors=color), static=True)
        for predictor in sorted(self._predictors):
            by_mover = preds.get(predictor, {})
            names = sorted(by_mover)
            strips = [by_mover[n] for n in names]
            self._buffer(E.prediction(predictor), rr.LineStrips3D, ground="strips").add(
                step, t, strips=strips, labels=names)
            self._buffer(E.prediction(predictor, top=True), rr.LineStrips2D).add(
                step, t, strips=strips, labels=names)

    def _queue_truth(self, s: TickState) -> None:
        """The predictions first made at this tick wait, with their true future, until their
        horizon has passed."""
        by_mover: dict[str, list[ScoredPrediction]] = {}
        for sp in s.scored:
            by_mover.setdefault(sp.mover, []).append(sp)
        for mover, scored in sorted(by_mover.items()):
            known_at = max(float(sp.times[-1]) for sp in scored)
            heapq.heappush(self._pending, _Pending(known_at, s.step, s.t, mover, tuple(scored)))

    def _resolve_truth(self, step: int, t: float) -> None:
        """Log the true future of every pending prediction whose horizon has passed, at the
        tick the prediction was made, and each predictor's error (ADE, m) now."""
        errors: dict[str, list[float]] = {}
        while self._pending and self._pending[0].known_at <= t + 1e-9:
            p = heapq.heappop(self._pending)
            truth = max((sp.truth for sp in p.scored), key=len)
            self._buffer(E.true_future(p.mover), rr.LineStrips3D, ground="strips").add(
                p.step, p.t, strips=[truth])
            self._buffer(E.true_future(p.mover, top=True), rr.LineStrips2D).add(
                p.step, p.t, strips=[truth])
            for sp in p.scored:
                errors.setdefault(sp.predictor, []).append(sp.ade)
        for predictor, errs in errors.items():
            self._buffer(E.prediction_error(predictor), rr.Scalars).add(
                step, t, scalars=[float(np.mean(errs))])

    def _log_events(self, step: int, t: float, events: tuple[Event, ...]) -> None:
        for ev in events:
            who = f" {ev.mover}:" if ev.mover else ""
            self._buffer(E.EVENTS, rr.TextLog).add(
                step, t, text=[f"[{ev.kind}]{who} {ev.message}"],
                level=[EVENT_LEVELS.get(ev.kind, rr.TextLogLevel.INFO)])


_UNSET = object()
_SCALARS = attrgetter("speed", "clearance", "cross_track_error", "planner_time")
"""The scalars of a tick, in the order of their entities."""
_FORCES = attrgetter(*E.FORCE_KINDS)


def _xy(a: Any) -> np.ndarray:
    return np.empty((0, 2)) if a is None else np.asarray(a, dtype=np.float64).reshape(-1, 2)


def _same(a: Any, b: Any) -> bool:
    """Equal values: arrays by shape and contents, mappings and tuples item by item (checked
    for identity first: the loop hands the same array on while it does not change)."""
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)
                and a.shape == b.shape and np.array_equal(a, b))
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        if a.keys() != b.keys():
            return False
        for k, x in a.items():
            y = b[k]
            if x is not y and not _same(x, y):
                return False
        return True
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(x is y or _same(x, y) for x, y in zip(a, b))
    return a == b
