"""The sampling controllers (DWA, MPPI) and their unicycle rollouts: exact kinematics, the
dynamic window's limits, the compiled MPPI costs against their numpy reference, determinism,
bad settings, short closed loops on an ideal unicycle (forecasts given), and the ``dwa`` /
``mppi`` methods closed loop on the point plant (movers only sensed and predicted)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maapf_mj.errors import ScenarioError
from maapf_mj.local.controller_cfg import DwaCfg, MppiCfg, TwistLimits
from maapf_mj.local.dwa import DwaController, dynamic_window
from maapf_mj.local.mppi import MppiController, _costs_kernel, _PATH_STRIDE, _weights, rollout_costs
from maapf_mj.local.rollout import (
    MoverForecast, PathProgress, polyline_distance, rollout, static_gaps,
    stop_at_goal, travelled, unicycle_step)
from maapf_mj.local.route import plan_global_path
from maapf_mj.loop import run_episode
from maapf_mj.scenario import parse_scenario

LIMITS = TwistLimits(v_min=0.0, v_max=0.5, w_max=2.0)
RR = 0.22


def _arc_end(pose, v, w, duration):
    """The closed-form end pose of a constant twist: the arc ``x + v/ω (sin θ' − sin θ)``."""
    x, y, th = pose
    if w == 0.0:
        return np.array([x + v * duration * math.cos(th), y + v * duration * math.sin(th), th])
    th1 = th + w * duration
    return np.array([x + v / w * (math.sin(th1) - math.sin(th)),
                     y - v / w * (math.cos(th1) - math.cos(th)), th1])


@pytest.mark.parametrize("v, w", [(0.5, 0.0), (0.4, 1e-9), (0.3, 1.3), (-0.2, -2.0), (0.0, 0.7)])
def test_rollout_end_pose_is_the_exact_unicycle_integral(v, w):
    pose = np.array([1.0, -2.0, 0.4])
    traj = rollout(pose, np.tile([v, w], (37, 1)), 0.08)
    assert traj.shape == (38, 3) and np.array_equal(traj[0], pose)
    assert np.allclose(traj[-1], _arc_end(pose, v, w, 37 * 0.08), atol=1e-12)
    assert np.allclose(traj[11], _arc_end(pose, v, w, 11 * 0.08), atol=1e-12)


def test_rollout_of_a_control_sequence_is_the_chain_of_exact_steps():
    rng = np.random.default_rng(3)
    controls = rng.normal(0.0, 1.0, (50, 20, 2))
    pose = np.array([0.5, 0.5, -1.0])
    traj = rollout(pose, controls, 0.1)
    p = np.broadcast_to(pose, (50, 3))
    for k in range(20):
        p = unicycle_step(p, controls[:, k, 0], controls[:, k, 1], 0.1)
        assert np.allclose(traj[:, k + 1], p, atol=1e-12)


def test_polyline_distance_and_arc_length_against_a_dense_sampling():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.5], [4.0, 3.0]])
    prog = PathProgress(pts, window=10.0)
    arcs, window = prog.ahead(100.0)
    assert np.allclose(window, pts) and arcs[-1] == pytest.approx(2.0 + 1.5 + 2.5)
    xy = np.random.default_rng(0).uniform(-1.0, 5.0, (200, 2))
    dense_s = np.linspace(0.0, arcs[-1], 20001)
    dense = prog.points(dense_s)
    d_all = np.hypot(xy[:, None, 0] - dense[:, 0], xy[:, None, 1] - dense[:, 1])
    d, s = polyline_distance(xy, arcs, window)
    assert np.allclose(d, d_all.min(axis=1), atol=3e-4)
    unique = np.sort(d_all, axis=1)[:, 1] > d + 0.05  # skip points equidistant from two legs
    assert np.allclose(s[unique], dense_s[d_all.argmin(axis=1)][unique], atol=1e-3)


def test_forecast_interpolates_in_time_and_holds_its_ends():
    f = MoverForecast.from_tracks([
        ("a", 0.3, 1.0, np.array([0.0, 0.0]), np.array([2.0, 3.0]), np.array([[1.0, 0.0], [1.0, 2.0]])),
        ("b", 0.5, 1.0, np.array([5.0, 5.0]), None, None)])
    xy = f.at(np.array([0.0, 1.5, 2.5, 9.0]))
    assert np.allclose(xy[0], [[0, 0], [0.5, 0], [1, 1], [1, 2]])
    assert np.allclose(xy[1], [[5, 5]] * 4) and np.array_equal(f.radii, [0.3, 0.5])


def _from_tracks_reference(tracks):
    """MoverForecast.from_tracks's knots as numpy built them before (the oracle): each mover's
    sighting and its later predicted knots, concatenated, padded by repeating the last."""
    knots = []
    for _, _, t_seen, xy, pt, pp in tracks:
        t = np.array([t_seen], dtype=np.float64)
        p = np.asarray(xy, dtype=np.float64).reshape(1, 2)
        if pt is not None and len(pt):
            keep = np.asarray(pt) > t_seen
            t = np.concatenate([t, np.asarray(pt, dtype=np.float64)[keep]])
            p = np.concatenate([p, np.asarray(pp, dtype=np.float64).reshape(-1, 2)[keep]])
        knots.append((t, p))
    n = max(len(t) for t, _ in knots)
    return (np.array([np.pad(t, (0, n - len(t)), mode="edge") for t, _ in knots]),
            np.array([np.pad(p, ((0, n - len(p)), (0, 0)), mode="edge") for _, p in knots]))


def test_forecast_positions_and_travel_are_the_numpy_formulas_bit_for_bit():
    # MoverForecast's knots (from lists: one array call for all movers), MoverForecast.at and
    # travelled (give_way's movers and their speeds) in kernels: what numpy's concatenation and
    # padding, np.interp per mover and coordinate and np.hypot(*np.diff).sum(axis=1) give.
    rng = np.random.default_rng(8)
    for _ in range(300):
        tracks = []
        for i in range(int(rng.integers(0, 4))):
            h = int(rng.integers(0, 10))
            seen = float(rng.uniform(0, 5))
            pt = seen + np.cumsum(rng.choice([0.0, 0.1, 1.0], h)) if rng.random() < 0.8 else None
            pp = rng.normal(0, 4, (h, 2)) if pt is not None else None
            tracks.append((f"m{i}", 0.3, seen, rng.normal(0, 4, 2), pt, pp))
        f = MoverForecast.from_tracks(tracks)
        if tracks:  # the knots: as numpy concatenated and padded them, byte for byte
            times, positions = _from_tracks_reference(tracks)
            assert f.times.tobytes() == times.tobytes() and f.times.shape == times.shape
            assert f.positions.tobytes() == positions.tobytes() and f.positions.shape == positions.shape
        t = float(rng.uniform(0, 8)) + np.arange(0.0, rng.uniform(0.1, 5.0) + 1e-9, 0.1)
        want = np.empty((len(f), len(t), 2))
        for i in range(len(f)):
            for k in range(2):
                want[i, :, k] = np.interp(t, f.times[i], f.positions[i, :, k])
        got = f.at(t)
        assert got.tobytes() == want.tobytes()
        step = got[:, 1:] - got[:, :-1]
        assert travelled(got).tobytes() == np.hypot(step[..., 0], step[..., 1]).sum(axis=1).tobytes()
    long = rng.normal(0, 1, (3, 400, 2))  # past numpy's 128-element blocks
    step = long[:, 1:] - long[:, :-1]
    assert travelled(long).tobytes() == np.hypot(step[..., 0], step[..., 1]).sum(axis=1).tobytes()


@pytest.mark.parametrize("seed", range(5))
def test_the_dynamic_window_and_every_dwa_command_stay_within_the_limits(seed):
    rng = np.random.default_rng(seed)
    cfg = DwaCfg(acc_v=0.8, acc_w=2.5, dt=0.1)
    lim = TwistLimits(v_min=-0.1, v_max=0.6, w_max=1.5)
    for v, w in rng.uniform(-3.0, 3.0, (200, 2)):
        v_lo, v_hi, w_lo, w_hi = dynamic_window(v, w, cfg, lim)
        assert lim.v_min <= v_lo <= v_hi <= lim.v_max and -lim.w_max <= w_lo <= w_hi <= lim.w_max
        vc, wc = np.clip(v, lim.v_min, lim.v_max), np.clip(w, -lim.w_max, lim.w_max)
        assert v_hi - vc <= 0.08 + 1e-12 and vc - v_lo <= 0.08 + 1e-12
        assert w_hi - wc <= 0.25 + 1e-12 and wc - w_lo <= 0.25 + 1e-12
    path = np.array([[0.0, 0.0], [3.0, 3.0], [6.0, 0.0]])
    ctl = DwaController(cfg, lim, path, np.array([[3.0, 2.0, 0.4]]), RR)
    pose, prev = np.array([0.0, 0.0, rng.uniform(-3, 3)]), (0.0, 0.0)
    for k in range(150):
        cmd = ctl.command(k * 0.1, pose)
        assert lim.v_min <= cmd.v <= lim.v_max and abs(cmd.omega) <= lim.w_max
        assert abs(cmd.v - prev[0]) <= 0.08 + 1e-12 and abs(cmd.omega - prev[1]) <= 0.25 + 1e-12
        prev, pose = (cmd.v, cmd.omega), unicycle_step(pose, cmd.v, cmd.omega, 0.1)


def test_compiled_mppi_costs_equal_the_numpy_reference():
    rng = np.random.default_rng(1)
    path = np.array([[0.0, 0.0], [0.6, 0.3], [1.0, 0.0]])
    statics = np.array([[0.9, 0.5, 0.2], [1.0, -0.5, 0.2], [3.0, 0.6, 0.3]])
    movers = MoverForecast(("a", "b"), np.array([0.3, 0.4]), np.array([[0.0, 5.0], [0.0, 5.0]]),
                           np.array([[[2.0, 2.0], [2.0, -2.0]], [[4.0, 0.0], [0.0, 0.0]]]))
    cfg = MppiCfg(batch_size=300, time_steps=24)
    ctl = MppiController(cfg, LIMITS, path, statics, RR, ((-1.0, -3.0), (8.0, 0.6)),
                         goal_tolerance=0.3)
    pose = np.array([0.2, 0.1, 0.3])
    scene = ctl.scene(0.5, pose, movers)
    nominal = np.tile([0.45, -0.2], (24, 1))
    eps = rng.normal(0.0, 0.4, (300, 24, 2))
    cost, contact = _costs_kernel(pose, nominal, eps, ctl.lo, ctl.hi, cfg.model_dt,
                                  *scene.arrays(), _PATH_STRIDE, cfg.inflation, _weights(cfg))
    controls = np.clip(nominal + eps, ctl.lo, ctl.hi)
    ref_cost, ref_contact = rollout_costs(pose, controls, cfg.model_dt, scene, cfg)
    reached = np.hypot(*(rollout(pose, controls, cfg.model_dt)[..., :2] - path[-1]).T) <= 0.3
    assert 0 < contact.sum() < len(contact) and 0 < reached.any(axis=0).sum()  # every kind
    assert np.array_equal(contact, ref_contact) and np.allclose(cost, ref_cost, rtol=1e-10)


def test_a_rollout_stops_where_it_reaches_the_goal():
    traj = rollout(np.zeros(3), np.tile([0.5, 0.0], (2, 20, 1)) * [[[1, 1]], [[0.1, 1]]], 0.1)
    stopped = stop_at_goal(traj, np.array([0.52, 0.0]), 0.05)
    assert np.allclose(stopped[0, :10], traj[0, :10]) and np.allclose(stopped[0, 10:], traj[0, 10])
    assert np.array_equal(stopped[1], traj[1])  # never gets there


def test_mppi_is_deterministic_for_a_seed():
    path = np.array([[0.0, 0.0], [5.0, 1.0]])

    def commands(seed):
        ctl = MppiController(MppiCfg(batch_size=200), LIMITS, path, np.zeros((0, 3)), RR, seed=seed)
        pose, out = np.zeros(3), []
        for k in range(40):
            cmd = ctl.command(k * 0.02, pose)
            out.append((cmd.v, cmd.omega))
            pose = unicycle_step(pose, cmd.v, cmd.omega, 0.02)
        return np.array(out)

    assert np.array_equal(commands(4), commands(4))
    assert not np.array_equal(commands(4), commands(5))


@pytest.mark.parametrize("cls, key, value, message", [
    (DwaCfg, "v_samples", 0, "v_samples must be > 0, got 0"),
    (DwaCfg, "sim_time", -1.0, "sim_time must be > 0, got -1.0"),
    (DwaCfg, "acc_w", 0.0, "acc_w must be > 0, got 0.0"),
    (DwaCfg, "w_heading", -0.5, "w_heading must be ≥ 0, got -0.5"),
    (MppiCfg, "batch_size", -5, "batch_size must be > 0, got -5"),
    (MppiCfg, "time_steps", 0, "time_steps must be > 0, got 0"),
    (MppiCfg, "temperature", 0.0, "temperature must be > 0, got 0.0"),
    (MppiCfg, "wz_std", -0.1, "wz_std must be > 0, got -0.1"),
    (MppiCfg, "w_goal", -1.0, "w_goal must be ≥ 0, got -1.0"),
])
def test_bad_controller_settings_fail_with_one_precise_message(cls, key, value, message):
    with pytest.raises(ValueError) as info:
        cls(**{key: value})
    assert str(info.value) == message
    section = "dwa" if cls is DwaCfg else "mppi"
    raw = {"start": [1.0, 1.0], "goal": [8.0, 8.0], "map": {"rows": 10, "cols": 10},
           section: {key: value}}
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw)
    assert str(info.value) == f"scenario: [{section}]: {message}"


def test_twist_limits_reject_what_cannot_be_driven():
    with pytest.raises(ValueError, match=r"^v_max must be > 0, got 0.0$"):
        TwistLimits(v_max=0.0)
    with pytest.raises(ValueError, match=r"^v_min must be ≤ 0, got 0.2$"):
        TwistLimits(v_min=0.2)


# --------------------------------------------------------------------------- closed loops


def _controller(kind, path, statics, bounds):
    if kind == "dwa":
        return DwaController(DwaCfg(), LIMITS, path, statics, RR, bounds)
    return MppiController(MppiCfg(), LIMITS, path, statics, RR, bounds, seed=0)


def _drive(kind, path, *, statics=np.zeros((0, 3)), mover=None, seen=True, duration=60.0,
           dt=0.02, bounds=((-1.0, -5.0), (15.0, 5.0))):
    """An ideal unicycle at 50 Hz under ``kind`` until within 0.3 m of the path's end; a mover
    ``(start, velocity, radius)`` goes straight and is forecast exactly (if ``seen``). Returns
    (reached, time, path length, smallest gap to anything)."""
    ctl = _controller(kind, path, statics, bounds)
    pose, travelled, gap = np.array([*path[0], 0.0]), 0.0, math.inf
    for k in range(int(duration / dt)):
        t = k * dt
        forecast = MoverForecast.empty()
        if mover is not None:
            p0, vel, r = mover
            knots = t + np.arange(0.0, 10.0, 0.5)
            if seen:
                forecast = MoverForecast(("m",), np.array([r]), knots[None],
                                         (p0 + vel * knots[:, None])[None])
            gap = min(gap, math.dist(pose[:2], p0 + vel * t) - r - RR)
        gap = min(gap, float(static_gaps(pose[:2], statics, RR)))
        if math.dist(pose[:2], path[-1]) < 0.3:
            return True, t, travelled, gap
        cmd = ctl.command(t, pose, forecast)
        new = unicycle_step(pose, cmd.v, cmd.omega, dt)
        travelled += math.dist(new[:2], pose[:2])
        pose = new
    return False, duration, travelled, gap


@pytest.mark.parametrize("kind", ["dwa", "mppi"])
def test_on_an_empty_map_each_drives_to_the_goal_almost_straight(kind):
    path = np.array([[0.0, 0.0], [12.0, 0.0]])
    reached, t, travelled, _ = _drive(kind, path)
    assert reached and travelled <= 1.02 * 11.7
    assert t <= 1.25 * 11.7 / LIMITS.v_max


@pytest.mark.parametrize("kind", ["dwa", "mppi"])
def test_a_static_cylinder_on_the_straight_line_is_passed_without_contact(kind):
    scenario = parse_scenario({"start": [1.0, 5.0], "goal": [13.0, 5.0],
                               "map": {"rows": 11, "cols": 15,
                                       "obstacles": {"cylinders": [[7.0, 5.0, 0.4]]}}})
    path = plan_global_path(scenario.grid_map, scenario.start, scenario.goal, scenario.planner,
                            "improved")
    statics = np.array([[7.0, 5.0, 0.4]])
    reached, _, travelled, gap = _drive(kind, path, statics=statics, bounds=((0, 0), (14, 10)))
    assert reached and gap > 0 and travelled <= 1.1 * 12.0


@pytest.mark.parametrize("kind", ["dwa", "mppi"])
def test_a_mover_crossing_when_the_robot_gets_there_is_avoided(kind):
    # At 0.5 m/s the robot reaches x = 6 at t ≈ 12 s; the mover crosses y = 0 there then.
    path = np.array([[0.0, 0.0], [12.0, 0.0]])
    mover = (np.array([6.0, 4.8]), np.array([0.0, -0.4]), 0.4)
    reached, _, _, gap = _drive(kind, path, mover=mover)
    assert reached and gap > 0
    _, _, _, blind_gap = _drive(kind, path, mover=mover, seen=False)
    assert blind_gap < -0.3  # without the forecast it drives into the mover


# --------------------------------------------------------------------------- on the point plant


def _scene(**extra):
    raw = {"name": "twist", "start": [1.0, 5.0], "goal": [13.0, 5.0],
           "map": {"rows": 11, "cols": 15}, "sim": {"duration": 60.0}}
    raw.update(extra)
    return parse_scenario(raw)


CROSSING = _scene(movers=[{"name": "crosser", "radius": 0.4, "motion": {
    "kind": "linear", "start": [7.0, 9.8], "velocity": [0.0, -0.4]}}])
"""At 0.5 m/s the robot reaches x = 7 after ≈ 12 s; the mover crosses y = 5 there then."""


@pytest.mark.parametrize("method", ["dwa", "mppi"])
def test_point_plant_closed_loop_on_an_empty_map(method):
    s = run_episode(_scene(), plant="point", method=method, seed=0)
    assert (s.outcome, s.collisions) == ("reached", 0)
    assert s.path_length <= 1.02 * 12.0 and s.time <= 1.25 * 12.0 / 0.5


@pytest.mark.parametrize("method", ["dwa", "mppi"])
def test_point_plant_closed_loop_passes_a_static_cylinder_on_the_line(method):
    scene = _scene(map={"rows": 11, "cols": 15, "obstacles": {"cylinders": [[7.0, 5.0, 0.4]]}})
    s = run_episode(scene, plant="point", method=method, seed=0)
    assert (s.outcome, s.collisions) == ("reached", 0) and s.min_clearance > 0
    assert s.path_length <= 1.1 * 12.0


@pytest.mark.parametrize("method", ["dwa", "mppi"])
def test_point_plant_closed_loop_avoids_a_crossing_mover_it_only_sees_and_predicts(method):
    blind = run_episode(CROSSING, plant="point", method="astar", seed=0)
    assert blind.collided_with == ("crosser",)  # the crossing is a real conflict
    s = run_episode(CROSSING, plant="point", method=method, seed=0)
    assert (s.outcome, s.collisions) == ("reached", 0) and s.min_clearance > 0


def test_a_bad_controller_setting_is_one_line_and_exit_2(tmp_path, capsys):
    from maapf_mj.cli import main

    path = tmp_path / "bad.toml"
    path.write_text('start = [1.0, 1.0]\ngoal = [8.0, 8.0]\n[map]\nrows = 10\ncols = 10\n'
                    '[mppi]\ntemperature = 0.0\n')
    assert main(["run", str(path), "--robot", "point", "--method", "mppi", "--no-rrd"]) == 2
    assert capsys.readouterr().err == f"maapf: error: {path}: [mppi]: temperature must be > 0, got 0.0\n"


def test_the_logged_rollouts_are_the_ones_the_loop_handed_over(tmp_path):
    import argparse

    from maapf_mj.viz import entities as E
    from maapf_mj.viz.blueprint import episode_blueprint
    from maapf_mj.viz.logger import RerunLogger
    from maapf_mj.viz.options import add_rerun_args
    from maapf_mj.viz.readback import read_rows
    from maapf_mj.viz.stream import open_recording

    class Both:
        """The rerun logger, and a note of every new plan it was handed."""

        def __init__(self, logger):
            self.logger, self.plans, self.samples = logger, [], []

        def on_start(self, start):
            self.logger.on_start(start)

        def on_tick(self, state):
            if not self.plans or state.nav.rollout is not self.plans[-1][1]:
                self.plans.append((state.step, state.nav.rollout))
                self.samples.append(state.nav.rollouts)
            self.logger.on_tick(state)

        def on_end(self, summary):
            self.logger.on_end(summary)

    path = tmp_path / "mppi.rrd"
    parser = argparse.ArgumentParser()
    add_rerun_args(parser)
    scene = _scene(goal=[4.0, 5.0], sim={"duration": 3.0})
    with open_recording(parser.parse_args(["--rrd", str(path)]), name="mppi",
                        blueprint=episode_blueprint()) as recording:
        both = Both(RerunLogger(recording.stream))
        run_episode(scene, plant="point", method="mppi", seed=0, observer=both)
    _, temporal = read_rows(path)
    plans = temporal[E.TOP_ROLLOUT]
    assert [r["step"] for r in plans] == [step for step, _ in both.plans]
    assert len(plans) == int(3.0 / MppiCfg().model_dt) + 1  # one per cycle
    for row, (_, plan) in zip(plans, both.plans):
        assert np.allclose(row["LineStrips2D:strips"][0], plan[:, :2])
    samples = temporal[E.TOP_ROLLOUTS]
    assert len(samples[0]["LineStrips2D:strips"]) == MppiCfg().log_samples
    assert np.allclose(samples[-1]["LineStrips2D:strips"][3], both.samples[-1][3, :, :2])


def test_on_the_mujoco_robot_the_twist_drives_the_wheels_to_the_goal():
    pytest.importorskip("mujoco")
    scene = _scene(map={"rows": 11, "cols": 15, "obstacles": {"cylinders": [[7.0, 5.0, 0.4]]}},
                   sim={"duration": 40.0})
    s = run_episode(scene, plant="mujoco", method="dwa", seed=0)
    assert (s.outcome, s.collisions, s.mujoco_warnings) == ("reached", 0, {})
    assert s.path_length <= 1.1 * 12.0 and s.time <= 1.3 * 12.0 / 0.5
