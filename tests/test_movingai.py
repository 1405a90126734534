"""MovingAI: parsing (.map with LF and CRLF, .scen), precise errors, and traditional A* against
the optimal length of the benchmark queries."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maapf_mj.cli import main
from maapf_mj.errors import DataError
from maapf_mj.movingai import REL_TOL, load_map, load_scen, run_queries
from maapf_mj.planning import TRADITIONAL, Planner

MAPS = ["arena", "lak104d", "ost102d", "random-32-32-10", "arena2", "Berlin_1_256", "maze512-32-9"]
MAZE_STRIDE = 200
"""maze512-32-9 has 8,010 long queries (~0.1 s each): the test plans every 200th, spread over
all buckets; ``maapf movingai maze512-32-9.map`` plans them all (docs/planning.md)."""

SMALL = "type octile\nheight 3\nwidth 4\nmap\n..@.\n.T..\nGS.W\n"


def _write(tmp_path, name, text, newline="\n"):
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode())
    return path


@pytest.mark.parametrize("newline", ["\n", "\r\n"], ids=["LF", "CRLF"])
def test_map_parses_with_either_line_end(tmp_path, newline):
    m = load_map(_write(tmp_path, "small.map", SMALL, newline))
    assert m.shape == (3, 4) and m.name == "small.map"
    np.testing.assert_array_equal(m.blocked, [[0, 0, 1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])


@pytest.mark.parametrize(("text", "message"), [
    ("", r"small\.map:1: expected 'type <value>', got end of file$"),
    ("type octile\nheight x\nwidth 4\nmap\n", r"small\.map:2: height and width must be integers$"),
    ("type tile\nheight 1\nwidth 1\nmap\n.\n", r"small\.map:1: unsupported map type 'tile' \(expected octile\)$"),
    ("type octile\nheight 2\nwidth 2\nmap\n..\n", r"small\.map: expected 2 map rows, found 1$"),
    ("type octile\nheight 1\nwidth 2\nmap\n...\n", r"small\.map:5: expected 2 characters, got 3$"),
    ("type octile\nheight 1\nwidth 2\nmap\n.x\n", r"small\.map:5: unknown terrain character 'x'$"),
    ("type octile\nheight 1\nwidth 2\nmaps\n..\n", r"small\.map:4: expected 'map', got 'maps'$"),
    ("type octile\nheight 1\nwidth 2\nmap\n..\n..\n", r"small\.map:6: unexpected text after the 1 map rows$"),
])
def test_bad_map_files(tmp_path, text, message):
    with pytest.raises(DataError, match=message):
        load_map(_write(tmp_path, "small.map", text))


def test_scen_parses_and_checks_the_map(tmp_path):
    scen = _write(tmp_path, "s.scen", "version 1\n0\tsmall.map\t4\t3\t0\t2\t3\t0\t3.82842712\n\n")
    (q,) = load_scen(scen, (3, 4))
    assert (q.bucket, q.start, q.goal, q.optimal, q.line) == (0, (2, 0), (0, 3), 3.82842712, 2)
    with pytest.raises(DataError, match=r"s\.scen:2: query is for a 3×4 map, the map is 5×5$"):
        load_scen(scen, (5, 5))
    bad = _write(tmp_path, "b.scen", "version 1\n0\tsmall.map\t4\t3\t0\t9\t3\t0\t1\n")
    with pytest.raises(DataError, match=r"b\.scen:2: node x=0, y=9 is off the map$"):
        load_scen(bad, (3, 4))
    short = _write(tmp_path, "c.scen", "version 1\n0 small.map 4 3 0 2 3 0 1\n")
    with pytest.raises(DataError, match=r"c\.scen:2: expected 9 tab-separated fields, got 1$"):
        load_scen(short)
    with pytest.raises(DataError, match=r"^file not found: .*nope\.scen$"):
        load_scen(tmp_path / "nope.scen")


def test_small_map_query_against_hand_computed_optimum(tmp_path):
    m = load_map(_write(tmp_path, "small.map", SMALL))
    # (2, 0) → (0, 3): every diagonal on the way would cut the corner of T, W or @, so the
    # shortest path is 5 straight moves: (2,0) (2,1) (2,2) (1,2) (1,3) (0,3).
    scen = _write(tmp_path, "s.scen", "version 1\n0\tsmall.map\t4\t3\t0\t2\t3\t0\t5\n")
    (r,) = run_queries(m, load_scen(scen, m.shape))
    assert r.length == 5.0 and r.ok


@pytest.mark.parametrize("name", MAPS)
def test_traditional_astar_reproduces_every_optimal_length(data_root, name):
    path = data_root / "movingai" / f"{name}.map"
    bench_map = load_map(path)
    queries = load_scen(path.with_name(path.name + ".scen"), bench_map.shape)
    if name == "maze512-32-9":
        queries = queries[::MAZE_STRIDE]
    results = run_queries(bench_map, queries)
    worst = max(results, key=lambda r: r.rel_error)
    assert worst.rel_error <= REL_TOL, worst
    assert all(np.isfinite(r.length) for r in results)


REFERENCE_STRIDE = 30
"""Every 30th query of two maps (~2 s of the Python reference each): long real queries in which
a shorter way to an open node often rounds to the same f as its entry (larger g first, so the
entry stays: the node kernel's heap must keep it, as the reference's lazy heap pops it first)."""


@pytest.mark.parametrize("name", ["arena2", "Berlin_1_256"])
def test_node_kernel_matches_the_python_reference_on_movingai_queries(data_root, name):
    path = data_root / "movingai" / f"{name}.map"
    grid_map = load_map(path).grid_map()
    queries = load_scen(path.with_name(path.name + ".scen"), grid_map.shape)[::REFERENCE_STRIDE]
    fast = Planner(grid_map, TRADITIONAL, engine="numba")
    ref = Planner(grid_map, TRADITIONAL, engine="python")
    for q in queries:
        nodes, cost, expanded = fast.search(q.start, q.goal)
        ref_nodes, ref_cost, ref_expanded = ref.search(q.start, q.goal)
        assert (cost, expanded) == (ref_cost, ref_expanded), q
        np.testing.assert_array_equal(nodes, ref_nodes)


def test_movingai_command_reports_mismatches_and_exit_code(tmp_path, capsys):
    _write(tmp_path, "small.map", SMALL)
    _write(tmp_path, "small.map.scen", "version 1\n0\tsmall.map\t4\t3\t0\t2\t3\t0\t5\n"
                                       "0\tsmall.map\t4\t3\t0\t0\t1\t0\t2.0\n")
    assert main(["movingai", str(tmp_path / "small.map"), "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["queries"] == 2 and out["mismatches"] == 1
    assert out["mismatched"] == [{"line": 3, "start": [0, 0], "goal": [0, 1], "optimal": 2.0, "found": 1.0}]
    assert main(["movingai", str(tmp_path / "small.map"), "--limit", "1"]) == 0
    text = capsys.readouterr().out
    assert "1 queries" in text and "mismatches      0" in text


def test_movingai_command_bad_map_is_one_line_exit_2(tmp_path, capsys):
    _write(tmp_path, "bad.map", "type octile\nheight 1\nwidth 2\nmap\n.?\n")
    assert main(["movingai", str(tmp_path / "bad.map")]) == 2
    err = capsys.readouterr().err
    assert err == f"maapf: error: {tmp_path / 'bad.map'}:5: unknown terrain character '?'\n"


def test_movingai_command_finds_bare_names_in_the_data_dir(data_root, capsys):
    assert main(["movingai", "arena.map", "--data", str(data_root), "--limit", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["queries"] == 20 and out["mismatches"] == 0 and out["rows"] == 49


def test_movingai_map_not_found_hints_at_the_data_dir(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MAAPF_DATA", raising=False)
    monkeypatch.chdir(tmp_path)
    assert main(["movingai", "arena2.map"]) == 2
    assert capsys.readouterr().err == (
        "maapf: error: map not found: arena2.map; a bare name is looked up in the movingai/ "
        "folder of --data DIR or $MAAPF_DATA\n")
    assert main(["movingai", str(tmp_path / "maps" / "x.map")]) == 2
    assert capsys.readouterr().err == f"maapf: error: map not found: {tmp_path / 'maps' / 'x.map'}\n"


def test_movingai_progress_is_one_line_per_few_percent_off_a_terminal(data_root, capsys):
    assert main(["movingai", "arena.map", "--data", str(data_root), "--limit", "100"]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("arena.map:   0% (0/100)")
    assert lines[-1].startswith("arena.map: 100% (100/100)")
    assert 10 <= len(lines) <= 22 and not any("\r" in line for line in lines)
