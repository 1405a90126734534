"""Stall handling: the improved A* on the local map finds the way the improved field cannot."""

from __future__ import annotations

import numpy as np
import pytest

from maapf_mj.gridmap import Cylinder, GridMap
from maapf_mj.local.apf import ApfParams, plan_local_path
from maapf_mj.local.local_astar import local_grid, plan_local_astar, plan_local_astar_clear
from maapf_mj.planning import IMPROVED, TRADITIONAL
from maapf_mj.terrain import flat_terrain, hills_terrain

ROBOT = 0.22
# a cup open to the west around the straight line to the goal: the field is trapped inside it
CUP = np.array([[2.0 + 0.5 * np.cos(a), 2.5 * np.sin(a), 0.3] for a in np.linspace(-1.4, 1.4, 9)]
               + [[2.5, 0.0, 0.3]])
START, GOAL = np.array([0.0, 0.0]), np.array([5.0, 0.0])


def _dense(points: np.ndarray, step: float = 0.01) -> np.ndarray:
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(int(np.ceil(np.hypot(*(b - a)) / step)), 1)
        out.append(a + (b - a) * np.linspace(0, 1, n + 1)[1:, None])
    return np.vstack(out)


def _gaps(points, obstacles):
    p = _dense(points)
    return np.hypot(p[:, None, 0] - obstacles[None, :, 0], p[:, None, 1] - obstacles[None, :, 1]) \
        - obstacles[None, :, 2] - ROBOT


def test_a_stall_of_the_field_is_resolved_by_the_local_astar():
    terrain = flat_terrain(41, 41, 0.25)
    trapped = plan_local_path(START + 10, GOAL + 10, CUP + [10, 10, 0], ApfParams(), margin=ROBOT)
    assert trapped.status == "stuck"
    lp = plan_local_astar(START + 10, GOAL + 10, CUP + [10, 10, 0], terrain, ROBOT, IMPROVED,
                          radius=5.0)
    assert lp is not None and lp.status == "reached"
    np.testing.assert_array_equal(lp.points[0], START + 10)
    np.testing.assert_array_equal(lp.points[-1], GOAL + 10)
    # collision-free all along (the grid keeps ≥ 0 clearance at its nodes; between nodes an
    # 8-connected step of 0.1 m can cut a cylinder's rim by at most a few mm)
    assert _gaps(lp.points, CUP + [10, 10, 0]).min() > -0.01
    # it goes round the cup: no shorter than the shortest grid path (traditional A*, F1 only)
    # round it, which itself is longer than the straight line through the cup
    shortest = plan_local_astar(START + 10, GOAL + 10, CUP + [10, 10, 0], terrain, ROBOT,
                                TRADITIONAL, radius=5.0)
    assert 5.0 + 1.0 < shortest.length <= lp.length + 1e-9


def test_the_local_astar_has_no_path_out_of_a_closed_ring():
    ring = np.array([[2.0 * np.cos(a), 2.0 * np.sin(a), 0.5] for a in np.linspace(0, 2 * np.pi, 16, endpoint=False)])
    terrain = flat_terrain(41, 41, 0.25)
    assert plan_local_astar([5.0, 5.0], [9.0, 5.0], ring + [5, 5, 0], terrain, ROBOT, IMPROVED,
                            radius=5.0) is None


def test_a_start_inside_a_footprint_snaps_to_the_nearest_free_cell():
    terrain = flat_terrain(41, 41, 0.25)
    footprint = np.array([[5.1, 5.0, 0.2]])  # the robot stands 0.1 m from its centre
    lp = plan_local_astar([5.0, 5.0], [9.0, 5.0], footprint, terrain, ROBOT, IMPROVED, radius=5.0)
    assert lp is not None
    np.testing.assert_array_equal(lp.points[0], [5.0, 5.0])
    assert np.hypot(*(lp.points[1] - [5.0, 5.0])) <= 0.5 + 1e-9  # the snap distance


def test_the_local_grid_is_the_map_around_the_robot():
    terrain = hills_terrain(21, 21, 1.0, amplitude=1.0, seed=3)
    obs = np.array([[6.0, 7.0, 0.3], [2.0, 2.0, 0.4]])
    grid = local_grid([6.0, 6.0], 5.0, obs, terrain, ROBOT, spacing=0.1, cutoff=1.0,
                      bounds=((0.0, 0.0), (20.0, 20.0)))
    gm = grid.grid_map
    np.testing.assert_allclose(grid.origin, [1.0, 1.0])
    assert gm.shape == (101, 101)
    nodes = np.argwhere(np.ones(gm.shape, dtype=bool))[::97]
    xy = grid.to_world(nodes)
    np.testing.assert_allclose(gm.terrain.heights[nodes[:, 0], nodes[:, 1]], terrain.height_at(*xy.T))
    full = GridMap.from_cylinders(gm.terrain, [Cylinder(x - 1, y - 1, r) for x, y, r in obs], ROBOT)
    np.testing.assert_array_equal(gm.blocked, full.blocked)
    near = full.dmin <= 1.0
    np.testing.assert_allclose(gm.dmin[near], full.dmin[near], atol=1e-12)
    assert np.all(gm.dmin[~near] > 1.0 - 1e-12)


@pytest.mark.parametrize("cutoff", [0.3, 1.0, 2.5])
def test_a_clearance_cutoff_keeps_every_distance_within_it(cutoff):
    rng = np.random.default_rng(7)
    cyl = [Cylinder(*rng.uniform(-1, 9, 2), rng.uniform(0.1, 0.6)) for _ in range(30)]
    terrain = flat_terrain(81, 61, 0.125)
    full = GridMap.from_cylinders(terrain, cyl, ROBOT)
    cut = GridMap.from_cylinders(terrain, cyl, ROBOT, cutoff=cutoff)
    near = full.dmin <= cutoff
    np.testing.assert_allclose(cut.dmin[near], full.dmin[near], atol=1e-12)
    assert np.all(cut.dmin[~near] > cutoff - 1e-12)
    np.testing.assert_array_equal(cut.blocked, full.blocked)


@pytest.mark.parametrize("offset", [(0.037, 0.037), (-0.04, 0.02), (0.0, 0.049), (0.01, -0.03)])
def test_the_local_astar_path_never_turns_back_at_the_robot(offset):
    """The robot stands between grid nodes: the path leaves from the node nearest to it, never
    from one behind it (a hairpin at the start, which a path follower cannot get out of)."""
    terrain = flat_terrain(41, 41, 0.25)
    start = np.array([3.6, 2.5]) + offset
    goal = np.array([7.6, 6.5])
    lp = plan_local_astar(start, goal, np.empty((0, 3)), terrain, ROBOT, IMPROVED, radius=5.0)
    heading = goal - start
    assert np.all((lp.points[1:] - start) @ heading > 0)


def _wall(gap: float) -> np.ndarray:
    """Cylinders (r 0.2 m, 0.3 m apart) along x = 5 m across the map but for one passage at
    y = 5 m, ``gap`` m wide between the cylinders' edges."""
    ys = np.arange(-2.0, 12.0, 0.3)
    half = 0.5 * gap + 0.2
    ys = np.concatenate([ys[ys < 5.0 - half], [5.0 - half, 5.0 + half], ys[ys > 5.0 + half]])
    return np.column_stack([np.full(len(ys), 5.0), ys, np.full(len(ys), 0.2)])


@pytest.mark.parametrize("gap", [1.0, 0.6])
def test_stall_margin_keeps_clear_of_static_cylinders_where_the_passage_allows(gap):
    """A 1 m passage leaves the 0.22 m robot 0.28 m a side: a margin of 0.15 m is kept. A 0.6 m
    one leaves 0.08 m: the path goes through it anyway, planned again without the margin."""
    terrain = flat_terrain(41, 41, 0.25)
    wall = _wall(gap)
    start, goal = np.array([2.0, 4.2]), np.array([8.0, 4.2])  # the straight line hits the wall
    plain = plan_local_astar(start, goal, wall, terrain, ROBOT, TRADITIONAL, radius=5.0)
    clear = plan_local_astar_clear(start, goal, wall, np.empty((0, 3)), terrain, ROBOT,
                                   TRADITIONAL, margin=0.15, radius=5.0)
    assert plain is not None and clear is not None and clear.status == "reached"
    assert 0.0 < _gaps(plain.points, wall).min() < 0.1  # the shortest path passes close by
    if gap == 1.0:
        assert _gaps(clear.points, wall).min() > 0.15 - 0.02
    else:
        np.testing.assert_array_equal(clear.points, plain.points)
    # the margin is the static cylinders' only: a footprint just as close is not grown
    footprint = np.array([[5.0, 5.0 - 0.5 * gap - 0.2, 0.2]])  # the passage's lower edge
    rest = wall[np.abs(wall[:, 1] - footprint[0, 1]) > 1e-9]
    with_fp = plan_local_astar_clear(start, goal, rest, footprint, terrain, ROBOT, TRADITIONAL,
                                     margin=0.15, radius=5.0)
    assert with_fp is not None
    assert _gaps(with_fp.points, footprint).min() < 0.1


def test_a_local_astar_path_runs_from_the_start_to_the_goal_and_is_never_shorter_than_the_line():
    """What ``commit_shorter`` relies on to skip the search when even the straight line to the
    local goal is too long: every local A* path begins at the robot and ends at the goal
    exactly, so its length (as ``LocalPath.length`` computes it) is at least their distance —
    on random maps with random starts and goals between the cells, snapped ones included."""
    rng = np.random.default_rng(3)
    terrain = hills_terrain(41, 41, amplitude=1.0, length_scale=3.0, seed=2, spacing=0.25)
    found = 0
    for _ in range(40):
        start, goal = rng.uniform(0.5, 9.5, 2), rng.uniform(0.5, 9.5, 2)
        obstacles = np.column_stack([rng.uniform(0, 10, (12, 2)), rng.uniform(0.1, 0.4, 12)])
        lp = plan_local_astar(start, goal, obstacles, terrain, ROBOT, IMPROVED, radius=5.0)
        if lp is None:
            continue
        found += 1
        assert np.array_equal(lp.points[0], start) and np.array_equal(lp.points[-1], goal)
        assert lp.length >= np.hypot(*(goal - start))
    assert found >= 20
