"""Scene generators: seeded, feasible by the planner's judgement, and loud when they cannot be."""

import dataclasses
import math

import numpy as np
import pytest
from scipy import ndimage

from maapf_mj.bench.barn import BARN_LEVELS, barn_raw, barn_scenario, load_barn_fields
from maapf_mj.bench.crowd import CROWD_LEVELS, crowd_scenario, replay_track
from maapf_mj.bench.generate import (
    RANDOM_LEVELS, InfeasibleScenarioError, check_feasible, random_scenario, shortest_path,
)
from maapf_mj.motion import Replay
from maapf_mj.bench.suites import make_scenario
from maapf_mj.errors import ScenarioError
from maapf_mj.scenario import parse_scenario


def _assert_feasible(gen):
    s = gen.scenario
    # the planner finds a path; its length is at least the straight line
    path = shortest_path(s.grid_map, s.start, s.goal, s.name)
    assert gen.reference_length >= math.dist(s.start, s.goal) - s.grid_map.spacing
    assert np.allclose(path[0, :2], np.asarray(s.grid_map.world_to_node(s.start))[::-1] * s.grid_map.spacing)
    assert check_feasible(s, min_distance=0.0) == pytest.approx(gen.reference_length)
    assert len(gen.rejected) == gen.attempts - 1


@pytest.mark.parametrize("level", ["easy", "medium", "hard"])
def test_random_scenes_are_seeded_and_feasible(level):
    params = RANDOM_LEVELS[level]
    for seed in range(4):
        a, b = random_scenario(seed, params), random_scenario(seed, params)
        assert a.scenario.movers == b.scenario.movers and a.scenario.obstacles == b.scenario.obstacles
        assert np.array_equal(a.scenario.terrain.heights, b.scenario.terrain.heights)
        assert len(a.scenario.movers) == params.movers
        sx, sy = a.scenario.terrain.size_xy
        assert math.dist(a.scenario.start, a.scenario.goal) >= params.min_separation * math.hypot(sx, sy)
        _assert_feasible(a)
    assert random_scenario(0, params).scenario.movers != random_scenario(1, params).scenario.movers


def test_rejected_attempts_are_regenerated_with_their_reason():
    gens = [random_scenario(s, RANDOM_LEVELS["hard"], name="random-hard") for s in range(10)]
    retried = [g for g in gens if g.attempts > 1]
    assert retried, "expected some hard seed to need a second attempt"
    for g in retried:
        assert all(r.startswith("random-hard-") and "no path" in r for r in g.rejected)
        _assert_feasible(g)


def test_infeasible_generation_is_rejected_with_reason():
    walls = dataclasses.replace(RANDOM_LEVELS["medium"], obstacle_density=0.5)
    with pytest.raises(InfeasibleScenarioError,
                       match=r"^random-7: no feasible scenario in 3 attempts; last reason: "
                             r"random-7\.2: no path from \(\d+, \d+\) to \(\d+, \d+\)$"):
        random_scenario(7, walls, max_attempts=3)


def _corridor(movers):
    """A 3-row corridor (rows 0 and 4 walled) from x = 1 to x = 13."""
    walls = [[float(c), float(r)] for c in range(15) for r in (0, 4)]
    return parse_scenario({"name": "corridor", "start": [1.0, 2.0], "goal": [13.0, 2.0],
                           "map": {"rows": 5, "cols": 15, "obstacles": {"radius": 0.5, "cylinders": walls}},
                           "movers": movers})


def test_check_feasible_reasons():
    stop_on_goal = {"name": "m", "motion": {"kind": "linear", "start": [13.0, 10.0],
                                            "velocity": [0.0, -1.0], "duration": 8.0}}
    with pytest.raises(InfeasibleScenarioError, match=r"^corridor: mover 'm' comes to rest on the goal$"):
        check_feasible(_corridor([stop_on_goal]), min_distance=1.0)
    run_at_start = {"name": "m", "motion": {"kind": "linear", "start": [4.0, 2.0], "velocity": [-1.0, 0.0]}}
    with pytest.raises(InfeasibleScenarioError, match=r"^corridor: mover 'm' reaches the start at t = 2\.4 s$"):
        check_feasible(_corridor([run_at_start]), min_distance=1.0)
    park_in_corridor = {"name": "m", "radius": 0.8, "motion": {
        "kind": "polynomial", "x_coeffs": [7.0], "y_coeffs": [9.0, -1.0], "duration": 7.0}}
    with pytest.raises(InfeasibleScenarioError, match=r"^corridor \(movers at rest\): no path from"):
        check_feasible(_corridor([park_in_corridor]), min_distance=1.0)
    with pytest.raises(InfeasibleScenarioError,
                       match=r"^corridor: start and goal are 12\.00 m apart, need ≥ 20\.00 m$"):
        check_feasible(_corridor([]), min_distance=20.0)
    assert check_feasible(_corridor([]), min_distance=1.0) == pytest.approx(12.0)


def test_unknown_suite_and_difficulty():
    with pytest.raises(ScenarioError, match=r"unknown suite 'maze' \(choose from random, barn, crowd\)"):
        make_scenario("maze", "medium", 0)
    with pytest.raises(ScenarioError, match=r"unknown difficulty 'extreme'"):
        make_scenario("random", "extreme", 0)


def test_barn_scene_matches_the_field(data_root):
    fields = load_barn_fields(data_root)
    assert fields.shape == (300, 30, 30)
    gen = barn_scenario(3, BARN_LEVELS["medium"], data_root)
    world = gen.info["world"]
    assert world == 103 + gen.attempts - 1
    s = gen.scenario
    field_cells = int(fields[world].sum())
    # field cylinders plus the side walls along the run-in and run-out rows
    assert len(s.obstacles) == field_cells + 2 * (s.map.rows - 30)
    assert s.map.spacing == pytest.approx(0.15 * BARN_LEVELS["medium"].scale)
    assert np.allclose([c.radius for c in s.obstacles], 0.075 * BARN_LEVELS["medium"].scale)
    _assert_feasible(gen)


@pytest.mark.parametrize("scale, neighbours", [(1.05, 8), (1.5, 8), (1.59, 8), (1.65, 4), (2.9, 4)])
def test_barn_blocked_mask_follows_the_documented_rule(data_root, scale, neighbours):
    """Below scale 1.6 the 0.22 m robot is blocked next to any occupied cell (8 neighbours, the
    Jackal's rule); above, only by edge neighbours."""
    field = load_barn_fields(data_root)[150]
    s = parse_scenario(barn_raw(field, scale, "b"))
    occ = np.zeros(s.terrain.shape, dtype=bool)
    for c in s.obstacles:
        occ[round(c.y / s.map.spacing), round(c.x / s.map.spacing)] = True
    footprint = np.ones((3, 3), bool) if neighbours == 8 else ndimage.generate_binary_structure(2, 1)
    assert np.array_equal(s.grid_map.blocked, ndimage.binary_dilation(occ, footprint))


def test_replay_track_keeps_recorded_timing():
    times = np.array([2.0, 2.4, 2.8, 3.2, 3.6, 4.0])
    xy = np.array([[0, 0], [0.5, 0], [0.5, 0], [0.5, 0], [1.0, 0], [1.5, 0]], dtype=float)  # stop-and-go
    track = replay_track(times, xy, t_end=10.0)
    assert np.allclose(track.position(times), xy)
    mean_speed = 1.5 / 2.0
    assert np.allclose(track.position(0.0), [-2.0 * mean_speed, 0.0])  # walked in along +x
    assert np.allclose(track.position(10.0), [1.5 + 6.0 * mean_speed, 0.0])  # walks on
    with pytest.raises(ValueError, match=r"^track times must increase strictly$"):
        Replay(times=(0.0, 0.0), points=((0.0, 0.0), (1.0, 0.0)))
    with pytest.raises(ValueError, match=r"^a track needs ≥ 2 times and as many \[x, y\] points"):
        Replay(times=(0.0,), points=((0.0, 0.0),))


def test_crowd_scene_replays_pedestrians(data_root):
    params = CROWD_LEVELS["medium"]
    for seed in range(3):
        gen = crowd_scenario(seed, params, data_root)
        s = gen.scenario
        assert params.min_movers <= len(s.movers) <= params.max_movers
        assert gen.info["recording"] in params.scenes
        assert all(isinstance(m.motion, Replay) for m in s.movers)
        assert not s.obstacles
        _assert_feasible(gen)
    again = crowd_scenario(2, params, data_root)
    assert again.scenario.movers == gen.scenario.movers
