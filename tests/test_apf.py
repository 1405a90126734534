"""Potential fields: forces are the negative gradients of the potentials, the improved field's
thresholds and goal behaviour, and the local planner's statuses."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from maapf_mj.local.apf import (
    ApfParams, FieldStepper, LocalPath, attractive_force, field_forces, plan_local_path, potential,
    _clip, distance, repulsive_force, same_point,
)
from maapf_mj.local.fieldkernel import hypot, inside, pairwise_sum

P = ApfParams()
OBSTACLES = np.array([[3.0, 2.0, 0.4], [4.2, 4.0, 0.3], [1.0, 4.5, 0.5]])
GOAL = np.array([6.0, 5.0])


def _numeric_gradient(fn, p: np.ndarray, h: float = 1e-6) -> np.ndarray:
    return np.array([(fn(p + e) - fn(p - e)) / (2 * h) for e in np.eye(2) * h])


def _away_from_thresholds(p: np.ndarray, margin: float, params: ApfParams) -> bool:
    rho = np.hypot(*(GOAL - p))
    gaps = np.hypot(*(OBSTACLES[:, :2] - p).T) - OBSTACLES[:, 2] - margin
    return (abs(rho - params.attract_threshold) > 1e-3 and np.all(np.abs(gaps - params.influence) > 1e-3)
            and np.all(gaps > 0.05))


@pytest.mark.parametrize("kind", ["improved", "conventional"])
@pytest.mark.parametrize("margin", [0.0, 0.2])
def test_forces_are_negative_gradients_of_the_potentials(kind, margin):
    rng = np.random.default_rng(1)
    checked = 0
    for p in rng.uniform([0, 0], [7, 6], size=(300, 2)):
        if not _away_from_thresholds(p, margin, P):
            continue
        f = field_forces(p, GOAL, OBSTACLES, P, kind, margin=margin).total
        grad = _numeric_gradient(lambda q: float(potential(q, GOAL, OBSTACLES, P, kind, margin=margin)), p)
        np.testing.assert_allclose(f, -grad, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(f).max()))
        checked += 1
    assert checked > 200


@pytest.mark.parametrize(("exponent", "length"), [(0.0, 1.0), (0.5, 1.0), (1.0, 1.0), (1.5, 5.0),
                                                  (2.0, 5.0), (3.0, 2.0)])
def test_guided_forces_are_negative_gradients_for_every_exponent(exponent, length):
    params = dataclasses.replace(P, goal_exponent=exponent, goal_length=length)
    rng = np.random.default_rng(4)
    checked = 0
    for p in rng.uniform([0, 0], [7, 6], size=(300, 2)):
        if not _away_from_thresholds(p, 0.2, params) or np.hypot(*(GOAL - p)) < 0.05:
            continue
        f = field_forces(p, GOAL, OBSTACLES, params, margin=0.2).total
        grad = _numeric_gradient(lambda q: float(potential(q, GOAL, OBSTACLES, params, margin=0.2)), p)
        np.testing.assert_allclose(f, -grad, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(f).max()))
        checked += 1
    assert checked > 200


@pytest.mark.parametrize("n_static", [0, 1, 3])
def test_a_mover_exponent_keeps_the_force_the_exact_gradient(n_static):
    """maapf+'s n = 0 for the static rows, the paper's n = 2 for the footprints after them: the
    force is still −∇U, and it is the static rows' field plus the footprints' repulsion."""
    params = dataclasses.replace(P, goal_exponent=0.0, mover_exponent=2.0)
    rng = np.random.default_rng(7)
    checked = 0
    for p in rng.uniform([0, 0], [7, 6], size=(300, 2)):
        if not _away_from_thresholds(p, 0.2, params) or np.hypot(*(GOAL - p)) < 0.05:
            continue
        f = field_forces(p, GOAL, OBSTACLES, params, margin=0.2, n_static=n_static)
        grad = _numeric_gradient(lambda q: float(potential(q, GOAL, OBSTACLES, params, margin=0.2,
                                                           n_static=n_static)), p)
        np.testing.assert_allclose(f.total, -grad, rtol=1e-5,
                                   atol=1e-6 * max(1.0, np.abs(f.total).max()))
        static = field_forces(p, GOAL, OBSTACLES[:n_static], params, margin=0.2)
        movers = repulsive_force(p, GOAL, OBSTACLES[n_static:], dataclasses.replace(
            P, goal_exponent=2.0), margin=0.2)
        np.testing.assert_allclose(f.repulsive, static.repulsive + movers, rtol=1e-12, atol=1e-12)
        checked += 1
    assert checked > 200


def test_without_a_mover_exponent_of_its_own_the_field_is_one_sum_bit_for_bit():
    """``mover_exponent`` unset, or equal to ``goal_exponent``, or no static count given: the
    forces are the single field's over every obstacle, bit for bit (the paper's and maapf+'s)."""
    pts = np.random.default_rng(8).uniform(0, 7, size=(50, 2))
    for params in (P, dataclasses.replace(P, mover_exponent=2.0)):
        for p in pts:
            one = field_forces(p, GOAL, OBSTACLES, P, margin=0.2)
            split = field_forces(p, GOAL, OBSTACLES, params, margin=0.2, n_static=1)
            assert np.array_equal(one.total, split.total)
    moved = dataclasses.replace(P, goal_exponent=0.0, mover_exponent=2.0)
    base = dataclasses.replace(P, goal_exponent=0.0)
    assert np.array_equal(field_forces(pts[0], GOAL, OBSTACLES, moved, margin=0.2).total,
                          field_forces(pts[0], GOAL, OBSTACLES, base, margin=0.2).total)


def test_a_local_path_keeps_further_from_a_footprint_than_from_a_static_cylinder():
    """One cylinder 0.3 m beside the straight way to a goal 5 m off, maapf+'s n = 0 with the
    paper's n = 2 for footprints: counted as a footprint (``n_static`` = 0) the path passes it
    further off than as a static cylinder (``n_static`` = 1), which passes it as n = 0 does."""
    obs = np.array([[2.0, 0.3, 0.3]])
    params = dataclasses.replace(P, goal_exponent=0.0, mover_exponent=2.0)

    def clearance(n_static, p=params):
        lp = plan_local_path([0.0, 0.0], [5.0, 0.0], obs, p, margin=0.2, n_static=n_static)
        assert lp.status == "reached"
        return np.hypot(*(lp.points - obs[0, :2]).T).min() - 0.5

    static = clearance(0, dataclasses.replace(P, goal_exponent=0.0))
    assert clearance(1) == static and clearance(0) > static + 0.3


def test_the_paper_exponent_is_exactly_eq_20():
    pts = np.random.default_rng(5).uniform(0, 7, size=(200, 2))
    to_goal = GOAL - pts
    gap = np.maximum(np.hypot(*(pts[:, None] - OBSTACLES[None, :, :2]).transpose(2, 0, 1))
                     - OBSTACLES[:, 2], 1e-3)
    excess = np.where(gap <= P.influence, 1 / gap - 1 / P.influence, 0.0)
    normal = (pts[:, None] - OBSTACLES[None, :, :2]) / np.hypot(
        *(pts[:, None] - OBSTACLES[None, :, :2]).transpose(2, 0, 1))[..., None]
    rho2 = np.sum(to_goal**2, axis=1)
    expected = (np.einsum("pk,pkd->pd", excess * rho2[:, None] / gap**2, normal)
                + np.sum(excess**2, axis=1)[:, None] * to_goal)
    np.testing.assert_allclose(repulsive_force(pts, GOAL, OBSTACLES, P), expected, rtol=1e-12)


def test_n0_is_the_conventional_repulsion():
    params = dataclasses.replace(P, goal_exponent=0.0)
    pts = np.random.default_rng(6).uniform(0, 7, size=(100, 2))
    np.testing.assert_array_equal(repulsive_force(pts, GOAL, OBSTACLES, params),
                                  repulsive_force(pts, GOAL, OBSTACLES, P, guided=False))


def test_a_static_gap_traps_the_paper_exponent_and_not_n0():
    """Two cylinders 2.4 m apart (1.36 m free for a 0.22 m robot), the local goal 4 m beyond the
    gap: with ρ² the repulsion at the gap's mouth outweighs the bounded attraction."""
    gap = np.array([[0.0, 1.2, 0.3], [0.0, -1.2, 0.3]])
    start, goal = [-1.0, 0.2], [4.0, 0.0]

    def status(**change):
        return plan_local_path(start, goal, gap, dataclasses.replace(P, **change), margin=0.22).status

    assert status() == "stuck"
    assert status(goal_exponent=0.0) == "reached"
    assert status(goal_length=5.0) == "reached"  # normalised by R_d: the factor is ≤ 1 on the map


def test_potential_is_vectorised_over_points():
    pts = np.random.default_rng(2).uniform(0, 6, size=(4, 5, 2))
    grid = potential(pts, GOAL, OBSTACLES, P)
    assert grid.shape == (4, 5)
    assert grid[2, 3] == pytest.approx(float(potential(pts[2, 3], GOAL, OBSTACLES, P)))


def test_improved_repulsion_vanishes_at_the_goal_even_next_to_an_obstacle():
    goal = np.array([2.0, 2.0])
    obstacle = np.array([[2.6, 2.0, 0.3]])  # goal 0.3 m from its surface: well inside r
    assert np.all(repulsive_force(goal, goal, obstacle, P) == 0.0)
    assert float(potential(goal, goal, obstacle, P)) == 0.0
    # ...while the conventional repulsion there pushes the robot off its goal
    assert np.hypot(*repulsive_force(goal, goal, obstacle, P, guided=False)) > 1.0


def test_improved_attraction_is_bounded_by_l_eps_beyond_l():
    params = ApfParams(attract_gain=0.7, attract_threshold=1.5)
    goal = np.zeros(2)
    directions = np.random.default_rng(3).normal(size=(50, 2))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    for rho in (0.5, 1.49, 1.51, 4.0, 100.0):
        f = attractive_force(directions * rho, goal, params)
        mag = np.linalg.norm(f, axis=1)
        expected = min(rho, params.attract_threshold) * params.attract_gain
        np.testing.assert_allclose(mag, expected)
        np.testing.assert_allclose(f / mag[:, None], -directions)  # towards the goal
    # the conventional attraction is not bounded
    assert np.linalg.norm(attractive_force([100.0, 0.0], goal, params, bounded=False)) == pytest.approx(70.0)


def test_repulsion_acts_only_within_the_influence_range():
    obstacle = np.array([[0.0, 0.0, 0.5]])
    inside, outside = np.array([0.5 + P.influence - 0.01, 0.0]), np.array([0.5 + P.influence + 0.01, 0.0])
    for guided in (True, False):
        assert np.hypot(*repulsive_force(inside, GOAL, obstacle, P, guided=guided)) > 0
        assert np.all(repulsive_force(outside, GOAL, obstacle, P, guided=guided) == 0)


def test_conventional_repulsion_is_khatibs_closed_form():
    obstacle = np.array([[0.0, 0.0, 0.5]])
    p = np.array([0.6, 0.8])  # distance 1, gap 0.5
    expected = P.repulse_gain * (1 / 0.5 - 1 / P.influence) / 0.5**2 * p
    np.testing.assert_allclose(repulsive_force(p, GOAL, obstacle, P, guided=False), expected)


def test_free_space_path_is_a_straight_line_of_steps_lambda():
    path = plan_local_path([0.0, 0.0], [3.0, 4.0], np.empty((0, 3)), P)
    assert path.status == "reached"
    np.testing.assert_allclose(path.points[-1], [3.0, 4.0])
    steps = np.linalg.norm(np.diff(path.points[:-1], axis=0), axis=1)
    np.testing.assert_allclose(steps, P.step)
    assert path.length == pytest.approx(5.0, abs=P.goal_tolerance)
    assert not path.points.flags.writeable


def test_paths_bend_around_an_obstacle_and_keep_the_footprint_clear():
    obstacle = np.array([[5.0, 5.2, 0.5]])
    for kind in ("improved", "conventional", "escape"):
        path = plan_local_path([0.0, 0.0], [10.0, 10.0], obstacle, P, kind, margin=0.2)
        assert path.status == "reached", (kind, path.reason)
        gaps = np.hypot(*(path.points - obstacle[0, :2]).T) - 0.5 - 0.2
        assert gaps.min() > 0


def test_a_symmetric_trap_stops_the_plain_fields_and_the_escape_force_frees_the_robot():
    obstacle = np.array([[5.0, 5.0, 1.0]])  # dead ahead on the line to the goal
    for kind in ("improved", "conventional"):
        path = plan_local_path([0.0, 0.0], [10.0, 10.0], obstacle, P, kind, margin=0.2)
        assert path.status == "stuck"
        assert path.reason.startswith("oscillation: moved ")
        assert path.escapes == 0
    escaped = plan_local_path([0.0, 0.0], [10.0, 10.0], obstacle, P, "escape", margin=0.2)
    assert escaped.status == "reached"
    assert escaped.escapes >= 1


def test_escape_gives_up_after_max_escapes():
    obstacle = np.array([[5.0, 5.0, 1.0]])
    params = dataclasses.replace(P, max_escapes=0)
    path = plan_local_path([0.0, 0.0], [10.0, 10.0], obstacle, params, "escape", margin=0.2)
    assert path.status == "stuck"
    assert path.reason.endswith("; 0 escapes did not free it")
    assert path.escapes == 0


def test_a_step_into_an_obstacle_is_a_collision_and_stays_out_of_the_path():
    weak = ApfParams(repulse_gain=1e-9)
    obstacle = np.array([[2.0, 0.0, 0.5]])
    path = plan_local_path([0.0, 0.0], [4.0, 0.0], obstacle, weak, "conventional")
    assert path.status == "collided"
    assert path.reason == "the next step enters obstacle 0 at (2.00, 0.00)"
    assert np.all(np.hypot(*(path.points - obstacle[0, :2]).T) >= 0.5)


def test_starting_inside_a_footprint_is_allowed_the_field_pushes_out():
    obstacle = np.array([[0.3, 0.0, 0.5]])
    path = plan_local_path([0.0, 0.0], [-4.0, 0.0], obstacle, P)
    assert path.status == "reached"


def test_step_limit():
    path = plan_local_path([0.0, 0.0], [100.0, 0.0], np.empty((0, 3)), P, max_steps=10)
    assert path.status == "limit"
    assert path.reason == "10 steps without reaching the goal"
    assert len(path.points) == 11


def test_stepper_reports_a_persisting_trap_every_window():
    stepper = FieldStepper([0.0, 0.0], P, "improved", margin=0.2)
    obstacle = np.array([[5.0, 5.0, 1.0]])
    traps = []
    for i in range(200):
        nxt, _, trap = stepper.propose([10.0, 10.0], obstacle)
        if trap:
            traps.append(i)
        stepper.accept(nxt)
    assert len(traps) >= 3
    assert np.all(np.diff(traps) >= P.stuck_window)


@pytest.mark.parametrize("field,value,message", [
    ("step", 0.0, "step must be > 0, got 0.0"),
    ("influence", -1.0, "influence must be > 0, got -1.0"),
    ("stuck_window", 0, "stuck_window must be > 0, got 0"),
    ("escape_gain", -0.5, "escape_gain must be ≥ 0, got -0.5"),
    ("mover_exponent", -1.0, "mover_exponent must be ≥ 0, got -1.0"),
])
def test_params_are_validated(field, value, message):
    with pytest.raises(ValueError) as exc:
        ApfParams(**{field: value})
    assert str(exc.value) == message


def test_unknown_field_kind():
    with pytest.raises(ValueError) as exc:
        plan_local_path([0, 0], [1, 1], np.empty((0, 3)), P, "magnetic")
    assert str(exc.value) == "unknown potential field 'magnetic' (expected one of: improved, conventional, escape)"


def test_local_path_is_frozen():
    path = LocalPath(np.zeros((2, 2)), "reached", "")
    with pytest.raises(dataclasses.FrozenInstanceError):
        path.status = "stuck"


def test_bounds_keep_a_local_path_on_the_map():
    bounds = ((0.3, 0.3), (10.0, 10.0))
    # an obstacle between start and goal pushes the path below the box's lower edge
    for obstacle, start, goal, status in [((4.0, 2.0, 0.5), (1.0, 1.5), (8.0, 1.0), "reached"),
                                          ((4.0, 1.2, 0.4), (1.0, 1.0), (7.0, 0.5), None)]:
        obstacles = np.array([obstacle])
        free = plan_local_path(start, goal, obstacles, ApfParams())
        kept = plan_local_path(start, goal, obstacles, ApfParams(), bounds=bounds)
        assert free.status == "reached" and free.points[:, 1].min() < 0.3
        assert np.all(kept.points >= 0.3) and np.all(kept.points <= 10.0)
        if status:
            assert kept.status == status


@pytest.mark.parametrize("kind", ["improved", "conventional", "escape"])
@pytest.mark.parametrize("exponent", [0.0, 2.0, 4.0, 1.0])
def test_one_point_forces_are_the_batched_numpy_ones_bit_for_bit(kind, exponent):
    """``field_forces`` at one point runs a numba kernel (the integration's step and every
    tick's forces): it gives exactly what ``attractive_force`` + ``repulsive_force`` give, on
    random local maps of 0 to 300 cylinders (numpy's pairwise sum changes its order past 8 and
    128 terms), at points on a cylinder's centre, inside one, at the goal and anywhere."""
    rng = np.random.default_rng(3)
    improved = kind == "improved"
    for trial in range(300):
        params = dataclasses.replace(P, goal_exponent=exponent,
                                     goal_length=float(rng.choice([1.0, 5.0, 0.7])),
                                     influence=float(rng.uniform(0.5, 2.5)),
                                     attract_threshold=float(rng.uniform(0.5, 4.0)))
        k = int(rng.choice([0, 1, 3, 8, 9, 17, 129, 300])) if trial % 3 == 0 else int(rng.integers(0, 40))
        obstacles = np.column_stack([rng.uniform(0, 10, (k, 2)), rng.uniform(0.1, 0.8, k)])
        goal = rng.uniform(0, 10, 2)
        margin = float(rng.choice([0.0, 0.25]))
        points = [rng.uniform(0, 10, 2), goal.copy()]
        if k:
            points += [obstacles[0, :2].copy(), obstacles[-1, :2] + rng.normal(0, 0.2, 2)]
        for p in points:
            f = field_forces(p, goal, obstacles, params, kind, margin=margin)
            att = attractive_force(p, goal, params, bounded=improved)
            rep = repulsive_force(p, goal, obstacles, params, guided=improved, margin=margin)
            for got, want in ((f.attractive, att), (f.repulsive, rep), (f.total, att + rep)):
                assert got.tobytes() == np.asarray(want, dtype=np.float64).tobytes()


def test_the_kernels_sum_is_numpys_pairwise_sum_bit_for_bit():
    """The forces kernel sums the pull terms in numpy's pairwise order, for any length."""
    rng = np.random.default_rng(9)
    for n in [*range(0, 300), 1000, 1025, 4097]:
        a = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4, n)
        assert pairwise_sum(a) == np.sum(a)


def test_the_inside_kernel_is_the_numpy_test():
    """The local field's "is this step inside an obstacle" test, point by point against the
    numpy formula it replaced, on points on and next to the grown surfaces (ties are outside)."""
    rng = np.random.default_rng(12)
    for _ in range(300):
        k = int(rng.integers(0, 10))
        obs = np.column_stack([rng.uniform(-4, 4, (k, 2)), rng.uniform(0.1, 0.6, k)])
        margin = float(rng.choice([0.0, 0.22]))
        q = rng.uniform(-4, 4, 2)
        if k:  # a point exactly at the grown radius in x from an obstacle (a tie)
            q = q if rng.random() < 0.5 else obs[0, :2] + [obs[0, 2] + margin, 0.0]
        want = np.hypot(*(q - obs[:, :2]).T) < obs[:, 2] + margin
        assert inside(q, obs, margin).tolist() == want.tolist()


def test_the_hypot_kernel_is_np_hypot():
    """``distance`` and the navigator's float arithmetic use the kernel's hypot: np.hypot's C
    hypot, bit for bit (signed zeros, infinities and NaN included)."""
    rng = np.random.default_rng(13)
    e = rng.integers(-30, 30, (2, 20_000))
    xs, ys = rng.normal(0, 1, (2, 20_000)) * 2.0 ** e
    special = [0.0, -0.0, 5e-324, 1.0, -3.0, 1e308, np.inf, -np.inf, np.nan]
    pairs = [*zip(xs.tolist(), ys.tolist()), *((x, y) for x in special for y in special)]
    got = np.array([hypot(x, y) for x, y in pairs])
    want = np.array([float(np.hypot(x, y)) for x, y in pairs])
    assert got.tobytes() == want.tobytes()


def test_the_steppers_float_clip_is_np_clip():
    """The integration step clips its point to the map in floats: exactly ``np.clip``, the
    bound on a tie of signed zeros and NaN passed through."""
    rng = np.random.default_rng(4)
    values = [*rng.uniform(-2, 12, 200), 0.0, -0.0, 10.0, np.nan, np.inf, -np.inf]
    for x in values:
        for lo, hi in ((0.0, 10.0), (-0.0, 10.0), (0.0, 0.0)):
            want = np.clip(np.array([x]), np.array([lo]), np.array([hi]))[0]
            got = _clip(float(x), lo, hi)
            assert np.array([got]).tobytes() == np.array([want]).tobytes()


@pytest.mark.parametrize("kind", ["improved", "conventional", "escape"])
def test_the_steppers_float_step_is_the_numpy_step_bit_for_bit(kind):
    """``FieldStepper.propose`` takes its step in floats after the forces: exactly the numpy
    step it replaced (the push through the map's edge dropped, the unit step, ``np.clip`` into
    the map), on random points inside, on and past the edges of a 10 m map."""
    rng = np.random.default_rng(8)
    bounds = ((0.0, 0.0), (10.0, 10.0))
    lo, hi = np.array(bounds[0]), np.array(bounds[1])
    for _ in range(400):
        start = rng.choice([0.0, 10.0, 5.0], 2) if rng.uniform() < 0.5 else rng.uniform(-0.5, 10.5, 2)
        stepper = FieldStepper(start, P, kind, margin=0.2, bounds=bounds)
        obstacles = np.column_stack([rng.uniform(0, 10, (6, 2)), rng.uniform(0.1, 0.6, 6)])
        goal = rng.uniform(-1, 11, 2)
        p = stepper.point.copy()
        nxt, f, _ = stepper.propose(goal, obstacles)
        total = np.where(((p <= lo) & (f.total < 0)) | ((p >= hi) & (f.total > 0)), 0.0, f.total)
        norm = float(np.hypot(*total))
        want = p.copy() if norm < P.force_floor else np.clip(p + P.step * total / norm, lo, hi)
        assert nxt.tobytes() == want.tobytes()


def test_two_point_helpers_are_numpys():
    """``distance`` and ``same_point`` (the navigator's per-tick tests on two points) are
    ``np.hypot(*(a - b))`` and ``np.array_equal``, on random points, equal ones and NaN."""
    rng = np.random.default_rng(2)
    pairs = [(rng.uniform(-50, 50, 2), rng.uniform(-50, 50, 2)) for _ in range(2000)]
    pairs += [(np.array([1.5, -0.0]), np.array([1.5, 0.0])), (np.array([np.nan, 1.0]),) * 2]
    for a, b in pairs:
        assert np.float64(distance(a, b)).tobytes() == np.float64(np.hypot(*(a - b))).tobytes()
        assert same_point(a, b) == np.array_equal(a, b)
