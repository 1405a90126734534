"""``maapf bench``: the files it writes, resuming, and one-line errors."""

import csv
import json

import pytest

from maapf_mj.cli import main


def test_bench_writes_log_tables_and_resumes(tmp_path, capsys):
    argv = ["bench", "random", "--difficulty", "easy", "--n", "1", "--methods", "astar",
            "--executor", "serial", "--out", str(tmp_path), "--json", "--no-plots"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["ran"], out["skipped"]) == (1, 0)
    [row] = out["rows"]
    assert (row["suite"], row["method"], row["predictor"], row["n"]) == ("random", "astar", "-", 1)
    assert set(row["rates"]) == {"success", "collided", "collided_while_moving", "timeout", "stuck",
                                 "flipped", "error"}
    [record] = [json.loads(line) for line in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    assert record["key"] == "random/easy/0/astar/-/point"
    with (tmp_path / "summary.csv").open() as fh:
        assert [r["method"] for r in csv.DictReader(fh)] == ["astar"]
    assert "| random (easy, point) | astar | 1 |" in (tmp_path / "summary.md").read_text()

    assert main(argv) == 0  # everything is in the log already
    again = json.loads(capsys.readouterr().out)
    assert (again["ran"], again["skipped"]) == (0, 1) and again["rows"] == out["rows"]


def test_a_failing_chart_is_one_line_after_the_results(tmp_path, capsys, monkeypatch):
    pytest.importorskip("matplotlib")
    import maapf_mj.plots.bench

    def broken(rows, path):
        raise RuntimeError("no room on the canvas")

    monkeypatch.setattr(maapf_mj.plots.bench, "write_outcomes", broken)
    argv = ["bench", "random", "--difficulty", "easy", "--n", "1", "--methods", "astar",
            "--executor", "serial", "--out", str(tmp_path)]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert err.endswith("maapf: error: the outcome chart failed (RuntimeError: no room on the "
                        "canvas); the log and the tables were written\n")
    assert "astar" in out and "1 episodes run" in out
    assert (tmp_path / "summary.md").exists() and (tmp_path / "summary.csv").exists()
    assert len((tmp_path / "episodes.jsonl").read_text().splitlines()) == 1


@pytest.mark.parametrize("extra, message", [
    (["--predictors", "lstm"], "maapf: error: unknown predictor 'lstm' (choose from ar, kf, pf, cv)\n"),
    (["--methods", "rrt"], "maapf: error: unknown method 'rrt' (choose from maapf, "),
    (["--n", "0"], "maapf: error: argument --n: must be ≥ 1, got 0 (see maapf bench --help)\n"),
])
def test_bench_bad_arguments_are_one_line_errors(tmp_path, capsys, extra, message):
    assert main(["bench", "random", "--out", str(tmp_path), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1


def test_bench_data_suite_needs_the_data(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MAAPF_DATA", raising=False)
    assert main(["bench", "barn", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == "maapf: error: no data directory: pass --data DIR or set MAAPF_DATA\n"


@pytest.mark.slow
def test_a_killed_bench_takes_its_workers_and_resource_tracker_with_it(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    import psutil

    bench = subprocess.Popen([sys.executable, "-m", "maapf_mj.cli", "bench", "random", "--n", "20",
                              "--methods", "maapf", "--workers", "2", "--out", str(tmp_path),
                              "--no-plots"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    parent = psutil.Process(bench.pid)
    deadline = time.monotonic() + 120
    children: list[psutil.Process] = []
    while time.monotonic() < deadline:  # the resource tracker and both workers running
        children = parent.children(recursive=True)
        if len(children) >= 3 and (tmp_path / "episodes.jsonl").exists():
            break
        time.sleep(0.1)
    assert len(children) >= 3, [c.cmdline() for c in children]
    bench.send_signal(signal.SIGKILL)
    bench.wait(timeout=10)
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, [(p.pid, p.cmdline()) for p in alive]


def test_bench_prints_the_compact_table_and_replays_an_episode(tmp_path, capsys):
    from maapf_mj.viz.readback import read_tables, verify

    argv = ["bench", "random", "--difficulty", "easy", "--n", "2", "--methods", "maapf",
            "--predictors", "cv", "--executor", "serial", "--out", str(tmp_path), "--no-plots"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0].split() == ["suite", "method", "n", "success", "%", "collided", "%", "stuck",
                                "%", "time", "s", "BARN"]
    assert lines[1].startswith("random (easy, point)  maapf (cv)  2")
    assert "| random (easy, point) | maapf (cv) | 2 |" in (tmp_path / "summary.md").read_text()
    progress = [line for line in captured.err.splitlines() if line.startswith("bench: ")]
    assert progress[-1].startswith("bench: 100% (2/2)")

    records = [json.loads(line) for line in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    key = records[1]["key"]
    rrd = tmp_path / "replay.rrd"
    assert main(["bench", "replay", key, "--out", str(tmp_path), "--rrd", str(rrd)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{key}: {records[1]['outcome']}, ")
    assert "identical to the logged record (timings aside)" in out
    verify(rrd)
    _, temporal = read_tables(rrd)
    assert temporal["world/robot"].num_rows == records[1]["ticks"]

    edited = dict(records[1], path_length=records[1]["path_length"] + 1.0)
    (tmp_path / "episodes.jsonl").write_text(json.dumps(edited) + "\n")
    assert main(["bench", "replay", key, "--out", str(tmp_path)]) == 1
    assert "differs from the logged record in path_length" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["bench", "replay"], "bench replay needs the KEY of an episode (see OUT/episodes.jsonl)"),
    (["bench", "replay", "random/easy/x"], "not an episode key: 'random/easy/x' (expected "
                                           "SUITE/DIFFICULTY/SEED/METHOD/PREDICTOR/ROBOT, as in episodes.jsonl)"),
    (["bench", "random", "--rrd", "x.rrd"], "KEY and --rrd are for `maapf bench replay`, not a random sweep"),
])
def test_bench_replay_errors(argv, message, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == f"maapf: error: {message}\n"
