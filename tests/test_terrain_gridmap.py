"""Terrain heights, the obstacle distance field and node conversions."""

import numpy as np
import pytest

from maapf_mj.errors import MapError, PlanningError
from maapf_mj.gridmap import DMIN_FLOOR, Cylinder, GridMap, clearance
from maapf_mj.terrain import Terrain, flat_terrain, hills_terrain, load_terrain_npy


def test_bilinear_height_is_exact_at_nodes_and_linear_between():
    z = np.arange(12, dtype=float).reshape(3, 4) ** 1.5
    t = Terrain(z, spacing=0.5)
    rows, cols = np.mgrid[0:3, 0:4]
    np.testing.assert_allclose(t.height_at(cols * 0.5, rows * 0.5), z)
    # midpoint of a cell is the mean of its four corners
    assert t.height_at(0.25, 0.75) == pytest.approx(z[1:3, 0:2].mean())
    # along an edge it is linear
    assert t.height_at(0.5 + 0.1, 0.0) == pytest.approx(z[0, 1] + 0.2 * (z[0, 2] - z[0, 1]))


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
