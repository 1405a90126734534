"""One episode, on any plant: :func:`run_episode` — the tick loop, the bookkeeping (prediction
scores, clearance, collisions, distance travelled) and the outcome rules, in one place.

Every control tick ``k`` (at ``t = k · dt``, the plant's :class:`~maapf_mj.plant.Clock`):

1. the movers are put at their scripted positions, the robot's pose is read and the planar
   distance since the last tick is added to the path length;
2. on scan ticks (``k % scan_every == 0``) the plant's sensor looks; on navigator ticks
   (``k % nav_every == 0``) the navigator is updated with what it saw and each new prediction
   is scored against the mover's true future (online ADE/FDE per predictor);
3. clearance is geometric: the planar gap between the robot's footprint disc and the nearest
   obstacle or mover; when it is below :data:`CONTACT_CHECK_GAP` the plant's contacts are read,
   and a contact is a new collision unless the same obstacle was touched within the plant's
   ``contact_gap`` s (contacts chatter);
4. the navigator's command becomes the plant's control (its cross-track error is logged);
5. the outcome rules (:func:`ending`): the robot within ``local.goal_tolerance`` of the goal
   is ``reached``; the base tilted past :data:`FLIP_TILT` ``flipped``; the navigator gave up
   ``stuck``; a simulator warning (checked on scan ticks) ``error``; the last tick ``timeout``;
6. the observer sees the tick; unless the episode ended the control is applied and the plant
   steps to the next tick.

The episode runs through contacts so that every obstacle the robot touches is counted; its
outcome is ``collided`` if any collision happened, else how it ended (``end``). The same
scenario, plant, method, predictor and seed give the identical summary (apart from
``wall_time`` and ``real_time_factor``).
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from typing import Any

import numba
import numpy as np

from maapf_mj.episode import (EpisodeObserver, EpisodeStart, EpisodeSummary, Event, PredictorError,
                              ScoredPrediction, TickState)
from maapf_mj.faults import ContactFault, classify_contact
from maapf_mj.gridmap import cylinder_array
from maapf_mj.local.navigator import Navigator, NavOutput
from maapf_mj.local.route import plan_global_path
from maapf_mj.methods import method_spec
from maapf_mj.motion import Mover, positions_at
from maapf_mj.plant import Command, Plant, Pose, make_plant
from maapf_mj.prediction.config import PREDICTOR_NAMES
from maapf_mj.scenario import Scenario

FLIP_TILT = math.radians(60.0)
"""The episode ends ``flipped`` when the base's up axis tilts more than this from vertical."""
_UP_Z_MIN = math.cos(FLIP_TILT)
"""The up axis's z below which the base has tilted past :data:`FLIP_TILT`."""
CONTACT_CHECK_GAP = 0.05
"""m: contacts are read only when the geometric clearance is below this (the robot's geoms
stay inside its footprint disc, so only a near obstacle can touch)."""


@numba.njit(cache=True, nogil=True)
def _moved_and_gap(static_xy, static_r, movers_xy, mover_r, x, y, px, py):  # pragma: no cover
    """The tick's geometry in one call: the planar distance (m) from (px, py) to (x, y)
    (``np.hypot`` of the differences: the C ``hypot``, as ``apf.distance``) and the smallest
    distance (m) from (x, y) to the surface of the static cylinders (K, 2) + radii and of the
    movers (M, 2) + radii (inf if none)."""
    moved = math.hypot(x - px, y - py)
    best = np.inf
    for i in range(static_r.shape[0]):
        best = min(best, math.hypot(static_xy[i, 0] - x, static_xy[i, 1] - y) - static_r[i])
    for i in range(mover_r.shape[0]):
        best = min(best, math.hypot(movers_xy[i, 0] - x, movers_xy[i, 1] - y) - mover_r[i])
    return moved, best


class ContactDebouncer:
    """Counts touches, not contact frames: a pair that was in contact counts again only after it
    has been apart for ``gap`` seconds."""

    def __init__(self, gap: float = 0.2) -> None:
        self.gap = gap
        self._last_seen: dict[str, float] = {}

    def update(self, t: float, touching: set[str]) -> list[str]:
        """Keys newly touching at time ``t`` (s)."""
        new = [k for k in sorted(touching)
               if k not in self._last_seen or t - self._last_seen[k] > self.gap]
        for k in touching:
            self._last_seen[k] = t
        return new


class PredictionScores:
    """Every predictor's online ADE/FDE over an episode: each new prediction the navigator makes
    (:attr:`NavOutput.predictions`) is compared with the mover's true positions at its times."""

    def __init__(self, movers: list[Mover]) -> None:
        self._movers = {m.name: m for m in movers}
        self._sums = {name: [0.0, 0.0, 0] for name in PREDICTOR_NAMES}
        self._seen: dict[tuple[str, str], float] = {}
        self._last: Any = None
        """The last ``NavOutput.predictions`` scored (the navigator hands the same on until
        one changes)."""

    def add(self, out: NavOutput) -> tuple[ScoredPrediction, ...]:
        """Score the predictions of ``out`` not scored yet; returns them."""
        if out.predictions is self._last:
            return ()
        self._last = out.predictions
        new = []
        for name, per_mover in out.predictions.items():
            for mover, positions in per_mover.items():
                times = out.prediction_times[name][mover]
                if self._seen.get((name, mover)) == times[0]:
                    continue
                self._seen[(name, mover)] = float(times[0])
                truth = self._movers[mover].position(times)
                err = np.hypot(*(positions - truth).T)
                ade, fde = float(err.mean()), float(err[-1])
                s = self._sums[name]
                s[0] += ade
                s[1] += fde
                s[2] += 1
                new.append(ScoredPrediction(name, mover, times, positions, truth, ade, fde))
        return tuple(new)

    def result(self) -> dict[str, PredictorError]:
        return {name: PredictorError(a / n, f / n, n) if n else PredictorError(math.nan, math.nan, 0)
                for name, (a, f, n) in self._sums.items()}


def ending(scenario: Scenario, plant: Plant, t: float, xy, pose: Pose, stuck: bool,
           *, check_warnings: bool, last: bool, events: list[Event]) -> str:
    """How the episode stands after this tick (``timeout`` while it goes on); appends the
    ending's event (``xy``: the robot's planar position, m). The outcome rules, in order of
    precedence."""
    if math.dist(scenario.goal, xy) <= scenario.local.goal_tolerance:
        events.append(Event(t, "reached", f"reached the goal after {t:.2f} s"))
        return "reached"
    if pose.up_z < _UP_Z_MIN:
        tilt = math.degrees(math.acos(max(-1.0, pose.up_z)))
        events.append(Event(t, "flipped", f"flipped at ({xy[0]:.2f}, {xy[1]:.2f}): tilt {tilt:.0f}°"))
        return "flipped"
    if stuck:
        return "stuck"  # the navigator has logged why
    if check_warnings and (warnings := plant.warnings()):
        events.append(Event(t, "error", "MuJoCo warning: " + ", ".join(
            f"{k} ×{v}" for k, v in warnings.items())))
        return "error"
    if last:
        events.append(Event(t, "timeout", f"timeout after {scenario.sim.duration:g} s"))
    return "timeout"


def _initial_yaw(path: np.ndarray | None, start: np.ndarray, goal: np.ndarray) -> float:
    """Facing the first node of the path that is not the start (or the goal)."""
    ahead = path[1:] if path is not None else goal[None]
    ahead = ahead[np.hypot(*(ahead - start).T) > 1e-9]
    aim = (ahead[0] if len(ahead) else goal) - start
    return math.atan2(aim[1], aim[0]) if np.any(aim) else 0.0


def _fault(name: str, robot_xy, robot_velocity, statics: np.ndarray, movers: list[str],
           track: np.ndarray, step: int, dt: float) -> ContactFault:
    """The :class:`~maapf_mj.faults.ContactFault` of a contact with ``name`` (``static{i}`` or a
    mover) beginning at tick ``step``: the robot's velocity ``robot_velocity`` going into the
    last tick, a mover's over that tick from its track."""
    if name in movers:
        j = movers.index(name)
        prev = track[max(step - 1, 0), j]
        return classify_contact(robot_xy, robot_velocity, track[step, j], (track[step, j] - prev) / dt)
    return classify_contact(robot_xy, robot_velocity, statics[int(name.removeprefix("static")), :2])


def run_episode(scenario: Scenario, *, plant: str = "point", method: str = "maapf",
                predictor: str | None = None, seed: int | None = None,
                observer: EpisodeObserver | None = None, plant_config: Any = None) -> EpisodeSummary:
    """Run one episode of ``scenario`` on ``plant`` (a name of :data:`~maapf_mj.plant.PLANTS`)
    with navigation ``method`` (a name of :data:`~maapf_mj.methods.METHODS`).

    ``predictor`` defaults to the scenario's ``[prediction] predictor``, ``seed`` to its
    ``[sim] seed`` (it seeds the sensor noise and the particle filter). ``plant_config`` is
    the plant's own settings (e.g. :class:`~maapf_mj.mujoco_sim.plant.MujocoRunConfig`).
    ``observer`` sees the start, every tick and the end (also when the episode is interrupted
    or fails: then ``on_end(None)``).
    """
    seed = scenario.sim.seed if seed is None else int(seed)
    spec = method_spec(method)
    p = make_plant(plant, scenario, seed=seed, config=plant_config)
    scenario = p.scenario
    path = None if spec.reactive else plan_global_path(
        scenario.grid_map, scenario.start, scenario.goal, scenario.planner, spec.global_planner)
    nav = Navigator(scenario.grid_map, path, scenario.goal, method=spec,
                    params=dataclasses.replace(scenario.nav_params(), holonomic=p.holonomic),
                    predictor=predictor, seed=seed)
    clock = p.clock
    dt, n_ticks, scan_every, nav_every = clock.dt, clock.n_ticks, clock.scan_every, clock.nav_every
    movers = scenario.movers
    track = positions_at(movers, dt * np.arange(n_ticks + 1))
    start = np.asarray(scenario.start, dtype=np.float64)
    p.reset(_initial_yaw(path, start, np.asarray(scenario.goal, dtype=np.float64)), track)

    statics = cylinder_array(scenario.obstacles)
    static_xy, static_r = np.ascontiguousarray(statics[:, :2]), np.ascontiguousarray(statics[:, 2])
    mover_r = np.array([m.radius for m in movers], dtype=np.float64)
    names = [m.name for m in movers]
    rr = scenario.robot.radius
    scores = PredictionScores(movers)
    debounce = ContactDebouncer(p.contact_gap)

    events: list[Event] = []
    collided_with: list[str] = []
    faults: list[dict] = []
    first_collision = None
    travelled, min_clear, end, t, xy = 0.0, math.inf, "timeout", 0.0, start
    out: NavOutput | None = None
    summary = None
    wall0 = _time.perf_counter()
    if observer is not None:
        observer.on_start(EpisodeStart(scenario=scenario, plant=p.name, method=spec,
                                       predictor=nav.predictor, seed=seed, global_path=path,
                                       world=p.handles()))
    try:
        px, py = p.pose().xyz[:2].tolist()
        # the robot's velocity into the coming tick, as its control is applied: a contact that
        # begins during the tick is judged by it (the MuJoCo robot's velocity at the tick's end
        # already holds the push of an obstacle that walked into it)
        entering = np.zeros(2)
        for step in range(n_ticks + 1):
            t = step * dt
            p.show_movers(step)
            movers_xy = track[step]
            pose = p.pose()
            xy = pose.xyz[:2]
            x, y = xy.tolist()
            moved, gap = _moved_and_gap(static_xy, static_r, movers_xy, mover_r, x, y, px, py)
            travelled += moved
            px, py = x, y
            scan = step % scan_every == 0
            detections = p.scan(step) if scan and movers else {}
            planner_time, tick_events, scored = 0.0, [], ()
            if step % nav_every == 0:
                tick0 = _time.perf_counter()
                out = nav.update(t, xy, detections, yaw=pose.yaw)
                planner_time = _time.perf_counter() - tick0
                tick_events = list(out.events)
                scored = scores.add(out)

            clear = gap - rr
            min_clear = min(min_clear, clear)
            touching = p.contacts(step) if clear < CONTACT_CHECK_GAP else ()
            for name in debounce.update(t, touching) if touching else ():
                faults.append(_fault(name, xy, entering, statics, names, track, step,
                                     dt).as_dict())
                collided_with.append(name)
                first_collision = t if first_collision is None else first_collision
                tick_events.append(Event(t, "collision", f"collision with {name} at "
                                         f"({xy[0]:.2f}, {xy[1]:.2f})", name))

            control = p.control(Command(out.reference_path, out.twist), pose)
            end = ending(scenario, p, t, (x, y), pose, out.stuck, check_warnings=scan,
                         last=step == n_ticks, events=tick_events)
            events += tick_events
            done = end != "timeout" or step == n_ticks
            if not done:
                p.apply(control)
                entering = p.velocity()
            if observer is not None:
                now = p.pose()  # after the control: the point robot turns to face its step
                observer.on_tick(TickState(
                    step=step, t=t, robot_xyz=now.xyz, robot_yaw=now.yaw, robot_quat=now.quat,
                    speed=p.speed(), movers_xy=dict(zip(names, movers_xy)),
                    detections={n: o[0] for n, o in detections.items()}, nav=out,
                    clearance=clear, cross_track_error=control.cross_track_error,
                    planner_time=planner_time, events=tuple(tick_events), scored=scored))
            if done:
                break
            p.step()
        wall = _time.perf_counter() - wall0
        summary = EpisodeSummary(
            scenario=scenario.name, robot=p.name, method=spec.name, predictor=nav.predictor,
            seed=seed, outcome="collided" if collided_with else end, end=end, time=round(t, 9),
            path_length=travelled, collisions=len(collided_with),
            collided_with=tuple(collided_with), first_collision_t=first_collision,
            collision_faults=tuple(faults),
            min_clearance=min_clear, local_plans=nav.local_plans,
            final_xy=(float(xy[0]), float(xy[1])), predictor_errors=scores.result(),
            wall_time=wall, real_time_factor=t / wall if wall > 0 else 0.0,
            events=tuple(events), **p.summary_fields())
        return summary
    finally:
        if observer is not None:
            observer.on_end(summary)
