"""Building the planning map's distance field: the k-d tree of ``maapf_mj.gridmap`` against the
former brute-force loop (every cylinder against every node), measured in the same run.

The full brute-force build of a 500² map with 50,000 cylinders took 279 s, so the baseline
runs on the first ``--baseline-cylinders`` cylinders and is scaled linearly (its cost is
exactly nodes × cylinders). Goals (issue 14): 500² × 50,000 under 5 s; 10⁶ cylinders on a
21 × 21 map in seconds. Median of ``--repeat`` runs; quote ``uptime`` with the numbers.

    python benchmarks/bench_gridmap.py [--repeat 3] [--baseline-cylinders 1000]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from maapf_mj.gridmap import DMIN_FLOOR, Cylinder, GridMap, clearance
from maapf_mj.terrain import flat_terrain


def brute_force(points: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    out = np.full(points.shape[:-1], np.inf)
    for cx, cy, r in cylinders:
        np.minimum(out, np.hypot(points[..., 0] - cx, points[..., 1] - cy) - r, out=out)
    return np.maximum(out, DMIN_FLOOR)


def timed(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline-cylinders", type=int, default=1000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"load average {os.getloadavg()[0]:.2f}; median of {args.repeat}")
    for side, count, extent in ((500, 50_000, 499.0), (21, 1_000_000, 20.0)):
        cyl = np.column_stack([rng.uniform(0, extent, (count, 2)), np.full(count, 0.35)])
        cylinders = [Cylinder(*c) for c in cyl]
        yy, xx = np.mgrid[0:side, 0:side].astype(float)
        nodes = np.stack([xx, yy], axis=-1)
        build = timed(lambda: GridMap.from_cylinders(flat_terrain(side, side), cylinders, 0.22),
                      args.repeat)
        field = timed(lambda: clearance(nodes, cyl), args.repeat)
        sub = cyl[:args.baseline_cylinders]
        base = timed(lambda: brute_force(nodes, sub), args.repeat) * count / len(sub)
        assert np.array_equal(clearance(nodes, sub), brute_force(nodes, sub))
        print(f"{side}² map, {count:,} cylinders: GridMap build {build:.2f} s (distance field "
              f"{field:.2f} s); brute force ≈ {base:.1f} s (scaled from {len(sub):,} "
              f"cylinders): {base / field:.0f}× faster")


if __name__ == "__main__":
    main()
