"""MuJoCo episodes: Table 4, tracking on hills, the hook, bad input (collisions and determinism:
tests/test_plants.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import SIM
from maapf_mj.cli import main
from maapf_mj.control import PathTracker, TrackerParams
from maapf_mj.errors import ScenarioError
from maapf_mj.loop import run_episode
from maapf_mj.mujoco_sim import World
from maapf_mj.mujoco_sim.plant import drive_from_model
from maapf_mj.scenario import load_scenario, parse_scenario

TABLE4 = SIM / "paper_table4.toml"


def run_mujoco_episode(scenario, **kw):
    return run_episode(scenario, plant="mujoco", **kw)


def _crossing(**extra):
    """A flat corridor whose straight route a mover crosses just when the robot gets there."""
    return parse_scenario({
        "name": "crossing", "map": {"rows": 11, "cols": 21}, "start": [1.0, 5.0],
        "goal": [19.0, 5.0],
        "movers": [{"name": "walker", "radius": 0.4, "motion": {
            "kind": "linear", "start": [10.0, -0.4], "velocity": [0.0, 0.3]}}], **extra})


@pytest.fixture(scope="module")
def table4():
    return load_scenario(TABLE4)


def test_table4_maapf_reaches_the_goal_without_collision(table4):
    s = run_mujoco_episode(table4, method="maapf", predictor="ar", seed=0)
    assert s.outcome == "reached", s.as_dict()
    assert s.collisions == 0 and s.min_clearance > 0.0
    assert np.hypot(s.final_xy[0] - 20.0, s.final_xy[1] - 20.0) <= table4.local.goal_tolerance
    assert s.local_plans > 0
    # Every predictor ran on the same observations and was scored against the true futures.
    assert set(s.predictor_errors) == {"ar", "kf", "pf", "cv"}
    assert len({e.n for e in s.predictor_errors.values()}) == 1
    assert all(e.n > 0 and 0 < e.ade <= e.fde for e in s.predictor_errors.values())
    assert s.path_length >= math.dist(table4.start, table4.goal)
    assert s.real_time_factor > 0 and s.end == "reached"


def test_table4_maapf_reaches_without_collision_seeing_through_the_lidar(table4):
    lidar = table4.with_overrides(sensor=dataclasses.replace(table4.sensor, mode="lidar"))
    s = run_mujoco_episode(lidar, method="maapf", seed=0)
    assert s.outcome == "reached" and s.collisions == 0, s.as_dict()
    assert s.local_plans > 0 and all(e.n > 0 for e in s.predictor_errors.values())


def test_tracker_follows_a_known_path_over_hills_with_bounded_cross_track_error():
    sc = parse_scenario({"map": {"rows": 16, "cols": 16, "terrain": {
        "kind": "hills", "amplitude": 1.5, "length_scale": 2.5, "seed": 7}},
        "start": [1.0, 1.0], "goal": [14.0, 14.0]})
    path = np.array([[1, 1], [6, 1], [6, 6], [11, 4], [14, 9], [9, 13], [14, 14]], dtype=float)
    world = World(sc)
    world.reset(0.0)
    drive, tracker = drive_from_model(world), PathTracker(TrackerParams(cruise_speed=0.5))
    dt, xte, pitch, done = 0.02, [], [], None
    for tick in range(int(120 / dt)):
        pose = world.pose()
        cmd = tracker.command(path, pose.xyz[:2], pose.yaw, pitch=pose.pitch)
        if cmd.at_goal:
            done = tick * dt
            break
        xte.append(cmd.cross_track_error)
        pitch.append(abs(pose.pitch))
        world.set_wheels(drive.wheel_speeds(cmd.v, cmd.omega))
        world.step(10)
    assert done is not None and world.warnings() == {}
    assert math.degrees(max(pitch)) > 8  # the hills are real
    # Measured: max 0.22 m (corner cutting at the sharp turns), mean 0.039 m, pitch up to
    # 13°, at the end after 71 s.
    assert max(xte) < 0.35
    assert np.mean(xte) < 0.08


def test_climbs_the_paper_static_hills_to_the_goal():
    sc = load_scenario(SIM / "paper_static.toml")  # 6 m hills, node-to-node slopes up to 22°
    s = run_mujoco_episode(sc, method="astar")
    assert s.outcome == "reached" and s.collisions == 0, s.as_dict()
    assert s.mujoco_warnings == {}


def test_observer_sees_start_every_tick_and_end(table4):
    class Recorder:
        def __init__(self):
            self.calls, self.ticks = [], []

        def on_start(self, start):
            self.calls.append("start")
            self.world = start.world
            self.plant = start.plant

        def on_tick(self, state):
            self.ticks.append(state)

        def on_end(self, summary):
            self.calls.append("end")
            self.summary = summary

    rec = Recorder()
    sc = table4.with_overrides(sim=dataclasses.replace(table4.sim, duration=2.0))
    s = run_mujoco_episode(sc, observer=rec)
    assert rec.calls == ["start", "end"] and rec.summary is s
    assert rec.plant == "mujoco"
    model = rec.world["model"]
    assert rec.world["robot_geoms"] and all(
        model.body(model.geom_bodyid[g]).name.startswith("robot/") for g in rec.world["robot_geoms"])
    assert [t.step for t in rec.ticks] == list(range(101))
    assert rec.ticks[-1].t == pytest.approx(2.0)
    assert rec.ticks[0].detections.keys() <= {"mover1", "mover2"}
    assert all(abs(np.linalg.norm(t.robot_quat) - 1) < 1e-9 for t in rec.ticks)

    class Failing(Recorder):
        def on_tick(self, state):
            if state.step == 3:
                raise RuntimeError("logger broke")

    bad = Failing()
    with pytest.raises(RuntimeError, match="logger broke"):
        run_mujoco_episode(sc, observer=bad)
    assert bad.calls == ["start", "end"] and bad.summary is None


def _write(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text('name = "bad"\n' + text)
    return str(p)


@pytest.mark.parametrize(("toml", "message"), [
    ('start = [-1.0, 1.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 6\ncols = 6\n',
     "start (-1, 1) is off the map [0, 5] × [0, 5]"),
    ('start = [1.0, 1.0]\ngoal = [5.0, 9.0]\n[map]\nrows = 6\ncols = 6\n',
     "goal (5, 9) is off the map [0, 5] × [0, 5]"),
    ('start = [1.0, 1.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 6\ncols = 6\n[[movers]]\nname = "m"\n'
     'motion = { kind = "linear", start = [1.3, 1.0], velocity = [0.1, 0.0] }\n',
     "mover 'm' starts on the robot at (1.3, 1)"),
    ('start = [1.0, 1.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 6\ncols = 6\n[sim]\ntimestep = 0.0\n',
     "[sim]: timestep must be > 0, got 0.0"),
    ('start = [1.0, 1.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 6\ncols = 6\n[sensor]\nrate = -2.0\n',
     "[sensor]: rate must be > 0 Hz, got -2.0"),
    ('start = [1.0, 1.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 6\ncols = 6\n[sim]\ncontrol_rate = 1000.0\n',
     "control_rate 1000 Hz is faster than the physics step 0.002 s allows"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, toml, message):
    path = _write(tmp_path, toml)
    assert main(["run", path, "--robot", "mujoco", "--no-rrd"]) == 2
    out = capsys.readouterr()
    assert out.err.count("\n") == 1 and out.err.startswith("maapf: error: ")
    assert message in out.err


def test_sensor_faster_than_control_is_rejected():
    with pytest.raises(ScenarioError, match=r"^scenario: \[sensor\] rate 100 Hz is faster than "
                                            r"the control rate 50 Hz$"):
        _crossing(sensor={"rate": 100.0})


def test_a_point_robot_radius_is_raised_to_the_mujoco_footprint():
    sc = load_scenario(SIM / "paper_table3.toml")
    assert sc.robot.radius == 0.1
    class Last:
        def on_start(self, start):
            pass

        def on_tick(self, state):
            self.state = state

        def on_end(self, summary):
            pass

    last = Last()
    short = sc.with_overrides(sim=dataclasses.replace(sc.sim, duration=1.0))
    s = run_mujoco_episode(short, observer=last)
    assert s.robot_radius == pytest.approx(0.22)
    xy = last.state.robot_xyz[:2]
    assert last.state.clearance == pytest.approx(
        min(math.dist(xy, m.position(1.0)) - m.radius for m in sc.movers) - 0.22)


def test_a_robot_at_rest_that_a_pedestrian_walks_into_is_not_moving():
    """The robot creeps at 1 cm/s (below the 5 cm/s of ``moving``) and a pedestrian walks into
    it head-on at 1.5 m/s: at rest, the pedestrian closed the gap. Its velocity at the end of
    the contact's tick holds the shove (> 0.3 m/s along the line of centres), so the fault is
    judged by the velocity it entered the tick with."""
    sc = parse_scenario({
        "name": "walk-in", "map": {"rows": 11, "cols": 21}, "start": [5.0, 5.0], "goal": [19.0, 5.0],
        "robot": {"cruise_speed": 0.01}, "sim": {"duration": 6.0},
        "movers": [{"name": "walker", "radius": 0.3, "motion": {
            "kind": "linear", "start": [12.0, 5.0], "velocity": [-1.5, 0.0]}}]})
    s = run_mujoco_episode(sc, method="astar")
    assert s.collided_with[0] == "walker"
    fault = s.collision_faults[0]
    assert not fault["robot_moving"] and fault["closer"] == "obstacle"
    assert fault["robot_speed"] < 0.05 and fault["obstacle_closing"] == pytest.approx(1.5)
