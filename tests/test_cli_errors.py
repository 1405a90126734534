"""Bad input on every command: one line ``maapf: error: …``, exit 2, before any work; and every
``--json`` output is strict JSON (no NaN, no Infinity)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from conftest import SIM
from maapf_mj.cli import main

TABLE4 = str(SIM / "paper_table4.toml")
EMPTY = "start = [1.0, 1.0]\ngoal = [5.0, 5.0]\n[map]\nrows = 8\ncols = 8\n"
"""No obstacles and no movers: min_clearance is inf, every predictor's ADE/FDE NaN (n = 0)."""


@pytest.fixture
def files(tmp_path) -> dict[str, str]:
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "lidar.toml").write_text(EMPTY + '[sensor]\nmode = "lidar"\n')
    (tmp_path / "empty.toml").write_text(EMPTY)
    return {"tmp": str(tmp_path), "file": str(tmp_path / "a_file"),
            "lidar": str(tmp_path / "lidar.toml"), "empty": str(tmp_path / "empty.toml")}


@pytest.mark.parametrize("argv, message", [
    (["run", TABLE4, "--seed", "-1"],
     "argument --seed: a seed must be an integer ≥ 0, got -1 (see maapf run --help)"),
    (["run", TABLE4, "--seed", "x"],
     "argument --seed: expected an integer, got 'x' (see maapf run --help)"),
    (["run", TABLE4, "--camera", "-1"],
     "argument --camera: must be a finite number ≥ 0, got -1 (see maapf run --help)"),
    (["run", TABLE4, "--camera", "nan"],
     "argument --camera: must be a finite number ≥ 0, got nan (see maapf run --help)"),
    (["run", TABLE4, "--robot", "point", "--camera", "2", "--no-rrd"],
     "--camera needs the MuJoCo robot (--robot mujoco), not 'point'"),
    (["run", "{lidar}", "--robot", "point"],
     "{lidar}: [sensor] mode 'lidar' needs the MuJoCo robot (--robot mujoco), not 'point'"),
    (["run", TABLE4, "--robot", "point", "--no-rrd", "--duration", "1e9"],
     f"{TABLE4}: [sim] duration 1e+09 s is 50,000,000,000 control ticks at 50 Hz; the limit is "
     "5,000,000 ticks"),
    (["predictors", "--particles", "2000000000"],
     "particles must be between 2 and 1,000,000, got 2,000,000,000"),
    (["predictors", "--seed", "-1"],
     "argument --seed: a seed must be an integer ≥ 0, got -1 (see maapf predictors --help)"),
    (["predictors", "--tracks", "0"],
     "argument --tracks: must be ≥ 1, got 0 (see maapf predictors --help)"),
    (["predictors", "--synthetic", "--out", "{file}"],
     "cannot write to --out {file}: it is a file, not a folder"),
    (["predictors", "--synthetic", "--out", "{file}/sub"],
     "cannot write to --out {file}/sub: Not a directory"),
    (["bench", "random", "--seed", "-1", "--out", "{tmp}/b"],
     "argument --seed: a seed must be an integer ≥ 0, got -1 (see maapf bench --help)"),
    (["bench", "random", "--safety-distance", "nan", "--out", "{tmp}/b"],
     "argument --safety-distance: must be a finite number ≥ 0, got nan (see maapf bench --help)"),
    (["bench", "random", "--safety-distance", "-1", "--out", "{tmp}/b"],
     "argument --safety-distance: must be a finite number ≥ 0, got -1 (see maapf bench --help)"),
    (["bench", "random", "--workers", "0", "--out", "{tmp}/b"],
     "argument --workers: must be ≥ 1, got 0 (see maapf bench --help)"),
    (["bench", "crowd", "--data", "{tmp}", "--out", "{tmp}/b"],
     "data directory not found: {tmp}/ethucy"),
    (["bench", "barn", "--data", "{tmp}", "--out", "{tmp}/b"],
     "data directory not found: {tmp}/barn"),
    (["bench", "random", "--out", "{file}"],
     "cannot write to --out {file}: it is a file, not a folder"),
    (["plan"], "the following arguments are required: SCENARIO (see maapf plan --help)"),
])
def test_bad_input_is_one_line_exit_2_before_any_work(files, capsys, argv, message):
    argv = [a.format(**files) for a in argv]
    code = main(argv)
    out = capsys.readouterr()
    assert (code, out.out) == (2, "")
    assert out.err == f"maapf: error: {message.format(**files)}\n"
    assert not Path(files["tmp"], "b").exists()  # no output folder, no empty log


def test_predictors_check_out_before_the_comparison(files, capsys, monkeypatch):
    import maapf_mj.commands.predictors as predictors

    monkeypatch.setattr(predictors, "run_comparison", lambda args: pytest.fail("it ran"))
    assert main(["predictors", "--synthetic", "--out", files["file"]]) == 2


def test_ray_executor_without_ray_fails_before_the_log_exists(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails, as without the extra
    out = tmp_path / "bench"
    assert main(["bench", "random", "--n", "1", "--executor", "ray", "--out", str(out)]) == 2
    assert capsys.readouterr().err == ("maapf: error: --executor ray needs Ray: pip install "
                                       "'maapf_mj[cluster]'\n")
    assert not out.exists()


def _strict(text: str):
    def reject(constant: str):
        raise ValueError(f"not strict JSON: {constant}")
    return json.loads(text, parse_constant=reject)


def test_every_json_output_is_strict_json(files, capsys, data_root):
    """Including the values that used to be NaN (ADE/FDE with n = 0) and Infinity (clearance
    on a map without obstacles): they are null."""
    tmp, empty = files["tmp"], files["empty"]
    commands = [
        ["run", empty, "--robot", "point", "--no-rrd", "--duration", "0.2"],
        ["run", empty, "--robot", "mujoco", "--no-rrd", "--duration", "0.2"],
        ["plan", empty], ["planners", empty],
        ["movingai", "random-32-32-10.map", "--data", str(data_root), "--limit", "2"],
        ["predictors", "--synthetic", "--tracks", "2"],
        ["bench", "random", "--difficulty", "easy", "--n", "1", "--methods", "astar",
         "--executor", "serial", "--out", f"{tmp}/bench", "--no-plots"],
    ]
    for argv in commands:
        assert main([*argv, "--json"]) in (0, 1), argv
        document = _strict(capsys.readouterr().out)
        if argv[0] == "run":
            assert document["min_clearance"] is None
            assert {v["ade"] for v in document["predictor_errors"].values()} == {None}
    for line in Path(tmp, "bench", "episodes.jsonl").read_text().splitlines():
        _strict(line)


def test_a_library_message_of_several_lines_is_printed_as_one(files, tmp_path, capsys):
    """MuJoCo's XML errors span lines; `maapf: error:` stays one line."""
    robot = tmp_path / "junk.xml"
    robot.write_text("not xml")
    assert main(["scene", TABLE4, "--out", str(tmp_path / "s.xml"), "--robot", str(robot)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"maapf: error: cannot load robot model {robot}: XML parse error")
    assert err.count("\n") == 1 and "XML_ERROR_PARSING_TEXT" in err
