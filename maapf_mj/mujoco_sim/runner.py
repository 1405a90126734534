"""One MAAPF episode on the MuJoCo robot: :func:`run_mujoco_episode`.

Clocks (all in simulated time): physics every ``sim.timestep``; every control tick
(``1/sim.control_rate``, a whole number of physics steps) the movers' mocap bodies are put at
their scripted positions and the pure-pursuit tracker (:mod:`maapf_mj.control`) turns the
current reference path into wheel-speed targets; every sensor scan (``1/sensor.rate``, a whole
number of control ticks) the sensor looks and the :class:`~maapf_mj.local.fusion.Navigator` is
updated with what it saw. So the planner runs at the sensor's rate and the tracker at the
control rate (the point plant updates the navigator every tick; here that would cost more than
the physics). The navigator runs every predictor on the same observations; each one's online
ADE/FDE against the movers' true futures goes into the summary (the point plant's bookkeeping).

The episode runs through contacts so that every obstacle the robot touches is counted (contacts
between robot geoms and obstacle or mover geoms, debounced) and ends when the robot is within
``local.goal_tolerance`` of the goal (reached), the navigator gives up (stuck), the base tilts
past ``FLIP_TILT`` (flipped), MuJoCo raises a warning (error: the physics went unstable; checked
at every scan, kept in ``extra["mujoco_warnings"]``) or ``sim.duration`` runs out (timeout). As
in the point plant the outcome is ``collided`` if any collision happened, else how it ended
(``extra["end"]``). Clearance is geometric: the planar gap between the robot's footprint disc
and the nearest obstacle or mover; a scenario's ``[robot] radius`` smaller than the model's
footprint (0.22 m) is raised to it for this plant (``extra["robot_radius"]``). The same
scenario, method, predictor and seed give the identical summary (apart from ``wall_time`` and
``real_time_factor``).
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from dataclasses import dataclass

import numba
import numpy as np

from maapf_mj.control import DiffDrive, PathTracker, TrackerParams
from maapf_mj.episode import EpisodeObserver, EpisodeSummary, Event, TickState
from maapf_mj.gridmap import cylinder_array
from maapf_mj.local.fusion import Navigator
from maapf_mj.mujoco_sim.scene import ROBOT_PREFIX, SceneConfig
from maapf_mj.mujoco_sim.sensing import make_sensor
from maapf_mj.mujoco_sim.world import ContactDebouncer, World
from maapf_mj.pointsim import PredictionScores, episode_summary
from maapf_mj.scenario import Scenario

FLIP_TILT = math.radians(60.0)
"""The episode ends ``flipped`` when the base's up axis tilts more than this from vertical."""
CONTACT_CHECK_GAP = 0.05
"""m: contacts are read only when the geometric clearance is below this."""


@numba.njit(cache=True, nogil=True)
def _gap(centres, radii, x, y):  # pragma: no cover - compiled
    """Smallest distance (m) from (x, y) to the surface of cylinders (K, 2) + radii; inf if none."""
    best = np.inf
    for i in range(radii.shape[0]):
        best = min(best, math.hypot(centres[i, 0] - x, centres[i, 1] - y) - radii[i])
    return best


@dataclass(frozen=True, kw_only=True)
class MujocoRunConfig:
    """Settings of the MuJoCo plant that the scenario does not carry."""

    scene: SceneConfig = SceneConfig()
    tracker: TrackerParams | None = None
    """Default: cruise speed and yaw-rate limit from ``[robot]``, stop at ``local.goal_tolerance / 2``."""
    contact_gap: float = 0.2
    """s without contact before touching the same obstacle counts as a new collision."""


def drive_from_model(world: World) -> DiffDrive:
    """The robot's wheel radius, track width and wheel-speed limit, read from its model."""
    m = world.model
    wheels = [m.geom(f"{ROBOT_PREFIX}{side}_wheel") for side in ("left", "right")]
    radius = float(m.geom_size[wheels[0].id][0])
    track = float(abs(m.body_pos[m.geom_bodyid[wheels[0].id]][1]
                      - m.body_pos[m.geom_bodyid[wheels[1].id]][1]))
    limit = float(np.min(np.abs(m.actuator_ctrlrange[world.wheel_actuators])))
    return DiffDrive(wheel_radius=radius, track_width=track, max_wheel_speed=limit)


def _tracker_for(scenario: Scenario) -> TrackerParams:
    r = scenario.robot
    return TrackerParams(cruise_speed=r.cruise_speed, max_yaw_rate=r.max_yaw_rate,
                         goal_tolerance=0.5 * scenario.local.goal_tolerance)


def _substeps(scenario: Scenario) -> tuple[int, int]:
    """(physics steps per control tick, control ticks per sensor scan); the scenario checked
    that both are ≥ 1 (:class:`~maapf_mj.scenario.SimConfig`, ``_validate``)."""
    sim, sensor = scenario.sim, scenario.sensor
    return (round(1.0 / (sim.control_rate * sim.timestep)),
            max(1, round(sim.control_rate / sensor.rate)))


def _ending(scenario: Scenario, world: World, t: float, xy: np.ndarray, pose, stuck: bool, *,
            check_warnings: bool, last: bool, events: list[Event]) -> str:
    """How the episode stands after this tick (``timeout`` while it goes on); appends the
    ending's event."""
    if math.dist(scenario.goal, xy) <= scenario.local.goal_tolerance:
        events.append(Event(t, "reached", f"reached the goal after {t:.2f} s"))
        return "reached"
    if pose.up_z < math.cos(FLIP_TILT):
        tilt = math.degrees(math.acos(max(-1.0, pose.up_z)))
        events.append(Event(t, "flipped", f"flipped at ({xy[0]:.2f}, {xy[1]:.2f}): tilt {tilt:.0f}°"))
        return "flipped"
    if stuck:
        return "stuck"  # the navigator has logged why
    if check_warnings and (warnings := world.warnings()):
        events.append(Event(t, "error", "MuJoCo warning: " + ", ".join(
            f"{k} ×{v}" for k, v in warnings.items())))
        return "error"
    if last:
        events.append(Event(t, "timeout", f"timeout after {scenario.sim.duration:g} s"))
    return "timeout"


def run_mujoco_episode(scenario: Scenario, *, method: str = "maapf", predictor: str | None = None,
                       seed: int | None = None, observer: EpisodeObserver | None = None,
                       config: MujocoRunConfig = MujocoRunConfig()) -> EpisodeSummary:
    """Run one episode of ``scenario`` with the MuJoCo differential-drive robot.

    ``predictor`` defaults to the scenario's ``[prediction] predictor``, ``seed`` to its
    ``[sim] seed`` (it seeds the sensor noise and the particle filter).
    """
    seed = scenario.sim.seed if seed is None else int(seed)
    per_control, scan_every = _substeps(scenario)
    world = World(scenario, config.scene)
    if scenario.robot.radius < world.footprint_radius:
        # The physical robot is as wide as its model: plan and count clearance with that.
        scenario = scenario.with_overrides(robot=dataclasses.replace(
            scenario.robot, radius=world.footprint_radius))
    nav = Navigator.from_scenario(scenario, method=method, predictor=predictor, seed=seed)
    drive = drive_from_model(world)
    tracker = PathTracker(config.tracker or _tracker_for(scenario))
    sensor = make_sensor(world, scenario.sensor, seed=seed)
    debounce = ContactDebouncer(config.contact_gap)

    goal = np.asarray(scenario.goal, dtype=np.float64)
    start = np.asarray(scenario.start, dtype=np.float64)
    ahead = nav.path[1:] if nav.path is not None else goal[None]
    ahead = ahead[np.hypot(*(ahead - start).T) > 1e-9]
    aim = (ahead[0] if len(ahead) else goal) - start
    world.reset(math.atan2(aim[1], aim[0]) if np.any(aim) else 0.0)

    statics = cylinder_array(scenario.obstacles)
    movers = scenario.movers
    movers_by_name = {m.name: m for m in movers}
    static_xy, static_r = np.ascontiguousarray(statics[:, :2]), np.ascontiguousarray(statics[:, 2])
    mover_radii = np.array([m.radius for m in movers], dtype=np.float64)
    rr = scenario.robot.radius
    scores = PredictionScores(movers)
    dt = per_control * scenario.sim.timestep
    n_ticks = int(math.ceil(scenario.sim.duration / dt))
    track = world.mover_track(dt * np.arange(n_ticks + 1))

    events: list[Event] = []
    collided_with: list[str] = []
    first_collision = None
    travelled, min_clear, end, t, step = 0.0, math.inf, "timeout", 0.0, 0
    summary = None
    wall0 = _time.perf_counter()
    if observer is not None:
        observer.on_start(scenario, {"robot": "mujoco", "model": world.model, "data": world.data,
                                     "robot_geoms": world.robot_geoms.tolist(),
                                     "robot_body": world.base_id,
                                     "camera": world.model.camera("chase").id})
    try:
        prev_xy = world.pose().xyz[:2]
        for step in range(n_ticks + 1):
            t = step * dt
            world.place_movers(track[step])
            movers_xy_arr = track[step, :, :2]
            pose = world.pose()
            xy = pose.xyz[:2]
            travelled += float(np.hypot(*(xy - prev_xy)))
            prev_xy = xy
            detections, planner_time, tick_events = {}, 0.0, []
            if step % scan_every == 0:
                if movers:
                    detections = sensor.scan(track[step])
                tick0 = _time.perf_counter()
                out = nav.update(t, xy, detections)
                planner_time = _time.perf_counter() - tick0
                tick_events = list(out.events)
                scores.add(out)

            clear = min(_gap(static_xy, static_r, xy[0], xy[1]),
                        _gap(movers_xy_arr, mover_radii, xy[0], xy[1])) - rr
            min_clear = min(min_clear, clear)
            # Robot geoms stay inside the footprint disc, so only a near obstacle can touch.
            touching = world.obstacle_contacts() if clear < CONTACT_CHECK_GAP else set()
            for name in debounce.update(t, touching):
                collided_with.append(name)
                first_collision = t if first_collision is None else first_collision
                tick_events.append(Event(t, "collision", f"collision with {name} at "
                                         f"({xy[0]:.2f}, {xy[1]:.2f})",
                                         name if name in movers_by_name else None))

            ref = out.reference_path
            cmd = tracker.command(ref, xy, pose.yaw, pitch=pose.pitch,
                                  stop_at_end=math.dist(ref[-1], scenario.goal) < 1e-9)
            end = _ending(scenario, world, t, xy, pose, out.stuck,
                          check_warnings=step % scan_every == 0, last=step == n_ticks,
                          events=tick_events)
            events += tick_events
            if observer is not None:
                observer.on_tick(TickState(
                    step=step, t=t, robot_xyz=pose.xyz, robot_yaw=pose.yaw, robot_quat=pose.quat,
                    speed=world.planar_speed(),
                    movers_xy={m.name: movers_xy_arr[i] for i, m in enumerate(movers)},
                    detections={n: o[0] for n, o in detections.items()}, mode=out.mode,
                    reference_path=ref, local_goal=out.local_goal, local_path=out.local_path,
                    local_obstacles=out.local_obstacles, forces=out.forces,
                    predictions=out.predictions, clearance=clear,
                    cross_track_error=cmd.cross_track_error, planner_time=planner_time,
                    events=tuple(tick_events)))
            if end != "timeout" or step == n_ticks:
                break
            world.set_wheels(drive.wheel_speeds(cmd.v, cmd.omega))
            world.step(per_control)
        wall = _time.perf_counter() - wall0
        summary = episode_summary(
            scenario, nav, scores, robot="mujoco", seed=seed, end=end, t=t, travelled=travelled,
            collided_with=collided_with, first_collision=first_collision, min_clearance=min_clear,
            final_xy=xy, wall=wall, cruise_speed=tracker.params.cruise_speed, robot_radius=rr,
            timestep=scenario.sim.timestep, mujoco_warnings=world.warnings(),
            events=events)
        return summary
    finally:
        if observer is not None:
            observer.on_end(summary)
