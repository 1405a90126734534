"""``maapf run`` recordings, read back from the file: they match the run's summary, a bad
``--rrd`` fails before the run, and a run stopped by SIGINT/SIGTERM still leaves a valid file."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from maapf_mj.cli import main
from maapf_mj.commands.run import DEFAULT_METHOD
from maapf_mj.viz import entities as E
from maapf_mj.viz.readback import read_rows, verify
from maapf_mj.viz.rrdfile import partial_path

SCENARIO = """
name = "headon"
start = [1.0, 1.0]
goal = [7.0, 7.0]
[map]
rows = 9
cols = 9
[map.terrain]
kind = "hills"
amplitude = 0.5
seed = 3
[map.obstacles]
cylinders = [[2.0, 5.0], [5.0, 2.0]]
[sim]
duration = 14.0
[[movers]]
name = "oncoming"
radius = 0.3
motion = { kind = "linear", start = [7.5, 7.5], velocity = [-0.5, -0.5] }
[[movers]]
name = "crossing"
radius = 0.3
motion = { kind = "back_and_forth", a = [1.0, 6.0], b = [6.0, 1.0], speed = 0.6 }
"""


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("scenario") / "headon.toml"
    path.write_text(SCENARIO)
    return path


def _run(capsys, *argv) -> tuple[dict, str]:
    assert main(["run", *map(str, argv), "--json"]) == 0
    out = capsys.readouterr()
    return json.loads(out.out), out.err


@pytest.fixture(scope="module")
def runs(scenario_file, tmp_path_factory):
    """One collision-prone A* run and one MAAPF run with local plans, each recorded."""
    folder = tmp_path_factory.mktemp("runs")
    result = {}
    with pytest.MonkeyPatch.context() as mp:
        capture = []
        mp.setattr(sys, "stdout", _Tee(capture))
        for method in ("astar", "maapf"):
            rrd = folder / f"{method}.rrd"
            capture.clear()
            assert main(["run", str(scenario_file), "--robot", "point", "--method", method,
                         "--json", "--rrd", str(rrd), "--events"]) == 0
            summary = json.loads("".join(capture))
            result[method] = (rrd, summary, *read_rows(rrd))
    return result


class _Tee:
    def __init__(self, sink: list[str]) -> None:
        self.sink = sink

    def write(self, text: str) -> int:
        self.sink.append(text)
        return len(text)

    def flush(self) -> None:
        pass


@pytest.mark.parametrize("method", ["astar", "maapf"])
def test_recording_matches_the_summary(runs, method):
    rrd, summary, static, temporal = runs[method]
    ok, message = verify(rrd)
    assert ok, message
    robot = temporal[E.ROBOT]
    steps = [r["step"] for r in robot]
    assert steps == list(range(len(steps)))  # one row per tick, none missing
    assert robot[-1]["sim_time"] == pytest.approx(summary["time"])
    np.testing.assert_allclose(robot[-1]["Transform3D:translation"][0][:2], summary["final_xy"], atol=1e-5)
    for path in (E.MOVERS, E.MOVER_TRAILS, E.SPEED, E.CLEARANCE, E.CROSS_TRACK, E.PLANNER_TIME,
                 E.TOP_ROBOT, E.TOP_DETECTION, E.TOP_MOVERS):
        assert [r["step"] for r in temporal[path]] == steps, path
    texts = [r["TextLog:text"][0] for r in temporal[E.EVENTS]]
    for kind in ("collision", "local_plan", "detected"):
        expected = sum(e["kind"] == kind for e in summary["events"])
        assert sum(t.startswith(f"[{kind}]") for t in texts) == expected, kind
    assert sum(t.startswith("[collision]") for t in texts) == summary["collisions"]
    assert min(r["Scalars:scalars"][0] for r in temporal[E.CLEARANCE]) == pytest.approx(
        summary["min_clearance"], abs=1e-5)
    for path in (E.TERRAIN, E.OBSTACLES, E.START, E.GOAL, E.GLOBAL_PATH):
        assert path in static, path


def test_collisions_and_local_plans_are_recorded(runs):
    assert runs["astar"][1]["collisions"] == 2
    _, summary, _, temporal = runs["maapf"]
    assert summary["local_plans"] > 0
    assert sum(t["kind"] == "local_plan" for t in summary["events"]) == summary["local_plans"]
    local = [r for r in temporal[E.LOCAL_PATH] if r["LineStrips3D:strips"]]
    assert local and all(len(r["LineStrips3D:strips"][0]) >= 2 for r in local)
    assert any(r["Ellipses2D:centers"] for r in temporal[E.TOP_LOCAL_MAP])
    assert any(r["Arrows3D:vectors"] for r in temporal[E.FORCES])


def test_every_predictor_and_the_true_future(runs):
    _, summary, _, temporal = runs["maapf"]
    for p in ("ar", "kf", "pf", "cv"):
        rows = [r for r in temporal[E.prediction(p)] if r["LineStrips3D:strips"]]
        assert rows, p
        assert set().union(*(r["LineStrips3D:labels"] for r in rows)) <= {"oncoming", "crossing"}
        assert temporal[E.prediction_error(p)], p
    for mover in ("oncoming", "crossing"):
        assert temporal[E.true_future(mover)], mover
        assert temporal[E.true_future(mover, top=True)], mover


def test_default_path_is_printed(scenario_file, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(scenario_file), "--robot", "point", "--method", "astar",
                 "--duration", "1"]) == 0
    out = capsys.readouterr().out
    path = Path("runs/headon-point-astar-0.rrd")
    assert f"recording: {path} (open with: rerun {path})" in out
    assert verify(tmp_path / path)[0]


def test_no_rrd_writes_nothing(scenario_file, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(scenario_file), "--robot", "point", "--duration", "1", "--no-rrd"]) == 0
    assert "recording" not in capsys.readouterr().out
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("target, reason", [
    ("{dir}", "it is a directory"),
    ("{file}/sub/x.rrd", "{file} is not a directory"),
])
def test_unwritable_rrd_fails_before_the_run(scenario_file, tmp_path, capsys, target, reason):
    blocker = tmp_path / "file"
    blocker.write_text("")
    rrd = target.format(dir=tmp_path, file=blocker)
    assert main(["run", str(scenario_file), "--robot", "point", "--rrd", rrd]) == 2
    out = capsys.readouterr()
    assert out.out == ""  # nothing ran
    lines = out.err.splitlines()
    assert lines == [f"maapf: error: cannot write recording {Path(rrd)}: "
                     f"{reason.format(file=blocker)}"]


LONG_RUN = """
name = "corridor"
start = [1.0, 1.0]
goal = [2999.0, 1.0]
[map]
rows = 3
cols = 3001
[sim]
duration = 100000.0
[[movers]]
name = "walker"
radius = 0.3
motion = { kind = "back_and_forth", a = [5.0, 2.0], b = [2995.0, 2.0], speed = 0.3 }
"""
"""A 2998 m corridor: about 6000 s of simulated time (~15 s of a point run, whose logger
flushes every second), so a run is still going when stopped."""


@pytest.mark.slow
def test_interrupted_runs_leave_valid_recordings(tmp_path):
    """Two long runs side by side, one stopped with SIGINT, one with SIGTERM, midway."""
    scenario = tmp_path / "corridor.toml"
    scenario.write_text(LONG_RUN)
    command = [sys.executable, "-m", "maapf_mj.cli", "run", str(scenario), "--robot", "point"]
    ticking = _ticking_size(command, tmp_path)
    runs = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        rrd = tmp_path / f"{sig.name}.rrd"
        runs[sig] = rrd, subprocess.Popen([*command, "--rrd", str(rrd)], stdout=subprocess.PIPE,
                                          stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not all(
            _size(partial_path(rrd)) > ticking for rrd, _ in runs.values()):
        time.sleep(0.05)
    for sig, (_, proc) in runs.items():
        proc.send_signal(sig)
    for sig, (rrd, proc) in runs.items():
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, (sig, err)
        assert "interrupted" in err and str(rrd) in err
        assert out == ""
        ok, message = verify(rrd)
        assert ok, (sig, message)
        assert not partial_path(rrd).exists()
        _, temporal = read_rows(rrd)
        steps = [r["step"] for r in temporal[E.ROBOT]]
        assert steps and steps == list(range(len(steps)))  # every tick up to the interruption
        assert [r["step"] for r in temporal[E.SPEED]] == steps
        texts = [r["TextLog:text"][0] for r in temporal.get(E.EVENTS, [])]
        assert not any(t.startswith("[summary]") for t in texts)  # the episode never finished


def _ticking_size(command: list[str], tmp_path: Path) -> int:
    """A recording size that a run of ``command`` is well past once it is ticking: a probe run's
    static scene and one tick, plus 100 kB."""
    probe = tmp_path / "probe.rrd"
    subprocess.run([*command, "--duration", "0.02", "--rrd", str(probe)], check=True,
                   capture_output=True)
    return probe.stat().st_size + 100_000


def _size(path: Path) -> int:
    try:
        return path.stat().st_size
    except FileNotFoundError:
        return 0


def test_mujoco_run_draws_the_model_geoms(scenario_file, tmp_path, capsys):
    rrd = tmp_path / "mujoco.rrd"
    summary, _ = _run(capsys, scenario_file, "--robot", "mujoco", "--duration", "2",
                      "--rrd", rrd)
    static, temporal = read_rows(rrd)
    from maapf_mj.mujoco_sim.world import World
    from maapf_mj.scenario import load_scenario
    world = World(load_scenario(scenario_file))
    m = world.model
    visual = {m.geom(g).name.rsplit("/", 1)[-1] for g in world.robot_geoms
              if m.geom_group[g] <= 2 and m.geom(g).name}
    drawn = {p.rsplit("/", 1)[-1] for p in static if p.startswith(f"{E.ROBOT_GEOMS}/")}
    assert visual and visual <= drawn
    assert not any(p.endswith("/body") for p in static)  # not the point robot's stand-in
    robot = temporal[E.ROBOT]
    np.testing.assert_allclose(robot[-1]["Transform3D:translation"][0][:2], summary["final_xy"], atol=1e-5)
    assert len(robot[-1]["Transform3D:quaternion"][0]) == 4


@pytest.mark.slow
def test_camera_frames_with_egl(scenario_file, tmp_path):
    rrd = tmp_path / "camera.rrd"
    out = subprocess.run(
        [sys.executable, "-m", "maapf_mj.cli", "run", str(scenario_file), "--robot", "mujoco",
         "--duration", "1", "--camera", "4", "--rrd", str(rrd)],
        capture_output=True, text=True, env={**__import__("os").environ, "MUJOCO_GL": "egl"})
    if out.returncode == 2 and "cannot render camera frames" in out.stderr:
        pytest.skip(out.stderr.strip())
    assert out.returncode == 0, out.stderr
    _, temporal = read_rows(rrd)
    frames = temporal[E.CAMERA]
    assert [r["sim_time"] for r in frames] == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0], abs=0.021)
    assert frames[0]["EncodedImage:media_type"] == ["image/jpeg"]


def test_connect_without_a_viewer_fails_before_the_run(scenario_file, capsys):
    url = "rerun+http://127.0.0.1:9/proxy"  # the discard port: nothing listens there
    assert main(["run", str(scenario_file), "--robot", "point", "--no-rrd", "--connect", url]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.startswith(f"maapf: error: cannot connect to {url}: no rerun viewer there")
    assert len(out.err.splitlines()) == 1


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _group_alive(pgid: int) -> bool:
    """Whether a process of group ``pgid`` still runs (a zombie — ended, not yet reaped by the
    subreaper in conftest — does not count)."""
    import psutil

    for p in psutil.process_iter(["status"]):
        try:
            if os.getpgid(p.pid) == pgid and p.info["status"] != psutil.STATUS_ZOMBIE:
                return True
        except (ProcessLookupError, psutil.NoSuchProcess):
            continue
    return False


@pytest.mark.slow
def test_connect_streams_to_a_viewer_and_saves_the_file(scenario_file, tmp_path):
    """A gRPC server (the `rerun` wrapper starts the viewer binary as its child) in a process
    group of its own, on a free port; the whole group is ended and checked gone."""
    import socket

    port = _free_port()
    server = subprocess.Popen(["rerun", "--serve-grpc", "--port", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    try:
        deadline = time.monotonic() + 20
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.skip("no rerun gRPC server could be started")
                time.sleep(0.1)
        rrd = tmp_path / "both.rrd"
        assert main(["run", str(scenario_file), "--robot", "point", "--duration", "2", "--rrd", str(rrd),
                     "--connect", f"rerun+http://127.0.0.1:{port}/proxy"]) == 0
        assert verify(rrd)[0]
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=10)
        deadline = time.monotonic() + 10
        while _group_alive(server.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
    assert not _group_alive(server.pid), "the viewer binary outlived the test"
    with pytest.raises(OSError):  # and nothing listens on the port any more
        socket.create_connection(("127.0.0.1", port), timeout=0.5).close()


def test_camera_needs_the_mujoco_robot(scenario_file, tmp_path, capsys):
    rrd = tmp_path / "camera.rrd"
    assert main(["run", str(scenario_file), "--robot", "point", "--camera", "2",
                 "--rrd", str(rrd)]) == 2
    assert not rrd.exists()
    assert capsys.readouterr().err == ("maapf: error: --camera needs the MuJoCo robot "
                                       "(--robot mujoco), not 'point'\n")


def test_an_interrupt_inside_a_held_block_waits_for_its_end():
    from maapf_mj.viz import stream

    previous = signal.signal(signal.SIGTERM, stream._raise_interrupt)
    done = []
    try:
        with pytest.raises(KeyboardInterrupt, match="SIGTERM"):
            with stream.hold_interrupts():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.01)  # the handler runs here, and must not raise yet
                done.append("whole block")
        assert done == ["whole block"]
        with pytest.raises(KeyboardInterrupt, match="SIGTERM"):  # outside a block: at once
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_spawn_starts_the_viewer_for_the_run_s_own_stream(scenario_file, tmp_path, capsys,
                                                          monkeypatch):
    """``--spawn`` without a display: the viewer start is recorded, its gRPC sink is a file."""
    from maapf_mj.viz import stream as stream_module

    calls = []
    viewer = tmp_path / "viewer.rrd"
    monkeypatch.setenv("DISPLAY", ":0")  # as on a desktop
    monkeypatch.setattr(stream_module.rr, "spawn", lambda **kw: calls.append(kw))
    monkeypatch.setattr(stream_module, "check_reachable", lambda url: None)
    monkeypatch.setattr(stream_module.rr, "GrpcSink", lambda url: stream_module.rr.FileSink(str(viewer)))
    opened = []
    real_stream = stream_module.rr.RecordingStream
    monkeypatch.setattr(stream_module.rr, "RecordingStream",
                        lambda *a, **kw: opened.append(real_stream(*a, **kw)) or opened[-1])
    assert main(["run", str(scenario_file), "--robot", "point", "--duration", "1", "--no-rrd",
                 "--spawn"]) == 0
    assert len(calls) == 1 and len(opened) == 1
    assert calls[0]["recording"] is opened[0]
    assert verify(viewer)[0]
    _, temporal = read_rows(viewer)
    assert temporal[E.ROBOT]  # what the viewer was sent is the run itself


def _cli(*argv: str) -> list[str]:
    return [sys.executable, "-m", "maapf_mj.cli", *argv]


@pytest.mark.slow
def test_a_killed_run_leaves_a_partial_file_that_recover_repairs(tmp_path):
    scenario = tmp_path / "corridor.toml"
    scenario.write_text(LONG_RUN)
    rrd = tmp_path / "killed.rrd"
    partial = partial_path(rrd)
    ticking = _ticking_size(_cli("run", str(scenario), "--robot", "point"), tmp_path)
    proc = subprocess.Popen(_cli("run", str(scenario), "--robot", "point", "--rrd", str(rrd)),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 90
    while _size(partial) <= ticking and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.kill()
    proc.wait(timeout=30)
    assert not rrd.exists() and partial.exists()
    assert not verify(partial)[0]  # no footer: rerun rejects it as it is
    # the path is not reused silently: a run asking for it is told what to do
    again = subprocess.run(_cli("run", str(scenario), "--robot", "point", "--rrd", str(rrd)),
                           capture_output=True, text=True)
    assert again.returncode == 2 and again.stdout == ""
    assert again.stderr == (f"maapf: error: cannot write recording {rrd}: {partial} is left from "
                            f"a run that was killed; recover it with `maapf recover {partial}` "
                            f"or delete it\n")
    out = subprocess.run(_cli("recover", str(partial)), capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout == f"recovered {partial} into {rrd} (verified; open with: rerun {rrd})\n"
    assert verify(rrd)[0] and not partial.exists()
    _, temporal = read_rows(rrd)
    steps = [r["step"] for r in temporal[E.ROBOT]]
    assert len(steps) > 10 and steps == list(range(len(steps)))


def test_recover_refuses_what_it_cannot_repair(tmp_path, capsys):
    assert main(["recover", str(tmp_path / "none.rrd.partial")]) == 2
    assert capsys.readouterr().err == (f"maapf: error: cannot recover "
                                       f"{tmp_path / 'none.rrd.partial'}: no such file\n")
    junk = tmp_path / "junk.rrd.partial"
    junk.write_bytes(b"not a recording")
    assert main(["recover", str(junk)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"maapf: error: cannot recover {junk}: ") and err.count("\n") == 1
    assert junk.exists() and not (tmp_path / "junk.rrd").exists()  # nothing lost
    from maapf_mj.viz.rrdfile import PartialFile

    holder = PartialFile.acquire(tmp_path / "live.rrd")  # a run writing it now
    try:
        assert main(["recover", str(holder.partial)]) == 2
        assert capsys.readouterr().err == (f"maapf: error: cannot recover {holder.partial}: a run "
                                           f"is still writing it\n")
    finally:
        holder.abandon()


def test_a_path_another_run_is_writing_is_refused_before_running(scenario_file, tmp_path,
                                                                 capsys):
    from maapf_mj.viz.rrdfile import PartialFile

    rrd = tmp_path / "busy.rrd"
    holder = PartialFile.acquire(rrd)  # as a run writing it holds it
    try:
        assert main(["run", str(scenario_file), "--robot", "point", "--rrd", str(rrd)]) == 2
        out = capsys.readouterr()
        assert out.out == ""
        assert out.err == (f"maapf: error: cannot write recording {rrd}: another run is writing "
                           f"it ({partial_path(rrd)} is locked)\n")
    finally:
        holder.abandon()


@pytest.mark.slow
def test_concurrent_runs_on_the_default_path_get_their_own_verified_files(tmp_path):
    """Two long `maapf run --json` on the same default --rrd, both writing at once (each
    holds its partial file), then stopped: two files, both valid."""
    (tmp_path / "corridor.toml").write_text(LONG_RUN)
    command = _cli("run", "corridor.toml", "--robot", "point", "--json")
    ticking = _ticking_size(_cli("run", str(tmp_path / "corridor.toml"), "--robot", "point"),
                            tmp_path)
    procs = [subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    names = [f"corridor-point-{DEFAULT_METHOD}-0.rrd", f"corridor-point-{DEFAULT_METHOD}-0-2.rrd"]
    partials = [partial_path(tmp_path / "runs" / n) for n in names]
    deadline = time.monotonic() + 90
    while not all(_size(p) > ticking for p in partials) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert all(_size(p) > ticking for p in partials)  # both running, each on its own file
    paths = []
    for proc in procs:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, err
        (line,) = [ln for ln in err.splitlines() if "recording so far is in" in ln]
        paths.append(tmp_path / line.rsplit(" ", 1)[1])
    assert sorted(p.name for p in paths) == sorted(names)
    for path in paths:
        assert verify(path)[0], path
    assert not list((tmp_path / "runs").glob("*.partial"))


def test_spawn_without_a_display_fails_before_the_run(scenario_file, tmp_path, capsys,
                                                      monkeypatch):
    from maapf_mj.viz import stream as stream_module

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(stream_module, "DEFAULT_URL", "rerun+http://127.0.0.1:9/proxy")  # no viewer
    monkeypatch.setattr(stream_module.rr, "spawn", lambda **kw: pytest.fail("spawned"))
    rrd = tmp_path / "x.rrd"
    assert main(["run", str(scenario_file), "--robot", "point", "--spawn", "--rrd", str(rrd)]) == 2
    out = capsys.readouterr()
    assert out.out == "" and not rrd.exists() and not partial_path(rrd).exists()
    assert out.err == ("maapf: error: cannot spawn a rerun viewer: no display (DISPLAY and "
                       "WAYLAND_DISPLAY are unset); save the recording with --rrd and open it "
                       "where there is one, or --connect to a viewer\n")


def test_an_unwritable_recording_path_names_the_path_asked_for(scenario_file, capsys):
    assert main(["run", str(scenario_file), "--robot", "point", "--rrd", "/proc/x.rrd"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("maapf: error: cannot write recording /proc/x.rrd: ") and err.count("\n") == 1
