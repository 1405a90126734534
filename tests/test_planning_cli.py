"""``maapf plan`` / ``maapf planners``: outputs, and bad input as one stderr line with exit code 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import SIM
from maapf_mj.cli import main
from maapf_mj.planning import PLANNERS, evaluate_path, turning_points, with_planner
from maapf_mj.scenario import load_scenario

PAPER = SIM / "paper_static.toml"


def test_plan_json_is_the_planned_path_with_its_metrics(capsys):
    assert main(["plan", str(PAPER), "--planner", "f123", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    scenario = load_scenario(PAPER)
    nodes = np.array(out["nodes"])
    assert tuple(nodes[0]) == (1, 1) and tuple(nodes[-1]) == (20, 20)
    terms = evaluate_path(scenario.grid_map, nodes, (20, 20), with_planner("f123", scenario.planner))
    assert out["cost"] == pytest.approx(terms.total, rel=1e-9)
    assert out["length"] == pytest.approx(terms.f1) and out["F3"] == pytest.approx(terms.f3)
    assert out["route_points"] == len(nodes) == len(out["path"])
    assert out["turning_points"] == turning_points(nodes)
    np.testing.assert_allclose(out["path"], scenario.grid_map.node_xyz(nodes))
    assert out["time_ms"] > 0 and out["planner"] == "f123"


def test_planners_compares_every_planner(capsys):
    assert main(["planners", str(PAPER), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["planners"]
    assert list(out) == list(PLANNERS)
    # Each planner minimises its own cost: no other planner's path is cheaper under it.
    scenario = load_scenario(PAPER)
    for name in PLANNERS:
        params = with_planner(name, scenario.planner)
        for other in out.values():
            assert evaluate_path(scenario.grid_map, np.array(other["nodes"]), (20, 20), params).total \
                >= out[name]["cost"] - 1e-9
    assert out["traditional"]["length"] <= min(r["length"] for r in out.values()) + 1e-12
    assert main(["planners", str(PAPER)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].split()[:3] == ["planner", "length", "m"] and len(lines) == 2 + len(PLANNERS)


def test_plan_text_output(capsys):
    assert main(["plan", str(PAPER), "--engine", "python"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("paper_static: improved A* from node (1, 1) to (20, 20)\n")
    assert "turning points" in out and "F5" in out


BASE = """
start = [1.0, 1.0]
goal = [8.0, 8.0]
[map]
rows = 10
cols = 10
"""


@pytest.mark.parametrize(("toml", "message"), [
    (BASE + "speed = 3\n", "unknown key 'speed'"),
    (BASE + "[planner]\nw_lenght = 2.0\n", "[planner]: unknown key 'w_lenght'"),
    (BASE + "[planner]\nsharp_turn_penalty = 'big'\n", "[planner] sharp_turn_penalty: expected a number, got 'big'"),
    (BASE + "[planner]\nsharp_turn_penalty = -1.0\n", "[planner]: sharp_turn_penalty must be finite and ≥ 0, got -1.0"),
    ("start = [1.0, 1.0\n", "not valid TOML"),
    (BASE.replace("[8.0, 8.0]", "[12.0, 8.0]"), "goal (12, 8) is off the map [0, 9] × [0, 9]"),
    (BASE + "[map.obstacles]\ncylinders = [[8.0, 8.0, 0.5]]\n", "goal (8, 8) is inside an obstacle"),
    (BASE + "[map.terrain]\nkind = 'npy'\npath = 'nan.npy'\n", "terrain has a non-finite height at node (2, 3)"),
    (BASE + "[map.obstacles]\ncylinders = " + str([[x, 4.0, 0.45] for x in range(10)]) + "\n",
     "no path from (1, 1) to (8, 8)"),
    (BASE.replace("[8.0, 8.0]", "[7.6, 7.6]") + "[map.obstacles]\ncylinders = [[8.0, 8.0, 0.25]]\n",
     "goal (8, 8) is blocked by an obstacle"),
])
@pytest.mark.parametrize("command", ["plan", "planners"])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, command, toml, message):
    heights = np.zeros((10, 10))
    heights[2, 3] = np.nan
    np.save(tmp_path / "nan.npy", heights)
    path = tmp_path / "s.toml"
    path.write_text(toml)
    assert main([command, str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("maapf: error: ") and captured.err.count("\n") == 1
    assert message in captured.err


def test_unknown_planner_is_a_usage_error(capsys):
    assert main(["plan", str(PAPER), "--planner", "dijkstra"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("maapf: error: argument --planner: invalid choice: 'dijkstra'")
    assert err.endswith(" (see maapf plan --help)\n") and err.count("\n") == 1
