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
    (_with(colour="red"), "scenario: unknown key 'colour' (expected one of: description, goal, "
     "local, map, movers, name, planner, prediction, robot, sensor, sim, start)"),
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
     "back_and_forth, waypoints, polynomial)"),
    (_with(movers=[{"name": "m", "motion": {"kind": "linear", "start": [5.0, 5.0]}}]),
     "scenario: mover 'm' motion: missing required key 'velocity'"),
    (_with(movers=[{"name": "m", "motion": {"kind": "linear", "start": [1.2, 1.0], "velocity": [1.0, 0.0]}}]),
     "scenario: mover 'm' starts on the robot at (1.2, 1)"),
    (_with(map__obstacles={"random": {"count": 500}}),
     "scenario: [map.obstacles.random] count 500 exceeds the 82 free nodes"),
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
