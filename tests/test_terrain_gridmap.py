"""Terrain heights, the obstacle distance field and node conversions."""

import numpy as np
import pytest

from maapf_mj.errors import MapError, PlanningError
from maapf_mj.gridmap import DMIN_FLOOR, Cylinder, CylinderIndex, GridMap, clearance
from maapf_mj.terrain import (Terrain, flat_terrain, gaussian_filter, hills_terrain,
                              load_terrain_npy)


def test_bilinear_height_is_exact_at_nodes_and_linear_between():
    z = np.arange(12, dtype=float).reshape(3, 4) ** 1.5
    t = Terrain(z, spacing=0.5)
    rows, cols = np.mgrid[0:3, 0:4]
    np.testing.assert_allclose(t.height_at(cols * 0.5, rows * 0.5), z)
    # midpoint of a cell is the mean of its four corners
    assert t.height_at(0.25, 0.75) == pytest.approx(z[1:3, 0:2].mean())
    # along an edge it is linear
    assert t.height_at(0.5 + 0.1, 0.0) == pytest.approx(z[0, 1] + 0.2 * (z[0, 2] - z[0, 1]))


def test_height_of_one_point_is_bitwise_that_of_the_array_path():
    t = hills_terrain(9, 13, spacing=0.7, amplitude=2.0, seed=3)
    pts = np.random.default_rng(0).uniform(-2.0, 11.0, (500, 2))  # some off the grid: clamped
    pts[:4] = [(0.0, 0.0), (8.4, 5.6), (-0.0, 5.6), (8.4, 0.0)]  # the corners exactly
    one_by_one = [t.height_at(x, y) for x, y in pts]
    assert all(isinstance(h, np.floating) for h in one_by_one)
    np.testing.assert_array_equal(one_by_one, t.height_at(pts[:, 0], pts[:, 1]))


def test_plane_terrain_is_reproduced_everywhere():
    rows, cols = np.mgrid[0:5, 0:6]
    t = Terrain(0.3 * cols - 0.2 * rows + 1.0)
    x, y = np.random.default_rng(0).uniform(0, 4, size=(2, 100))
    np.testing.assert_allclose(t.height_at(x, y), 0.3 * x - 0.2 * y + 1.0)


def test_hills_are_seeded_and_span_the_amplitude():
    a = hills_terrain(30, 20, amplitude=3.0, length_scale=2.0, seed=4)
    b = hills_terrain(30, 20, amplitude=3.0, length_scale=2.0, seed=4)
    c = hills_terrain(30, 20, amplitude=3.0, length_scale=2.0, seed=5)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)
    assert a.heights.min() == 0.0 and a.heights.max() == pytest.approx(3.0)


def test_gaussian_filter_is_scipys_bit_for_bit():
    from scipy.ndimage import gaussian_filter as scipy_gaussian_filter

    rng = np.random.default_rng(7)
    for _ in range(150):
        shape = tuple(int(n) for n in rng.integers(1, 50, 2))
        sigma = float(rng.choice([rng.uniform(0.01, 30.0), 2.5, 1e-16]))  # radius up to 120 > shape
        a = rng.standard_normal(shape) * 10.0 ** rng.integers(-3, 4)
        np.testing.assert_array_equal(gaussian_filter(a, sigma),
                                      scipy_gaussian_filter(a, sigma=sigma, mode="reflect"))


def test_terrain_rejects_nan_and_bad_shapes(tmp_path):
    z = np.zeros((4, 4))
    z[2, 1] = np.nan
    with pytest.raises(MapError, match=r"^terrain has a non-finite height at node \(2, 1\)$"):
        Terrain(z)
    with pytest.raises(MapError, match="at least 2×2"):
        Terrain(np.zeros(5))
    np.save(tmp_path / "z.npy", z)
    with pytest.raises(MapError, match="non-finite"):
        load_terrain_npy(tmp_path / "z.npy")
    with pytest.raises(MapError, match="^cannot read terrain"):
        load_terrain_npy(tmp_path / "missing.npy")


def test_clearance_is_distance_to_the_nearest_surface():
    cyl = np.array([[0.0, 0.0, 1.0], [5.0, 0.0, 0.5]])
    pts = np.array([[3.0, 0.0], [0.0, 2.0], [5.0, 0.0], [4.0, 0.0]])
    np.testing.assert_allclose(clearance(pts, cyl), [1.5, 1.0, DMIN_FLOOR, 0.5])
    assert np.isinf(clearance(pts, np.empty((0, 3)))).all()


def test_blocked_mask_uses_robot_radius_and_node_coordinates():
    gm = GridMap.from_cylinders(flat_terrain(5, 7), [Cylinder(3.0, 2.0, 0.3)], robot_radius=0.75)
    assert gm.blocked[2, 3]  # the node under the cylinder (row = y, col = x)
    assert gm.blocked[2, 4] and gm.blocked[1, 3]  # 1 m away: D = 0.7 ≤ 0.75
    assert not gm.blocked[1, 4]  # √2 − 0.3 > 0.75
    assert gm.blocked.sum() == 5
    np.testing.assert_allclose(gm.node_xyz(np.array([[2, 3]])), [[3.0, 2.0, 0.0]])
    assert gm.world_to_node((3.4, 1.6)) == (2, 3)
    with pytest.raises(PlanningError, match=r"^point \(7\.5, 1\) is off the map \[0, 6\] × \[0, 4\]$"):
        gm.world_to_node((7.5, 1.0))


def test_occupancy_map_distance_field():
    occ = np.zeros((5, 5), dtype=bool)
    occ[2, 2] = True
    gm = GridMap.from_occupancy(occ)
    assert gm.dmin[2, 4] == pytest.approx(1.5)
    assert gm.dmin[2, 2] == DMIN_FLOOR
    assert gm.blocked.sum() == 1


def _brute_force_clearance(points: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """The former implementation: every cylinder against every point."""
    out = np.full(points.shape[:-1], np.inf)
    for cx, cy, r in cylinders:
        np.minimum(out, np.hypot(points[..., 0] - cx, points[..., 1] - cy) - r, out=out)
    return np.maximum(out, DMIN_FLOOR)


@pytest.mark.parametrize("query", ["tree", "direct"])
@pytest.mark.parametrize("radii", ["equal", "varied", "one_large"])
def test_clearance_equals_the_brute_force_minimum_on_random_maps(radii, query, monkeypatch):
    monkeypatch.setattr(CylinderIndex, "BRUTE_PAIRS", {"tree": 0, "direct": 1 << 40}[query])
    rng = np.random.default_rng({"equal": 0, "varied": 1, "one_large": 2}[radii])
    for _ in range(20):
        k, n = int(rng.integers(1, 400)), int(rng.integers(1, 3000))
        r = {"equal": np.full(k, 0.35), "varied": rng.uniform(0.05, 3.0, k),
             "one_large": np.r_[rng.uniform(0.1, 0.3, k - 1), 12.0]}[radii]
        cyl = np.column_stack([rng.uniform(0, 40, (k, 2)), r])
        pts = rng.uniform(-5, 45, (n, 2))
        np.testing.assert_array_equal(clearance(pts, cyl), _brute_force_clearance(pts, cyl))


def test_grid_map_distance_field_equals_the_brute_force_one():
    rng = np.random.default_rng(3)
    cyl = [Cylinder(float(x), float(y), float(r)) for x, y, r in
           zip(*rng.uniform(0, 60, (2, 3000)), rng.uniform(0.1, 0.8, 3000))]
    gm = GridMap.from_cylinders(flat_terrain(61, 61), cyl, robot_radius=0.22)
    yy, xx = np.mgrid[0:61, 0:61].astype(float)
    expected = _brute_force_clearance(np.stack([xx, yy], axis=-1), np.array(
        [(c.x, c.y, c.radius) for c in cyl]))
    np.testing.assert_array_equal(gm.dmin, expected)
    np.testing.assert_array_equal(gm.blocked, expected <= 0.22)
    pts = rng.uniform(0, 60, (500, 2))
    np.testing.assert_array_equal(gm.clearance_at(pts), _brute_force_clearance(pts, np.array(
        [(c.x, c.y, c.radius) for c in cyl])))


def test_a_map_over_the_node_limit_is_refused_before_allocating(tmp_path):
    from maapf_mj.terrain import MAX_NODES, check_map_size

    check_map_size(2000, 2000)  # the documented limit itself is allowed
    assert MAX_NODES == 4_000_000
    with pytest.raises(MapError, match=r"^a 100000×100000 map has 10,000,000,000 nodes \(about "
                                       r"6 TB to plan and simulate on\); the limit is "
                                       r"4,000,000 nodes$"):
        check_map_size(100_000, 100_000)
    big = tmp_path / "big.npy"
    np.lib.format.open_memmap(big, mode="w+", dtype=np.float32, shape=(3000, 3000)).flush()
    with pytest.raises(MapError, match=rf"^terrain {big}: a 3000×3000 map has 9,000,000 nodes"):
        load_terrain_npy(big)


def test_a_terrain_of_strings_is_refused(tmp_path):
    path = tmp_path / "words.npy"
    np.save(path, np.array([["a", "b"], ["c", "d"]]))
    with pytest.raises(MapError, match=rf"^terrain {path} holds <U1 values, not numbers$"):
        load_terrain_npy(path)
