"""The robot's mover sensor in MuJoCo: range, line of sight by ray casting, Gaussian noise.

A scan sees a mover when its centre is within the detection radius ``R_d`` (horizontal distance
from the robot) and, with ``line_of_sight``, the ray from the robot's ``sensor`` site to the
mover's centre hits that mover before anything else (terrain and static cylinders occlude).
Rays skip the robot's own geoms by geom group (:data:`~maapf_mj.mujoco_sim.scene.RAY_GEOMGROUP`),
one ``mj_ray`` per mover in range (``mj_multiRay`` gives the same hits, ``tests/test_mujoco_scene.py``
compares them, but spends ~3 µs a call setting up bounds over every geom first). Each seen
position gets independent Gaussian noise of ``noise_std`` (m) per coordinate from the sensor's
own seeded generator.
"""

from __future__ import annotations

import math

import mujoco
import numba
import numpy as np

from maapf_mj.mujoco_sim.scene import OBSTACLE_GROUP, RAY_GEOMGROUP, ROBOT_PREFIX
from maapf_mj.mujoco_sim.world import World
from maapf_mj.scenario import SensorConfig


class _Sensor:
    """What every sensor on the robot's ``sensor`` site holds: the world, its settings, its own
    seeded noise generator and the movers' names and radii."""

    def __init__(self, world: World, config: SensorConfig, seed: int, n_rays: int) -> None:
        self.world = world
        self.config = config
        self.rng = np.random.default_rng(seed)
        self.site = world.model.site(f"{ROBOT_PREFIX}sensor").id
        movers = world.scenario.movers
        self.names = tuple(m.name for m in movers)
        self.radii = np.array([m.radius for m in movers])
        self._geomid = np.zeros(n_rays, dtype=np.int32)
        self._dist = np.zeros(n_rays)


class MoverSensor(_Sensor):
    """Scans the movers of a :class:`World` (call after the world's state is current)."""

    def __init__(self, world: World, config: SensorConfig, seed: int = 0) -> None:
        super().__init__(world, config, seed, 1)
        self._site_xpos = world.data.site_xpos
        """A view of the data's site positions (it lives as long as the world), read every scan."""

    def visible(self, movers_xyz: np.ndarray) -> np.ndarray:
        """(W,) bool: which movers (true centres ``(W, 3)``, m) the sensor sees now."""
        cfg, world = self.config, self.world
        origin = self._site_xpos[self.site]
        in_range, vec = _rays(movers_xyz, origin, cfg.detection_radius)
        if not cfg.line_of_sight or not in_range.any():
            return in_range
        # a ray only to each mover in range: a long ray across the heightfield costs tens of µs
        seen, gid = np.zeros(len(in_range), dtype=bool), self._geomid
        for i in np.flatnonzero(in_range).tolist():
            mujoco.mj_ray(world.model, world.data, origin, vec[i], RAY_GEOMGROUP, 1, -1, gid)
            seen[i] = gid[0] == world.mover_geoms[i]
        return seen

    def scan(self, movers_xyz: np.ndarray) -> dict[str, tuple[np.ndarray, float]]:
        """Observations ``{name: (noisy xy (2,), radius)}`` of the movers seen now."""
        if not self.names:
            return {}
        seen = self.visible(movers_xyz)
        noise = self.rng.normal(0.0, self.config.noise_std, size=(len(self.names), 2))
        return {self.names[i]: (movers_xyz[i, :2] + noise[i], float(self.radii[i]))
                for i in np.flatnonzero(seen)}


@numba.njit(cache=True, nogil=True)
def _rays(movers_xyz, origin, radius):  # pragma: no cover - compiled
    """(W,) whether each mover's centre lies within ``radius`` (m) of ``origin`` horizontally
    (``np.hypot``'s C ``hypot``) and ``(W, 3)`` the unit vectors from ``origin`` to those that do
    (``rel / max(|rel|, 1e-9)``, ``|rel|`` summed left to right as ``np.linalg.norm`` of a row
    of three does; zeros for the others): the numpy it replaced, bit for bit
    (``tests/test_mujoco_scene.py`` keeps it as the oracle)."""
    n = movers_xyz.shape[0]
    in_range = np.zeros(n, dtype=np.bool_)
    vec = np.zeros((n, 3))
    for i in range(n):
        x, y, z = (movers_xyz[i, 0] - origin[0], movers_xyz[i, 1] - origin[1],
                   movers_xyz[i, 2] - origin[2])
        if math.hypot(x, y) <= radius:
            in_range[i] = True
            length = max(math.sqrt(x * x + y * y + z * z), 1e-9)
            vec[i, 0], vec[i, 1], vec[i, 2] = x / length, y / length, z / length
    return in_range, vec


LIDAR_GEOMGROUP = np.array([g == OBSTACLE_GROUP for g in range(6)], dtype=np.uint8)
"""The lidar's rays see obstacles and movers only: casting 360 rays against the heightfield
costs ~12 ms a scan, against the cylinders 0.07 ms (so hills do not occlude the lidar)."""
LIDAR_MAP_TOLERANCE = 0.05
"""m: a return this close to a known static cylinder's surface belongs to the map."""
LIDAR_CLUSTER_GAP = 0.3
"""m: neighbouring returns farther apart than this start a new cluster."""


class LidarSensor(_Sensor):
    """A planar lidar on the robot's ``sensor`` site: ``lidar_rays`` rays over 360° in the
    robot's frame (so it tilts with the robot), range ``detection_radius``.

    A scan drops the returns on the known static map, clusters the rest by
    neighbouring rays and estimates each cluster's cylinder: radius = half the cluster's chord,
    centre = the mean return pushed away from the sensor by ``2r/π`` (the centroid of a half
    circle). Each range carries Gaussian noise ``noise_std``. Clusters are associated with the
    mover whose true centre is nearest (within its radius plus 0.5 m) — identities are not
    estimated, only positions — and a mover matched by several clusters keeps the nearest.
    """

    def __init__(self, world: World, config: SensorConfig, seed: int = 0) -> None:
        n = config.lidar_rays
        super().__init__(world, config, seed, n)
        ang = 2 * np.pi * np.arange(n) / n
        self._local = np.column_stack([np.cos(ang), np.sin(ang), np.zeros(n)])
        self._statics = np.array([(c.x, c.y, c.radius) for c in world.scenario.obstacles]).reshape(-1, 3)

    def returns(self) -> np.ndarray:
        """(n, 3) world points of this scan's returns off the static map (NaN where a ray found
        nothing or a known static cylinder), in ray order."""
        d, cfg = self.world.data, self.config
        origin = d.site_xpos[self.site].copy()
        vec = np.ascontiguousarray(self._local @ d.site_xmat[self.site].reshape(3, 3).T)
        n = len(vec)
        mujoco.mj_multiRay(self.world.model, d, origin, vec.ravel(), LIDAR_GEOMGROUP, 1, -1,
                           self._geomid, self._dist, None, n, cfg.detection_radius)
        rng = self._dist + self.rng.normal(0.0, cfg.noise_std, n)
        hit = (self._geomid >= 0) & (self._dist >= 0)
        pts = origin + rng[:, None] * vec
        if len(self._statics):
            gap = np.min(np.hypot(pts[:, None, 0] - self._statics[None, :, 0],
                                  pts[:, None, 1] - self._statics[None, :, 1])
                         - self._statics[None, :, 2], axis=1)
            hit &= gap > LIDAR_MAP_TOLERANCE
        pts[~hit] = np.nan
        return pts

    def clusters(self, pts: np.ndarray) -> list[tuple[np.ndarray, float]]:
        """Cylinders (centre xy, radius) estimated from the returns of one scan."""
        origin = self.world.data.site_xpos[self.site, :2]
        valid = ~np.isnan(pts[:, 0])
        if not valid.any():
            return []
        idx = np.flatnonzero(valid)
        # Start the circular sweep just after an empty ray so no cluster wraps around.
        if not valid.all():
            first_gap = int(np.flatnonzero(~valid)[0])
            idx = np.roll(idx, -int(np.searchsorted(idx, first_gap)))
        groups, current = [], [idx[0]]
        for a, b in zip(idx[:-1], idx[1:]):
            adjacent = (b - a) % len(pts) == 1
            if adjacent and np.hypot(*(pts[b, :2] - pts[a, :2])) <= LIDAR_CLUSTER_GAP:
                current.append(b)
            else:
                groups.append(current)
                current = [b]
        groups.append(current)
        out = []
        for g in groups:
            if len(g) < 2:
                continue
            p = pts[g, :2]
            r = max(0.5 * float(np.hypot(*(p[-1] - p[0]))), 0.05)
            mean = p.mean(axis=0)
            away = mean - origin
            out.append((mean + away / max(np.hypot(*away), 1e-9) * (2 * r / np.pi), r))
        return out

    def scan(self, movers_xyz: np.ndarray) -> dict[str, tuple[np.ndarray, float]]:
        """Observations ``{name: (xy (2,), estimated radius)}`` of the movers seen now."""
        found = self.clusters(self.returns())
        if not found or not self.names:
            return {}
        out: dict[str, tuple[np.ndarray, float, float]] = {}
        for centre, r in found:
            dist = np.hypot(*(movers_xyz[:, :2] - centre).T)
            i = int(np.argmin(dist))
            if dist[i] <= self.radii[i] + 0.5 and (self.names[i] not in out
                                                   or dist[i] < out[self.names[i]][2]):
                out[self.names[i]] = (centre, r, float(dist[i]))
        return {name: (c, r) for name, (c, r, _) in out.items()}


def make_sensor(world: World, config: SensorConfig, seed: int = 0) -> MoverSensor | LidarSensor:
    """The sensor ``config.mode`` asks for."""
    return (LidarSensor if config.mode == "lidar" else MoverSensor)(world, config, seed)
