"""The robot's mover sensor in MuJoCo: range, line of sight by ray casting, Gaussian noise.

A scan sees a mover when its centre is within the detection radius ``R_d`` (horizontal distance
from the robot) and, with ``line_of_sight``, the ray from the robot's ``sensor`` site to the
mover's centre hits that mover before anything else (terrain and static cylinders occlude).
Rays skip the robot's own geoms by geom group (:data:`~maapf_mj.mujoco_sim.scene.RAY_GEOMGROUP`),
all movers in one ``mj_multiRay`` call. Each seen position gets independent Gaussian noise of
``noise_std`` (m) per coordinate from the sensor's own seeded generator.
"""

from __future__ import annotations

import mujoco
import numpy as np

from maapf_mj.mujoco_sim.scene import RAY_GEOMGROUP, ROBOT_PREFIX
from maapf_mj.mujoco_sim.world import World
from maapf_mj.scenario import SensorConfig


class MoverSensor:
    """Scans the movers of a :class:`World` (call after the world's state is current)."""

    def __init__(self, world: World, config: SensorConfig, seed: int = 0) -> None:
        self.world = world
        self.config = config
        self.rng = np.random.default_rng(seed)
        self.site = world.model.site(f"{ROBOT_PREFIX}sensor").id
        movers = world.scenario.movers
        self.names = tuple(m.name for m in movers)
        self.radii = np.array([m.radius for m in movers])
        self._geomid = np.zeros(len(movers), dtype=np.int32)
        self._dist = np.zeros(len(movers))

    def visible(self, movers_xyz: np.ndarray) -> np.ndarray:
        """(W,) bool: which movers (true centres ``(W, 3)``, m) the sensor sees now."""
        d = self.world.data
        origin = d.site_xpos[self.site].copy()
        rel = movers_xyz - origin
        in_range = np.hypot(rel[:, 0], rel[:, 1]) <= self.config.detection_radius
        if not self.config.line_of_sight or not in_range.any():
            return in_range
        length = np.linalg.norm(rel, axis=1)
        vec = np.ascontiguousarray(rel / np.maximum(length, 1e-9)[:, None])
        n = len(vec)
        mujoco.mj_multiRay(self.world.model, d, origin, vec.ravel(), RAY_GEOMGROUP, 1, -1,
                           self._geomid[:n], self._dist[:n], None, n,
                           self.config.detection_radius + 5.0)
        return in_range & (self._geomid[:n] == self.world.mover_geoms)

    def scan(self, movers_xyz: np.ndarray) -> dict[str, tuple[np.ndarray, float]]:
        """Observations ``{name: (noisy xy (2,), radius)}`` of the movers seen now."""
        if not self.names:
            return {}
        seen = self.visible(movers_xyz)
        noise = self.rng.normal(0.0, self.config.noise_std, size=(len(self.names), 2))
        return {self.names[i]: (movers_xyz[i, :2] + noise[i], float(self.radii[i]))
                for i in np.flatnonzero(seen)}
