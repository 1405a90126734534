"""Improved / traditional A*: optimality against an independent exhaustive search, the evaluator,
numba vs the Python reference, presets, metrics and exact error messages."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from maapf_mj.errors import NoPathError, PlanningError
from maapf_mj.gridmap import Cylinder, GridMap
from maapf_mj.planning import (
    IMPROVED, PLANNERS, TRADITIONAL, CostParams, Planner, evaluate_path, path_metrics, plan,
    turning_points, with_planner,
)
from maapf_mj.terrain import Terrain, flat_terrain, hills_terrain

MOVES = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def oracle_cost(gm: GridMap, start, goal, p: CostParams) -> float:
    """Dijkstra over the explicitly built graph of states (node, last move or none, has a sharp
    turn, has a steep step): every walk of the grid, its F as edge costs. Written from the spec
    with world-frame geometry, sharing nothing with the planner."""
    rows, cols = gm.shape
    R = gm.spacing
    z = gm.terrain.heights
    free = ~gm.blocked
    goal_p = np.array([goal[1] * R, goal[0] * R, z[goal]])
    nmoves = len(MOVES) + 1  # last move index, or len(MOVES) for "none yet"

    def sid(r, c, m, t, s):
        return (((r * cols + c) * nmoves + m) * 2 + t) * 2 + s

    def xyz(r, c):
        return np.array([c * R, r * R, z[r, c]])

    def f2(r, c):
        d = gm.dmin[r, c]
        return p.k * (1 / d - 1 / p.influence) if d <= p.influence else 0.0

    src, dst, cost = [], [], []
    for r in range(rows):
        for c in range(cols):
            if not free[r, c]:
                continue
            for j, (dr, dc) in enumerate(MOVES):
                r1, c1 = r + dr, c + dc
                if not (0 <= r1 < rows and 0 <= c1 < cols and free[r1, c1]):
                    continue
                if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                    continue
                a, b = xyz(r, c), xyz(r1, c1)
                step = b - a
                base = p.w_length * np.linalg.norm(step) + p.w_proximity * f2(r1, c1)
                va, vb = a - goal_p, b - goal_p
                if (r1, c1) != tuple(goal):
                    ang = math.atan2(np.linalg.norm(np.cross(va, vb)), va @ vb)
                    base += p.w_smoothness * ang / math.pi
                slope = math.degrees(math.atan2(step[2], math.hypot(step[0], step[1])))
                steep = not (p.slope_min_deg - 1e-7 <= slope <= p.slope_max_deg + 1e-7)
                for m in range(nmoves):
                    if m < len(MOVES):
                        pr, pc = MOVES[m]
                        turn = abs(math.degrees(math.atan2(pc * dr - pr * dc, pc * dc + pr * dr)))
                        sharp = turn >= p.max_turn_deg - 1e-7
                    else:
                        sharp = False
                    for t in (0, 1):
                        for s in (0, 1):
                            w = base
                            if sharp:
                                w += p.w_steering * (1 if t else p.sharp_turn_penalty + 1)
                            if steep:
                                w += p.w_slope * (1 if s else p.sharp_turn_penalty + 1)
                            src.append(sid(r, c, m, t, s))
                            dst.append(sid(r1, c1, j, t or sharp, s or steep))
                            cost.append(w + 1e-300)  # csgraph drops explicit zeros
    n = rows * cols * nmoves * 4
    graph = coo_matrix((cost, (src, dst)), shape=(n, n)).tocsr()
    dist = dijkstra(graph, indices=sid(*start, len(MOVES), 0, 0))
    goal_states = [sid(*goal, m, t, s) for m in range(nmoves) for t in (0, 1) for s in (0, 1)]
    return float(dist[goal_states].min())


def random_map(seed: int, rows: int = 9, cols: int = 9) -> tuple[GridMap, tuple, tuple]:
    rng = np.random.default_rng(seed)
    spacing = float(rng.choice([0.5, 1.0, 1.5]))
    terrain = hills_terrain(rows, cols, spacing, amplitude=float(rng.uniform(0, 3 * spacing)),
                            length_scale=float(rng.uniform(1, 3)) * spacing, seed=seed)
    count = int(rng.integers(0, rows * cols // 5))
    centres = rng.uniform(0, [(cols - 1) * spacing, (rows - 1) * spacing], size=(count, 2))
    obstacles = [Cylinder(x, y, float(rng.uniform(0.1, 0.5)) * spacing) for x, y in centres]
    gm = GridMap.from_cylinders(terrain, obstacles, robot_radius=0.1 * spacing)
    free = np.argwhere(~gm.blocked)
    i, j = rng.choice(len(free), size=2, replace=False)
    return gm, tuple(free[i]), tuple(free[j])


def random_params(seed: int) -> CostParams:
    rng = np.random.default_rng(1000 + seed)
    lo = -float(rng.uniform(10, 60))
    return CostParams(
        w_length=float(rng.choice([0.0, 0.5, 1.0, 2.0], p=[0.1, 0.3, 0.4, 0.2])),
        w_proximity=float(rng.uniform(0, 2)), w_smoothness=float(rng.uniform(0, 3)),
        w_steering=float(rng.choice([0.0, 0.5, 1.0, 3.0])), w_slope=float(rng.choice([0.0, 1.0, 2.0])),
        k=float(rng.uniform(0.1, 1)), influence=float(rng.uniform(0.3, 2)),
        sharp_turn_penalty=float(rng.choice([0.0, 1.0, 4.0, 12.0])),
        max_turn_deg=float(rng.choice([45.0, 90.0, 100.0, 135.0, 180.0])),
        slope_min_deg=lo, slope_max_deg=float(rng.uniform(10, 60)),
    )


def _reachable(gm, start, goal) -> bool:
    try:
        plan(gm, start, goal, TRADITIONAL)
    except NoPathError:
        return False
    return True


@pytest.mark.parametrize("seed", range(40))
def test_plan_is_optimal_for_f_against_exhaustive_search(seed):
    gm, start, goal = random_map(seed)
    params = random_params(seed) if seed % 4 else IMPROVED
    if not _reachable(gm, start, goal):
        with pytest.raises(NoPathError):
            plan(gm, start, goal, params)
        assert math.isinf(oracle_cost(gm, start, goal, params))
        return
    result = plan(gm, start, goal, params)
    assert result.cost == pytest.approx(oracle_cost(gm, start, goal, params), rel=1e-9, abs=1e-9)
    assert result.evaluation.total == pytest.approx(result.cost, rel=1e-9, abs=1e-12)
    assert tuple(result.nodes[0]) == start and tuple(result.nodes[-1]) == goal


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_is_optimal_for_its_cost(name):
    for seed in range(40, 46):
        gm, start, goal = random_map(seed, 8, 10)
        if not _reachable(gm, start, goal):
            continue
        params = PLANNERS[name]
        result = plan(gm, start, goal, params)
        assert result.cost == pytest.approx(oracle_cost(gm, start, goal, params), rel=1e-9)
        assert result.evaluation.total == pytest.approx(result.cost, rel=1e-9)


def test_pruning_keeps_the_optimum_and_saves_expansions():
    occ = np.random.default_rng(3).random((80, 80)) < 0.2
    occ[0, 0] = occ[-1, -1] = False
    gm = GridMap.from_occupancy(occ, hills_terrain(80, 80, amplitude=3.0, length_scale=6.0, seed=3))
    start, goal = (0, 0), (79, 79)
    pruned = Planner(gm, IMPROVED, prune=True).plan(start, goal)
    full = Planner(gm, IMPROVED, prune=False).plan(start, goal)
    assert pruned.cost == pytest.approx(full.cost, rel=1e-12)
    assert pruned.expanded < 0.7 * full.expanded


def test_inflated_heuristic_trades_optimality_for_expansions():
    gm, start, goal = random_map(5, 30, 30)
    exact = plan(gm, start, goal, IMPROVED)
    greedy = plan(gm, start, goal, dataclasses.replace(IMPROVED, heuristic_weight=3.0))
    assert greedy.cost >= exact.cost - 1e-12 and greedy.expanded <= exact.expanded
    assert greedy.evaluation.total == pytest.approx(greedy.cost, rel=1e-9)


@pytest.mark.parametrize("seed", range(8))
def test_numba_kernels_match_python_reference(seed):
    gm, _, _ = random_map(100 + seed, 24, 30)
    free = np.argwhere(~gm.blocked)
    start, goal = tuple(free[0]), tuple(free[-1])
    if not _reachable(gm, start, goal):
        pytest.skip("unreachable pair")
    for params in [*PLANNERS.values(), random_params(seed)]:
        fast = plan(gm, start, goal, params, engine="numba")
        ref = plan(gm, start, goal, params, engine="python")
        assert fast.cost == pytest.approx(ref.cost, rel=1e-12)
        assert fast.expanded == ref.expanded
        np.testing.assert_array_equal(fast.nodes, ref.nodes)


def test_node_kernel_matches_the_reference_when_its_heap_grows():
    # A 360-node wall between start and goal on an open 420² map: the open list peaks at 1,132
    # nodes (counted with a copy of the reference), past the 1,016 of the heap's first 1,024 rows
    # at which the loop returns for the kernel to grow the heap (its rows kept in `pos`).
    occ = np.zeros((420, 420), dtype=bool)
    occ[30:390, 210] = True
    gm = GridMap.from_occupancy(occ)
    fast = plan(gm, (210, 150), (210, 270), TRADITIONAL, engine="numba")
    ref = plan(gm, (210, 150), (210, 270), TRADITIONAL, engine="python")
    assert (fast.cost, fast.expanded) == (ref.cost, ref.expanded)
    np.testing.assert_array_equal(fast.nodes, ref.nodes)


def test_traditional_on_a_flat_open_map_is_the_octile_distance():
    gm = GridMap.from_cylinders(flat_terrain(30, 40, spacing=0.5), [], 0.1)
    result = plan(gm, (2, 3), (27, 11), TRADITIONAL)
    assert result.cost == pytest.approx(0.5 * (25 + (math.sqrt(2) - 1) * 8), rel=1e-12)
    assert result.terms["F1"] == pytest.approx(result.cost, rel=1e-12)


def test_start_equal_to_goal_is_a_one_node_path():
    gm = GridMap.from_cylinders(flat_terrain(5, 5), [], 0.1)
    result = plan(gm, (2, 2), (2, 2))
    assert result.nodes.tolist() == [[2, 2]] and result.cost == 0.0
    assert result.xyz.tolist() == [[2.0, 2.0, 0.0]]


def test_result_is_frozen_and_xyz_matches_nodes():
    gm, start, goal = random_map(7, 12, 12)
    result = plan(gm, start, goal)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.cost = 0.0
    with pytest.raises(ValueError):
        result.nodes[0, 0] = 1
    np.testing.assert_allclose(result.xyz[:, :2], result.nodes[:, ::-1] * gm.spacing)
    np.testing.assert_allclose(result.xyz[:, 2], gm.terrain.heights[result.nodes[:, 0], result.nodes[:, 1]])
    assert result.expanded > 0 and result.time_s > 0
    assert set(result.terms) == {"F1", "F2", "F3", "F4", "F5"}


def test_determinism():
    gm, start, goal = random_map(11, 20, 20)
    a, b = plan(gm, start, goal), plan(gm, start, goal)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    assert a.cost == b.cost and a.expanded == b.expanded


# ----------------------------------------------------------------------------- the evaluator


def test_evaluator_charges_s_once_then_one_per_sharp_turn():
    gm = GridMap.from_cylinders(flat_terrain(6, 6), [], 0.1)
    zigzag = np.array([[0, 0], [0, 1], [1, 1], [1, 2], [2, 2]])  # right, up, right, up: 3 × 90°
    terms = evaluate_path(gm, zigzag, (2, 2), CostParams(sharp_turn_penalty=4.0))
    assert terms.turn_violations == 3 and terms.f4 == 7.0
    assert evaluate_path(gm, zigzag, (2, 2), CostParams(max_turn_deg=91)).f4 == 0.0
    straight = evaluate_path(gm, np.array([[0, 0], [1, 1], [2, 2]]), (2, 2))
    assert straight.f4 == 0.0 and straight.f3 == 0.0 and straight.f1 == pytest.approx(2 * math.sqrt(2))


def test_evaluator_slope_and_smoothness():
    heights = np.zeros((3, 4))
    heights[0, 1] = 2.0  # a 63° step up, then down
    gm = GridMap.from_cylinders(Terrain(heights), [], 0.1)
    path = np.array([[0, 0], [0, 1], [0, 2], [1, 3]])
    terms = evaluate_path(gm, path, (1, 3), CostParams(sharp_turn_penalty=4.0))
    assert terms.slope_violations == 2 and terms.f5 == 6.0
    assert terms.f1 == pytest.approx(2 * math.sqrt(5) + math.sqrt(2))
    # f3: the angle each step subtends at the goal (1, 3), over π; the last step adds nothing.
    goal = np.array([3.0, 1.0, 0.0])
    pts = gm.node_xyz(path)
    angles = [math.acos(np.dot(a - goal, b - goal) / np.linalg.norm(a - goal) / np.linalg.norm(b - goal))
              for a, b in zip(pts[:2], pts[1:3])]
    assert terms.f3 == pytest.approx(sum(angles) / math.pi)


def test_evaluator_proximity_counts_every_node_but_the_start():
    gm = GridMap.from_cylinders(flat_terrain(3, 5), [Cylinder(2.0, 2.0, 0.5)], 0.1)
    path = np.array([[0, 0], [0, 1], [0, 2], [0, 3]])
    p = CostParams(k=0.5, influence=2.0)
    d = gm.dmin[0, 1:4]
    expected = sum(0.5 * (1 / x - 1 / 2.0) for x in d if x <= 2.0)
    assert evaluate_path(gm, path, (0, 3), p).f2 == pytest.approx(expected)


def test_evaluator_rejects_a_path_with_jumps():
    gm = GridMap.from_cylinders(flat_terrain(5, 5), [], 0.1)
    with pytest.raises(PlanningError, match="^path is not a sequence of 8-neighbour steps$"):
        evaluate_path(gm, np.array([[0, 0], [0, 2]]), (0, 2))


def test_turning_points_and_metrics():
    assert turning_points(np.array([[0, 0], [0, 1], [0, 2], [1, 3], [2, 3], [3, 3]])) == 2
    assert turning_points(np.array([[0, 0], [1, 1]])) == 0
    gm = GridMap.from_cylinders(flat_terrain(10, 10), [], 0.1)
    m = path_metrics(plan(gm, (0, 0), (9, 4), TRADITIONAL))
    assert m.route_points == 10 and m.length == pytest.approx(5 + 4 * math.sqrt(2))
    assert m.as_dict()["F1"] == m.length and m.time_ms > 0


def test_with_planner_keeps_scenario_tuning_and_the_presets_weights():
    base = CostParams(k=0.9, sharp_turn_penalty=7.0, w_smoothness=2.5)
    trad = with_planner("traditional", base)
    assert trad.weights == (1.0, 0.0, 0.0, 0.0, 0.0) and trad.k == 0.9
    f123 = with_planner("f123", base)
    assert f123.weights == (1.0, 1.0, 2.5, 0.0, 0.0) and f123.sharp_turn_penalty == 7.0
    assert with_planner("improved", base) == base
    assert list(PLANNERS) == ["traditional", "f12", "f123", "f1234", "improved"]


# ----------------------------------------------------------------------------- errors


@pytest.fixture(scope="module")
def walled():
    occ = np.zeros((6, 7), dtype=bool)
    occ[:, 3] = True
    return GridMap.from_occupancy(occ)


def test_no_path_message(walled):
    for engine in ("numba", "python"):
        with pytest.raises(NoPathError, match=r"^no path from \(1, 1\) to \(4, 5\)$"):
            plan(walled, (1, 1), (4, 5), engine=engine)


@pytest.mark.parametrize(("start", "goal", "message"), [
    ((6, 0), (0, 0), r"^start \(6, 0\) is off the 6×7 map$"),
    ((0, 0), (0, -1), r"^goal \(0, -1\) is off the 6×7 map$"),
    ((2, 3), (0, 0), r"^start \(2, 3\) is blocked by an obstacle$"),
    ((0, 0), (5, 3), r"^goal \(5, 3\) is blocked by an obstacle$"),
])
def test_bad_start_or_goal(walled, start, goal, message):
    with pytest.raises(PlanningError, match=message):
        plan(walled, start, goal)


def test_diagonal_moves_never_cut_corners():
    occ = np.zeros((3, 3), dtype=bool)
    occ[0, 1] = occ[1, 0] = True
    with pytest.raises(NoPathError):
        plan(GridMap.from_occupancy(occ), (0, 0), (1, 1))


def test_auto_engine_is_the_reference_up_to_its_node_limit_and_numba_beyond():
    from maapf_mj.planning.astar import AUTO_PYTHON_NODES, Planner

    small = GridMap.from_cylinders(flat_terrain(32, 32), [], 0.1)
    large = GridMap.from_cylinders(flat_terrain(32, 33), [], 0.1)
    assert small.blocked.size == AUTO_PYTHON_NODES
    assert Planner(small, engine="auto").engine == "python"
    assert Planner(large, engine="auto").engine == "numba"
    gm, _, _ = random_map(7, 24, 30)
    free = np.argwhere(~gm.blocked)
    auto = plan(gm, tuple(free[0]), tuple(free[-1]), engine="auto")
    ref = plan(gm, tuple(free[0]), tuple(free[-1]), engine="python")
    assert (auto.cost, auto.expanded) == (ref.cost, ref.expanded)
    np.testing.assert_array_equal(auto.nodes, ref.nodes)


def test_bad_engine_and_params():
    gm = GridMap.from_cylinders(flat_terrain(3, 3), [], 0.1)
    with pytest.raises(PlanningError, match="^unknown engine 'cuda' \\(expected one of: numba, python, auto\\)$"):
        plan(gm, (0, 0), (1, 1), engine="cuda")
    with pytest.raises(ValueError, match="^sharp_turn_penalty must be finite and ≥ 0, got -1.0$"):
        CostParams(sharp_turn_penalty=-1.0)


def test_first_build_notice_only_when_numba_has_no_cache(tmp_path, capsys):
    from types import SimpleNamespace

    from maapf_mj.planning import kernels
    from maapf_mj.planning.astar import _notice_first_build

    def kernel(index_exists: bool, signatures=()):
        index = tmp_path / f"{index_exists}.nbi"
        if index_exists:
            index.write_text("")
        return SimpleNamespace(__name__="search_states", signatures=list(signatures),
                               _cache=SimpleNamespace(_cache_file=SimpleNamespace(_index_path=str(index))))

    _notice_first_build(kernel(False))
    assert capsys.readouterr().err == "maapf: building the numba cache (first run, ~6 s)\n"
    for quiet in (kernel(True), kernel(False, signatures=["loaded"])):
        _notice_first_build(quiet)
        assert capsys.readouterr().err == ""
    # the attribute the notice reads is numba's real cache index of the kernel
    assert kernels.search_states._cache._cache_file._index_path.endswith(".nbi")


@pytest.mark.parametrize("w_steering, w_slope", [(0.0, 1.0), (1.0, 0.0), (1.0, 1.0)])
def test_state_slots_place_every_state_id_once(w_steering, w_slope):
    """The state arrays' layout (flags, node, direction) is a bijection from the state ids
    (node, direction, flags) onto the arrays' indices, the start's included."""
    from maapf_mj.planning.kernels import _slot_of, state_layout

    tb, vb = state_layout(w_steering, w_slope)
    nodes, shift, fb = 12, 4 * tb + vb, tb + vb
    start_node = 5
    start = nodes << shift if tb else start_node << shift
    start_slot = nodes << shift if tb else start_node
    ids = [(node << shift) + (d << fb) + (t << vb) + v for node in range(nodes)
           for d in range(8 if tb else 1) for t in range(tb + 1) for v in range(vb + 1)]
    slots = [_slot_of(s, start, start_slot, nodes, tb, vb) for s in ids + [start] * tb]
    assert sorted(slots) == list(range((nodes << shift) + tb))


def test_the_search_leaves_a_flag_plane_it_never_enters_untouched(monkeypatch):
    """On flat terrain no step is steep: the slope-violated planes of g and info are never
    written (so their pages are never mapped), the others are."""
    from maapf_mj.planning import astar

    arrays = []

    def zeros(n, dtype):
        arrays.append(np.zeros(n, dtype))
        return arrays[-1]

    monkeypatch.setattr(astar, "_zeros", zeros)
    occ = np.random.default_rng(5).random((40, 50)) < 0.2
    occ[0, 0] = occ[-1, -1] = False
    gm = GridMap.from_occupancy(occ)
    if not _reachable(gm, (0, 0), (39, 49)):
        pytest.fail("the test's map should connect its corners")
    arrays.clear()
    result = Planner(gm, IMPROVED).plan((0, 0), (39, 49))
    assert result.terms["F5"] == 0
    g, info = arrays
    plane = 40 * 50 * 8  # one per flags (turn << 1) + slope
    for flags, entered in ((0, True), (1, False), (2, True), (3, False)):
        part = slice(flags * plane, (flags + 1) * plane)
        assert bool(info[part].any()) == entered and bool(g[part].any()) == entered, flags
