"""The notebook API: ``maapf_mj.run_episode`` returns arrays that agree with the loop's summary
on both plants, a recording on request, and ``import maapf_mj`` stays light."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import maapf_mj
from conftest import REPO, SIM

TABLE4 = SIM / "paper_table4.toml"


@pytest.fixture(scope="module", params=["point", "mujoco"])
def episode(request):
    return maapf_mj.run_episode(TABLE4, robot=request.param, method="maapf", seed=0)


def test_arrays_agree_with_the_summary(episode):
    s = episode.summary
    assert s.robot == episode.robot
    np.testing.assert_allclose(episode.robot_xy[-1], s.final_xy, atol=1e-12)
    assert episode.path_length == pytest.approx(s.path_length, rel=1e-9)
    assert len(episode.events_of("collision")) == s.collisions
    assert len(episode.local_plans) == s.local_plans
    assert episode.t[-1] == pytest.approx(s.time)
    assert episode.clearance.min() == pytest.approx(s.min_clearance)
    n = len(episode.t)
    assert episode.robot_xy.shape == (n, 2) and episode.robot_yaw.shape == (n,)
    assert episode.speed.shape == (n,) and set(episode.mode) <= {"global", "local"}
    assert set(episode.movers) == {m.name for m in episode.scenario.movers}
    for name, xy in episode.movers.items():
        mover = next(m for m in episode.scenario.movers if m.name == name)
        np.testing.assert_allclose(xy, mover.position(episode.t), atol=1e-9)


def test_forecasts_are_the_scored_predictions(episode):
    s = episode.summary
    for name, err in s.predictor_errors.items():
        f = episode.forecasts.get(name)
        if err.n == 0:
            assert f is None
            continue
        assert len(f.t) == err.n
        assert f.ade.mean() == pytest.approx(err.ade) and f.fde.mean() == pytest.approx(err.fde)
        ade = np.nanmean(np.hypot(*(f.xy - f.truth).transpose(2, 0, 1)), axis=1)
        np.testing.assert_allclose(ade, f.ade, rtol=1e-9)
    # every forecast is of a mover the sensor had seen
    seen = set(episode.detection_mover)
    assert all(set(f.mover) <= seen for f in episode.forecasts.values())


def test_detections_are_near_the_true_movers(episode):
    assert len(episode.detection_t)
    noise = episode.scenario.sensor.noise_std
    for t, name, xy in zip(episode.detection_t, episode.detection_mover, episode.detection_xy):
        k = int(np.searchsorted(episode.t, t))
        assert np.hypot(*(xy - episode.movers[name][k])) < 6 * noise + 1e-9


def test_local_plans_are_snapshots_of_the_local_map(episode):
    plans = [p for p in episode.local_plans if len(p.path)]
    assert plans
    for p in plans:
        k = int(np.searchsorted(episode.t, p.t))
        assert episode.mode[k] == "local"
        assert np.hypot(*(p.path[0] - p.robot_xy)) < 0.5
        assert len(p.obstacles) and np.all(np.isfinite(p.goal))


def test_record_writes_the_recording(tmp_path):
    rrd = tmp_path / "ep.rrd"
    ep = maapf_mj.run_episode(SIM / "paper_table3.toml", robot="point", method="apf", seed=1,
                              record=rrd)
    static, temporal = maapf_mj.read_tables(rrd)
    robot = temporal["world/robot"]
    assert robot.num_rows == len(ep.t)
    np.testing.assert_allclose(robot.column("sim_time").to_numpy(), ep.t, atol=1e-9)
    xyz = np.array(robot.column("Transform3D:translation").to_pylist()).reshape(-1, 3)
    np.testing.assert_allclose(xyz[:, :2], ep.robot_xy, atol=1e-5)


def test_scenarios_from_paths_and_benchmark_scenes():
    gen = maapf_mj.make_scenario("random", "easy", 3)
    ep = maapf_mj.run_episode(gen, robot="point", method="astar", seed=3)
    assert ep.summary.scenario == gen.scenario.name and ep.summary.seed == 3
    scenario = maapf_mj.load_scenario(TABLE4)
    assert maapf_mj.run_episode(scenario, method="astar").summary.method == "astar"


def test_import_is_light():
    code = ("import sys, maapf_mj; heavy = {'matplotlib', 'mujoco', 'rerun', 'numba', 'scipy'}; "
            "sys.exit(sorted(heavy & set(sys.modules)) or 0)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "run_episode" in dir(maapf_mj)
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        maapf_mj.nope  # noqa: B018
