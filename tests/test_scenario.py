"""Scenario files: every shipped one loads; bad ones fail with one precise message."""

import copy
import textwrap

import numpy as np
import pytest

from conftest import SIM
from maapf_mj.errors import ScenarioError
from maapf_mj.scenario import load_scenario, parse_scenario

BASE = {
    "start": [1.0, 1.0],
    "goal": [8.0, 8.0],
    "map": {"rows": 10, "cols": 10, "obstacles": {"cylinders": [[4.0, 4.0]]}},
}


def _with(**changes):
    raw = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        node = raw
        *parents, leaf = dotted.split("__")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return raw


@pytest.mark.parametrize("path", sorted(SIM.glob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_scenario_loads(path):
    s = load_scenario(path)
    assert s.grid_map.shape == s.terrain.shape
    assert not s.grid_map.blocked[s.grid_map.world_to_node(s.start)]


def test_paper_static_scenario_matches_the_paper_setup():
    s = load_scenario(SIM / "paper_static.toml")
    assert s.terrain.shape == (21, 21) and s.start == (1.0, 1.0) and s.goal == (20.0, 20.0)
    assert len(s.obstacles) == 92
    centres = {(c.x, c.y) for c in s.obstacles}
    assert len(centres) == 92 and all(float(x).is_integer() and float(y).is_integer() for x, y in centres)
    again = load_scenario(SIM / "paper_static.toml")
    assert [(c.x, c.y) for c in again.obstacles] == [(c.x, c.y) for c in s.obstacles]


@pytest.mark.parametrize("raw, message", [
    (_with(colour="red"), "scenario: unknown key 'colour' (expected one of: description, dwa, "
     "goal, local, map, movers, mppi, name, planner, prediction, robot, sensor, sim, start)"),
    ({k: v for k, v in BASE.items() if k != "goal"}, "scenario: missing required key 'goal'"),
    (_with(map__rowz=3), "scenario: [map]: unknown key 'rowz' (expected one of: rows, cols, "
     "spacing, terrain, obstacles)"),
    (_with(map__rows="ten"), "scenario: [map] rows: expected an integer, got 'ten'"),
    (_with(robot__radius=-1.0), "scenario: [robot]: radius must be > 0, got -1.0"),
    (_with(sensor__detection_radius=0.0), "scenario: [sensor]: detection_radius must be > 0 m, got 0.0"),
    (_with(sim__timestep=0.0), "scenario: [sim]: timestep must be > 0, got 0.0"),
    (_with(sim__control_rate=-5.0), "scenario: [sim]: control_rate must be > 0, got -5.0"),
    (_with(map__terrain={"kind": "lava"}), "scenario: [map] terrain kind: expected one of "
     "'flat', 'hills', 'npy', got 'lava'"),
    (_with(start=[1.0]), "scenario: start: expected 2 values, got 1"),
    (_with(start=[30.0, 1.0]), "scenario: start (30, 1) is off the map [0, 9] × [0, 9]"),
    (_with(goal=[4.1, 4.0]), "scenario: goal (4.1, 4) is inside an obstacle"),
    (_with(movers=[{"name": "m", "radius": 0.4}]), "scenario: mover 'm' has no motion"),
    (_with(movers=[{"name": "m", "motion": {"kind": "teleport"}}]),
     "scenario: mover 'm': unknown motion kind 'teleport' (expected one of: linear, "
     "back_and_forth, waypoints, polynomial, replay)"),
    (_with(movers=[{"name": "m", "motion": {"kind": "linear", "start": [5.0, 5.0]}}]),
     "scenario: mover 'm' motion: missing required key 'velocity'"),
    (_with(movers=[{"name": "m", "motion": {"kind": "linear", "start": [1.2, 1.0], "velocity": [1.0, 0.0]}}]),
     "scenario: mover 'm' starts on the robot at (1.2, 1)"),
    (_with(map__obstacles={"random": {"count": 500}}),
     "scenario: [map.obstacles.random] count 500 exceeds the 82 free nodes"),
    (_with(sim__seed=-1), "scenario: [sim]: seed must be ≥ 0, got -1"),
    (_with(map__terrain={"kind": "hills", "seed": -1}),
     "scenario: [map] terrain: seed must be ≥ 0, got -1"),
    (_with(map__obstacles={"random": {"count": 3, "seed": -2}}),
     "scenario: [map] obstacles random: seed must be ≥ 0, got -2"),
    (_with(map__obstacles={"random": {"count": 3, "keep_clear": -1.0}}),
     "scenario: [map] obstacles random: keep_clear must be ≥ 0, got -1.0"),
    (_with(movers=[{"name": "m", "height": 0.0, "motion": {"kind": "linear", "start": [5.0, 5.0],
                                                           "velocity": [1.0, 0.0]}}]),
     "scenario: mover 'm': height must be > 0 m, got 0.0"),
    (_with(sim__timestep=10.0), "scenario: [sim]: control_rate 50 Hz is faster than the physics "
     "step 10 s allows"),
    (_with(sensor__rate=100.0), "scenario: [sensor] rate 100 Hz is faster than the control rate 50 Hz"),
    (_with(map__rows=100_000, map__cols=100_000), "scenario: [map]: a 100000×100000 map has "
     "10,000,000,000 nodes (about 6 TB to plan and simulate on); the limit is 4,000,000 nodes"),
    (_with(map__rows=1000, map__cols=1000, map__obstacles={"random": {"count": 1_000_000}}),
     "scenario: [map] obstacles: 1,000,000 cylinders asked for; the limit is 200,000"),
    (_with(sim__duration=1e9), "scenario: [sim] duration 1e+09 s is 50,000,000,000 control ticks "
     "at 50 Hz; the limit is 5,000,000 ticks"),
    (_with(sensor__lidar_rays=10**9), "scenario: [sensor]: lidar_rays must be between 8 and "
     "100,000, got 1,000,000,000"),
    (_with(prediction__particles=2 * 10**9), "scenario: [prediction]: particles must be between 2 "
     "and 1,000,000, got 2,000,000,000"),
])
def test_bad_scenarios_fail_with_one_precise_message(raw, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw)
    assert str(info.value) == message


def test_file_errors_name_the_file(tmp_path):
    with pytest.raises(ScenarioError, match=r"^scenario file not found: .*nope\.toml$"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("start = [1, 1\n")
    with pytest.raises(ScenarioError, match=r"^.*bad\.toml: not valid TOML: "):
        load_scenario(bad)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"name = 1\n\xff\xfe\x00")
    with pytest.raises(ScenarioError, match=rf"^{binary}: not a text file \(byte 9 is not UTF-8\)$"):
        load_scenario(binary)


def test_a_scenario_file_over_the_size_limit_is_refused_before_parsing(tmp_path):
    """10⁶ explicit cylinders: 15 MB of TOML, which tomllib alone takes ~10 s to parse."""
    big = tmp_path / "big.toml"
    big.write_text('start = [0.0, 0.0]\ngoal = [20.0, 20.0]\n[map]\nrows = 21\ncols = 21\n'
                   '[map.obstacles]\ncylinders = [' + ",".join(["[10.125, 10.125]"] * 1_000_000)
                   + "]\n")
    with pytest.raises(ScenarioError, match=rf"^{big}: the file is 17.0 MB; the limit is 8 MB$"):
        load_scenario(big)


def test_npy_terrain_is_read_relative_to_the_file(tmp_path):
    z = np.linspace(0, 1, 100).reshape(10, 10)
    np.save(tmp_path / "z.npy", z)
    (tmp_path / "s.toml").write_text(textwrap.dedent("""
        start = [1, 1]
        goal = [8, 8]
        [map]
        rows = 10
        cols = 10
        [map.terrain]
        kind = "npy"
        path = "z.npy"
    """))
    s = load_scenario(tmp_path / "s.toml")
    np.testing.assert_array_equal(s.terrain.heights, z)
    z[3, 3] = np.nan
    np.save(tmp_path / "z.npy", z)
    with pytest.raises(ScenarioError, match=r"\[map.terrain\] terrain has a non-finite height at node \(3, 3\)$"):
        load_scenario(tmp_path / "s.toml")
