"""Sweep throughput: the same benchmark sweep on a process pool of 1 and of 2 workers.

    python benchmarks/bench_sweep.py [--n 8] [--suite random] [--difficulty easy] [--robot point]

Prints the wall time of each, the speed-up (goal: ≥ 1.8× on 2 cores) and whether both gave the
same episode records (they must, apart from the wall-clock fields). Both runs pay the pool's
start-up (spawned workers importing the package), so the ratio is what a user sees.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from maapf_mj.bench.metrics import TIMING_FIELDS
from maapf_mj.bench.log import EpisodeLog
from maapf_mj.bench.spec import plan_sweep
from maapf_mj.bench.sweep import run_sweep


def _timed(specs, workers: int) -> tuple[float, list[dict]]:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        res = run_sweep(specs, out, executor="process", workers=workers)
        wall = time.perf_counter() - t0
        records = EpisodeLog(res.log).records()
    return wall, sorted(({k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in records),
                        key=lambda r: r["key"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="random")
    ap.add_argument("--difficulty", default="easy")
    ap.add_argument("--n", type=int, default=8, help="seeds (episodes = 2 × n)")
    ap.add_argument("--robot", default="point", choices=("point", "mujoco"))
    args = ap.parse_args()
    specs = plan_sweep([args.suite], difficulty=args.difficulty, n=args.n, seed=0,
                       methods=["maapf", "astar"], predictors=["ar"], robot=args.robot,
                       data=os.environ.get("MAAPF_DATA"))
    print(f"{len(specs)} episodes ({args.suite}/{args.difficulty}, {args.robot} robot, "
          f"maapf + astar), {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}")
    t1, r1 = _timed(specs, 1)
    print(f"1 worker : {t1:7.2f} s  ({len(specs) / t1:.2f} episodes/s)")
    t2, r2 = _timed(specs, 2)
    print(f"2 workers: {t2:7.2f} s  ({len(specs) / t2:.2f} episodes/s)")
    print(f"speed-up : {t1 / t2:.2f}×  (goal ≥ 1.8×); identical records: {r1 == r2}")


if __name__ == "__main__":
    main()
