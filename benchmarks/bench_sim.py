"""Cost of a full MuJoCo episode against bare physics stepping of the same scene.

Runs the scenario's episode (no logging, no observer) and then steps the same compiled scene
with ``mj_step`` alone — robot standing on its wheels, same physics step, same simulated time,
same chunks of physics steps per control tick — and the point-robot episode of the same
scenario. Prints the wall times, their real-time factors and the ratios (goals: episode ≤ 1.5×
bare stepping; the point plant ≥ 5× faster per simulated second than MuJoCo's). Medians of
``--repeat`` runs of each, interleaved, because the machine is shared and noisy.

A fourth run per repeat times the MuJoCo plant's physics steps inside the episode
(``MujocoPlant.step`` wrapped for that run only): the episode against its own physics and the
wall time of everything else (the loop, the navigator, the tracker, the sensor). That split is
taken within one run, so it moves less with the machine's load than the ratio to bare stepping,
which is taken across two.

    python benchmarks/bench_sim.py [SCENARIO] [--method maapf+] [--repeat 3] [--timestep S]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time
from pathlib import Path

from maapf_mj.loop import run_episode
from maapf_mj.mujoco_sim import World
from maapf_mj.mujoco_sim.plant import MujocoPlant, substeps
from maapf_mj.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]


def bare_stepping(scenario, n_ticks: int, per_control: int) -> float:
    """Wall seconds of ``n_ticks × per_control`` physics steps of the scenario's scene."""
    world = World(scenario)
    world.reset(0.0)
    t0 = time.perf_counter()
    for _ in range(n_ticks):
        world.step(per_control)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", type=Path, default=REPO / "sim" / "paper_table4.toml")
    ap.add_argument("--method", default="maapf+", help="the navigation method (default: maapf run's)")
    ap.add_argument("--predictor", default=None)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--timestep", type=float, default=None,
                    help="override [sim] timestep (s), e.g. 0.004")
    args = ap.parse_args()
    scenario = load_scenario(args.scenario)
    if args.timestep is not None:
        scenario = scenario.with_overrides(
            sim=dataclasses.replace(scenario.sim, timestep=args.timestep))
    per_control, _ = substeps(scenario)
    run_episode(scenario, plant="mujoco", method=args.method, predictor=args.predictor)  # warm caches

    episode, bare, point, split, summary, point_summary = [], [], [], [], None, None
    for _ in range(args.repeat):  # interleaved: MuJoCo episode, bare stepping, point, split
        summary = run_episode(scenario, plant="mujoco", method=args.method, predictor=args.predictor)
        episode.append(summary.wall_time)
        n_ticks = round(summary.time / (per_control * scenario.sim.timestep))
        bare.append(bare_stepping(scenario, n_ticks, per_control))
        point_summary = run_episode(scenario, plant="point", method=args.method,
                                    predictor=args.predictor)
        point.append(point_summary.wall_time)
        split.append(physics_split(scenario, args.method, args.predictor))
    sim_time = summary.time
    e, b, p = (statistics.median(v) for v in (episode, bare, point))
    print(f"scenario {scenario.name}, method {args.method}: {summary.outcome} after "
          f"{sim_time:.2f} s simulated ({round(sim_time / scenario.sim.timestep)} physics steps "
          f"of {scenario.sim.timestep:g} s, control {scenario.sim.control_rate:g} Hz, sensor "
          f"{scenario.sensor.rate:g} Hz); medians of {args.repeat}, load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"bare stepping   {b:7.3f} s wall  {sim_time / b:7.1f}× real time")
    print(f"full episode    {e:7.3f} s wall  {sim_time / e:7.1f}× real time")
    print(f"episode / bare  {e / b:7.2f}  (goal ≤ 1.5)")
    pt = point_summary.time
    print(f"point episode   {p:7.3f} s wall  {pt / p:7.1f}× real time ({point_summary.outcome} "
          f"after {pt:.2f} s simulated)")
    print(f"point vs MuJoCo per simulated second: {(e / sim_time) / (p / pt):.2f}× faster (goal ≥ 5)")
    within = statistics.median(w / s for w, s in split)
    rest = statistics.median(w - s for w, s in split)
    print(f"episode / its own physics {within:.2f}, everything but physics {rest:.3f} s wall "
          f"(separate runs with MujocoPlant.step timed)")
    nav = _PlannerTime()
    run_episode(scenario, plant="mujoco", method=args.method, predictor=args.predictor, observer=nav)
    print(f"navigator (planning, prediction, local field), from a separate observed run: "
          f"{nav.total:.3f} s")


def physics_split(scenario, method: str, predictor: str | None) -> tuple[float, float]:
    """(episode wall s, of it inside the MuJoCo plant's physics steps s) of one MuJoCo episode."""
    spent = [0.0]
    step = MujocoPlant.step

    def timed(plant) -> None:
        t0 = time.perf_counter()
        step(plant)
        spent[0] += time.perf_counter() - t0

    MujocoPlant.step = timed
    try:
        summary = run_episode(scenario, plant="mujoco", method=method, predictor=predictor)
    finally:
        MujocoPlant.step = step
    return summary.wall_time, spent[0]


class _PlannerTime:
    """An observer that only adds up ``TickState.planner_time``."""

    total = 0.0

    def on_start(self, start) -> None:
        pass

    def on_tick(self, state) -> None:
        self.total += state.planner_time

    def on_end(self, summary) -> None:
        pass


if __name__ == "__main__":
    main()
