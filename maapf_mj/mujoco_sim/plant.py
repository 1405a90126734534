"""The MuJoCo differential-drive robot as a plant of the episode loop: :class:`MujocoPlant`.

Clocks (all in simulated time): physics every ``sim.timestep``; every control tick
(``1/sim.control_rate``, a whole number of physics steps) the movers' mocap bodies are put at
their scripted positions and the pure-pursuit tracker (:mod:`maapf_mj.control`) turns the
current reference path into wheel-speed targets (a twist ``(v, ω)`` from ``dwa`` or ``mppi`` goes
to the wheels through the same drive mapping, bypassing the tracker); every sensor scan (``1/sensor.rate``, a whole
number of control ticks) the sensor looks and the navigator is updated with what it saw. So the
planner runs at the sensor's rate and the tracker at the control rate (the point plant updates
the navigator every tick; here that would cost more than the physics).

Contacts are MuJoCo's, between robot geoms and obstacle or mover geoms, debounced by
``contact_gap``. A scenario's ``[robot] radius`` smaller than the model's footprint (0.22 m) is
raised to it for this plant (the summary's ``robot_radius``). MuJoCo's warnings (checked at
every scan) end the episode as ``error`` (the physics went unstable; the summary's
``mujoco_warnings``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from maapf_mj.control import DiffDrive, PathTracker, TrackerParams
from maapf_mj.local.route import project_on_path
from maapf_mj.mujoco_sim.scene import ROBOT_PREFIX, SceneConfig
from maapf_mj.mujoco_sim.sensing import make_sensor
from maapf_mj.mujoco_sim.world import World
from maapf_mj.plant import Clock, Command, Control, Pose
from maapf_mj.scenario import Scenario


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


def substeps(scenario: Scenario) -> tuple[int, int]:
    """(physics steps per control tick, control ticks per sensor scan); the scenario checked
    that both are ≥ 1 (:class:`~maapf_mj.scenario.SimConfig`, ``_validate``)."""
    sim, sensor = scenario.sim, scenario.sensor
    return (round(1.0 / (sim.control_rate * sim.timestep)),
            max(1, round(sim.control_rate / sensor.rate)))


class MujocoPlant:
    """The MuJoCo robot in ``scenario``'s scene (a :class:`~maapf_mj.plant.Plant`); ``seed``
    seeds the sensor noise."""

    name = "mujoco"
    holonomic = False

    def __init__(self, scenario: Scenario, *, seed: int,
                 config: MujocoRunConfig = MujocoRunConfig()) -> None:
        self._per_control, scan_every = substeps(scenario)
        self.world = world = World(scenario, config.scene)
        if scenario.robot.radius < world.footprint_radius:
            # The physical robot is as wide as its model: plan and count clearance with that.
            scenario = scenario.with_overrides(robot=dataclasses.replace(
                scenario.robot, radius=world.footprint_radius))
        self.scenario = scenario
        dt = self._per_control * scenario.sim.timestep
        self.clock = Clock(dt=dt, n_ticks=int(math.ceil(scenario.sim.duration / dt)),
                           scan_every=scan_every, nav_every=scan_every)
        self.contact_gap = config.contact_gap
        self.drive = drive_from_model(world)
        self.tracker = PathTracker(config.tracker or _tracker_for(scenario))
        self.sensor = make_sensor(world, scenario.sensor, seed=seed)
        self._goal = scenario.goal
        self._ref, self._ends_at_goal = None, False
        """The last path tracked, and whether it ends at the goal."""
        self._track = np.zeros((1, len(scenario.movers), 3))

    def reset(self, yaw: float, movers_xy: np.ndarray) -> None:
        self.world.reset(yaw)
        self._track = self.world.stand_movers(movers_xy)

    def show_movers(self, step: int) -> None:
        self.world.place_movers(self._track[step])

    def pose(self) -> Pose:
        return self.world.pose()

    def speed(self) -> float:
        vx, vy = self.world.planar_velocity()
        return math.hypot(vx, vy)

    def velocity(self) -> np.ndarray:
        return self.world.planar_velocity()

    def scan(self, step: int) -> dict[str, tuple[np.ndarray, float]]:
        return self.sensor.scan(self._track[step])

    def contacts(self, step: int) -> set[str]:
        return self.world.obstacle_contacts()

    def control(self, command: Command, pose: Pose) -> Control:
        ref = command.path
        if command.twist is not None:  # straight to the wheels, bypassing the path tracker
            v, w = self.scenario.twist_limits.clip(*command.twist)
            return Control(self.drive.wheel_speeds(float(v), float(w)),
                           project_on_path(ref, pose.xyz[:2])[2] if len(ref) else 0.0)
        if ref is not self._ref:  # the navigator hands the same path on while it stays
            self._ref, self._ends_at_goal = ref, math.dist(ref[-1], self._goal) < 1e-9
        return Control(*self.tracker.wheel_speeds(self.drive, ref, pose.xyz, pose.yaw,
                                                  pitch=pose.pitch, stop_at_end=self._ends_at_goal))

    def apply(self, control: Control) -> None:
        self.world.set_wheels(control.actuation)

    def step(self) -> None:
        self.world.step(self._per_control)

    def warnings(self) -> dict[str, int]:
        return self.world.warnings()

    def handles(self) -> Mapping[str, Any]:
        w = self.world
        return {"model": w.model, "data": w.data, "robot_geoms": w.robot_geoms.tolist(),
                "robot_body": w.base_id, "camera": w.model.camera("chase").id}

    def summary_fields(self) -> dict[str, Any]:
        return {"cruise_speed": self.tracker.params.cruise_speed,
                "robot_radius": self.scenario.robot.radius,
                "timestep": self.scenario.sim.timestep,
                "mujoco_warnings": self.world.warnings()}
