"""The point-robot plant — the paper's own setting, without physics.

The robot is a point (with a footprint radius for collisions) that moves at
``robot.cruise_speed`` along the path the :class:`~maapf_mj.local.fusion.Navigator` hands it;
the movers follow their scripted motions on the same clock. Every ``1/sensor.rate`` s the
sensor sees the movers within ``sensor.detection_radius`` of the robot (centre distance),
hidden behind a static cylinder when ``line_of_sight`` is on, with Gaussian noise of
``noise_std`` per coordinate from a seeded generator. Collisions are geometric: the robot is in
contact with an obstacle while ``distance < robot radius + obstacle radius``; every new contact
counts once. The episode runs through contacts (so that every mover it hits is counted) until
the robot is within ``local.goal_tolerance`` of the goal (reached), the navigator gives up
(stuck) or ``sim.duration`` runs out (timeout); its outcome is ``collided`` if any contact
happened, else how it ended (``extra["end"]`` keeps that in both cases).

The same scenario, method, predictor and seed give the identical summary (apart from
``wall_time`` and ``real_time_factor``).
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from maapf_mj.episode import EpisodeObserver, EpisodeSummary, Event, PredictorError, TickState
from maapf_mj.gridmap import cylinder_array
from maapf_mj.local.fusion import PREDICTOR_NAMES, Navigator, NavOutput
from maapf_mj.scenario import Scenario


def project_on_path(path: np.ndarray, p: np.ndarray) -> tuple[int, float, float]:
    """Closest point of polyline ``path`` (K, 2) to ``p``: (segment index, fraction, distance)."""
    if len(path) == 1:
        return 0, 0.0, float(np.hypot(*(path[0] - p)))
    a, b = path[:-1], path[1:]
    ab = b - a
    len2 = np.sum(ab * ab, axis=1)
    frac = np.clip(np.sum((p - a) * ab, axis=1) / np.where(len2 > 0, len2, 1.0), 0.0, 1.0)
    dist = np.hypot(*(a + frac[:, None] * ab - p).T)
    i = int(np.argmin(dist))
    return i, float(frac[i]), float(dist[i])


def advance_along(path: np.ndarray, p: np.ndarray, distance: float) -> np.ndarray:
    """Move ``p`` by at most ``distance`` (m) towards the point ``distance`` ahead of its
    projection on ``path`` — exactly along the path when ``p`` is on it, converging when not."""
    target = path[0]
    if len(path) > 1:
        i, frac, _ = project_on_path(path, p)
        rest = np.vstack([path[i] + frac * (path[i + 1] - path[i]), path[i + 1:]])
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rest, axis=0).T))])
        s = min(distance, arc[-1])
        target = np.array([np.interp(s, arc, rest[:, 0]), np.interp(s, arc, rest[:, 1])])
    step = target - p
    n = float(np.hypot(*step))
    return p.copy() if n == 0 else p + step * min(1.0, distance / n)


def visible(robot: np.ndarray, target: np.ndarray, statics: np.ndarray) -> bool:
    """Whether the segment robot → target misses every static cylinder (K, 3)."""
    if not len(statics):
        return True
    d = target - robot
    len2 = float(d @ d)
    c = statics[:, :2]
    frac = np.clip(((c - robot) @ d) / len2, 0.0, 1.0) if len2 > 0 else np.zeros(len(c))
    dist = np.hypot(*(robot + frac[:, None] * d - c).T)
    return bool(np.all(dist >= statics[:, 2]))


class _PredictionScore:
    """Running ADE/FDE of one predictor against the movers' true futures."""

    def __init__(self) -> None:
        self.ade = self.fde = 0.0
        self.n = 0
        self.seen: dict[str, float] = {}

    def add(self, mover, times: np.ndarray, positions: np.ndarray) -> None:
        if self.seen.get(mover.name) == times[0]:
            return
        self.seen[mover.name] = float(times[0])
        err = np.hypot(*(positions - mover.position(times)).T)
        self.ade += float(err.mean())
        self.fde += float(err[-1])
        self.n += 1

    def result(self) -> PredictorError:
        if not self.n:
            return PredictorError(math.nan, math.nan, 0)
        return PredictorError(self.ade / self.n, self.fde / self.n, self.n)


class PredictionScores:
    """Every predictor's online ADE/FDE over an episode: each new prediction the navigator makes
    (:attr:`NavOutput.predictions`) is compared with the mover's true positions at its times.
    Shared by the point and the MuJoCo runners."""

    def __init__(self, movers) -> None:
        self._movers = {m.name: m for m in movers}
        self._scores = {name: _PredictionScore() for name in PREDICTOR_NAMES}

    def add(self, out: NavOutput) -> None:
        for name, per_mover in out.predictions.items():
            for mover, positions in per_mover.items():
                self._scores[name].add(self._movers[mover], out.prediction_times[name][mover], positions)

    def result(self) -> dict[str, PredictorError]:
        return {name: score.result() for name, score in self._scores.items()}


def episode_summary(scenario: Scenario, nav: Navigator, scores: PredictionScores, *, robot: str,
                    seed: int, end: str, t: float, travelled: float, collided_with: list[str],
                    first_collision: float | None, min_clearance: float,
                    final_xy: np.ndarray, wall: float, events: list[Event],
                    **extra) -> EpisodeSummary:
    """The :class:`EpisodeSummary` of a finished episode, the same for every plant: the outcome
    is ``collided`` whenever anything was touched (``extra["end"]`` keeps how it ended)."""
    return EpisodeSummary(
        scenario=scenario.name, robot=robot, method=nav.method.name, predictor=nav.predictor,
        seed=seed, outcome="collided" if collided_with else end, time=round(t, 9),
        path_length=travelled, collisions=len(collided_with), min_clearance=min_clearance,
        local_plans=nav.local_plans, final_xy=(float(final_xy[0]), float(final_xy[1])),
        predictor_errors=scores.result(),
        wall_time=wall, real_time_factor=t / wall if wall > 0 else 0.0,
        extra={"end": end, "collided_with": collided_with, "first_collision_t": first_collision,
               **extra},
        events=tuple(events))


def run_point_episode(scenario: Scenario, *, method: str = "maapf", predictor: str | None = None,
                      seed: int | None = None,
                      observer: EpisodeObserver | None = None) -> EpisodeSummary:
    """Run one episode of ``scenario`` with the point robot.

    ``predictor`` defaults to the scenario's ``[prediction] predictor``, ``seed`` to its
    ``[sim] seed`` (it seeds the sensor noise and the particle filter).
    """
    seed = scenario.sim.seed if seed is None else int(seed)
    nav = Navigator.from_scenario(scenario, method=method, predictor=predictor, seed=seed)
    robot_cfg, sensor, sim = scenario.robot, scenario.sensor, scenario.sim
    rng = np.random.default_rng(seed)
    dt = 1.0 / sim.control_rate
    scan_every = max(1, round(sim.control_rate / sensor.rate))
    statics = cylinder_array(scenario.obstacles)
    rr = robot_cfg.radius
    names = [f"static{i}" for i in range(len(statics))] + [m.name for m in scenario.movers]
    radii = np.concatenate([statics[:, 2], [m.radius for m in scenario.movers]])
    scores = PredictionScores(scenario.movers)
    radius = {m.name: m.radius for m in scenario.movers}

    robot = np.asarray(scenario.start, dtype=np.float64)
    goal = np.asarray(scenario.goal, dtype=np.float64)
    yaw, travelled, min_clear = 0.0, 0.0, math.inf
    contacts: set[str] = set()
    collided_with: list[str] = []
    first_collision = None
    events: list[Event] = []
    end, t, step = "timeout", 0.0, 0
    n_steps = int(math.ceil(sim.duration / dt))
    wall0 = _time.perf_counter()
    summary = None
    if observer is not None:
        observer.on_start(scenario, {"robot": "point"})
    try:
        for step in range(n_steps + 1):
            t = step * dt
            movers_xy = {m.name: m.position(t) for m in scenario.movers}
            detections: dict[str, np.ndarray] = {}
            if step % scan_every == 0:
                for m in scenario.movers:
                    xy = movers_xy[m.name]
                    if (np.hypot(*(xy - robot)) <= sensor.detection_radius
                            and (not sensor.line_of_sight or visible(robot, xy, statics))):
                        detections[m.name] = xy + rng.normal(0.0, sensor.noise_std, 2)
            tick0 = _time.perf_counter()
            out = nav.update(t, robot, {n: (xy, radius[n]) for n, xy in detections.items()})
            planner_time = _time.perf_counter() - tick0
            tick_events = list(out.events)
            scores.add(out)

            centres = np.vstack([statics[:, :2], *(movers_xy[m.name][None] for m in scenario.movers)])
            gaps = np.hypot(*(centres - robot).T) - radii - rr
            clear = float(gaps.min()) if len(gaps) else math.inf
            min_clear = min(min_clear, clear)
            now = {names[i] for i in np.flatnonzero(gaps < 0)}
            for name in sorted(now - contacts):
                collided_with.append(name)
                first_collision = t if first_collision is None else first_collision
                tick_events.append(Event(t, "collision", f"collision with {name} at "
                                         f"({robot[0]:.2f}, {robot[1]:.2f})", name))
            contacts = now

            rho = float(np.hypot(*(goal - robot)))
            if rho <= scenario.local.goal_tolerance:
                end = "reached"
            elif out.stuck:
                end = "stuck"
            elif step == n_steps:
                end = "timeout"
                tick_events.append(Event(t, "timeout", f"timeout after {sim.duration:g} s"))
            if end == "reached":
                tick_events.append(Event(t, "reached", f"reached the goal after {t:.2f} s"))
            events += tick_events
            done = end in ("reached", "stuck") or step == n_steps

            new = robot if done else advance_along(out.reference_path, robot,
                                                   robot_cfg.cruise_speed * dt)
            moved = new - robot
            speed = float(np.hypot(*moved)) / dt
            if speed > 0:
                yaw = math.atan2(moved[1], moved[0])
            if observer is not None:
                observer.on_tick(_tick_state(step, t, robot, yaw, speed, scenario, movers_xy,
                                             detections, out, clear, planner_time, tick_events))
            if done:
                break
            travelled += float(np.hypot(*moved))
            robot = new
        wall = _time.perf_counter() - wall0
        summary = episode_summary(
            scenario, nav, scores, robot="point", seed=seed, end=end, t=t, travelled=travelled,
            collided_with=collided_with, first_collision=first_collision, min_clearance=min_clear,
            final_xy=robot, wall=wall, events=events, cruise_speed=robot_cfg.cruise_speed)
        return summary
    finally:
        if observer is not None:
            observer.on_end(summary)


def _tick_state(step, t, robot, yaw, speed, scenario, movers_xy, detections, out: NavOutput,
                clear, planner_time, events) -> TickState:
    z = float(scenario.terrain.height_at(robot[0], robot[1]))
    ref = out.reference_path
    cte = project_on_path(ref, robot)[2] if len(ref) else 0.0
    return TickState(
        step=step, t=t, robot_xyz=np.array([robot[0], robot[1], z]), robot_yaw=yaw,
        robot_quat=np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]), speed=speed,
        movers_xy=dict(movers_xy), detections=dict(detections), mode=out.mode,
        reference_path=ref, local_goal=out.local_goal, local_path=out.local_path,
        local_obstacles=out.local_obstacles, forces=out.forces, predictions=out.predictions,
        clearance=clear, cross_track_error=cte, planner_time=planner_time, events=tuple(events))
