"""The recording's top views carry the global path, start, goal and the robot's trail; the
detections (the predictors' input) and the navigator mode are logged; the blueprint shows the
camera when there is one."""

from __future__ import annotations

import numpy as np
import pytest

import maapf_mj
from conftest import SIM
from maapf_mj.viz import entities as E


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    rrd = tmp_path_factory.mktemp("viz") / "table4.rrd"
    ep = maapf_mj.run_episode(SIM / "paper_table4.toml", robot="point", seed=0, record=rrd)
    return ep, *maapf_mj.read_tables(rrd)


def test_top_view_has_path_endpoints_and_trail(recorded):
    ep, static, temporal = recorded
    [strip] = static[E.TOP_GLOBAL_PATH].column("LineStrips2D:strips").to_pylist()[-1]
    np.testing.assert_allclose(np.array(strip), ep.global_path)
    for path, xy in ((E.TOP_START, ep.scenario.start), (E.TOP_GOAL, ep.scenario.goal)):
        [point] = static[path].column("Points2D:positions").to_pylist()[-1]
        np.testing.assert_allclose(point, xy)
    segments = temporal[E.TOP_ROBOT_TRAIL].column("LineStrips2D:strips").to_pylist()
    assert len(segments) == len(ep.t)
    np.testing.assert_allclose(segments[-1][0][-1], ep.summary.final_xy, atol=1e-6)
    np.testing.assert_allclose(segments[0][0][0], ep.scenario.start, atol=1e-6)


def test_detections_and_mode_are_logged(recorded):
    ep, _, temporal = recorded
    table = temporal[E.TOP_DETECTIONS]
    rows = [(t, xy) for t, xy in zip(table.column("sim_time").to_numpy(),
                                     table.column("Points2D:positions").to_pylist()) if xy]
    logged = np.array([p for _, xy in rows for p in xy])
    np.testing.assert_allclose(logged, ep.detection_xy, atol=1e-6)
    np.testing.assert_allclose(np.repeat([t for t, xy in rows], [len(xy) for _, xy in rows]),
                               ep.detection_t, atol=1e-9)
    mode = np.array([v[0] for v in temporal[E.MODE].column("Scalars:scalars").to_pylist()])
    np.testing.assert_array_equal(mode == 1.0, ep.mode == "local")


def _views(item):
    views = []
    for child in getattr(item, "contents", None) or []:
        views += _views(child) if hasattr(child, "contents") and not hasattr(child, "origin") \
            else [child]
    return views


def test_blueprint_shows_the_camera_only_with_camera():
    from maapf_mj.viz.blueprint import episode_blueprint

    def names(bp):
        return {(v.name, str(v.origin)) for v in _views(bp.root_container)}
    assert ("Chase camera", E.CAMERA) in names(episode_blueprint(camera=True))
    assert "Chase camera" not in {n for n, _ in names(episode_blueprint())}
    assert ("Navigator mode", E.MODE) in names(episode_blueprint())
