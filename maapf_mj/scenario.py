"""Scenario files: TOML (stdlib ``tomllib``) describing a map, a start and goal, movers and the
settings of every component. The schema is documented in ``docs/scenario.md``.

Every section maps onto a keyword-only frozen dataclass (the schema engine,
:mod:`maapf_mj.schema`); the keys of a section are exactly that dataclass's fields, so an
unknown key, a wrong type or a value the dataclass rejects is a :class:`ScenarioError` naming
the file, the section and the key. This module holds the sections, the :class:`Scenario` and
how it is built and checked.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from maapf_mj.errors import MaapfError, ScenarioError
from maapf_mj.gridmap import Cylinder, GridMap, check_cylinder_count
from maapf_mj.local.apf import ApfParams
from maapf_mj.local.controller_cfg import DwaCfg, MppiCfg, TwistLimits
from maapf_mj.local.params import NavParams
from maapf_mj.motion import MOTION_KINDS, Mover
from maapf_mj.planning.cost import CostParams
from maapf_mj.prediction.config import PredictionConfig
from maapf_mj.resources import SCENARIO_SUFFIX, resource_dir
from maapf_mj.schema import from_table, list_of_tables, point
from maapf_mj.terrain import Terrain, check_map_size, flat_terrain, hills_terrain, load_terrain_npy
from maapf_mj.validation import require_non_negative, require_positive

MAX_TICKS = 5_000_000
"""Most control ticks an episode may have (27.8 h at 50 Hz): the loop computes every mover's
position at every tick up front, 16 bytes per mover and tick."""
MAX_LIDAR_RAYS = 100_000
"""Most rays a lidar scan may cast (a real 360° lidar has a few thousand)."""
MAX_SCENARIO_BYTES = 8_000_000
"""Largest scenario file read (8 MB, room for :data:`~maapf_mj.gridmap.MAX_CYLINDERS` explicit
cylinders): a larger one is refused before parsing, which alone would take minutes."""


# --------------------------------------------------------------------------- config sections


@dataclass(frozen=True, kw_only=True)
class TerrainSpec:
    """``[map.terrain]``: how the heightfield is made."""

    kind: Literal["flat", "hills", "npy"] = "flat"
    height: float = 0.0
    """flat: the ground height (m)."""
    amplitude: float = 2.0
    """hills: peak-to-valley height (m)."""
    length_scale: float = 3.0
    """hills: typical hill radius (m)."""
    seed: int = 0
    path: str = ""
    """npy: the array file, relative to the scenario file."""

    def __post_init__(self) -> None:
        require_non_negative(self, "seed")


@dataclass(frozen=True, kw_only=True)
class RandomObstacles:
    """``[map.obstacles.random]``: ``count`` cylinders on distinct free nodes, seeded."""

    count: int
    seed: int = 0
    keep_clear: float = 1.5
    """No obstacle node within this distance (m) of the start or the goal."""

    def __post_init__(self) -> None:
        require_non_negative(self, "count", "seed", "keep_clear")


@dataclass(frozen=True, kw_only=True)
class ObstacleSpec:
    """``[map.obstacles]``: explicit cylinders ``[x, y]`` or ``[x, y, r]`` and/or random ones."""

    radius: float = 0.35
    """Radius (m) of cylinders given without one, and of random ones."""
    cylinders: tuple[tuple[float, ...], ...] = ()
    random: RandomObstacles | None = None

    def __post_init__(self) -> None:
        if not self.radius > 0:
            raise ValueError(f"radius must be > 0 m, got {self.radius}")
        check_cylinder_count(len(self.cylinders) + (self.random.count if self.random else 0))
        for c in self.cylinders:
            if len(c) not in (2, 3):
                raise ValueError(f"each cylinder is [x, y] or [x, y, radius], got {list(c)}")


@dataclass(frozen=True, kw_only=True)
class MapSpec:
    """``[map]``: node grid size and spacing, terrain and static obstacles."""

    rows: int
    cols: int
    spacing: float = 1.0
    terrain: TerrainSpec = field(default_factory=TerrainSpec)
    obstacles: ObstacleSpec = field(default_factory=ObstacleSpec)

    def __post_init__(self) -> None:
        if self.rows < 2 or self.cols < 2:
            raise ValueError(f"the map needs at least 2×2 nodes, got {self.rows}×{self.cols}")
        if not self.spacing > 0:
            raise ValueError(f"spacing must be > 0 m, got {self.spacing}")
        check_map_size(self.rows, self.cols)


@dataclass(frozen=True, kw_only=True)
class RobotConfig:
    """``[robot]``: the robot as the planners and the point plant see it."""

    radius: float = 0.22
    """Footprint radius (m) used for the blocked mask and collisions."""
    cruise_speed: float = 0.5
    """Forward speed (m/s) the robot travels at (spec §6 default)."""
    max_speed: float = 0.8
    max_yaw_rate: float = 2.0
    """rad/s."""

    def __post_init__(self) -> None:
        require_positive(self, "radius", "cruise_speed", "max_speed", "max_yaw_rate")
        if self.cruise_speed > self.max_speed:
            raise ValueError("cruise_speed must not exceed max_speed")


@dataclass(frozen=True, kw_only=True)
class SensorConfig:
    """``[sensor]``: what the planner can see of the movers."""

    detection_radius: float = 5.0
    """``R_d`` (m)."""
    rate: float = 10.0
    """Hz."""
    noise_std: float = 0.02
    """Standard deviation (m) of the Gaussian noise on each observed coordinate."""
    line_of_sight: bool = True
    """A mover hidden behind a static obstacle is not seen."""
    mode: Literal["objects", "lidar"] = "objects"
    """``objects``: each mover's noisy centre when in range (and in sight); ``lidar`` (MuJoCo
    robot only): a planar scan of ``lidar_rays`` rays, returns off the known static map
    clustered into mover detections (always line of sight)."""
    lidar_rays: int = 360

    def __post_init__(self) -> None:
        if not self.detection_radius > 0:
            raise ValueError(f"detection_radius must be > 0 m, got {self.detection_radius}")
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0 Hz, got {self.rate}")
        if not self.noise_std >= 0:
            raise ValueError(f"noise_std must be ≥ 0 m, got {self.noise_std}")
        if not 8 <= self.lidar_rays <= MAX_LIDAR_RAYS:
            raise ValueError(f"lidar_rays must be between 8 and {MAX_LIDAR_RAYS:,}, "
                             f"got {self.lidar_rays:,}")


@dataclass(frozen=True, kw_only=True)
class SimConfig:
    """``[sim]``: clocks and limits of an episode."""

    timestep: float = 0.002
    """Physics step (s)."""
    control_rate: float = 50.0
    """Hz."""
    duration: float = 150.0
    """Timeout (s of simulated time)."""
    seed: int = 0
    """Default seed (sensor noise, particle filter); ``--seed`` overrides it."""

    def __post_init__(self) -> None:
        require_positive(self, "timestep", "control_rate", "duration")
        require_non_negative(self, "seed")
        if round(1.0 / (self.control_rate * self.timestep)) < 1:
            raise ValueError(f"control_rate {self.control_rate:g} Hz is faster than the physics "
                             f"step {self.timestep:g} s allows")


@dataclass(frozen=True, kw_only=True)
class MoverSpec:
    """``[[movers]]``: a moving cylinder with its ``motion`` table (``kind`` + that motion's keys)."""

    name: str = ""
    radius: float = 0.4
    height: float = 1.0
    motion: Mapping[str, Any] | None = None


# --------------------------------------------------------------------------- the scenario


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A parsed, validated scenario. ``grid_map`` builds (once) the planning map."""

    name: str
    description: str
    source: Path | None
    map: MapSpec
    start: tuple[float, float]
    goal: tuple[float, float]
    robot: RobotConfig
    planner: CostParams
    prediction: PredictionConfig
    local: ApfParams
    sensor: SensorConfig
    sim: SimConfig
    dwa: DwaCfg
    mppi: MppiCfg
    movers: tuple[Mover, ...]
    terrain: Terrain = field(repr=False)
    obstacles: tuple[Cylinder, ...] = field(repr=False)

    @functools.cached_property
    def grid_map(self) -> GridMap:
        return GridMap.from_cylinders(self.terrain, self.obstacles, self.robot.radius)

    def nav_params(self) -> NavParams:
        """The navigator's parameters: ``[local]``, ``[sensor] detection_radius``, ``[prediction]``,
        the twist limits of ``[robot]`` (``cruise_speed``, ``max_yaw_rate``), ``[dwa]``, ``[mppi]``,
        ``[planner]`` (the local A*'s cost)."""
        return NavParams(local=self.local, detection_radius=self.sensor.detection_radius,
                         prediction=self.prediction, dwa=self.dwa, mppi=self.mppi,
                         limits=self.twist_limits, planner=self.planner)

    @property
    def twist_limits(self) -> TwistLimits:
        """The twists a plant accepts and the twist controllers command: forward up to
        ``[robot] cruise_speed`` (no reversing), yaw rate up to ``max_yaw_rate``."""
        return TwistLimits(v_max=self.robot.cruise_speed, w_max=self.robot.max_yaw_rate)

    def with_overrides(self, **changes: Any) -> Scenario:
        """A copy with some top-level fields replaced (e.g. ``sensor=...``), re-validated."""
        new = dataclasses.replace(self, **changes)
        _validate(new, str(self.source or self.name))
        return new


_SECTIONS: dict[str, type] = {
    "map": MapSpec,
    "robot": RobotConfig,
    "planner": CostParams,
    "prediction": PredictionConfig,
    "local": ApfParams,
    "sensor": SensorConfig,
    "sim": SimConfig,
    "dwa": DwaCfg,
    "mppi": MppiCfg,
}
_TOP_KEYS = {"name", "description", "start", "goal", "movers", *_SECTIONS}


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file; every problem is a :class:`ScenarioError`.

    A bare name that is no file (``paper_table4``) is a scenario shipped in ``sim/``."""
    path = _shipped(Path(path))
    try:
        with path.open("rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            if size > MAX_SCENARIO_BYTES:
                raise ScenarioError(f"{path}: the file is {size / 1e6:.1f} MB; the limit is "
                                    f"{MAX_SCENARIO_BYTES / 1e6:g} MB")
            raw = tomllib.loads(fh.read().decode("utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"scenario file not found: {path}") from None
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    return parse_scenario(raw, source=path)


def _shipped(path: Path) -> Path:
    """``path``, or the shipped scenario of that name when ``path`` is a bare name and no file."""
    if path.exists() or path.parent != Path("."):
        return path
    shipped = resource_dir("sim") / path.with_suffix(SCENARIO_SUFFIX).name
    return shipped if shipped.is_file() else path


def parse_scenario(raw: Mapping[str, Any], source: Path | None = None) -> Scenario:
    """Build a :class:`Scenario` from a TOML-shaped dict (``source`` resolves relative paths)."""
    where = str(source) if source else "scenario"
    unknown = sorted(set(raw) - _TOP_KEYS)
    if unknown:
        raise ScenarioError(f"{where}: unknown key '{unknown[0]}' (expected one of: "
                            f"{', '.join(sorted(_TOP_KEYS))})")
    for key in ("map", "start", "goal"):
        if key not in raw:
            raise ScenarioError(f"{where}: missing required key '{key}'")
    sections = {name: from_table(cls, raw.get(name, {}), f"{where}: [{name}]")
                for name, cls in _SECTIONS.items()}
    start = point(raw["start"], f"{where}: start")
    goal = point(raw["goal"], f"{where}: goal")
    base = source.parent if source else Path.cwd()
    terrain = _build_terrain(sections["map"], base, where)
    obstacles = _build_obstacles(sections["map"], start, goal, where)
    movers = tuple(_build_mover(m, i, where) for i, m in enumerate(list_of_tables(raw.get("movers", []), f"{where}: movers")))
    scenario = Scenario(
        name=str(raw.get("name", source.stem if source else "scenario")),
        description=str(raw.get("description", "")),
        source=source, start=start, goal=goal, movers=movers,
        terrain=terrain, obstacles=obstacles, **sections,
    )
    _validate(scenario, where)
    return scenario


def _validate(s: Scenario, where: str) -> None:
    ticks = math.ceil(s.sim.duration * s.sim.control_rate)
    if ticks > MAX_TICKS:
        raise ScenarioError(f"{where}: [sim] duration {s.sim.duration:g} s is {ticks:,} control "
                            f"ticks at {s.sim.control_rate:g} Hz; the limit is {MAX_TICKS:,} ticks")
    if s.sensor.rate > s.sim.control_rate:
        raise ScenarioError(f"{where}: [sensor] rate {s.sensor.rate:g} Hz is faster than the "
                            f"control rate {s.sim.control_rate:g} Hz")
    gm = s.grid_map
    for label, p in (("start", s.start), ("goal", s.goal)):
        if not s.terrain.contains(*p):
            sx, sy = s.terrain.size_xy
            raise ScenarioError(f"{where}: {label} ({p[0]:g}, {p[1]:g}) is off the map "
                                f"[0, {sx:g}] × [0, {sy:g}]")
        if gm.clearance_at(np.asarray(p)) <= s.robot.radius:
            raise ScenarioError(f"{where}: {label} ({p[0]:g}, {p[1]:g}) is inside an obstacle")
    for m in s.movers:
        p0 = m.position(0.0)
        if math.dist(p0, s.start) <= m.radius + s.robot.radius:
            raise ScenarioError(f"{where}: mover '{m.name}' starts on the robot at "
                                f"({p0[0]:g}, {p0[1]:g})")


# --------------------------------------------------------------------------- builders


def _build_terrain(spec: MapSpec, base: Path, where: str) -> Terrain:
    t = spec.terrain
    try:
        if t.kind == "flat":
            return flat_terrain(spec.rows, spec.cols, spec.spacing, t.height)
        if t.kind == "hills":
            return hills_terrain(spec.rows, spec.cols, spec.spacing, amplitude=t.amplitude,
                                 length_scale=t.length_scale, seed=t.seed)
        if not t.path:
            raise ScenarioError(f"{where}: [map.terrain] kind 'npy' needs a 'path'")
        terrain = load_terrain_npy(base / t.path, spec.spacing)
    except ScenarioError:
        raise
    except MaapfError as exc:
        raise ScenarioError(f"{where}: [map.terrain] {exc}") from None
    if terrain.shape != (spec.rows, spec.cols):
        raise ScenarioError(f"{where}: [map.terrain] array has shape {terrain.shape}, "
                            f"the map is {spec.rows}×{spec.cols}")
    return terrain


def _build_obstacles(spec: MapSpec, start, goal, where: str) -> tuple[Cylinder, ...]:
    o = spec.obstacles
    cyl = [Cylinder(c[0], c[1], c[2] if len(c) == 3 else o.radius) for c in o.cylinders]
    if o.random is not None and o.random.count:
        r = o.random
        rows, cols = np.mgrid[0:spec.rows, 0:spec.cols]
        xy = np.stack([cols.ravel(), rows.ravel()], axis=1) * spec.spacing
        far = ((np.hypot(*(xy - start).T) > r.keep_clear) & (np.hypot(*(xy - goal).T) > r.keep_clear))
        taken = {(round(c.x, 6), round(c.y, 6)) for c in cyl}
        free = [i for i in np.flatnonzero(far) if (round(xy[i, 0], 6), round(xy[i, 1], 6)) not in taken]
        if r.count > len(free):
            raise ScenarioError(f"{where}: [map.obstacles.random] count {r.count} exceeds the "
                                f"{len(free)} free nodes")
        pick = np.random.default_rng(r.seed).choice(free, size=r.count, replace=False)
        cyl += [Cylinder(float(xy[i, 0]), float(xy[i, 1]), o.radius) for i in np.sort(pick)]
    return tuple(cyl)


def _build_mover(spec_raw: Mapping[str, Any], index: int, where: str) -> Mover:
    spec = from_table(MoverSpec, spec_raw, f"{where}: movers[{index}]")
    name = spec.name or f"mover{index}"
    here = f"{where}: mover '{name}'"
    if spec.motion is None:
        raise ScenarioError(f"{here} has no motion")
    if not spec.radius > 0:
        raise ScenarioError(f"{here}: radius must be > 0 m, got {spec.radius}")
    if not spec.height > 0:
        raise ScenarioError(f"{here}: height must be > 0 m, got {spec.height}")
    motion = dict(spec.motion)
    kind = motion.pop("kind", None)
    if kind not in MOTION_KINDS:
        raise ScenarioError(f"{here}: unknown motion kind {kind!r} (expected one of: "
                            f"{', '.join(MOTION_KINDS)})")
    return Mover(name, float(spec.radius), from_table(MOTION_KINDS[kind], motion, f"{here} motion"),
                 float(spec.height))
