"""Aggregation of sweep records into the table (synthetic records, no episodes run)."""

import csv

import pytest
from statsmodels.stats.proportion import proportion_confint

from maapf_mj.bench.report import aggregate, markdown_table, write_csv


def _rec(suite, method, predictor, seed, outcome, **kw):
    return {"suite": suite, "difficulty": "medium", "robot": "point", "method": method,
            "predictor": predictor, "seed": seed, "outcome": outcome,
            "success": outcome == "reached", "collisions": int(outcome == "collided"), **kw}


RECORDS = (
    [_rec("crowd", "astar", "-", k, "reached" if k < 3 else "collided",
          time_to_goal=30.0 + k if k < 3 else None) for k in range(10)]
    + [_rec("random", "maapf", "cv", k, "stuck") for k in range(4)]
    + [_rec("random", "maapf", "ar", k, "reached", time_to_goal=60.0, safety=0.1) for k in range(4)]
    + [_rec("random", "maapf", "ar", 4, "rejected", reason="no path")]
)


def test_rows_follow_registry_order_and_count_outcomes():
    rows = aggregate(RECORDS)
    assert [(r.suite, r.label) for r in rows] == [
        ("random", "maapf (ar)"), ("random", "maapf (cv)"), ("crowd", "astar")]
    ar, cv, astar = rows
    assert (ar.n, ar.rejected) == (4, 1)  # the rejected seed is counted, not rated
    assert ar.rates["success"].value == 1.0 and cv.rates["stuck"].value == 1.0
    lo, hi = proportion_confint(3, 10, method="wilson")
    assert astar.rates["success"].low == pytest.approx(lo) and astar.rates["success"].high == pytest.approx(hi)
    assert astar.rates["collided"].value == 0.7
    assert astar.means["time_to_goal"].value == pytest.approx(31.0) and astar.means["time_to_goal"].n == 3
    assert ar.means["safety"].value == pytest.approx(10.0)  # shown in %


def test_markdown_and_csv(tmp_path):
    rows = aggregate(RECORDS)
    md = markdown_table(rows).splitlines()
    width = md[0].count(" | ")
    assert all(line.count(" | ") == width for line in md[2:])  # escaped pipes keep the columns
    assert md[2].startswith("| random (medium, point) | maapf (ar) | 4 (+1 rejected) | 100 [51, 100] |")
    write_csv(rows, tmp_path / "s.csv")
    with (tmp_path / "s.csv").open() as fh:
        got = list(csv.DictReader(fh))
    assert [g["method"] for g in got] == ["maapf", "maapf", "astar"]
    assert float(got[2]["success_rate"]) == pytest.approx(0.3) and got[2]["time_to_goal_n"] == "3"
