"""``maapf plan`` and ``maapf planners``: the global path of a scenario's static map and the
paper's Table 2 comparison of traditional, ablated and improved A* (``docs/planning.md``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from maapf_mj.commands import SUMMARIES
from maapf_mj.jsonout import dumps
from maapf_mj.planning import (ENGINES, PLANNERS, PathMetrics, choose_engine, path_metrics, plan,
                               warm_up, with_planner)
from maapf_mj.planning.astar import AUTO_PYTHON_NODES
from maapf_mj.scenario import Scenario, load_scenario

TERMS = ("F1", "F2", "F3", "F4", "F5")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plan", help=SUMMARIES["plan"],
        description="Plan from the scenario's start to its goal on its static map (terrain and "
                    "cylinders) and print length, planning time, turning points, route points "
                    "and the cost terms F1-F5.")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario file (.toml)")
    p.add_argument("--planner", choices=list(PLANNERS), default="improved",
                   help="cost: traditional (F1), f12, f123, f1234 or improved (all five; default)")
    _common(p, engine="auto")
    p.set_defaults(func=_plan)

    q = subparsers.add_parser(
        "planners", help=SUMMARIES["planners"],
        description="Plan the scenario with every planner (traditional F1, F1+F2, F1+F2+F3, "
                    "F1+F2+F3+F4, improved) and print the Table 2 comparison.")
    q.add_argument("scenario", metavar="SCENARIO", help="scenario file (.toml)")
    _common(q, engine="numba")
    q.set_defaults(func=_planners)


def _common(p: argparse.ArgumentParser, *, engine: str) -> None:
    p.add_argument("--engine", choices=ENGINES, default=engine,
                   help=f"numba kernel, the pure-Python reference, or auto: the reference on maps "
                        f"of at most {AUTO_PYTHON_NODES} nodes, where the whole command ends "
                        f"before numba would have loaded, numba on larger ones (default: {engine})")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--plot", metavar="FILE", type=Path, default=None,
                   help="also draw the map and path(s) to FILE (PNG; needs the plots extra)")
    p.add_argument("--svg", action="store_true", help="with --plot, also write FILE as .svg")


def _run(scenario: Scenario, planner: str, engine: str):
    gm = scenario.grid_map
    params = with_planner(planner, scenario.planner)
    engine = choose_engine(engine, gm)
    warm_up(params, engine=engine)
    result = plan(gm, gm.world_to_node(scenario.start), gm.world_to_node(scenario.goal), params,
                  engine=engine)
    return result, path_metrics(result)


def _record(planner: str, result, metrics: PathMetrics) -> dict:
    return {"planner": planner, **metrics.as_dict(), "nodes": result.nodes.tolist(),
            "path": result.xyz.tolist()}


def planners_figure(scenario: Scenario, rows: dict) -> Any:
    """The figure of ``rows`` (planner → (result, metrics)) on ``scenario``'s map, titled."""
    from maapf_mj.plots.planning import plan_figure

    gm = scenario.grid_map
    what = f"{len(rows)} planners" if len(rows) > 1 else f"{next(iter(rows))} A*"
    title = (f"{scenario.name}: {what} — {gm.shape[0]}×{gm.shape[1]} nodes, "
             f"{len(gm.obstacles)} cylinders")
    return plan_figure(scenario, {n: r for n, (r, _) in rows.items()},
                       {n: m for n, (_, m) in rows.items()}, title=title)


def _figure(args: argparse.Namespace, scenario: Scenario, rows: dict) -> None:
    """``--plot``: the map and the paths of ``rows`` (planner → (result, metrics))."""
    if args.plot is None:
        return
    from maapf_mj.plots import save

    for path in save(planners_figure(scenario, rows), args.plot, svg=args.svg):
        print(f"figure: {path}", file=sys.stderr)


def _plan(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    engine = choose_engine(args.engine, scenario.grid_map)
    result, m = _run(scenario, args.planner, engine)
    _figure(args, scenario, {args.planner: (result, m)})
    if args.json:
        print(dumps({"scenario": scenario.name, "engine": engine,
                     **_record(args.planner, result, m)}))
        return 0
    start, goal = (tuple(int(v) for v in result.nodes[i]) for i in (0, -1))
    print(f"{scenario.name}: {args.planner} A* from node {start} to {goal}")
    print(f"  length          {m.length:.4f} m")
    print(f"  planning time   {m.time_ms:.3f} ms ({m.expanded} states expanded, {engine} engine)")
    print(f"  turning points  {m.turning_points}")
    print(f"  route points    {m.route_points}")
    print(f"  cost F          {m.cost:.4f}  (weighted sum of the terms below)")
    print("  terms           " + "  ".join(f"{t} {m.terms[t]:.4f}" for t in TERMS))
    return 0


def _planners(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    rows = {name: _run(scenario, name, args.engine) for name in PLANNERS}
    _figure(args, scenario, rows)
    if args.json:
        print(dumps({"scenario": scenario.name,
                          "planners": {n: _record(n, r, m) for n, (r, m) in rows.items()}}))
        return 0
    print(f"{scenario.name}: Table 2 ({scenario.description})" if scenario.description
          else f"{scenario.name}: Table 2")
    header = (f"{'planner':<12} {'length m':>9} {'time ms':>8} {'turning':>7} {'route':>5} "
              f"{'cost F':>8} " + " ".join(f"{t:>7}" for t in TERMS))
    print(header)
    for name, (_, m) in rows.items():
        print(f"{name:<12} {m.length:>9.4f} {m.time_ms:>8.3f} {m.turning_points:>7d} "
              f"{m.route_points:>5d} {m.cost:>8.4f} " + " ".join(f"{m.terms[t]:>7.3f}" for t in TERMS))
    return 0
