"""Aggregate sweep records into the benchmark table: rates with Wilson intervals, means with
Student-t intervals, per suite × difficulty × robot × method (× predictor).

``rejected`` episodes (no feasible scene for that seed) are counted but are not in any
denominator; ``error`` episodes are: a method that crashes has not reached its goal.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from maapf_mj.bench.stats import Estimate, mean_interval, wilson_interval

RATES: tuple[tuple[str, str], ...] = (
    ("success", "reached the goal with no collision"),
    ("collided", "touched an obstacle (static or moving)"),
    ("collided_while_moving", "a contact began while the robot was moving (its own fault)"),
    ("timeout", "ran out of time"),
    ("stuck", "the navigator gave up (no progress)"),
    ("flipped", "the MuJoCo robot tipped over"),
    ("error", "crashed"),
)
MEANS: tuple[tuple[str, str, float], ...] = (
    ("time_to_goal", "time to goal of successes (s)", 1.0),
    ("path_length", "path length (m)", 1.0),
    ("min_clearance", "minimum clearance (m)", 1.0),
    ("safety", "share of time closer than the safety distance (%)", 100.0),
    ("barn_score", "BARN score", 1.0),
    ("mean_abs_accel", "mean |Δv|/Δt (m/s²)", 1.0),
    ("heading_change", "total heading change (rad)", 1.0),
    ("planner_time_mean", "planner time per cycle (ms)", 1000.0),
)
"""(record field, meaning, scale to the table's unit)."""


def config_label(method: str, predictor: str) -> str:
    return method if predictor == "-" else f"{method} ({predictor})"


@dataclass(frozen=True)
class Row:
    """One line of the table."""

    suite: str
    difficulty: str
    robot: str
    method: str
    predictor: str
    n: int
    """Episodes run (rejected ones excluded)."""
    rejected: int
    rates: dict[str, Estimate]
    means: dict[str, Estimate]

    @property
    def label(self) -> str:
        return config_label(self.method, self.predictor)


def _is(outcome: str, r: dict) -> bool:
    if outcome == "success":
        return bool(r.get("success"))
    if outcome == "collided":
        return r["outcome"] == "collided" or (r.get("collisions") or 0) > 0
    if outcome == "collided_while_moving":
        return bool(r.get("collided_while_moving"))
    return r["outcome"] == outcome


def _order(key: tuple[str, ...]) -> tuple:
    """Suites, levels and methods in their registries' order; predictors ar, kf, pf, cv, -."""
    from maapf_mj.bench.suites import DIFFICULTIES, SUITES
    from maapf_mj.methods import METHODS
    from maapf_mj.prediction.config import PREDICTOR_NAMES

    def index(seq, v):
        seq = list(seq)
        return (seq.index(v), "") if v in seq else (len(seq), v)
    suite, diff, robot, method, pred = key
    return (index(SUITES, suite), index(DIFFICULTIES, diff), robot, index(METHODS, method),
            index((*PREDICTOR_NAMES, "-"), pred))


def aggregate(records: Iterable[dict[str, Any]]) -> list[Row]:
    """Table rows: per suite, difficulty, robot, method and predictor, in registry order."""
    groups: dict[tuple[str, ...], list[dict]] = {}
    for r in records:
        groups.setdefault((r["suite"], r["difficulty"], r["robot"], r["method"], r["predictor"]),
                          []).append(r)
    rows = []
    for (suite, diff, robot, method, pred), recs in sorted(groups.items(), key=lambda g: _order(g[0])):
        ran = [r for r in recs if r["outcome"] != "rejected"]
        rates = {name: wilson_interval(sum(_is(name, r) for r in ran), len(ran)) for name, _ in RATES}
        means = {}
        for name, _, scale in MEANS:
            vals = [r[name] * scale for r in ran if isinstance(r.get(name), (int, float))]
            means[name] = mean_interval(vals)
        rows.append(Row(suite, diff, robot, method, pred, len(ran), len(recs) - len(ran), rates, means))
    return rows


def _pct(e: Estimate) -> str:
    if e.n == 0 or math.isnan(e.value):
        return "—"
    return f"{100 * e.value:.0f} [{100 * e.low:.0f}, {100 * e.high:.0f}]"


def _mean(e: Estimate, digits: int = 2) -> str:
    if e.n == 0:
        return "—"
    if math.isnan(e.low):
        return f"{e.value:.{digits}f}"
    return f"{e.value:.{digits}f} ± {(e.high - e.low) / 2:.{digits}f}"


_TABLE = (("success %", "success", "rate"), ("collided %", "collided", "rate"),
          ("collided while moving %", "collided_while_moving", "rate"),
          ("timeout %", "timeout", "rate"), ("stuck %", "stuck", "rate"),
          ("flipped %", "flipped", "rate"),
          ("time to goal s", "time_to_goal", "mean"), ("path m", "path_length", "mean"),
          ("min clear m", "min_clearance", "mean"), ("unsafe time %", "safety", "mean"),
          ("BARN score", "barn_score", "mean"), ("\\|Δv\\|/Δt m/s²", "mean_abs_accel", "mean"),
          ("heading rad", "heading_change", "mean"), ("plan ms/cycle", "planner_time_mean", "mean"))


def markdown_table(rows: Sequence[Row]) -> str:
    """The summary as a markdown table: rates in % with 95 % Wilson intervals, means ± the
    half-width of their 95 % t interval."""
    head = ["suite", "method", "n", *(h for h, _, _ in _TABLE)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [f"{row.suite} ({row.difficulty}, {row.robot})", row.label,
                 f"{row.n}" + (f" (+{row.rejected} rejected)" if row.rejected else "")]
        for _, key, kind in _TABLE:
            cells.append(_pct(row.rates[key]) if kind == "rate" else _mean(row.means[key]))
        errors = row.rates["error"]
        if errors.n and errors.value > 0:
            cells[1] += f" — {round(errors.value * errors.n)} errors"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


_COMPACT = (("success %", "success", "rate"), ("collided %", "collided", "rate"),
            ("stuck %", "stuck", "rate"), ("time s", "time_to_goal", "mean"),
            ("BARN", "barn_score", "mean"))
"""The columns ``maapf bench`` prints (the full table is ``summary.md``)."""


def compact_table(rows: Sequence[Row]) -> str:
    """A fixed-width text table of the headline columns: rates in % (95 % Wilson interval), time
    to goal of the successes (s) and the BARN score, each ± half its 95 % t interval."""
    head = ["suite", "method", "n", *(h for h, _, _ in _COMPACT)]
    body = [[f"{r.suite} ({r.difficulty}, {r.robot})", r.label, str(r.n),
             *(_pct(r.rates[k]) if kind == "rate" else _mean(r.means[k])
               for _, k, kind in _COMPACT)] for r in rows]
    widths = [max(len(line[i]) for line in [head, *body]) for i in range(len(head))]
    fmt = lambda line: "  ".join(c.ljust(w) if i < 2 else c.rjust(w)  # noqa: E731
                                 for i, (c, w) in enumerate(zip(line, widths))).rstrip()
    return "\n".join([fmt(head), *(fmt(line) for line in body)]) + "\n"


def write_csv(rows: Sequence[Row], path: str | Path) -> None:
    """The summary as CSV: every rate and mean with its interval bounds and n."""
    fields = ["suite", "difficulty", "robot", "method", "predictor", "n", "rejected"]
    for name, _ in RATES:
        fields += [f"{name}_rate", f"{name}_low", f"{name}_high"]
    for name, _, _ in MEANS:
        fields += [name, f"{name}_low", f"{name}_high", f"{name}_n"]
    with Path(path).open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(fields)
        for row in rows:
            line: list[Any] = [row.suite, row.difficulty, row.robot, row.method, row.predictor,
                               row.n, row.rejected]
            for name, _ in RATES:
                e = row.rates[name]
                line += [e.value, e.low, e.high]
            for name, _, _ in MEANS:
                e = row.means[name]
                line += [e.value, e.low, e.high, e.n]
            w.writerow(line)


def as_json(rows: Sequence[Row]) -> list[dict[str, Any]]:
    """The rows as plain dicts (``--json``); NaN becomes None."""
    def est(e: Estimate) -> dict[str, Any]:
        return {k: (None if isinstance(v, float) and math.isnan(v) else v)
                for k, v in (("value", e.value), ("low", e.low), ("high", e.high), ("n", e.n))}
    return [{"suite": r.suite, "difficulty": r.difficulty, "robot": r.robot, "method": r.method,
             "predictor": r.predictor, "n": r.n, "rejected": r.rejected,
             "rates": {k: est(v) for k, v in r.rates.items()},
             "means": {k: est(v) for k, v in r.means.items()}} for r in rows]
