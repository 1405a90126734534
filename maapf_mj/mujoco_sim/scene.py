"""The MuJoCo scene of a scenario, built with :class:`mujoco.MjSpec`.

One heightfield array feeds the planner and the physics: the hfield samples the scenario's
``Terrain`` (its ``heights`` and their bilinear interpolation) ``subdivision`` times per cell,
normalised to [0, 1] (MuJoCo rescales hfield data to that range anyway), with ``size[2]`` = the
height span and the geom lifted to the lowest height. So the physics ground at node
``(row, col)`` is exactly ``heights[row, col]``, and between nodes MuJoCo's flat triangles stay
within 1.5 mm of the planner's bilinear surface (23 mm with one sample per node, on
``paper_static``'s 6 m hills). Hfield row 0 lies at −y, like terrain row 0 at ``y = 0``; the
hfield extends ``edge_margin`` past the edge nodes with the edge heights.

Collision bits: the world (terrain, static cylinders, movers) has ``contype=2, conaffinity=1``,
the robot's collision geoms ``contype=1, conaffinity=2``: robot↔world contacts only. Robot geoms
live in groups 2 (visual) and 3 (collision), the world in groups 0 (terrain) and 1 (obstacles),
so a ray with groups 2–3 masked out never hits the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from maapf_mj.errors import SimulationError
from maapf_mj.resources import resource_dir
from maapf_mj.scenario import Scenario
from maapf_mj.terrain import Terrain
from maapf_mj.validation import require_positive

ASSETS = resource_dir("assets")
ROBOT_XML = ASSETS / "robot.xml"
"""The default robot model (Menagerie layout; see ``assets/README.md``)."""

ROBOT_PREFIX = "robot/"
TERRAIN_GROUP = 0
OBSTACLE_GROUP = 1
ROBOT_GROUPS = (2, 3)
WORLD_CONTYPE, WORLD_CONAFFINITY = 2, 1

RAY_GEOMGROUP = np.array([g not in ROBOT_GROUPS for g in range(6)], dtype=np.uint8)
"""``geomgroup`` mask for rays that must not see the robot itself."""


@dataclass(frozen=True, kw_only=True)
class SceneConfig:
    """How a scenario becomes a MuJoCo scene (lengths in m)."""

    robot_xml: Path = ROBOT_XML
    obstacle_height: float = 1.0
    """Height of the static cylinders above the highest ground under them."""
    base_depth: float = 1.0
    """Thickness of the heightfield's base below its lowest point."""
    drop: float = 0.005
    """The robot starts this far above the highest ground under its footprint."""
    edge_margin: float = 1.0
    """The heightfield reaches this far past the map's edge nodes (edge heights repeated, as
    ``Terrain.height_at`` clamps), so a robot on an edge node does not hang over a cliff."""
    subdivision: int = 4
    """Heightfield samples per map cell along each axis: the planner's bilinear surface is
    sampled at ``spacing / subdivision`` (nodes exact). MuJoCo splits every hfield cell into two
    flat triangles; with one sample per node the creases between them run along the robot's
    diagonal moves and its wheels hop on them (measured: in contact only ~55 % of the steps on
    ``paper_static``'s 20° slopes)."""

    def __post_init__(self) -> None:
        require_positive(self, "obstacle_height", "base_depth", "edge_margin", unit="m")
        if isinstance(self.subdivision, bool) or not isinstance(self.subdivision, int) \
                or self.subdivision < 1:
            raise ValueError(f"subdivision must be an integer ≥ 1, got {self.subdivision!r}")
        if self.drop < 0:
            raise ValueError(f"drop must be ≥ 0 m, got {self.drop}")


def footprint_heights(terrain: Terrain, x: float, y: float, radius: float) -> np.ndarray:
    """Ground heights (m) at the centre and on two rings of a disc of ``radius`` at (x, y)."""
    ang = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    rr = np.concatenate([[0.0], np.full(16, 0.5 * radius), np.full(16, radius)])
    aa = np.concatenate([[0.0], ang, ang])
    return terrain.height_at(x + rr * np.cos(aa), y + rr * np.sin(aa))


def yaw_quat(yaw: float) -> np.ndarray:
    """(w, x, y, z) rotation by ``yaw`` rad about +z."""
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def mover_body_name(name: str) -> str:
    return f"mover/{name}"


def build_spec(scenario: Scenario, config: SceneConfig = SceneConfig(), *,
               start_yaw: float | None = None) -> mujoco.MjSpec:
    """The scene of ``scenario`` as an (uncompiled) :class:`mujoco.MjSpec`.

    ``start_yaw`` (rad) is the robot's initial heading; default: facing the goal.
    """
    robot_xml = Path(config.robot_xml)
    if not robot_xml.is_file():
        raise SimulationError(f"robot model not found: {robot_xml}")
    try:
        robot = mujoco.MjSpec.from_file(str(robot_xml))
    except ValueError as exc:
        raise SimulationError(f"cannot load robot model {robot_xml}: {exc}") from None

    spec = mujoco.MjSpec()
    spec.modelname = f"maapf {scenario.name}"
    spec.option.timestep = scenario.sim.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Elliptic friction cones: with pyramidal ones the loaded wheels bounce on slopes (on
    # paper_static's 20° climb they touched the ground in ~45 % of the steps and slid back).
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    _add_visuals(spec, scenario.terrain)
    _add_terrain(spec, scenario.terrain, config)
    _add_static_obstacles(spec, scenario, config)
    _add_movers(spec, scenario)
    _add_robot(spec, robot, scenario, config, start_yaw)
    _add_cameras(spec, scenario.terrain)
    return spec


def compile_spec(spec: mujoco.MjSpec) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as exc:
        raise SimulationError(f"the scene does not compile: {exc}") from None


# --------------------------------------------------------------------------- pieces


def _add_visuals(spec: mujoco.MjSpec, terrain: Terrain) -> None:
    sx, sy = terrain.size_xy
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.visual.map.znear = 0.01
    spec.visual.quality.shadowsize = 4096
    spec.visual.map.shadowclip = 0.3  # the default (1 × extent) draws shadow acne on the terrain
    spec.stat.center = [sx / 2, sy / 2, float(terrain.heights.mean())]
    spec.stat.extent = float(max(sx, sy))
    spec.add_texture(name="skybox", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.35, 0.55, 0.75], rgb2=[0.0, 0.0, 0.0], width=512, height=3072)
    spec.add_texture(name="ground", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     mark=mujoco.mjtMark.mjMARK_EDGE, rgb1=[0.36, 0.42, 0.30],
                     rgb2=[0.30, 0.36, 0.25], markrgb=[0.75, 0.75, 0.7], width=300, height=300)
    ground = spec.add_material(name="ground", texrepeat=[1.0, 1.0], texuniform=True,
                               reflectance=0.05)
    ground.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "ground"
    spec.add_material(name="obstacle", rgba=[0.55, 0.5, 0.45, 1.0])
    spec.add_material(name="mover", rgba=[0.9, 0.35, 0.2, 1.0])
    spec.worldbody.add_light(name="sun", pos=[sx / 2, sy / 2, 30.0], dir=[0.3, 0.2, -1.0],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=True,
                             diffuse=[0.7, 0.7, 0.7])
    spec.worldbody.add_light(name="fill", pos=[sx / 2, sy / 2, 30.0], dir=[-0.3, -0.2, -1.0],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=False,
                             diffuse=[0.25, 0.25, 0.25])


def _edge_cells(terrain: Terrain, config: SceneConfig) -> int:
    return max(1, math.ceil(config.edge_margin / terrain.spacing - 1e-9))


def hfield_heights(terrain: Terrain, config: SceneConfig = SceneConfig()) -> np.ndarray:
    """The physics heightfield (m): the terrain's bilinear surface sampled ``subdivision`` times
    per cell, on a grid padded by the edge margin (clamped, i.e. edge heights repeated). Every
    ``subdivision``-th sample is a node's own height."""
    sub, pad = config.subdivision, _edge_cells(terrain, config)
    rows, cols = terrain.shape
    u = (np.arange((cols - 1 + 2 * pad) * sub + 1) - pad * sub) / sub
    v = (np.arange((rows - 1 + 2 * pad) * sub + 1) - pad * sub) / sub
    vv, uu = np.meshgrid(v * terrain.spacing, u * terrain.spacing, indexing="ij")
    return terrain.height_at(uu, vv)


def _hfield_elevation(terrain: Terrain, config: SceneConfig) -> tuple[np.ndarray, float, float]:
    """(elevation in [0, 1] as float32 (:func:`hfield_heights`), z of the lowest sample, span)."""
    z = hfield_heights(terrain, config)
    zmin, span = float(z.min()), float(np.ptp(z))
    elev = (z - zmin) / span if span > 0 else np.zeros_like(z)
    return elev.astype(np.float32), zmin, span if span > 0 else 1.0


def _add_terrain(spec: mujoco.MjSpec, terrain: Terrain, config: SceneConfig) -> None:
    sx, sy = terrain.size_xy
    elev, zmin, span = _hfield_elevation(terrain, config)
    rows, cols = elev.shape
    pad = _edge_cells(terrain, config) * terrain.spacing
    spec.add_hfield(name="terrain", nrow=rows, ncol=cols,
                    size=[sx / 2 + pad, sy / 2 + pad, span, config.base_depth],
                    userdata=elev.ravel().tolist())
    spec.worldbody.add_geom(
        name="terrain", type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="terrain",
        pos=[sx / 2, sy / 2, zmin], material="ground", group=TERRAIN_GROUP,
        contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY, friction=[1.0, 0.005, 0.0001])


def _add_static_obstacles(spec: mujoco.MjSpec, scenario: Scenario, config: SceneConfig) -> None:
    for i, c in enumerate(scenario.obstacles):
        ground = footprint_heights(scenario.terrain, c.x, c.y, c.radius)
        bottom = float(ground.min()) - 0.05
        top = float(ground.max()) + config.obstacle_height
        spec.worldbody.add_geom(
            name=f"obstacle/{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[c.radius, (top - bottom) / 2, 0.0], pos=[c.x, c.y, (top + bottom) / 2],
            material="obstacle", group=OBSTACLE_GROUP,
            contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)


def mover_z(terrain: Terrain, xy: np.ndarray, height: float) -> np.ndarray:
    """Centre height (m) of a mover cylinder of ``height`` standing on the ground at ``xy``."""
    xy = np.asarray(xy, dtype=np.float64)
    return terrain.height_at(xy[..., 0], xy[..., 1]) + height / 2


def _add_movers(spec: mujoco.MjSpec, scenario: Scenario) -> None:
    for m in scenario.movers:
        xy = m.position(0.0)
        body = spec.worldbody.add_body(
            name=mover_body_name(m.name), mocap=True,
            pos=[xy[0], xy[1], float(mover_z(scenario.terrain, xy, m.height))])
        body.add_geom(name=f"{mover_body_name(m.name)}/geom",
                      type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[m.radius, m.height / 2, 0.0],
                      material="mover", group=OBSTACLE_GROUP,
                      contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)


def _add_robot(spec: mujoco.MjSpec, robot: mujoco.MjSpec, scenario: Scenario,
               config: SceneConfig, start_yaw: float | None) -> None:
    x, y = scenario.start
    if start_yaw is None:
        gx, gy = scenario.goal
        start_yaw = math.atan2(gy - y, gx - x)
    base = robot.body("base")
    if base is None:
        raise SimulationError(f"robot model {config.robot_xml} has no body named 'base'")
    ground = float(footprint_heights(scenario.terrain, x, y, scenario.robot.radius).max())
    frame_pos, frame_quat = np.array([x, y, ground + config.drop]), yaw_quat(start_yaw)
    home = robot.key("home")
    home_qpos = np.array(home.qpos if home is not None else [], dtype=np.float64)
    frame = spec.worldbody.add_frame(pos=frame_pos.tolist(), quat=frame_quat.tolist())
    spec.attach(robot, prefix=ROBOT_PREFIX, frame=frame)
    if len(home_qpos) >= 7:
        # The robot's `home` key puts its free joint in the robot file's frame; move it to the
        # start pose so that resetting to the key in a viewer puts the robot at the start.
        pos, quat = np.zeros(3), np.zeros(4)
        mujoco.mju_rotVecQuat(pos, home_qpos[:3], frame_quat)
        mujoco.mju_mulQuat(quat, frame_quat, home_qpos[3:7])
        home_qpos[:3], home_qpos[3:7] = frame_pos + pos, quat
        spec.key(f"{ROBOT_PREFIX}home").qpos = home_qpos.tolist()


def _add_cameras(spec: mujoco.MjSpec, terrain: Terrain) -> None:
    sx, sy = terrain.size_xy
    fovy = 45.0
    height = 0.5 * max(sx, sy) * 1.15 / math.tan(math.radians(fovy / 2)) + float(terrain.heights.max())
    spec.worldbody.add_camera(name="top", pos=[sx / 2, sy / 2, height], fovy=fovy)
    base = spec.body(f"{ROBOT_PREFIX}base")
    base.add_camera(name="chase", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                    pos=[-2.5, 0.0, 1.6], xyaxes=[0.0, -1.0, 0.0, 0.55, 0.0, 0.83], fovy=60.0)


def export_scene(scenario: Scenario, out: str | Path, config: SceneConfig = SceneConfig()) -> tuple[Path, Path]:
    """Write the scene as MJCF at ``out`` plus its heightfield beside it; returns both paths.

    The heightfield goes into MuJoCo's binary hfield format (int32 rows, int32 cols, float32
    elevations, row 0 at −y) so it survives exactly; the XML itself keeps MuJoCo's 6
    significant digits for every other number.
    """
    out = Path(out)
    if not out.parent.is_dir():
        raise SimulationError(f"output directory does not exist: {out.parent}")
    spec = build_spec(scenario, config)
    compile_spec(spec)
    elev, _, _ = _hfield_elevation(scenario.terrain, config)
    hfield_path = out.with_name(f"{out.stem}.terrain.bin")
    try:
        with hfield_path.open("wb") as fh:
            np.array(elev.shape, dtype=np.int32).tofile(fh)
            elev.tofile(fh)
        hfield = spec.hfield("terrain")
        hfield.userdata = []
        hfield.file = hfield_path.name
        spec.modelfiledir = str(out.parent.resolve())
        out.write_text(spec.to_xml())
    except OSError as exc:
        raise SimulationError(f"cannot write {exc.filename}: {exc.strerror}") from None
    except ValueError as exc:
        raise SimulationError(f"cannot export the scene: {exc}") from None
    return out, hfield_path
