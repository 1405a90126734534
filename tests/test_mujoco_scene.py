"""The MuJoCo scene: same terrain as the planner, MJCF export, the robot's kinematics, sensing."""

from __future__ import annotations

import collections
import math

import mujoco
import numpy as np
import pytest

from conftest import SIM
from maapf_mj.cli import main
from maapf_mj.control import DiffDrive
from maapf_mj.errors import SimulationError
from maapf_mj.mujoco_sim.scene import (
    RAY_GEOMGROUP, ROBOT_XML, SceneConfig, build_spec, export_scene)
from maapf_mj.mujoco_sim.sensing import LidarSensor, MoverSensor, _rays
from maapf_mj.mujoco_sim.world import World
from maapf_mj.scenario import SensorConfig, load_scenario, parse_scenario

HILLS = {"map": {"rows": 15, "cols": 12, "terrain": {"kind": "hills", "amplitude": 3.0, "seed": 3},
                 "obstacles": {"cylinders": [[6.0, 4.0], [3.0, 9.0, 0.5]]}},
         "start": [1.0, 1.0], "goal": [10.0, 13.0]}


def _flat(**extra):
    return parse_scenario({"map": {"rows": 11, "cols": 21}, "start": [2.0, 5.0],
                           "goal": [18.0, 5.0], **extra})


def _ground_by_ray(model, data, x, y):
    top = 100.0
    dist = mujoco.mj_ray(model, data, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]),
                         np.array([1, 0, 0, 0, 0, 0], np.uint8), 1, -1, np.zeros(1, np.int32))
    return top - dist


def test_physics_ground_equals_planner_heights_at_nodes_and_rows_run_along_y():
    sc = parse_scenario(HILLS)
    world = World(sc)
    mujoco.mj_forward(world.model, world.data)
    z = sc.terrain.heights
    assert np.ptp(z) > 2.0  # a real relief, so a flipped or rescaled field would show
    for r in range(1, 14, 2):
        for c in range(1, 11, 2):
            x, y = c * sc.terrain.spacing, r * sc.terrain.spacing
            assert _ground_by_ray(world.model, world.data, x, y) == pytest.approx(z[r, c], abs=1e-5)


def test_physics_ground_follows_the_planners_bilinear_surface_between_nodes():
    sc = load_scenario(SIM / "paper_static.toml")  # 6 m hills
    fine, coarse = (World(sc, SceneConfig(subdivision=k)) for k in (4, 1))
    pts = np.random.default_rng(0).uniform((0, 0), sc.terrain.size_xy, (200, 2))
    for world in (fine, coarse):
        mujoco.mj_forward(world.model, world.data)
    err = {w: np.array([abs(_ground_by_ray(w.model, w.data, x, y) - sc.terrain.height_at(x, y))
                        for x, y in pts]) for w in (fine, coarse)}
    # Measured: max 1.5 mm with 4 samples per cell, 23 mm with one per node.
    assert err[fine].max() < 0.003
    assert err[coarse].max() > 5 * err[fine].max()


def test_static_cylinders_stand_on_the_ground_and_stick_out_of_it():
    sc = parse_scenario(HILLS)
    world = World(sc)
    for g, c in zip(world.obstacle_geoms, sc.obstacles):
        x, y, zc = world.model.geom_pos[g]
        half = world.model.geom_size[g][1]
        ground = sc.terrain.height_at(c.x + c.radius * np.cos(np.linspace(0, 6.3, 24)),
                                      c.y + c.radius * np.sin(np.linspace(0, 6.3, 24)))
        assert (x, y) == pytest.approx((c.x, c.y))
        # The builder samples the rim at 16 points, so allow 1 cm between them.
        assert zc - half < ground.min() and zc + half >= ground.max() + 1.0 - 0.01


def test_exported_mjcf_loads_in_plain_mujoco_and_gives_the_same_model(tmp_path):
    sc = parse_scenario({**HILLS, "movers": [{"name": "walker", "motion": {
        "kind": "linear", "start": [8.0, 8.0], "velocity": [0.1, 0.0]}}]})
    original = build_spec(sc).compile()
    xml, hfield = export_scene(sc, tmp_path / "scene.xml")
    assert hfield.name == "scene.terrain.bin"
    loaded = mujoco.MjModel.from_xml_path(str(xml))
    for attr in ("nq", "nv", "nu", "nbody", "ngeom", "nmocap", "nsensor", "ncam", "nlight",
                 "hfield_nrow", "hfield_ncol"):
        assert getattr(loaded, attr) == getattr(original, attr), attr
    assert np.array_equal(loaded.hfield_data, original.hfield_data)
    assert np.array_equal(loaded.hfield_size, original.hfield_size)
    assert np.array_equal(loaded.geom_type, original.geom_type)
    # MJCF keeps 6 significant digits of every other number.
    for attr in ("geom_pos", "geom_size", "body_pos", "body_mass", "actuator_ctrlrange"):
        assert np.allclose(getattr(loaded, attr), getattr(original, attr), atol=1e-5), attr


def test_scene_command_writes_mjcf_and_rejects_a_missing_robot(tmp_path, capsys):
    assert main(["scene", str(SIM / "paper_static.toml"), "--out", str(tmp_path / "s.xml")]) == 0
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "s.xml")).ngeom > 92
    capsys.readouterr()
    assert main(["scene", str(SIM / "paper_static.toml"), "--out", str(tmp_path / "t.xml"),
                 "--robot", str(tmp_path / "nope.xml")]) == 2
    err = capsys.readouterr().err
    assert err == f"maapf: error: robot model not found: {tmp_path / 'nope.xml'}\n"
    with pytest.raises(SimulationError, match="output directory does not exist"):
        export_scene(_flat(), tmp_path / "missing" / "s.xml")


@pytest.mark.parametrize("path", sorted(SIM.glob("*.toml")), ids=lambda p: p.stem)
def test_every_scenario_compiles_and_steps_under_noisy_wheel_commands(path):
    sc = load_scenario(path)
    world = World(sc)
    world.reset(0.0)
    rng = np.random.default_rng(0)
    lo, hi = world.model.actuator_ctrlrange[world.wheel_actuators].T
    n = int(round(1.0 / sc.sim.timestep))
    for i in range(0, n, 10):
        world.set_movers(i * sc.sim.timestep)
        world.set_wheels(rng.uniform(lo, hi))
        world.step(10)
    assert world.warnings() == {}
    assert np.isfinite(world.data.qpos).all()


def _drive(world, dd, v, omega, seconds):
    """Command (v, ω) for ``seconds`` then zero, let it settle; returns the yaw history."""
    dt = world.model.opt.timestep
    yaws = []
    for cmd, t in (((v, omega), seconds), ((0.0, 0.0), 1.5)):
        world.set_wheels(dd.wheel_speeds(*cmd))
        for _ in range(int(round(t / dt))):
            world.step()
            yaws.append(world.pose().yaw)
    return np.unwrap(yaws)


def test_straight_run_and_spin_match_the_commands_on_flat_ground():
    world = World(_flat())
    dd = DiffDrive()
    world.reset(0.0)
    start = world.pose().xyz
    _drive(world, dd, 0.4, 0.0, 10.0)
    moved = world.pose().xyz - start
    assert moved[0] == pytest.approx(4.0, rel=0.02)
    assert abs(moved[1]) < 0.01 and world.warnings() == {}

    world.reset(0.0)
    yaws = _drive(world, dd, 0.0, 1.0, 2 * math.pi)
    assert yaws[-1] - yaws[0] == pytest.approx(2 * math.pi, rel=0.02)
    assert np.hypot(*(world.pose().xyz[:2] - start[:2])) < 0.02


def _pose_reference(q):
    """World.pose as it was in Python before its kernel (the oracle)."""
    q = q.tolist()
    w, x, y, z = q[3:]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = -math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return q[:3], [w, x, y, z], yaw, pitch, roll, 1 - 2 * (x * x + y * y)


def test_the_pose_kernel_is_the_python_formula_bit_for_bit():
    # Unit quaternions, slightly unnormalised ones (as integration leaves them) and the poles
    # where 2 (w y − z x) leaves [−1, 1] and is clamped.
    world = World(_flat())
    world.reset(0.3)
    adr = world._qadr
    rng = np.random.default_rng(17)
    quats = rng.normal(0.0, 1.0, (2000, 4))
    quats /= np.linalg.norm(quats, axis=1)[:, None]
    quats[::3] *= 1.0 + rng.normal(0.0, 1e-6, (len(quats[::3]), 1))
    s = math.sqrt(0.5) * (1 + 1e-12)
    quats = np.vstack([quats, [[s, 0.0, s, 0.0], [s, 0.0, -s, 0.0], [1.0, 0.0, 0.0, 0.0]]])
    for quat in quats:
        world.data.qpos[adr:adr + 3] = rng.uniform(-5.0, 5.0, 3)
        world.data.qpos[adr + 3:adr + 7] = quat
        got, want = world.pose(), _pose_reference(world.data.qpos[adr:adr + 7])
        assert got.xyz.tolist() == want[0] and got.quat.tolist() == want[1]
        assert (got.yaw, got.pitch, got.roll, got.up_z) == want[2:]


def _hills_with_movers(rng, n, yaw):
    """A world of :data:`HILLS` with ``n`` standing movers at random places, the robot facing
    ``yaw``, one step taken."""
    movers = [{"name": f"m{i}", "motion": {"kind": "linear", "start": xy.tolist(),
                                           "velocity": [0.0, 0.0]}}
              for i, xy in enumerate(rng.uniform([0.5, 0.5], [10.5, 13.5], (n, 2)))]
    world = World(parse_scenario({**HILLS, "movers": movers}))
    world.reset(yaw)
    world.step()
    return world


def test_sensor_casting_rays_to_the_movers_in_range_only_sees_what_casting_to_all_does():
    # The sensor casts rays only to the movers within range; each ray's hit is the one of a
    # mj_multiRay over every mover (a ray's result does not depend on the others cast with it).
    rng = np.random.default_rng(7)
    world = _hills_with_movers(rng, 6, 0.0)
    sensor = MoverSensor(world, SensorConfig(detection_radius=6.0))
    n, agreed = len(world.mover_geoms), 0
    for xy in rng.uniform([0.5, 0.5], [10.5, 13.5], (40, 2)):
        world.data.mocap_pos[:, :2] = xy + rng.normal(0.0, 3.0, (n, 2))
        mujoco.mj_forward(world.model, world.data)
        xyz = world.data.mocap_pos.copy()
        origin = world.data.site_xpos[sensor.site].copy()
        rel = xyz - origin
        vec = rel / np.linalg.norm(rel, axis=1)[:, None]
        gid, dist = np.zeros(n, np.int32), np.zeros(n)
        mujoco.mj_multiRay(world.model, world.data, origin, vec.ravel(), RAY_GEOMGROUP, 1, -1,
                           gid, dist, None, n, 11.0)
        expected = (np.hypot(rel[:, 0], rel[:, 1]) <= 6.0) & (gid == world.mover_geoms)
        assert sensor.visible(xyz).tolist() == expected.tolist()
        agreed += expected.any() and not expected.all()
    assert agreed > 5  # the case that matters: some movers seen, some not


def _rays_reference(movers_xyz, origin, radius):
    """The numpy the sensor's ray kernel replaced (the oracle): the range test and the unit
    vectors to the movers in range."""
    rel = movers_xyz - origin
    in_range = np.hypot(rel[:, 0], rel[:, 1]) <= radius
    rel = rel[in_range]
    length = np.sqrt(np.add.reduce(rel * rel, axis=1))
    return in_range, rel / np.maximum(length, 1e-9)[:, None]


def test_the_sensors_ray_kernel_is_its_numpy_formula_bit_for_bit():
    rng = np.random.default_rng(23)
    for _ in range(3000):
        n = int(rng.integers(1, 9))
        origin = rng.uniform(-20.0, 20.0, 3)
        xyz = origin + rng.normal(0.0, 1.0, (n, 3)) * 10.0 ** rng.uniform(-3.0, 1.5, (n, 1))
        xyz[rng.random(n) < 0.1] = origin  # a mover at the sensor: the length clamped to 1e-9
        radius = float(rng.uniform(0.5, 8.0))
        in_range, vec = _rays(xyz, origin, radius)
        want_in, want_vec = _rays_reference(xyz, origin, radius)
        assert in_range.tolist() == want_in.tolist()
        assert vec[in_range].tobytes() == want_vec.tobytes()
        assert not vec[~in_range].any()


def test_mj_ray_per_ray_hits_what_mj_multiray_hits():
    # The sensor casts one mj_ray per mover; mj_multiRay (which it replaced) culls geoms by
    # bounding angles and by its cutoff first. Within the cutoff both find the same geom at
    # the same distance: rays from the sensor and from random points, to movers, into the hills
    # (the heightfield), along the ground and into the sky (misses), robot geoms masked.
    rng = np.random.default_rng(11)
    world = _hills_with_movers(rng, 6, 0.7)
    m, d = world.model, world.data
    site = m.site("robot/sensor").id
    cutoff, kinds, gid = 11.0, collections.Counter(), np.zeros(1, np.int32)
    hfield = int(np.flatnonzero(m.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD)[0])
    for scene in range(60):
        d.mocap_pos[:, :2] = rng.uniform([0.5, 0.5], [10.5, 13.5], (len(d.mocap_pos), 2))
        d.qpos[world._qadr:world._qadr + 2] = rng.uniform([1.0, 1.0], [10.0, 13.0])
        mujoco.mj_forward(m, d)
        origin = d.site_xpos[site].copy() if scene % 2 else np.array(
            [*rng.uniform([0.0, 0.0], [11.0, 14.0]), rng.uniform(0.5, 6.0)])
        to_movers = d.mocap_pos - origin
        vec = np.vstack([to_movers, rng.normal(0.0, 1.0, (30, 3)),
                         rng.normal(0.0, 1.0, (10, 3)) * [1.0, 1.0, 0.02]])
        vec /= np.linalg.norm(vec, axis=1)[:, None]
        ids, dist = np.zeros(len(vec), np.int32), np.zeros(len(vec))
        mujoco.mj_multiRay(m, d, origin, vec.ravel(), RAY_GEOMGROUP, 1, -1, ids, dist, None,
                           len(vec), cutoff)
        for k, v in enumerate(vec):
            x = mujoco.mj_ray(m, d, origin, v, RAY_GEOMGROUP, 1, -1, gid)
            if 0.0 <= x <= cutoff:
                assert (int(gid[0]), x) == (int(ids[k]), float(dist[k]))
                kinds["hfield" if ids[k] == hfield else "mover" if ids[k] in world.mover_geoms
                      else "cylinder"] += 1
            else:  # nothing within the cutoff for either (past it mj_multiRay may skip a geom)
                assert ids[k] == -1 or dist[k] > cutoff and (gid[0] == -1 or dist[k] >= x)
                kinds["miss" if gid[0] == -1 else "past the cutoff"] += 1
            assert not world._is_robot[gid[0]] or gid[0] < 0
    # measured: 1753 heightfield, 672 misses, 259 movers, 58 past the cutoff, 18 cylinders
    assert set(kinds) == {"hfield", "mover", "cylinder", "miss", "past the cutoff"}
    assert min(kinds.values()) >= 10


def test_sensor_sees_in_range_movers_and_not_those_behind_an_obstacle():
    def mover(name, x, y):
        return {"name": name, "motion": {"kind": "linear", "start": [x, y], "velocity": [0.0, 0.0]}}
    sc = _flat(**{"map": {"rows": 11, "cols": 21, "obstacles": {"cylinders": [[5.0, 5.0, 0.5]]}},
                  "movers": [mover("hidden", 8.0, 5.0), mover("clear", 7.0, 8.0),
                             mover("far", 15.0, 5.0)]})
    world = World(sc)
    world.reset(0.0)
    world.step()
    xyz = world.data.mocap_pos.copy()
    sensor = MoverSensor(world, SensorConfig(detection_radius=7.0, noise_std=0.0))
    assert sensor.visible(xyz).tolist() == [False, True, False]
    blind = MoverSensor(world, SensorConfig(detection_radius=7.0, line_of_sight=False))
    assert blind.visible(xyz).tolist() == [True, True, False]
    # The robot's own geoms never block a ray: cast one out of the chassis.
    origin = world.data.xpos[world.base_id] + [0.0, 0.0, 0.05]
    gid = np.zeros(1, np.int32)
    mujoco.mj_ray(world.model, world.data, origin, np.array([1.0, 0.0, 0.0]), RAY_GEOMGROUP, 1, -1, gid)
    assert gid[0] == world.obstacle_geoms[0]


def test_lidar_finds_the_visible_mover_and_ignores_the_map_and_hidden_ones():
    def mover(name, x, y, r):
        return {"name": name, "radius": r,
                "motion": {"kind": "linear", "start": [x, y], "velocity": [0.0, 0.0]}}
    sc = _flat(**{"map": {"rows": 11, "cols": 21, "obstacles": {"cylinders": [[5.0, 5.0, 0.5]]}},
                  "movers": [mover("hidden", 8.0, 5.0, 0.4), mover("clear", 4.0, 8.0, 0.25),
                             mover("far", 15.0, 5.0, 0.4)]})
    world = World(sc)
    world.reset(0.3)
    world.step()
    xyz = world.data.mocap_pos.copy()
    for noise in (0.0, 0.02):
        seen = LidarSensor(world, SensorConfig(detection_radius=7.0, noise_std=noise,
                                               mode="lidar")).scan(xyz)
        assert set(seen) == {"clear"}
        centre, radius = seen["clear"]
        # Measured: 7 cm off, radius 0.21 m (the chord of the visible arc at 4.5 m).
        assert np.hypot(*(centre - (4.0, 8.0))) < 0.12
        assert radius == pytest.approx(0.25, abs=0.08)
    with pytest.raises(ValueError, match="lidar_rays must be between 8 and 100,000, got 4"):
        SensorConfig(mode="lidar", lidar_rays=4)


def test_sensor_noise_is_gaussian_with_the_configured_spread_and_seeded():
    sc = _flat(movers=[{"name": "m", "motion": {"kind": "linear", "start": [5.0, 5.0],
                                                 "velocity": [0.0, 0.0]}}])
    world = World(sc)
    world.reset(0.0)
    world.step()
    xyz = world.data.mocap_pos.copy()
    cfg = SensorConfig(noise_std=0.05)
    first = MoverSensor(world, cfg, seed=4).scan(xyz)["m"][0]
    a = MoverSensor(world, cfg, seed=4)
    samples = np.array([a.scan(xyz)["m"][0] for _ in range(2000)]) - xyz[0, :2]
    assert np.array_equal(first - xyz[0, :2], samples[0])
    assert np.std(samples, axis=0) == pytest.approx([0.05, 0.05], rel=0.08)
    assert np.abs(samples.mean(axis=0)).max() < 0.005


def test_bad_robot_asset_is_a_simulation_error(tmp_path):
    with pytest.raises(SimulationError, match=r"^robot model not found: .*nope\.xml$"):
        build_spec(_flat(), SceneConfig(robot_xml=tmp_path / "nope.xml"))
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body name='x'/></worldbody></mujoco>")
    with pytest.raises(SimulationError, match="has no body named 'base'"):
        build_spec(_flat(), SceneConfig(robot_xml=bad))
    fixed = tmp_path / "fixed.xml"
    fixed.write_text("<mujoco><worldbody><body name='base'><geom size='0.2'/></body>"
                     "</worldbody></mujoco>")
    with pytest.raises(SimulationError, match="'base' needs a free joint"):
        World(_flat(), SceneConfig(robot_xml=fixed))
    wheelless = tmp_path / "wheelless.xml"
    wheelless.write_text("<mujoco><worldbody><body name='base'><freejoint/><geom size='0.2'/>"
                         "</body></worldbody></mujoco>")
    with pytest.raises(SimulationError, match="needs actuators 'left_wheel' and 'right_wheel'"):
        World(_flat(), SceneConfig(robot_xml=wheelless))


def test_pose_reads_yaw_pitch_roll_and_upside_down_from_the_free_joint():
    world = World(_flat())
    world.reset(0.0)
    q = world.data.qpos
    # Nose up by 0.3 rad is a rotation of −0.3 rad about +y (x forward, z up).
    q[3:7] = [math.cos(-0.15), 0.0, math.sin(-0.15), 0.0]
    p = world.pose()
    assert (p.pitch, p.roll, p.yaw) == pytest.approx((0.3, 0.0, 0.0))
    assert p.up_z == pytest.approx(math.cos(0.3))
    q[3:7] = [math.cos(0.6), 0.0, 0.0, math.sin(0.6)]
    assert world.pose().yaw == pytest.approx(1.2)
    q[3:7] = [0.0, 1.0, 0.0, 0.0]  # upside down
    assert world.pose().up_z == pytest.approx(-1.0)


def test_robot_asset_demo_scene_loads_and_stands_still_at_home():
    model = mujoco.MjModel.from_xml_path(str(ROBOT_XML.parent / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    start = data.qpos[:3].copy()
    mujoco.mj_step(model, data, nstep=int(1.0 / model.opt.timestep))
    assert not data.warning.number.any()
    assert np.hypot(*(data.qpos[:2] - start[:2])) < 1e-3
    assert data.qpos[2] == pytest.approx(0.07, abs=2e-3)  # on its wheels, axle at wheel radius
    assert model.nu == 2 and (model.actuator_ctrlrange[:, 1] > 0).all()
    assert {model.sensor(i).name for i in range(model.nsensor)} >= {"imu_gyro", "imu_accel",
                                                                    "imu_quat"}


def test_scene_home_key_puts_the_robot_at_the_start_facing_the_goal():
    sc = parse_scenario(HILLS)
    model = build_spec(sc).compile()
    home = model.key("robot/home")
    assert np.allclose(home.qpos, model.qpos0)
    assert np.allclose(home.qpos[:2], sc.start)
    yaw = 2 * math.atan2(home.qpos[6], home.qpos[3])
    assert yaw == pytest.approx(math.atan2(13.0 - 1.0, 10.0 - 1.0))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, home.id)
    mujoco.mj_step(model, data, nstep=250)
    assert not data.warning.number.any()
    assert np.hypot(*(data.qpos[:2] - sc.start)) < 0.05
