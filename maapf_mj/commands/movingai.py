"""``maapf movingai``: traditional A* on a MovingAI map, checked against the optimal length of
every query of its ``.scen`` file (``docs/planning.md``)."""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from maapf_mj.commands import SUMMARIES
from maapf_mj.data import DATA_ENV, data_dir
from maapf_mj.errors import DataError
from maapf_mj.jsonout import dumps
from maapf_mj.movingai import REL_TOL, load_map, load_scen, run_queries
from maapf_mj.planning import ENGINES, TRADITIONAL, warm_up


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "movingai", help=SUMMARIES["movingai"],
        description="Plan every query of a MovingAI .scen file with traditional A* (8-connected, "
                    "no corner cutting) and report the queries whose length differs from the "
                    f"listed optimum by more than {REL_TOL:g} (relative), and the time per query. "
                    "Exit code 1 if any query mismatches.")
    p.add_argument("map", metavar="MAP", help="a .map file; a bare name is looked up in the "
                   f"movingai/ folder of --data or ${DATA_ENV}")
    p.add_argument("scen", metavar="SCEN", nargs="?", default=None,
                   help="the .scen file (default: MAP.scen)")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="plan the first N queries")
    p.add_argument("--data", metavar="DIR", default=None, help=f"data directory (default: ${DATA_ENV})")
    p.add_argument("--engine", choices=ENGINES, default="numba")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=_movingai)


def _resolve(path: str, data: str | None) -> Path:
    p = Path(path)
    if p.exists() or p.parent != Path("."):
        return p
    try:
        return data_dir(data, "movingai") / p
    except DataError:
        return p


def _movingai(args: argparse.Namespace) -> int:
    if args.limit is not None and args.limit < 0:
        raise DataError(f"--limit must be ≥ 0, got {args.limit}")
    map_path = _resolve(args.map, args.data)
    if not map_path.exists():
        where = ("" if Path(args.map).parent != Path(".") else
                 f"; a bare name is looked up in the movingai/ folder of --data DIR or ${DATA_ENV}")
        raise DataError(f"map not found: {map_path}{where}")
    scen_path = Path(args.scen) if args.scen else map_path.with_name(map_path.name + ".scen")
    bench_map = load_map(map_path)
    queries = load_scen(scen_path, bench_map.shape)[:args.limit]
    warm_up(TRADITIONAL, engine=args.engine)
    from maapf_mj.progress import progress

    with progress(queries, desc=bench_map.name, unit="query") as bar:
        results = run_queries(bench_map, bar, engine=args.engine)
    bad = [r for r in results if not r.ok]
    times_ms = [1e3 * r.time_s for r in results]
    summary = {
        "map": str(map_path), "scen": str(scen_path), "rows": bench_map.shape[0],
        "cols": bench_map.shape[1], "queries": len(results), "mismatches": len(bad),
        "max_rel_error": max((r.rel_error for r in results), default=0.0),
        "mean_ms_per_query": statistics.fmean(times_ms) if times_ms else 0.0,
        "max_ms_per_query": max(times_ms, default=0.0),
        "total_s": sum(times_ms) / 1e3,
        "mismatched": [{"line": r.query.line, "start": list(r.query.start),
                        "goal": list(r.query.goal), "optimal": r.query.optimal, "found": r.length}
                       for r in bad],
    }
    if args.json:
        print(dumps(summary))
    else:
        print(f"{bench_map.name} {summary['rows']}×{summary['cols']}: {len(results)} queries from "
              f"{scen_path.name}, traditional A*")
        print(f"  mismatches      {len(bad)}  (max relative error {summary['max_rel_error']:.2e}, "
              f"tolerance {REL_TOL:g})")
        print(f"  time per query  {summary['mean_ms_per_query']:.3f} ms mean, "
              f"{summary['max_ms_per_query']:.3f} ms max, {summary['total_s']:.2f} s total")
        for m in summary["mismatched"][:10]:
            print(f"  line {m['line']}: (row, col) {tuple(m['start'])} → {tuple(m['goal'])}: "
                  f"found {m['found']:.6f}, optimal {m['optimal']:.6f}")
    return 1 if bad else 0
