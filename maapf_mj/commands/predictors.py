"""``maapf predictors``: compare the obstacle predictors on the paper's synthetic protocol and on
ETH/UCY pedestrians (``docs/prediction.md``). Prints a table (or ``--json``) and, with the
``plots`` extra, writes figures like the paper's Figs. 2–3 to ``--out``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from maapf_mj.commands import SUMMARIES, argtypes
from maapf_mj.data import DATA_ENV, data_dir
from maapf_mj.errors import PredictionError
from maapf_mj.jsonout import dumps
from maapf_mj.prediction import PREDICTORS, PredictionConfig
from maapf_mj.prediction.ethucy import DATASETS, load_dataset
from maapf_mj.prediction.evaluate import Evaluation, evaluate
from maapf_mj.prediction.synthetic import PaperProtocol, paper_protocol
from maapf_mj.viz.options import add_rerun_args

def _names(text: str, allowed, what: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    for n in names:
        if n not in allowed:
            raise PredictionError(f"unknown {what} {n!r} (choose from {', '.join(allowed)})")
    if not names:
        raise PredictionError(f"no {what} given")
    return names


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "predictors", help=SUMMARIES["predictors"],
        description="Score the predictors on the paper's protocol (synthetic 25-point tracks in "
                    "a 25 x 25 m area, 16 observed, 9 predicted) and on ETH/UCY pedestrians "
                    "(20-frame windows, 8 observed, 12 predicted). Without --synthetic or "
                    f"--data, runs the synthetic protocol and, if ${DATA_ENV} is set, ETH/UCY.")
    p.add_argument("--synthetic", action="store_true", help="run the paper's synthetic protocol")
    p.add_argument("--data", metavar="DIR", default=None,
                   help=f"data directory holding ethucy/ (default: ${DATA_ENV})")
    p.add_argument("--datasets", metavar="NAMES", default=",".join(DATASETS),
                   help=f"ETH/UCY data sets, comma-separated (default: {','.join(DATASETS)})")
    p.add_argument("--predictors", metavar="NAMES", default=",".join(PREDICTORS),
                   help=f"predictors, comma-separated (default: {','.join(PREDICTORS)})")
    p.add_argument("--tracks", type=argtypes.positive_int, default=200, metavar="N",
                   help="synthetic tracks per family (default: 200)")
    p.add_argument("--noise", type=argtypes.non_negative_float, default=0.1, metavar="M",
                   help="synthetic measurement noise, m per coordinate (default: 0.1)")
    p.add_argument("--seed", type=argtypes.seed, default=0, metavar="N", help="seed of tracks and particle filter")
    defaults = PredictionConfig()
    p.add_argument("--ar-order", type=int, default=defaults.ar_order, metavar="P")
    p.add_argument("--ar-max-order", type=int, default=defaults.ar_max_order, metavar="P",
                   help="> 0: choose the AR order by AIC up to this")
    p.add_argument("--ar-max-root", type=float, default=defaults.ar_max_root, metavar="R",
                   help="AR fits with a larger root modulus use constant velocity (inf: off)")
    p.add_argument("--process-noise", type=float, default=defaults.process_noise, metavar="Q",
                   help="KF/PF white-acceleration variance, (m/s^2)^2")
    p.add_argument("--measurement-noise", type=float, default=defaults.measurement_noise,
                   metavar="M",
                   help="KF/PF measurement standard deviation, m")
    p.add_argument("--particles", type=int, default=defaults.particles, metavar="N")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="folder for results.json and figures (figures need the plots extra)")
    add_rerun_args(p)
    p.set_defaults(func=_run)


def config_from_args(args: argparse.Namespace) -> PredictionConfig:
    try:
        return PredictionConfig(ar_order=args.ar_order, ar_max_order=args.ar_max_order,
                                ar_max_root=args.ar_max_root,
                                process_noise=args.process_noise,
                                measurement_noise=args.measurement_noise,
                                particles=args.particles)
    except ValueError as exc:
        raise PredictionError(str(exc)) from None


def run_comparison(args: argparse.Namespace) -> list[Evaluation]:
    """The evaluations the command prints (one per data set), for tables, figures and loggers."""
    config = config_from_args(args)
    predictors = _names(args.predictors, PREDICTORS, "predictor")
    sets = []
    use_data = args.data is not None or (not args.synthetic and DATA_ENV in os.environ)
    if args.synthetic or args.data is None:
        sets += paper_protocol(args.tracks, seed=args.seed, noise=args.noise)
    if not use_data and not args.synthetic:
        print(f"maapf: ETH/UCY skipped (pass --data DIR or set {DATA_ENV})", file=sys.stderr)
    if use_data:
        root = data_dir(args.data, "ethucy")
        sets += [load_dataset(root, n) for n in _names(args.datasets, DATASETS, "data set")]
    from maapf_mj.progress import progress

    bar = progress(sets, desc="predictors", unit="data set")
    evaluations = []
    for ws in bar:
        bar.set_postfix_str(ws.name, refresh=False)
        evaluations.append(evaluate(ws, predictors, config=config, seed=args.seed))
    return evaluations


def _run(args: argparse.Namespace) -> int:
    from maapf_mj.viz.session import comparison_session

    if args.out is not None:
        argtypes.output_dir(args.out)  # before the comparison, which takes minutes
    with comparison_session(args) as recorder:
        evaluations = run_comparison(args)
        if recorder is not None:
            recorder.log(evaluations)
    if recorder is not None and recorder.recording.path is not None:
        print(f"recording: {recorder.recording.path} (open with: rerun "
              f"{recorder.recording.path})", file=sys.stderr)
    rows = [row for ev in evaluations for row in ev.rows()]
    document = {"protocol": _protocol(args), "results": rows}
    if args.json:
        print(dumps(document, indent=2))
    else:
        print(format_table(evaluations))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "results.json").write_text(
            dumps(document, indent=2) + "\n")
        from maapf_mj.plots.predictors import write_figures

        written = write_figures(evaluations, args.out, seed=args.seed)
        print(f"wrote {args.out / 'results.json'} and {len(written)} figures to {args.out}",
              file=sys.stderr)
    return 0


def _protocol(args: argparse.Namespace) -> dict:
    paper = PaperProtocol()
    return {"synthetic": {"area_m": paper.area, "points": paper.n_points,
                          "observed": paper.n_observed, "dt_s": paper.dt,
                          "tracks_per_family": args.tracks, "noise_m": args.noise},
            "ethucy": {"observed": 8, "predicted": 12, "dt_s": 0.4},
            "seed": args.seed, "config": vars(config_from_args(args))}


def format_table(evaluations: list[Evaluation]) -> str:
    """The comparison as a fixed-width text table (one line per data set × predictor)."""
    header = (f"{'dataset':<20} {'predictor':<9} {'windows':>7} {'MSE m²':>9} {'ADE m':>7} "
              f"{'FDE m':>7} {'batch µs':>9} {'online ms':>9}")
    lines = [header, "-" * len(header)]
    for ev in evaluations:
        for name, s in ev.scores.items():
            lines.append(f"{ev.windows.name:<20} {name:<9} {s.n_windows:>7d} {s.mse:>9.4f} "
                         f"{s.ade:>7.3f} {s.fde:>7.3f} {s.time_per_prediction * 1e6:>9.1f} "
                         f"{s.online_time_per_prediction * 1e3:>9.3f}")
    return "\n".join(lines)
