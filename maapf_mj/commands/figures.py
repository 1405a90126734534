"""``maapf figures``: regenerate every figure the README and docs/ embed, from the code as it is
(planners, paper scenario runs, predictors and, given a sweep's folder, the benchmark chart)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from maapf_mj.commands import SUMMARIES
from maapf_mj.data import DATA_ENV

RUNS: tuple[tuple[str, str, str], ...] = (
    ("paper_table4", "mujoco", "maapf"),
    ("paper_table4", "point", "apf"),
    ("paper_table3", "point", "maapf"),
    ("paper_table4", "point", "dwa"),
)
"""(scenario in sim/, robot, method) of the run figures, all with the scenario's seed."""
PREDICTOR_TRACKS = ("paper-all", "eth", "zara1")
"""Data sets whose example windows are drawn (the ETH/UCY ones need the data)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "figures", help=SUMMARIES["figures"],
        description="Draw the docs' figures into OUT: the planners on sim/paper_static.toml "
                    "(Figs. 5-6), the paper's dynamic scenarios run closed loop (Figs. 7-12), "
                    "the predictor comparison (Figs. 2-3; ETH/UCY with --data or "
                    f"${DATA_ENV}) and, with --bench DIR, the outcome chart of that sweep.")
    p.add_argument("--out", type=Path, default=Path("docs/figures"), metavar="DIR",
                   help="output folder (default: docs/figures)")
    p.add_argument("--data", metavar="DIR", default=None,
                   help=f"data directory holding ethucy/ (default: ${DATA_ENV})")
    p.add_argument("--bench", metavar="DIR", type=Path, default=None,
                   help="a `maapf bench` output folder whose episodes.jsonl is charted")
    p.set_defaults(func=_run)


def figures(args: argparse.Namespace) -> list[tuple[str, Callable[[Path], list[Path]]]]:
    """(file name, function writing it into a folder) for every figure, in order."""
    from maapf_mj.resources import resource_dir

    sim = resource_dir("sim")
    jobs: list[tuple[str, Callable[[Path], list[Path]]]] = [
        ("planners_paper_static.png", lambda out: _planners(sim / "paper_static.toml", out))]
    for scenario, robot, method in RUNS:
        name = f"run_{scenario}_{robot}_{method}.png"
        jobs.append((name, lambda out, s=scenario, r=robot, m=method, n=name:
                     _run_figure(sim / f"{s}.toml", r, m, out / n)))
    jobs.append(("predictors", lambda out: _predictors(args, out)))
    if args.bench is not None:
        jobs.append(("bench_outcomes.png", lambda out: _bench(args.bench, out)))
    return jobs


def _run(args: argparse.Namespace) -> int:
    from maapf_mj.plots import pyplot
    from maapf_mj.progress import progress

    pyplot("maapf figures")  # fail now if the plots extra is missing
    written: list[Path] = []
    with progress(figures(args), desc="figures", unit="figure") as bar:
        for name, job in bar:
            bar.set_postfix_str(name, refresh=False)
            written += job(args.out)
    total = sum(p.stat().st_size for p in written)
    for p in written:
        print(f"{p}  {p.stat().st_size / 1024:.0f} KiB")
    print(f"{len(written)} figures, {total / 2**20:.2f} MiB in {args.out}")
    return 0


def _planners(path: Path, out: Path) -> list[Path]:
    from maapf_mj.commands.plan import _run as plan_one
    from maapf_mj.commands.plan import planners_figure
    from maapf_mj.planning import PLANNERS
    from maapf_mj.plots import save
    from maapf_mj.scenario import load_scenario

    scenario = load_scenario(path)
    rows = {n: plan_one(scenario, n, "numba") for n in PLANNERS}
    return save(planners_figure(scenario, rows), out / "planners_paper_static.png")


def _run_figure(path: Path, robot: str, method: str, file: Path) -> list[Path]:
    from maapf_mj.api import run_episode
    from maapf_mj.plots import save
    from maapf_mj.plots.episode import episode_figure

    return save(episode_figure(run_episode(path, robot=robot, method=method)), file)


def _predictors(args: argparse.Namespace, out: Path) -> list[Path]:
    import os

    from maapf_mj.cli import build_parser
    from maapf_mj.commands.predictors import run_comparison
    from maapf_mj.plots import save
    from maapf_mj.plots.predictors import errors_figure, tracks_figure

    data = args.data or os.environ.get(DATA_ENV)
    if data is None:
        print(f"maapf: ETH/UCY figures skipped (pass --data DIR or set {DATA_ENV})", file=sys.stderr)
    # `maapf predictors --synthetic [--data DIR]` with its defaults, as the docs quote it
    options = build_parser("predictors").parse_args(
        ["predictors", "--synthetic", *(["--data", str(data)] if data else [])])
    evaluations = run_comparison(options)
    written = save(errors_figure(evaluations, seed=options.seed), out / "predictors_errors.png")
    for ev in evaluations:
        if ev.windows.name in PREDICTOR_TRACKS:
            written += save(tracks_figure(ev), out / f"predictors_tracks_{ev.windows.name}.png")
    return written


def _bench(folder: Path, out: Path) -> list[Path]:
    from maapf_mj.bench.log import EpisodeLog
    from maapf_mj.bench.report import aggregate
    from maapf_mj.errors import DataError
    from maapf_mj.plots.bench import write_outcomes

    log = folder / "episodes.jsonl"
    rows = aggregate(EpisodeLog(log).records())
    if not rows:
        raise DataError(f"no benchmark episodes in {log}")
    return write_outcomes(rows, out / "bench_outcomes.png")
