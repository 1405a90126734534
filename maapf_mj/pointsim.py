"""The point-robot plant — the paper's own setting, without physics: :class:`PointPlant`.

The robot is a point (with a footprint radius for collisions) that moves at
``robot.cruise_speed`` along the path the navigator hands it, turning instantly to face its
step — or, when the navigator hands it a twist ``(v, ω)`` (``dwa``, ``mppi``), integrates that
as an exact unicycle over the tick, clipped into ``[robot]``'s limits (``0 ≤ v ≤ cruise_speed``,
``|ω| ≤ max_yaw_rate``, :attr:`~maapf_mj.scenario.Scenario.twist_limits`); the movers follow their scripted motions on the same clock. Every ``1/sensor.rate`` s the
sensor sees the movers within ``sensor.detection_radius`` of the robot (centre distance),
hidden behind a static cylinder when ``line_of_sight`` is on, with Gaussian noise of
``noise_std`` per coordinate from a seeded generator. Contacts are geometric: the robot touches
an obstacle while ``distance < robot radius + obstacle radius``; a contact counts again after
one tick apart. The navigator is updated every control tick.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from maapf_mj.gridmap import cylinder_array
from maapf_mj.local.apf import distance
from maapf_mj.local.fieldkernel import hypot
from maapf_mj.local.rollout import unicycle_step
from maapf_mj.local.route import advance_along, project_on_path
from maapf_mj.plant import Clock, Command, Control, Pose
from maapf_mj.scenario import Scenario


def visible(robot: np.ndarray, target: np.ndarray, statics: np.ndarray) -> bool:
    """Whether the segment robot → target misses every static cylinder (K, 3)."""
    if not len(statics):
        return True
    d = target - robot
    len2 = float(d @ d)
    c = statics[:, :2]
    # np.clip's result by its ufuncs (the bound on a tie, as np.clip), without its wrapper.
    frac = np.minimum(np.maximum(((c - robot) @ d) / len2, 0.0), 1.0) if len2 > 0 else np.zeros(len(c))
    dist = np.hypot(*(robot + frac[:, None] * d - c).T)
    return bool(np.all(dist >= statics[:, 2]))


class PointPlant:
    """The point robot of ``scenario`` (a :class:`~maapf_mj.plant.Plant`); ``seed`` seeds the
    sensor noise."""

    name = "point"
    holonomic = True

    def __init__(self, scenario: Scenario, *, seed: int) -> None:
        self.scenario = scenario
        sim = scenario.sim
        dt = 1.0 / sim.control_rate
        self.clock = Clock(dt=dt, n_ticks=int(math.ceil(sim.duration / dt)),
                           scan_every=max(1, round(sim.control_rate / scenario.sensor.rate)),
                           nav_every=1)
        self._step = scenario.robot.cruise_speed * dt
        """Metres per control tick."""
        self.contact_gap = 1.5 * dt
        """Apart for one tick, touching again is a new collision."""
        self._rng = np.random.default_rng(seed)
        self._statics = cylinder_array(scenario.obstacles)
        movers = scenario.movers
        self._names = [f"static{i}" for i in range(len(self._statics))] + [m.name for m in movers]
        self._radii = np.concatenate([self._statics[:, 2], [m.radius for m in movers]])
        self._xy = np.asarray(scenario.start, dtype=np.float64)
        self._yaw = 0.0
        self._next: np.ndarray | None = None
        self._movers = np.zeros((1, len(movers), 2))
        self._z, self._z_of = 0.0, None
        self._quat, self._quat_of = np.array([1.0, 0.0, 0.0, 0.0]), math.nan

    def reset(self, yaw: float, movers_xy: np.ndarray) -> None:
        self._xy = np.asarray(self.scenario.start, dtype=np.float64)
        self._yaw, self._next, self._movers = float(yaw), None, movers_xy

    def show_movers(self, step: int) -> None:
        pass  # nothing to draw them on

    def pose(self) -> Pose:
        x, y = self._xy.tolist()
        if self._z_of is not self._xy:  # the ground height under a position read once (the
            # loop reads the pose again after the control: same place, a new heading)
            self._z, self._z_of = float(self.scenario.terrain.height_at(x, y)), self._xy
        yaw = self._yaw
        if not (yaw == self._quat_of and math.copysign(1.0, yaw) == math.copysign(1.0, self._quat_of)):
            # the heading's quaternion (read-only) while the heading stays (-0.0 is not 0.0 here)
            self._quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
            self._quat.flags.writeable, self._quat_of = False, yaw
        return Pose(np.array([x, y, self._z]), self._quat, yaw, 0.0, 0.0, 1.0)

    def speed(self) -> float:
        if self._next is None:
            return 0.0
        # distance's C hypot (np.hypot's), not Python's math.hypot: the sweep's mean_abs_accel
        # is made of these speeds
        return distance(self._next, self._xy) / self.clock.dt

    def velocity(self) -> np.ndarray:
        return np.zeros(2) if self._next is None else (self._next - self._xy) / self.clock.dt

    def scan(self, step: int) -> dict[str, tuple[np.ndarray, float]]:
        sensor, robot = self.scenario.sensor, self._xy
        out = {}
        for m, xy in zip(self.scenario.movers, self._movers[step]):
            if (distance(xy, robot) <= sensor.detection_radius
                    and (not sensor.line_of_sight or visible(robot, xy, self._statics))):
                out[m.name] = (xy + self._rng.normal(0.0, sensor.noise_std, 2), m.radius)
        return out

    def contacts(self, step: int) -> set[str]:
        centres = np.vstack([self._statics[:, :2], self._movers[step]])
        gaps = np.hypot(*(centres - self._xy).T) - self._radii - self.scenario.robot.radius
        return {self._names[i] for i in np.flatnonzero(gaps < 0)}

    def control(self, command: Command, pose: Pose) -> Control:
        ref, robot = command.path, self._xy
        if command.twist is not None:
            v, w = self.scenario.twist_limits.clip(*command.twist)
            new = unicycle_step(np.array([robot[0], robot[1], self._yaw]), v, w, self.clock.dt)
            return Control(new, project_on_path(ref, robot)[2] if len(ref) else 0.0)
        if not len(ref):
            return Control(advance_along(ref, robot, self._step), 0.0)
        projection = project_on_path(ref, robot)
        return Control(advance_along(ref, robot, self._step, projection), projection[2])

    def apply(self, control: Control) -> None:
        if len(control.actuation) == 3:  # a twist's exact unicycle step: (x, y, yaw)
            self._next, self._yaw = control.actuation[:2], float(control.actuation[2])
            return
        (ax, ay), (x, y) = control.actuation.tolist(), self._xy.tolist()
        mx, my = ax - x, ay - y  # in floats: the same differences as the arrays'
        if hypot(mx, my) / self.clock.dt > 0:
            self._yaw = math.atan2(my, mx)
        self._next = control.actuation

    def step(self) -> None:
        if self._next is not None:
            self._xy, self._next = self._next, None

    def warnings(self) -> dict[str, int]:
        return {}

    def handles(self) -> Mapping[str, Any]:
        return {}

    def summary_fields(self) -> dict[str, Any]:
        return {"cruise_speed": self.scenario.robot.cruise_speed}
