"""A/B of two versions of the A* kernels in one process: time and the state arrays' mapped pages.

Run by hand (not a test), from the repository whose kernels are "new":
``python3 benchmarks/ab_astar.py OLD_KERNELS.py [--planner improved|traditional]
[--sizes 100,500,1000,1500] [--repeats 5] [--data DIR]``, where ``OLD_KERNELS.py`` is a copy of another version's
``maapf_mj/planning/kernels.py`` under a name of its own (numba caches by file, so a copy
elsewhere keeps the two caches apart), e.g. ``git show main:maapf_mj/planning/kernels.py >
/tmp/kernels_old.py``.

Cases: improved A* corner to corner on the random 20 %-blocked grids over 3 m hills of
``bench_astar.py``, and on maze512-32-9's longest query over the same hills (with the data);
with ``--planner traditional``, traditional A* on the same grids and query, flat (as
``bench_astar.py`` times it against the octile C++).
Both versions search the same Planner's arrays alternately; every run asserts the same path,
cost and expansions. Printed: medians of the search times and their ratio (new / old), and how
many MiB of the g and info arrays each version's search wrote to (4 KiB pages holding a nonzero
entry: the pages it mapped, since they start as zero pages).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from pathlib import Path

import numpy as np

import maapf_mj.planning as planning
from bench_astar import REPO, random_grid
from maapf_mj.gridmap import GridMap
from maapf_mj.planning import IMPROVED, TRADITIONAL, Planner, astar, kernels, warm_up
from maapf_mj.terrain import hills_terrain

PAGE = 4096


def load_kernels(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module  # numba's cache finds the module again by this name
    spec.loader.exec_module(module)
    return module


def use(kernels) -> None:
    """Make :class:`Planner` call ``kernels`` (it imports ``maapf_mj.planning.kernels`` per search)."""
    planning.kernels = kernels
    sys.modules["maapf_mj.planning.kernels"] = kernels


def mapped_mib(arrays) -> float:
    """MiB of 4 KiB pages of ``arrays`` that hold a nonzero byte."""
    total = 0
    for a in arrays:
        raw = a.view(np.uint8)
        pages = raw[:len(raw) // PAGE * PAGE].reshape(-1, PAGE).any(axis=1).sum()
        total += int(pages) + int(raw[len(raw) // PAGE * PAGE:].any())
    return total * PAGE / 2**20


def searched(planner: Planner, start, goal):
    """One search: ``(path, cost, expanded, seconds, the state arrays it was given)``."""
    arrays = []
    zeros = astar._zeros

    def keep(n, dtype):
        arrays.append(zeros(n, dtype))
        return arrays[-1]

    astar._zeros = keep
    try:
        t0 = time.perf_counter()
        nodes, cost, expanded = planner.search(start, goal)
        seconds = time.perf_counter() - t0
    finally:
        astar._zeros = zeros
    return nodes.tolist(), cost, expanded, seconds, arrays


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path, help="the other version's kernels.py, copied under its own name")
    ap.add_argument("--planner", choices=("improved", "traditional"), default="improved")
    ap.add_argument("--sizes", default="100,500,1000,1500")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--data", default=os.environ.get("MAAPF_DATA", str(REPO.parent / "shared" / "data")))
    args = ap.parse_args()
    params = IMPROVED if args.planner == "improved" else TRADITIONAL
    versions = {"old": load_kernels(args.old), "new": kernels}
    for version in versions.values():
        use(version)
        warm_up(params)

    def terrain(rows, cols):
        if args.planner == "traditional":
            return None
        return hills_terrain(rows, cols, amplitude=3.0, length_scale=10.0, seed=1)

    cases = []
    for n in (int(s) for s in args.sizes.split(",")):
        cases.append((f"{args.planner} {n}²", GridMap.from_occupancy(random_grid(n), terrain(n, n)),
                      (0, 0), (n - 1, n - 1)))
    maze = Path(args.data) / "movingai" / "maze512-32-9.map"
    if maze.exists():
        from maapf_mj.movingai import load_map, load_scen
        blocked = load_map(maze).blocked
        longest = max(load_scen(maze.with_name(maze.name + ".scen")), key=lambda q: q.optimal)
        cases.append((f"{args.planner} maze512",
                      GridMap.from_occupancy(blocked, terrain(*blocked.shape)), longest.start,
                      longest.goal))
    print(f"load average {os.getloadavg()[0]:.2f} at start", flush=True)
    for label, grid_map, start, goal in cases:
        planner = Planner(grid_map, params)
        times = {name: [] for name in versions}
        first = {}
        for _ in range(args.repeats):  # alternate, so both get the quiet and the busy moments
            for name, version in versions.items():
                use(version)
                *result, seconds, arrays = searched(planner, start, goal)
                times[name].append(seconds)
                first.setdefault(name, (result, mapped_mib(arrays)))
                if result != first["old"][0]:
                    raise SystemExit(f"{label}: {name}'s path, cost or expansions differ")
        old, new = np.median(times["old"]), np.median(times["new"])
        print(f"{label:<21} old {1e3 * old:8.1f} ms {first['old'][1]:6.1f} MiB   new {1e3 * new:8.1f} ms "
              f"{first['new'][1]:6.1f} MiB   new/old {new / old:.3f} (medians of {args.repeats}; "
              f"{first['new'][0][2]} expanded in both)", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
