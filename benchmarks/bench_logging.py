"""What logging a run to rerun costs: the recording's size and the run's speed with and without
the logger, measured in the same process (interleaved repeats; the machine is
noisy, so the ratio is what to read; medians of the repeats).

    python benchmarks/bench_logging.py [--scenario sim/paper_table4.toml] [--robot mujoco|point]
                                       [--repeats 3]

Prints one line per configuration: simulated time, wall time without and with logging (the
logger's ``on_start`` scene and paths and the final flush and close included), the real-time
factors, the slowdown ratio, the same ratio in CPU time of the whole process (rerun's threads
included; other processes on the machine do not inflate it the way they inflate wall time),
and the ``.rrd`` size in MB. The goal is ≥ 20× real time with logging, a slowdown ≤ 1.2× and a
recording of a few MB.

Each timed run starts after ``gc.collect()``: otherwise the garbage of the runs before, piled
up in one long process, makes a full collection (~0.1 s with mujoco, numba and scipy loaded)
land in an arbitrary later run, which a single ``maapf run`` never sees.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from maapf_mj.loop import run_episode  # noqa: E402
from maapf_mj.scenario import load_scenario  # noqa: E402
from maapf_mj.viz.blueprint import episode_blueprint  # noqa: E402
from maapf_mj.viz.logger import RerunLogger  # noqa: E402
from maapf_mj.viz.stream import open_recording  # noqa: E402


def _timed_run(scenario, robot: str, method: str, rrd: Path | None) -> tuple[float, float, float]:
    """(wall s, process CPU s, simulated s) of one episode, logged to ``rrd`` when given."""
    gc.collect()
    start, cpu = time.perf_counter(), time.process_time()
    if rrd is None:
        summary = run_episode(scenario, plant=robot, method=method, predictor=None, seed=0)
    else:
        args = argparse.Namespace(rrd=str(rrd), spawn=False, connect=None)
        with open_recording(args, name="bench", blueprint=episode_blueprint()) as recording:
            summary = run_episode(scenario, plant=robot, method=method, predictor=None, seed=0,
                              observer=RerunLogger(recording.stream))
    return time.perf_counter() - start, time.process_time() - cpu, summary.time


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=REPO / "sim" / "paper_table4.toml")
    parser.add_argument("--robot", choices=("mujoco", "point", "both"), default="both")
    parser.add_argument("--method", default="maapf")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    robots = ("mujoco", "point") if args.robot == "both" else (args.robot,)
    print(f"{'scenario':<14} {'robot':<7} {'sim s':>6} {'plain s':>8} {'logged s':>9} "
          f"{'plain ×rt':>9} {'logged ×rt':>10} {'slowdown':>8} {'CPU ×':>6} {'rrd MB':>7}")
    with tempfile.TemporaryDirectory() as tmp:
        for robot in robots:
            rrd = Path(tmp) / f"{robot}.rrd"
            _timed_run(scenario, robot, args.method, rrd)  # warm up: imports, JIT, caches
            plain, logged, plain_cpu, logged_cpu = [], [], [], []
            for _ in range(args.repeats):
                wall, cpu, sim = _timed_run(scenario, robot, args.method, None)
                plain.append(wall)
                plain_cpu.append(cpu)
                wall, cpu, sim = _timed_run(scenario, robot, args.method, rrd)
                logged.append(wall)
                logged_cpu.append(cpu)
            p, q = statistics.median(plain), statistics.median(logged)
            cpu_ratio = statistics.median(logged_cpu) / statistics.median(plain_cpu)
            print(f"{scenario.name:<14} {robot:<7} {sim:>6.1f} {p:>8.2f} {q:>9.2f} {sim / p:>9.1f} "
                  f"{sim / q:>10.1f} {q / p:>8.2f} {cpu_ratio:>6.2f} {rrd.stat().st_size / 1e6:>7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
