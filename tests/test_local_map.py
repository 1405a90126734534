"""The local map (static cylinders in the detection disc + predicted footprints) and the local
goal rules of docs/spec.md §5.4."""

from __future__ import annotations

import numpy as np

from maapf_mj.local.localmap import build_local_map, comes_within, local_goal, reachable

PATH = np.column_stack([np.arange(11.0), np.zeros(11)])  # nodes (0, 0) … (10, 0)


def test_local_map_keeps_cylinders_that_reach_into_the_disc():
    static = np.array([[0.0, 5.2, 0.3], [0.0, 5.4, 0.3], [9.0, 0.0, 0.5], [-3.0, -3.0, 1.0]])
    predicted = {"a": (np.array([[4.0, 3.0], [5.0, 1.0], [9.0, 9.0]]), 0.4)}
    lm = build_local_map([0.0, 0.0], 5.0, static, predicted)
    # (0, 5.2, 0.3) reaches to 4.9 ≤ 5; (0, 5.4) reaches to 5.1 > 5; (9, 0) is far; (-3,-3) is in
    np.testing.assert_allclose(lm.obstacles[:lm.n_static], static[[0, 3]])
    np.testing.assert_allclose(lm.predicted, [[4.0, 3.0, 0.4], [5.0, 1.0, 0.4]])
    assert lm.owners == ("a", "a")
    assert lm.radius == 5.0
    assert not lm.obstacles.flags.writeable


def test_local_map_without_anything():
    lm = build_local_map([1.0, 1.0], 3.0, np.empty((0, 3)), {})
    assert lm.obstacles.shape == (0, 3)
    assert lm.n_static == 0


def test_local_goal_is_the_first_node_ahead_at_the_detection_radius():
    assert local_goal(PATH, 0, [0.0, 0.0], 5.0, np.empty((0, 3))) == 5
    assert local_goal(PATH, 0, [2.3, 0.0], 5.0, np.empty((0, 3))) == 8
    # progress: nodes behind the robot's progress never count, even when far enough
    assert local_goal(PATH, 6, [6.0, 0.0], 3.0, np.empty((0, 3))) == 9


def test_local_goal_skips_nodes_in_a_predicted_footprint():
    footprints = np.array([[5.0, 0.3, 0.4], [6.2, 0.0, 0.4]])
    # 5 is inside the first (0.3 < 0.4), 6 inside the second (0.2 < 0.4), 7 is 0.8 from it
    assert local_goal(PATH, 0, [0.0, 0.0], 5.0, footprints) == 7
    # grown by the robot's radius, 7 is inside too (0.8 < 0.4 + 0.5)
    assert local_goal(PATH, 0, [0.0, 0.0], 5.0, footprints, margin=0.5) == 8


def test_local_goal_falls_back_to_the_global_goal():
    assert local_goal(PATH, 8, [8.0, 0.0], 5.0, np.empty((0, 3))) == 10
    footprints = np.array([[10.0, 0.0, 0.5]])
    assert local_goal(PATH, 4, [4.0, 0.0], 5.0, np.column_stack([PATH[5:], np.full(6, 0.6)])) == 10
    assert local_goal(PATH, 9, [9.0, 0.0], 0.5, footprints) == 10


def test_space_time_footprints_drop_what_the_robot_cannot_reach_in_time():
    # a mover 4 m ahead crossing the robot's way at 0.5 m/s; the robot (0.5 m/s) at the origin
    times = np.arange(10.0)
    pos = np.column_stack([np.full(10, 4.0), -2.0 + 0.5 * times])
    keep = reachable(pos, times, 0.25, [0.0, 0.0], speed=0.5, robot_radius=0.22, margin=0.5)
    dist = np.hypot(*pos.T)
    reach = 0.5 * times + 0.22 + 0.25 + 0.5 + 0.25
    np.testing.assert_array_equal(keep, dist <= reach)
    # now (4.5 m away) and 1 s ahead (4.3 m away, reach 1.72 m) it cannot be there: dropped
    assert not keep[0] and not keep[1]
    # from 7 s on (reach 4.72 m) the robot could be anywhere near the crossing: kept
    assert keep[7:].all()


def reachable_reference(positions, times, radius, robot_xy, *, speed, robot_radius, margin):
    """The numpy formula the kernel of :func:`reachable` replaced (the oracle)."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    tau = np.maximum(np.asarray(times, dtype=np.float64).reshape(-1), 0.0)
    if len(pos) == 0:
        return np.zeros(0, dtype=bool)
    step = np.hypot(*np.diff(pos, axis=0).T)
    half = 0.5 * np.minimum(np.concatenate([[np.inf], step]), np.concatenate([step, [np.inf]]))
    half = np.where(np.isfinite(half), half, 0.0)
    dist = np.hypot(*(pos - np.asarray(robot_xy, dtype=np.float64).reshape(2)).T)
    return dist <= speed * tau + robot_radius + radius + margin + half


def test_space_time_footprints_are_the_numpy_formula_bit_for_bit():
    rng = np.random.default_rng(3)
    for k in range(600):
        n = int(rng.integers(0, 25))
        step = rng.choice([0.0, 0.05, 0.5, 3.0])  # standing, walking, running; repeated samples
        pos = np.cumsum(rng.normal(0.0, step, (n, 2)), axis=0) + rng.uniform(-3, 3, 2)
        times = np.arange(n) * rng.choice([0.1, 0.5, 1.0]) - rng.uniform(0, 1)  # some past ones
        robot = rng.uniform(-3, 3, 2)
        kw = dict(speed=float(rng.uniform(0, 1)), robot_radius=float(rng.uniform(0, 0.4)),
                  margin=float(rng.choice([0.0, 0.2])))
        radius = float(rng.uniform(0.1, 0.5))
        got = reachable(pos, times, radius, robot, **kw)
        assert got.dtype == bool
        np.testing.assert_array_equal(got, reachable_reference(pos, times, radius, robot, **kw))
        if n:  # the robot on a sample, standing still
            kw["speed"] = 0.0
            np.testing.assert_array_equal(reachable(pos, times, radius, pos[-1], **kw),
                                          reachable_reference(pos, times, radius, pos[-1], **kw))


def test_comes_within_is_the_numpy_formula_bit_for_bit():
    # The navigator's "is the path ahead threatened / the local path blocked" test; the
    # clearance is set to the exact smallest gap (a tie counts) and to the float just below it,
    # and some points share a coordinate with a cylinder (hypot = |dx|: the kernel's cheap
    # |dx|, |dy| test that skips far pairs is then tight).
    rng = np.random.default_rng(5)
    for trial in range(1200):
        pts = rng.uniform(-5, 5, (int(rng.integers(0, 12)), 2))
        k = int(rng.integers(0, 8))
        cyl = np.column_stack([rng.uniform(-5, 5, (k, 2)), rng.uniform(0.1, 0.6, k)])
        if k and len(pts) and trial % 2:
            axis = trial // 2 % 2
            pts[::2, axis] = cyl[rng.integers(0, k, len(pts[::2])), axis]
        margin = float(rng.choice([0.0, 0.22]))
        d = np.hypot(pts[:, None, 0] - cyl[None, :, 0], pts[:, None, 1] - cyl[None, :, 1])
        gaps = d - cyl[None, :, 2] - margin
        tight = float(gaps.min()) if gaps.size else 0.0
        for clearance in (tight, np.nextafter(tight, -np.inf), float(rng.uniform(-1, 3))):
            assert comes_within(pts, cyl, margin, clearance) == bool(np.any(gaps <= clearance))


def test_space_time_footprints_keep_a_fast_movers_whole_segment():
    # a pedestrian at 3 m/s: samples 3 m apart; half a step (1.5 m) widens each footprint
    times = np.array([0.0, 1.0, 2.0])
    pos = np.array([[6.0, 0.0], [3.0, 0.0], [0.0, 0.0]])
    keep = reachable(pos, times, 0.25, [0.0, 0.0], speed=0.5, robot_radius=0.22, margin=0.0)
    # at 1 s it is 3 m away: beyond the reach 0.5 + 0.47 but within it + 1.5 m (half its step)
    np.testing.assert_array_equal(keep, [False, False, True])
    assert reachable(pos[1:2], times[1:2], 0.25, [1.0, 0.0], speed=0.5, robot_radius=0.22,
                     margin=0.0).tolist() == [False]  # alone, without neighbours: no widening
    keep_near = reachable(pos, times, 0.25, [1.5, 0.0], speed=0.5, robot_radius=0.22, margin=0.0)
    assert keep_near[1]  # 1.5 m ≤ 0.5 + 0.47 + 1.5
