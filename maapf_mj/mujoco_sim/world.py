"""The compiled scene at run time: the robot's pose and wheels, the movers' mocap bodies, contacts.

:class:`World` owns an ``MjModel``/``MjData`` pair built by :mod:`maapf_mj.mujoco_sim.scene`
and exposes what the MuJoCo plant (:mod:`maapf_mj.mujoco_sim.plant`) needs in world units (m, rad, s).
"""

from __future__ import annotations

import math

import mujoco
import numba
import numpy as np

from maapf_mj.errors import SimulationError
from maapf_mj.mujoco_sim.scene import (
    ROBOT_PREFIX, SceneConfig, build_spec, compile_spec, footprint_heights, mover_body_name,
    mover_z, yaw_quat)
from maapf_mj.motion import positions_at
from maapf_mj.plant import Pose
from maapf_mj.scenario import Scenario


class World:
    """A scenario's MuJoCo scene with handles to the robot, the obstacles and the movers."""

    def __init__(self, scenario: Scenario, config: SceneConfig = SceneConfig()) -> None:
        self.scenario = scenario
        self.spec = build_spec(scenario, config)
        self.model = compile_spec(self.spec)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.base_id = m.body(f"{ROBOT_PREFIX}base").id
        self.axle_height = float(self.spec.body(f"{ROBOT_PREFIX}base").pos[2])
        """m, height of the base frame above flat ground when the robot stands."""
        self._drop = config.drop
        root = m.body_jntadr[self.base_id]
        if root < 0 or int(m.jnt_type[root]) != int(mujoco.mjtJoint.mjJNT_FREE):
            raise SimulationError(f"robot model {config.robot_xml}: 'base' needs a free joint")
        self._qadr = int(m.jnt_qposadr[root])
        self._vadr = int(m.jnt_dofadr[root])
        try:
            self.wheel_actuators = np.array([m.actuator(f"{ROBOT_PREFIX}left_wheel").id,
                                             m.actuator(f"{ROBOT_PREFIX}right_wheel").id])
        except KeyError:
            raise SimulationError(f"robot model {config.robot_xml} needs actuators 'left_wheel' "
                                  "and 'right_wheel'") from None
        robot_bodies = {b for b in range(m.nbody) if m.body_rootid[b] == self.base_id}
        self.robot_geoms = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] in robot_bodies])
        self.robot_collision_geoms = np.array(
            [g for g in self.robot_geoms if m.geom_contype[g] or m.geom_conaffinity[g]])
        self.terrain_geom = m.geom("terrain").id
        self.obstacle_geoms = np.array([m.geom(f"obstacle/{i}").id
                                        for i in range(len(scenario.obstacles))], dtype=int)
        self.mover_bodies = np.array([m.body(mover_body_name(mv.name)).id for mv in scenario.movers],
                                     dtype=int)
        self.mover_geoms = np.array([m.body_geomadr[b] for b in self.mover_bodies], dtype=int)
        self._mocap = m.body_mocapid[self.mover_bodies] if len(self.mover_bodies) else np.zeros(0, int)
        mocap = self._mocap
        first = int(mocap[0]) if len(mocap) else 0
        consecutive = np.array_equal(mocap, np.arange(first, first + len(mocap)))
        self._mocap_rows = slice(first, first + len(mocap)) if consecutive else mocap
        """The movers' rows of ``mocap_pos``: a slice when consecutive (they are: a cheaper write)."""
        self._qpos, self._mocap_pos, self._ctrl = self.data.qpos, self.data.mocap_pos, self.data.ctrl
        self._velocity = self.data.qvel[self._vadr:self._vadr + 2]
        self._warning_counts = self.data.warning.number
        """Views of the data's arrays (it lives as long as the world), used every tick."""
        wheels = self.wheel_actuators
        self._wheel_rows = (slice(int(wheels[0]), int(wheels[0]) + 2)
                            if wheels[1] == wheels[0] + 1 else wheels)
        self._is_robot = np.zeros(m.ngeom, dtype=bool)
        self._is_robot[self.robot_geoms] = True
        # Names as the point plant reports them: static{i} and the movers' own names.
        self._obstacle_name = {int(g): f"static{i}" for i, g in enumerate(self.obstacle_geoms)}
        self._obstacle_name.update({int(g): mv.name
                                    for g, mv in zip(self.mover_geoms, scenario.movers)})
        self._mover_heights = np.array([mv.height for mv in scenario.movers])
        mujoco.mj_forward(m, self.data)
        self.footprint_radius = round(self._footprint_radius(), 9)
        """m, planar reach of the robot's collision geoms from its vertical axis, upright."""

    def _footprint_radius(self) -> float:
        m, d = self.model, self.data
        axis = d.xpos[self.base_id, :2]
        sphere = int(mujoco.mjtGeom.mjGEOM_SPHERE)
        upright_round = {int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_CAPSULE)}
        reach = 0.0
        for g in self.robot_collision_geoms:
            kind, upright = int(m.geom_type[g]), abs(d.geom_xmat[g, 8]) > 1 - 1e-9
            extent = m.geom_size[g][0] if kind == sphere or (kind in upright_round and upright) \
                else m.geom_rbound[g]
            reach = max(reach, float(np.hypot(*(d.geom_xpos[g, :2] - axis)) + extent))
        return reach

    # ------------------------------------------------------------------ state

    def reset(self, yaw: float) -> None:
        """Robot at the scenario's start facing ``yaw`` (rad), at rest; movers at t = 0."""
        mujoco.mj_resetData(self.model, self.data)
        x, y = self.scenario.start
        ground = float(footprint_heights(self.scenario.terrain, x, y,
                                         self.footprint_radius).max())
        q = self.data.qpos
        q[self._qadr:self._qadr + 3] = [x, y, ground + self.axle_height + self._drop]
        q[self._qadr + 3:self._qadr + 7] = yaw_quat(yaw)
        self.set_movers(0.0)
        mujoco.mj_forward(self.model, self.data)

    def mover_track(self, times: np.ndarray) -> np.ndarray:
        """(T, W, 3) the movers' centres (m) at ``times`` (T,) s, standing on the ground."""
        return self.stand_movers(positions_at(self.scenario.movers, times))

    def stand_movers(self, xy: np.ndarray) -> np.ndarray:
        """(T, W, 3) the movers' centres (m) standing on the ground at ``xy`` (T, W, 2)."""
        z = mover_z(self.scenario.terrain, xy, self._mover_heights)
        return np.concatenate([xy, z[..., None]], axis=-1)

    def set_movers(self, t: float) -> np.ndarray:
        """Put every mover at its scripted position at time ``t`` (s); returns them (W, 2)."""
        xyz = self.mover_track(np.array([t]))[0]
        self.place_movers(xyz)
        return xyz[:, :2]

    def place_movers(self, xyz: np.ndarray) -> None:
        """Put the movers' mocap bodies at centres ``xyz`` (W, 3) (m)."""
        if len(xyz):
            self._mocap_pos[self._mocap_rows] = xyz

    def set_wheels(self, speeds: np.ndarray) -> None:
        """Velocity targets (rad/s) of the (left, right) wheels."""
        self._ctrl[self._wheel_rows] = speeds

    def step(self, n: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n)

    # ------------------------------------------------------------------ reading

    def pose(self) -> Pose:
        return Pose(*_pose(self._qpos, self._qadr))

    def planar_velocity(self) -> np.ndarray:
        """(2,) m/s of the base in the xy plane."""
        return self._velocity.copy()

    def obstacle_contacts(self) -> set[str]:
        """Names of the obstacles and movers touching a robot geom now (``static{i}`` or the
        mover's name)."""
        d = self.data
        if d.ncon == 0:
            return set()
        con = d.contact
        g = con.geom
        robot = self._is_robot[g]
        other = np.where(robot[:, 0], g[:, 1], g[:, 0])[(robot[:, 0] != robot[:, 1]) & (con.dist <= 0.0)]
        return {self._obstacle_name[g] for g in other.tolist() if g in self._obstacle_name}

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far: name → count (empty when none)."""
        counts = self._warning_counts
        if not counts.any():
            return {}
        return {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(counts) if n}


@numba.njit(cache=True, nogil=True)
def _pose(qpos, adr):  # pragma: no cover - compiled
    """:meth:`World.pose` of the free joint at ``qpos[adr:adr + 7]`` (xyz, then the quaternion
    w, x, y, z): yaw, pitch, roll and the up axis's z in one call, the float arithmetic of the
    Python it replaced (``tests/test_mujoco_scene.py`` keeps it and compares them)."""
    w, x, y, z = qpos[adr + 3], qpos[adr + 4], qpos[adr + 5], qpos[adr + 6]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    sin_pitch = 2 * (w * y - z * x)
    sin_pitch = sin_pitch if sin_pitch < 1.0 else 1.0  # Python's min(1.0, ·), then max(-1.0, ·)
    sin_pitch = sin_pitch if sin_pitch > -1.0 else -1.0
    pitch = -math.asin(sin_pitch)
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    up_z = 1 - 2 * (x * x + y * y)
    return (np.array([qpos[adr], qpos[adr + 1], qpos[adr + 2]]), np.array([w, x, y, z]), yaw,
            pitch, roll, up_z)
