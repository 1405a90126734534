"""Figures: every file a command writes opens as a real picture, the data drawn is the data
computed, matplotlib stays out of commands that draw nothing, and a missing ``plots`` extra is
one line naming it."""

from __future__ import annotations

import builtins
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, SIM
from maapf_mj.cli import main
from maapf_mj.planning import PLANNERS
from plotting import assert_picture, line_data

PAPER = SIM / "paper_static.toml"


def test_planners_plot_draws_every_planners_path(tmp_path, capsys):
    out = tmp_path / "planners.png"
    assert main(["planners", str(PAPER), "--json", "--plot", str(out), "--svg"]) == 0
    captured = capsys.readouterr()
    # on a cold numba cache (this test run first) the planner's one-line notice comes before
    figures = [line for line in captured.err.splitlines()
               if not line.startswith("maapf: building the numba cache")]
    assert figures == [f"figure: {out}", f"figure: {out.with_suffix('.svg')}"]
    assert_picture(out, min_size=(1000, 800))
    assert out.with_suffix(".svg").read_text().lstrip().startswith("<?xml")

    import json

    from maapf_mj.commands.plan import _run
    from maapf_mj.plots.planning import plan_figure
    from maapf_mj.scenario import load_scenario

    planned = json.loads(captured.out)["planners"]
    scenario = load_scenario(PAPER)
    rows = {n: _run(scenario, n, "numba") for n in PLANNERS}
    fig = plan_figure(scenario, {n: r for n, (r, _) in rows.items()},
                      {n: m for n, (_, m) in rows.items()}, title="t")
    for name in PLANNERS:
        np.testing.assert_allclose(line_data(fig, f"path:{name}"),
                                   np.array(planned[name]["path"])[:, :2])
    bars = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "bars:turning_points"]
    assert [b.get_height() for b in bars] == [planned[n]["turning_points"] for n in PLANNERS]
    cylinders = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "cylinder"]
    assert len(cylinders) == len(scenario.grid_map.obstacles)


def test_plan_plot_is_one_path(tmp_path):
    out = tmp_path / "plan.png"
    assert main(["plan", str(PAPER), "--planner", "traditional", "--plot", str(out)]) == 0
    assert_picture(out)


def test_unwritable_figure_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["plan", str(PAPER), "--plot", str(blocker / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"maapf: error: cannot write figure {blocker / 'x.png'}: ")
    assert err.count("\n") == 1


def test_missing_plots_extra_is_one_line_naming_it(tmp_path, monkeypatch, capsys):
    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    assert main(["plan", str(PAPER), "--plot", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert err == ("maapf: error: plan figures need matplotlib: install the plots extra: "
                   "pip install 'maapf_mj[plots]'\n")
    assert not (tmp_path / "p.png").exists()


@pytest.mark.parametrize("argv", [
    ["plan", str(PAPER)],
    ["planners", str(PAPER), "--json"],
    ["predictors", "--synthetic", "--tracks", "3"],
    ["run", str(SIM / "paper_table3.toml"), "--robot", "point", "--no-rrd", "--duration", "2"],
])
def test_commands_without_plot_never_import_matplotlib(argv):
    code = ("import sys; from maapf_mj.cli import main; code = main(sys.argv[1:]); "
            "sys.exit(3 if 'matplotlib' in sys.modules else code)")
    proc = subprocess.run([sys.executable, "-c", code, *argv], cwd=REPO, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]


# -- predictors ------------------------------------------------------------------------------

def _evaluation():
    from maapf_mj.prediction.evaluate import evaluate
    from maapf_mj.prediction.synthetic import paper_protocol

    windows = next(ws for ws in paper_protocol(20, seed=3, noise=0.1) if ws.name == "paper-all")
    return evaluate(windows, ("ar", "kf", "cv"), online_sample=2)


def test_informative_windows_are_the_extremes():
    from maapf_mj.plots.predictors import informative_windows, turning_angle, window_ade

    ev = _evaluation()
    picks = informative_windows(ev)
    errors = window_ade(ev)
    assert [why for _, why in picks] == ["largest error spread", "sharpest turn", "hardest",
                                         "typical (median error)"]
    assert len({w for w, _ in picks}) == 4
    assert picks[0][0] == int(np.argmax(np.ptp(errors, axis=0)))
    turn = turning_angle(ev.windows.observed, ev.windows.future)
    assert turn[picks[1][0]] >= np.sort(turn)[-2] - 1e-12  # the sharpest, or next if taken
    assert errors.mean(0)[picks[2][0]] >= np.sort(errors.mean(0))[-3]


def test_turning_angle_of_a_right_angle():
    from maapf_mj.plots.predictors import turning_angle

    obs = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]])
    fut = np.array([[[3.0, 1.0], [3.0, 2.0]]])
    assert turning_angle(obs, fut)[0] == pytest.approx(np.pi / 2)


def test_predictor_figures_mark_points_and_label_small_errors(tmp_path):
    from maapf_mj.plots.predictors import errors_figure, informative_windows, tracks_figure, write_figures

    ev = _evaluation()
    fig = tracks_figure(ev)
    w = informative_windows(ev)[0][0]
    drawn = line_data(fig, f"predicted:kf:{w}")
    np.testing.assert_allclose(drawn[1:], ev.predictions["kf"][w])
    np.testing.assert_allclose(drawn[0], ev.windows.observed[w, -1])
    line = next(l for ax in fig.axes for l in ax.get_lines() if l.get_gid() == f"predicted:kf:{w}")
    assert line.get_marker() == "x"

    small = [ev.__class__(ev.windows, ev.predictions,
                          {k: s.__class__(**{**vars(s), "mse": 0.03 + 0.2 * i})
                           for i, (k, s) in enumerate(ev.scores.items())})]
    fig = errors_figure(small, seed=0)
    fig.canvas.draw()
    ax = fig.axes[0]
    low, high = ax.get_ylim()
    labels = [t.get_text() for t, v in zip(ax.get_yticklabels(), ax.get_yticks())
              if low <= v <= high]
    assert len([s for s in labels if s]) >= 2 and all(s and float(s) < 1 for s in labels), labels
    written = write_figures([ev], tmp_path)
    assert [p.name for p in written] == ["tracks_paper-all.png", "errors_and_times.png"]
    for p in written:
        assert_picture(p)


# -- benchmark -------------------------------------------------------------------------------

def test_bench_outcome_figure_draws_every_rate():
    from maapf_mj.bench.report import aggregate
    from maapf_mj.plots.bench import OUTCOMES, outcomes_figure

    def rec(suite, method, seed, outcome):
        return {"suite": suite, "difficulty": "medium", "robot": "point", "method": method,
                "predictor": "-", "seed": seed, "outcome": outcome,
                "success": outcome == "reached", "collisions": int(outcome == "collided")}
    outcomes = ["reached", "reached", "stuck", "timeout", "collided"]
    records = [rec(s, m, k, outcomes[(k + i) % 5]) for s in ("random", "crowd")
               for i, m in enumerate(("astar", "apf")) for k in range(5)]
    rows = aggregate(records)
    fig = outcomes_figure(rows)
    assert len(fig.axes) == 2
    for key, _, _ in OUTCOMES:
        bars = [p for p in fig.axes[0].patches if p.get_gid() == f"{key}:random/medium/point"]
        assert [b.get_height() for b in bars] == pytest.approx(
            [100 * r.rates[key].value for r in rows if r.suite == "random"])
    assert fig.legends and not fig.axes[0].get_legend()  # the legend is off the bars


def test_bench_outcome_figure_of_a_flawless_sweep(tmp_path):
    # every episode reached: a success rate of 100 % (and 0 % elsewhere) draws without error
    from maapf_mj.bench.report import aggregate
    from maapf_mj.plots.bench import write_outcomes

    records = [{"suite": "random", "difficulty": "medium", "robot": "point", "method": "maapf+",
                "predictor": "ar", "seed": k, "outcome": "reached", "success": True,
                "collisions": 0} for k in range(30)]
    (path,) = write_outcomes(aggregate(records), tmp_path / "outcomes.png")
    assert_picture(path)


# -- a closed-loop run -----------------------------------------------------------------------

TABLE4 = SIM / "paper_table4.toml"


@pytest.fixture(scope="module")
def table4_point():
    import maapf_mj

    return maapf_mj.run_episode(TABLE4, robot="point", method="maapf", seed=0)


def _collection(fig, gid):
    found = [c for ax in fig.axes for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def test_run_figure_draws_the_trace(table4_point):
    from maapf_mj.plots.episode import episode_figure, pick_plans

    trace = table4_point
    fig = episode_figure(trace)
    segments = _collection(fig, "trail:robot").get_segments()
    np.testing.assert_allclose(segments[-1][-1], trace.summary.final_xy, atol=1e-12)
    np.testing.assert_allclose(segments[0][0], trace.scenario.start, atol=1e-12)
    assert len(segments) == len(trace.t) - 1
    for name, xy in trace.movers.items():
        np.testing.assert_allclose(_collection(fig, f"trail:{name}").get_segments()[-1][-1], xy[-1])
    np.testing.assert_allclose(line_data(fig, "global_path"), trace.global_path)
    for i in pick_plans(trace.local_plans):
        if len(trace.local_plans[i].path):
            np.testing.assert_allclose(line_data(fig, f"local_path:{i}"), trace.local_plans[i].path)
    assert len(fig.axes) >= 2 + len(pick_plans(trace.local_plans))
    np.testing.assert_allclose(line_data(fig, "clearance"), np.column_stack([trace.t, trace.clearance]))


def test_local_plan_picks():
    from types import SimpleNamespace

    from maapf_mj.plots.episode import pick_plans

    plans = tuple(SimpleNamespace(t=t) for t in (0.0, 1.0, 2.5, 3.0, 7.0, 7.5, 20.0))
    assert pick_plans(plans, every=2.0) == [0, 2, 4, 6]
    assert pick_plans(plans, every=2.0, panels=2) == [0, 2]
    assert pick_plans(plans, panels=3) == [0, 3, 6]
    assert pick_plans(plans[:2]) == [0, 1] and pick_plans(()) == []


def test_run_plot_and_video_from_the_command(tmp_path, capsys):
    import json

    from PIL import Image

    png, gif = tmp_path / "run.png", tmp_path / "run.gif"
    assert main(["run", str(SIM / "paper_table3.toml"), "--robot", "point", "--no-rrd",
                 "--duration", "12", "--json", "--plot", str(png), "--plot-every", "3",
                 "--video", str(gif)]) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert summary["time"] == pytest.approx(12.0)
    assert f"figure: {png}" in captured.err.splitlines()
    frames = int(captured.err.rsplit(f"video: {gif} (", 1)[1].split(" frames")[0])
    assert_picture(png, min_size=(700, 600))
    with Image.open(gif) as im:
        assert im.n_frames == frames and im.width >= 400
        im.seek(frames - 1)
        assert len(np.unique(np.asarray(im.convert("RGB")).reshape(-1, 3), axis=0)) > 20
    from maapf_mj.plots.video import frame_times

    assert frames == len(frame_times(np.arange(0, 12.0 + 1e-9, 0.02), fps=15.0, speed=4.0))


def test_mp4_has_every_frame(table4_point, tmp_path):
    import imageio.v2 as imageio

    from maapf_mj.plots.video import write_top_view_video

    out = write_top_view_video(table4_point, tmp_path / "v.mp4", fps=5, speed=20)
    with imageio.get_reader(tmp_path / "v.mp4") as reader:
        frames = [f for f in reader]
    assert len(frames) == out["frames"] and out["ticks"][-1] == len(table4_point.t) - 1
    assert frames[0].shape[2] == 3 and frames[0].std() > 10


@pytest.mark.parametrize(("extra", "message"), [
    (["--video", "x.avi"], "--video: unsupported format '.avi' (use .mp4 or .gif)"),
    (["--video", "x.mp4", "--video-view", "chase"],
     "--video-view chase needs the MuJoCo robot (--robot mujoco), not 'point'"),
    (["--plot", "x.png", "--plot-every", "0"], "--plot-every must be > 0 s, got 0"),
])
def test_bad_picture_options_fail_before_anything_is_written(extra, message, tmp_path, capsys,
                                                             monkeypatch):
    monkeypatch.chdir(tmp_path)
    rrd = tmp_path / "r.rrd"
    assert main(["run", str(TABLE4), "--robot", "point", "--rrd", str(rrd), *extra]) == 2
    assert capsys.readouterr().err == f"maapf: error: {message}\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option", [["--camera", "2"], ["--video", "c.mp4", "--video-view", "chase"]])
def test_offscreen_gl_is_checked_before_any_file(option, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(["run", str(TABLE4), "--robot", "mujoco", "--rrd", "r.rrd", *option]) == 2
    what = "--camera" if option[0] == "--camera" else "--video-view chase"
    assert capsys.readouterr().err == (
        f"maapf: error: {what} renders MuJoCo frames off-screen: set MUJOCO_GL=egl (GPU) or "
        "MUJOCO_GL=osmesa (CPU) on a machine without a display\n")
    monkeypatch.setenv("MUJOCO_GL", "vulkan")
    assert main(["run", str(TABLE4), "--robot", "mujoco", "--rrd", "r.rrd", *option]) == 2
    assert "MUJOCO_GL=vulkan is not a MuJoCo OpenGL backend" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_chase_camera_video_with_egl(tmp_path):
    out = tmp_path / "chase.mp4"
    proc = subprocess.run(
        [sys.executable, "-m", "maapf_mj", "run", str(TABLE4), "--no-rrd", "--duration", "1",
         "--video", str(out), "--video-view", "chase"], cwd=REPO, capture_output=True, text=True,
        env={**__import__("os").environ, "MUJOCO_GL": "egl"}, timeout=300)
    if proc.returncode == 2 and "cannot render the chase camera" in proc.stderr:
        pytest.skip(f"no EGL here: {proc.stderr.strip()}")
    assert proc.returncode == 0, proc.stderr[-2000:]
    import imageio.v2 as imageio

    with imageio.get_reader(out) as reader:
        frames = [f for f in reader]
    assert len(frames) == 8 and frames[0].shape == (480, 640, 3) and frames[0].std() > 10
