"""Time one local A* re-plan (stall handling of ``maapf+``) on 10 m local maps of real scenes.

    python benchmarks/bench_local_astar.py [--data DIR] [--seeds 0 20] [--spacing 0.1]

For random and BARN scenes (medium, development seeds) it takes robot positions every 2 m along
the global path, the local goal on the path ``R_d`` = 5 m ahead, the static cylinders of the
local map plus a synthetic mover's 10 predicted footprints crossing the path ahead, and times
``plan_local_astar`` (grid + search, the improved cost) — goal: < 5 ms. The baseline, measured
in the same run on the same local maps, is one improved-APF local plan (``plan_local_path``),
what the paper's MAAPF computes at every re-plan.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from maapf_mj.bench.suites import make_scenario
from maapf_mj.gridmap import cylinder_array
from maapf_mj.local.apf import plan_local_path
from maapf_mj.local.route import plan_global_path
from maapf_mj.local.local_astar import plan_local_astar
from maapf_mj.local.localmap import build_local_map, local_goal
from maapf_mj.planning import PLANNERS, warm_up
from maapf_mj.planning.presets import with_planner


def _cases(suite: str, seeds: range, data: str | None):
    for seed in seeds:
        sc = make_scenario(suite, "medium", seed, data).scenario
        path = plan_global_path(sc.grid_map, sc.start, sc.goal, sc.planner, "improved")
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        rd = sc.sensor.detection_radius
        sx, sy = sc.terrain.size_xy
        for s in np.arange(0.0, arc[-1] - 1.0, 2.0):
            i = int(np.searchsorted(arc, s))
            robot = path[i]
            g = local_goal(path, i, robot, rd, np.empty((0, 3)))
            mid = path[(i + g) // 2]
            heading = path[g] - robot
            normal = np.array([-heading[1], heading[0]]) / max(np.hypot(*heading), 1e-9)
            chain = mid + np.linspace(-2.0, 2.0, 10)[:, None] * normal
            lm = build_local_map(robot, rd, cylinder_array(sc.obstacles), {"m": (chain, 0.25)})
            yield sc, robot, path[g], lm, ((0.0, 0.0), (sx, sy))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.environ.get("MAAPF_DATA"))
    parser.add_argument("--seeds", type=int, nargs=2, default=(0, 20), metavar=("FIRST", "END"))
    parser.add_argument("--spacing", type=float, default=0.1)
    parser.add_argument("--planner", default="f123", choices=list(PLANNERS),
                        help="the cost preset of the local search (maapf+ uses f123)")
    args = parser.parse_args()
    warm_up()
    print(f"local A* re-plan, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}, "
          f"planner {args.planner}, grid spacing {args.spacing} m, seeds {args.seeds[0]}–{args.seeds[1] - 1}")
    for suite in ("random", "barn"):
        astar_ms, apf_ms, found, n = [], [], 0, 0
        for sc, robot, goal, lm, bounds in _cases(suite, range(*args.seeds), args.data):
            cost = with_planner(args.planner, sc.planner)
            r = sc.robot.radius
            t0 = time.perf_counter()
            lp = plan_local_astar(robot, goal, lm.obstacles, sc.terrain, r, cost,
                                  radius=lm.radius, spacing=args.spacing, bounds=bounds)
            t1 = time.perf_counter()
            plan_local_path(robot, goal, lm.obstacles, sc.local, margin=r, bounds=bounds)
            t2 = time.perf_counter()
            astar_ms.append((t1 - t0) * 1e3)
            apf_ms.append((t2 - t1) * 1e3)
            found += lp is not None
            n += 1
        q = statistics.quantiles(astar_ms, n=10)
        print(f"{suite:6s} {n} local maps: local A* median {statistics.median(astar_ms):.2f} ms, "
              f"p90 {q[-1]:.2f} ms, max {max(astar_ms):.2f} ms (path found {found}/{n}); "
              f"improved-APF plan median {statistics.median(apf_ms):.2f} ms; "
              f"ratio {statistics.median(astar_ms) / statistics.median(apf_ms):.2f}×")


if __name__ == "__main__":
    main()
