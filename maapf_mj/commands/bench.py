"""``maapf bench SUITE``: a closed-loop benchmark sweep — many seeded scenes × methods, in
parallel, logged per episode, summarised with intervals."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from maapf_mj.commands import SUMMARIES, argtypes
from maapf_mj.jsonout import dumps
from maapf_mj.plant import PLANTS
from maapf_mj.prediction.config import PREDICTOR_NAMES

SUITE_CHOICES = ("random", "barn", "crowd", "all", "replay")


def register(subparsers: argparse._SubParsersAction) -> None:
    from maapf_mj.bench.metrics import DEFAULT_SAFETY_DISTANCE
    from maapf_mj.bench.suites import DIFFICULTIES
    from maapf_mj.bench.executors import EXECUTORS

    p = subparsers.add_parser(
        "bench", help=SUMMARIES["bench"],
        description="Run every method on N seeded scenes of a suite, in parallel; append each "
                    "episode to OUT/episodes.jsonl (a second run resumes, skipping episodes "
                    "already there) and write OUT/summary.md, OUT/summary.csv and, with "
                    "the plots extra, the outcome chart OUT/plots/outcomes.png.")
    p.add_argument("suite", choices=SUITE_CHOICES, metavar="SUITE",
                   help="random (generated), barn (BARN fields + movers), crowd (ETH/UCY "
                        "pedestrians), all three, or replay (re-run the episode KEY)")
    p.add_argument("key", metavar="KEY", nargs="?", default=None,
                   help="with replay: an episode's key in OUT/episodes.jsonl, e.g. "
                        "random/medium/3/maapf/ar/point")
    p.add_argument("--rrd", metavar="FILE", type=Path, default=None,
                   help="with replay: record the episode to this rerun file")
    p.add_argument("--difficulty", choices=DIFFICULTIES, default="medium",
                   help="parameter set of the generators (default: medium)")
    p.add_argument("--n", type=argtypes.positive_int, default=50, help="seeds per suite (default: 50)")
    p.add_argument("--seed", type=argtypes.seed, default=0, metavar="S", help="first seed (default: 0)")
    p.add_argument("--methods", nargs="+", default=None, metavar="METHOD",
                   help="methods to run (default: every method of `maapf run --method`)")
    p.add_argument("--predictors", nargs="+", default=list(PREDICTOR_NAMES),
                   metavar="PREDICTOR",
                   help="predictors MAAPF runs with, one configuration each; other predicting "
                        f"methods use the first (default: {' '.join(PREDICTOR_NAMES)})")
    p.add_argument("--robot", choices=tuple(PLANTS), default="point",
                   help="plant: the kinematic point robot or the MuJoCo robot (default: point)")
    p.add_argument("--workers", type=argtypes.positive_int, default=os.cpu_count() or 1, metavar="K",
                   help="parallel episodes (default: the number of CPUs)")
    p.add_argument("--executor", choices=EXECUTORS, default="process",
                   help="process pool (default), ray (needs the cluster extra) or serial "
                        "(in this process)")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="Ray cluster address (with --executor ray; default: start a local Ray)")
    p.add_argument("--out", type=Path, default=Path("bench_out"), metavar="DIR",
                   help="output folder (default: bench_out)")
    p.add_argument("--data", default=None, metavar="DIR",
                   help="data directory for barn and crowd (default: $MAAPF_DATA)")
    p.add_argument("--safety-distance", type=argtypes.non_negative_float, default=DEFAULT_SAFETY_DISTANCE, metavar="M",
                   help=f"m; closer than this counts as unsafe time (default: {DEFAULT_SAFETY_DISTANCE})")
    p.add_argument("--ablate", action="store_true",
                   help="run the ablation of maapf+ instead of --methods: the paper's MAAPF, each "
                        "of its four fixes alone, the four together and maapf+ (all with the "
                        "first predictor); any combination runs as --methods maapf+NAME+…, "
                        "e.g. maapf+stall+rejoin")
    p.add_argument("--no-plots", action="store_true", help="do not draw the outcome chart")
    p.add_argument("--json", action="store_true",
                   help="print the summary rows as JSON instead of the markdown table")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from maapf_mj.errors import MaapfError

    if args.suite == "replay":
        return _replay(args)
    if args.key is not None or args.rrd is not None:
        raise MaapfError(f"KEY and --rrd are for `maapf bench replay`, not a {args.suite} sweep")
    from maapf_mj.bench import report
    from maapf_mj.bench.suites import SUITES
    from maapf_mj.bench.executors import check_executor
    from maapf_mj.bench.log import EpisodeLog
    from maapf_mj.bench.progress import SweepProgress
    from maapf_mj.bench.spec import plan_sweep
    from maapf_mj.bench.sweep import run_sweep
    from maapf_mj.data import data_dir
    from maapf_mj.methods import ABLATION, METHODS, method_spec

    check_executor(args.executor)
    suites = list(SUITES) if args.suite == "all" else [args.suite]
    data = None
    for name in suites:  # fail now, not in every worker
        if SUITES[name].data_subdir:
            data_dir(args.data, SUITES[name].data_subdir)
            data = str(data_dir(args.data))
    for name in args.predictors:
        if name not in PREDICTOR_NAMES:
            raise MaapfError(f"unknown predictor {name!r} (choose from {', '.join(PREDICTOR_NAMES)})")
    # `kill PID` stops a background sweep like Ctrl-C (maapf_mj.cli): the records written so
    # far stay, and the same command resumes.
    if args.ablate and args.methods:
        raise MaapfError("--ablate runs its own methods: leave out --methods")
    methods = list(ABLATION) if args.ablate else args.methods or list(METHODS)
    for m in methods:
        method_spec(m)  # an unknown name fails here, not in every worker
    specs = plan_sweep(suites, difficulty=args.difficulty, n=args.n, seed=args.seed,
                       methods=methods,
                       predictors=args.predictors[:1] if args.ablate else args.predictors,
                       robot=args.robot, data=data, safety_distance=args.safety_distance)
    argtypes.output_dir(args.out)
    result = run_sweep(specs, args.out, executor=args.executor, workers=args.workers,
                       address=args.address, progress=SweepProgress())
    keys = {s.key for s in specs}
    rows = report.aggregate(r for r in EpisodeLog(result.log).records() if r["key"] in keys)
    args.out.mkdir(parents=True, exist_ok=True)
    table = report.markdown_table(rows)
    (args.out / "summary.md").write_text(table, encoding="utf-8")
    report.write_csv(rows, args.out / "summary.csv")
    plots = [] if args.no_plots or not rows else _chart(rows, args.out)
    chart_failed, plots = plots is None, plots or []
    if args.json:
        print(dumps({"episodes": str(result.log), "ran": result.ran, "skipped": result.skipped,
                          "rows": report.as_json(rows)}, indent=2))
    else:
        print(report.compact_table(rows), end="")
        print(f"\n{result.ran} episodes run, {result.skipped} already in {result.log}; "
              f"full table in {args.out / 'summary.md'} and summary.csv"
              + (f", chart {plots[0]}" if plots else ""))
    return 2 if chart_failed else 0


def _chart(rows: list, out: Path) -> list[Path] | None:
    """The outcome chart of ``rows`` under ``out``: its files, ``[]`` without the plots extra, or
    ``None`` when drawing failed — said in one line; the log and the tables are written by then,
    so a sweep's results are never lost to its picture (the command then exits 2)."""
    from maapf_mj.errors import MissingExtraError

    try:
        from maapf_mj.plots.bench import write_outcomes

        return write_outcomes(rows, out / "plots" / "outcomes.png")
    except MissingExtraError as exc:
        print(f"maapf: {exc} (the tables were written)", file=sys.stderr)
        return []
    except Exception as exc:  # noqa: BLE001 - any failure of the picture, reported, not raised
        print(f"maapf: error: the outcome chart failed ({type(exc).__name__}: {exc}); the log "
              f"and the tables were written", file=sys.stderr)
        return None


def _replay(args: argparse.Namespace) -> int:
    """Re-run one episode of a sweep from its key, optionally into a recording, and compare the
    new record with the logged one (every field but the wall-clock timings)."""
    from maapf_mj.bench.log import EpisodeLog
    from maapf_mj.bench.metrics import TIMING_FIELDS
    from maapf_mj.bench.spec import EpisodeSpec
    from maapf_mj.bench.suites import SUITES
    from maapf_mj.bench.sweep import run_episode
    from maapf_mj.data import data_dir
    from maapf_mj.errors import MaapfError

    if args.key is None:
        raise MaapfError("bench replay needs the KEY of an episode (see OUT/episodes.jsonl)")
    spec = EpisodeSpec.from_key(args.key)
    if spec.suite not in SUITES:
        raise MaapfError(f"unknown suite {spec.suite!r} in key {args.key!r}")
    log = args.out / "episodes.jsonl"
    logged = {r["key"]: r for r in EpisodeLog(log).records()}.get(args.key)
    data = str(data_dir(args.data)) if SUITES[spec.suite].data_subdir else None
    spec = EpisodeSpec.from_key(args.key, data=data, safety_distance=(
        logged["safety_distance"] if logged else args.safety_distance))
    with _replay_recording(args, spec) as rec:
        record = run_episode(spec, observer=rec.observer if rec else None)
    if record["outcome"] == "error":
        raise MaapfError(f"{args.key}: {record['error']} ({record.get('where', '')})")
    text = (f"{args.key}: {record['outcome']}, {record.get('time', float('nan')):.2f} s, "
            f"{record.get('collisions', 0)} collisions")
    differ = []
    if logged is not None:
        differ = sorted(k for k in set(record) | set(logged)
                        if k not in TIMING_FIELDS and record.get(k) != logged.get(k))
        text += ("; identical to the logged record (timings aside)" if not differ else
                 "; differs from the logged record in " + ", ".join(differ))
    else:
        text += f"; not in {log}, nothing to compare"
    print(text)
    if args.rrd is not None:
        print(f"recording: {args.rrd} (open with: rerun {args.rrd})")
    return 1 if differ else 0


def _replay_recording(args: argparse.Namespace, spec: Any) -> Any:
    """The recording session for ``bench replay --rrd`` (a no-op context without it)."""
    import contextlib

    if args.rrd is None:
        return contextlib.nullcontext(None)
    from maapf_mj.bench.suites import make_scenario
    from maapf_mj.viz.session import episode_session

    scenario = make_scenario(spec.suite, spec.difficulty, spec.seed, spec.data).scenario
    options = argparse.Namespace(rrd=str(args.rrd), spawn=False, connect=None, camera=0.0)
    return episode_session(options, scenario, robot=spec.robot, method=spec.method,
                           seed=spec.seed)
