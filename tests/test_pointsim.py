"""The point-robot plant and ``maapf run``: outcomes, geometric collisions, sensing, the
observer protocol and the command's errors (determinism: tests/test_plants.py)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import SIM
from maapf_mj.cli import main
from maapf_mj.local.route import advance_along, project_on_path
from maapf_mj.loop import run_episode
from maapf_mj.pointsim import visible
from maapf_mj.scenario import load_scenario, parse_scenario

CROSSING = {
    "name": "crossing",
    "start": [0.0, 5.0], "goal": [10.0, 5.0],
    "map": {"rows": 11, "cols": 11},
    "robot": {"radius": 0.2},
    "sensor": {"detection_radius": 5.0},
    "sim": {"duration": 60.0},
    "movers": [{"name": "crosser", "radius": 0.4,
                "motion": {"kind": "linear", "start": [5.0, 9.0], "velocity": [0.0, -0.35]}}],
}


def test_open_map_without_movers_is_reached_at_cruise_speed():
    raw = {**CROSSING, "movers": []}
    s = run_episode(parse_scenario(raw), method="maapf")
    assert s.outcome == "reached" and s.collisions == 0 and s.local_plans == 0
    assert s.path_length == pytest.approx(10.0 - 0.2, abs=0.02)
    assert s.time == pytest.approx(s.path_length / 0.5, abs=0.05)
    assert s.min_clearance == math.inf


def test_blind_astar_collides_and_maapf_avoids():
    scenario = parse_scenario(CROSSING)
    blind = run_episode(scenario, method="astar")
    assert blind.outcome == "collided" and blind.collisions == 1
    assert blind.collided_with == ("crosser",) and blind.end == "reached"
    assert blind.min_clearance < 0
    assert [e.kind for e in blind.events].count("collision") == 1
    fused = run_episode(scenario, method="maapf")
    assert fused.outcome == "reached" and fused.collisions == 0 and fused.local_plans >= 1
    assert fused.min_clearance > 0
    # every predictor was scored online against the mover's true future
    for name in ("ar", "kf", "pf", "cv"):
        err = fused.predictor_errors[name]
        assert err.n > 0 and 0 <= err.ade <= err.fde * 2 + 1


def test_constant_velocity_prediction_of_a_linear_mover_is_nearly_exact():
    raw = {**CROSSING, "sensor": {"detection_radius": 5.0, "noise_std": 0.0}}
    s = run_episode(parse_scenario(raw), method="astar")
    assert s.predictor_errors["cv"].fde < 1e-6


class Recorder:
    def __init__(self, fail_at: int | None = None) -> None:
        self.starts, self.ticks, self.ends, self.fail_at = [], [], [], fail_at

    def on_start(self, start):
        self.starts.append(start)

    def on_tick(self, state):
        if self.fail_at is not None and state.step == self.fail_at:
            raise RuntimeError("observer failed")
        self.ticks.append(state)

    def on_end(self, summary):
        self.ends.append(summary)


def test_observer_sees_every_tick_and_the_summary():
    rec = Recorder()
    s = run_episode(parse_scenario(CROSSING), method="maapf", observer=rec)
    assert [(st.plant, st.method.name, dict(st.world)) for st in rec.starts] == [("point", "maapf", {})]
    np.testing.assert_array_equal(rec.starts[0].global_path[[0, -1]], [[0.0, 5.0], [10.0, 5.0]])
    assert rec.ends == [s]
    steps = [st.step for st in rec.ticks]
    assert steps == list(range(len(steps)))
    assert rec.ticks[-1].t == pytest.approx(s.time)
    kinds = [e.kind for st in rec.ticks for e in st.events]
    assert kinds == [e.kind for e in s.events]
    assert any(st.nav.mode == "local" and st.nav.local_path is not None for st in rec.ticks)
    assert all(st.detections.keys() <= {"crosser"} for st in rec.ticks)
    # detections only on scan ticks (10 Hz of a 50 Hz control loop)
    assert all(not st.detections for st in rec.ticks if st.step % 5)


def test_observer_gets_none_when_the_episode_fails():
    rec = Recorder(fail_at=10)
    with pytest.raises(RuntimeError):
        run_episode(parse_scenario(CROSSING), observer=rec)
    assert rec.ends == [None]


def test_line_of_sight_hides_a_mover_behind_a_static_cylinder():
    statics = np.array([[5.0, 0.0, 0.5]])
    assert not visible(np.zeros(2), np.array([10.0, 0.0]), statics)
    assert visible(np.zeros(2), np.array([10.0, 2.0]), statics)
    raw = {**CROSSING, "map": {"rows": 11, "cols": 11, "obstacles": {"cylinders": [[5.0, 7.0, 0.5]]}},
           "movers": [{"name": "hidden", "radius": 0.3,
                       "motion": {"kind": "linear", "start": [5.0, 9.0], "velocity": [0.0, 0.0]}}]}
    rec = Recorder()
    run_episode(parse_scenario(raw), method="astar", observer=rec)
    seen_x = np.array([st.robot_xyz[0] for st in rec.ticks if st.detections])
    # in range (4 m off the path, R_d 5 m) for |x − 5| ≤ 3; in the cylinder's shadow near x = 5
    assert seen_x.min() < 3.0 and seen_x.max() > 7.0
    assert np.all(np.abs(seen_x - 5.0) > 0.9)
    assert np.all(np.abs(seen_x - 5.0) <= 3.0 + 1e-9)


def test_path_following_is_exact_on_the_path():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    p = np.array([0.5, 0.0])
    np.testing.assert_allclose(advance_along(path, p, 0.7), [1.0, 0.2])
    np.testing.assert_allclose(advance_along(path, p, 5.0), [1.0, 1.0])  # holds at the end
    i, frac, dist = project_on_path(path, np.array([1.3, 0.5]))
    assert (i, frac, dist) == (1, 0.5, pytest.approx(0.3))


def test_paper_table4_is_a_drivable_fixed_scene():
    s = load_scenario(SIM / "paper_table4.toml")
    assert len(s.obstacles) == 97 and len(s.movers) == 2
    assert (s.start, s.goal) == ((1.0, 1.0), (20.0, 20.0))
    z = s.terrain.heights
    slopes = np.degrees(np.arctan(np.maximum(np.abs(np.diff(z, axis=0)).max(), np.abs(np.diff(z, axis=1)).max())))
    assert slopes < 15.0
    statics = np.array([(c.x, c.y, c.radius) for c in s.obstacles])
    for m in s.movers:
        track = m.position(np.linspace(0, 60, 601))
        gap = np.hypot(track[:, None, 0] - statics[None, :, 0], track[:, None, 1] - statics[None, :, 1]) - statics[:, 2]
        assert gap.min() > m.radius  # movers never run through static cylinders
    np.testing.assert_allclose(s.movers[1].position(0.0), [3.0, 4.0])
    np.testing.assert_allclose(s.movers[1].position(100.0), [3.0, 8.0], atol=1e-4)
    np.testing.assert_allclose((s.movers[1].position(1e-4) - s.movers[1].position(0.0)) / 1e-4,
                               [0.0284, 0.2558], atol=1e-5)


def test_paper_table3_second_mover_uses_the_spec_velocity():
    s = load_scenario(SIM / "paper_table3.toml")
    np.testing.assert_allclose(s.movers[1].position(200.0), [14.0, 15.0])
    np.testing.assert_allclose([m.position(200.0) for m in s.movers][::2], [[20.8, 14.0], [13.0, -2.0]])


# --------------------------------------------------------------------------- the command


def _write(tmp_path, text: str):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


BASE = 'start = [0.0, 0.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 6\ncols = 6\n'


@pytest.mark.parametrize("extra,message", [
    ('[[movers]]\nname = "m"\n', "mover 'm' has no motion"),
    ('[[movers]]\nname = "m"\nmotion = { kind = "teleport" }\n',
     "mover 'm': unknown motion kind 'teleport' (expected one of: linear, back_and_forth, waypoints, polynomial, replay)"),
    ('[sensor]\ndetection_radius = 0.0\n', "[sensor]: detection_radius must be > 0 m, got 0.0"),
    ('[sensor]\ndetection_radius = -2.0\n', "[sensor]: detection_radius must be > 0 m, got -2.0"),
    ('[map.obstacles]\ncylinders = [[0.0, 0.1]]\n', "start (0, 0) is inside an obstacle"),
])
def test_bad_scenarios_are_one_line_and_exit_2(tmp_path, capsys, extra, message):
    path = _write(tmp_path, BASE + extra)
    assert main(["run", str(path), "--robot", "point", "--no-rrd"]) == 2
    err = capsys.readouterr().err
    assert err == f"maapf: error: {path}: {message}\n"


def test_bad_options_exit_2(tmp_path, capsys):
    path = _write(tmp_path, BASE)
    assert main(["run", str(path), "--robot", "point", "--no-rrd", "--speed", "-1"]) == 2
    assert capsys.readouterr().err == "maapf: error: --speed must be > 0 m/s, got -1\n"
    assert main(["run", str(path), "--method", "teleport"]) == 2
    assert "invalid choice: 'teleport'" in capsys.readouterr().err


def test_run_json_is_the_summary_dict(tmp_path, capsys):
    path = tmp_path / "crossing.toml"
    path.write_text(
        'start = [0.0, 5.0]\ngoal = [10.0, 5.0]\n[map]\nrows = 11\ncols = 11\n[robot]\nradius = 0.2\n'
        '[[movers]]\nname = "crosser"\nradius = 0.4\n'
        'motion = { kind = "linear", start = [5.0, 9.0], velocity = [0.0, -0.35] }\n')
    assert main(["run", str(path), "--robot", "point", "--no-rrd", "--method", "astar", "--seed", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["outcome"] == "collided" and d["collisions"] == 1 and d["seed"] == 1
    assert d["method"] == "astar" and d["robot"] == "point"
    assert set(d["predictor_errors"]) == {"ar", "kf", "pf", "cv"}
    assert main(["run", str(path), "--robot", "point", "--no-rrd", "--speed", "1.0"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[1].split() == ["outcome", "reached"]
