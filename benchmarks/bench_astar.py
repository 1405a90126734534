"""Benchmark: traditional and improved A* (numba kernels) against a compiled C++ A*.

Run by hand (not a test): ``python3 benchmarks/bench_astar.py [--data DIR] [--repeats N]``.

Cases: random 20 %-blocked grids of 100², 500² and 1000² nodes (corner to corner), the
MovingAI maze512-32-9 map (its longest query; needs the data), and the paper's 21×21 scenario.
Traditional A* runs on the flat grid and is compared with ``astar_baseline.cpp`` (the same
algorithm: 8-connected, no corner cutting, octile heuristic, same tie-breaking), compiled here
with ``g++ -O2``; improved A* runs on the same occupancy over 3 m hills (as in MAAPF_SPEC §2's
figures). Times are the best of ``--repeats`` runs of the search alone (kernels loaded),
alternating with the baseline's runs on the same machine. Finally, the cold-process wall time of
``maapf plan sim/paper_static.toml`` once the numba cache exists.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from maapf_mj.errors import DataError, NoPathError
from maapf_mj.gridmap import GridMap
from maapf_mj.planning import IMPROVED, TRADITIONAL, Planner, warm_up
from maapf_mj.scenario import load_scenario
from maapf_mj.terrain import hills_terrain

REPO = Path(__file__).resolve().parents[1]
BASELINE = Path(__file__).with_name("astar_baseline.cpp")


def random_grid(n: int, seed: int = 0) -> np.ndarray:
    """A 20 %-blocked n×n grid whose corners are free and connected (first such seed)."""
    while True:
        occ = np.random.default_rng(seed).random((n, n)) < 0.2
        occ[0, 0] = occ[-1, -1] = False
        try:
            Planner(GridMap.from_occupancy(occ), TRADITIONAL).search((0, 0), (n - 1, n - 1))
            return occ
        except NoPathError:
            seed += 1


def best_of(fn, repeats: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def compile_baseline(workdir: Path) -> Path | None:
    if shutil.which("g++") is None:
        print("g++ not found: no C++ baseline")
        return None
    exe = workdir / "astar_baseline"
    subprocess.run(["g++", "-O2", "-o", str(exe), str(BASELINE)], check=True)
    return exe


def run_baseline(exe: Path, occ: np.ndarray, start, goal, repeats: int, workdir: Path):
    grid = workdir / "grid.bin"
    occ.astype(np.uint8).tofile(grid)
    out = subprocess.run([str(exe), str(grid), *map(str, occ.shape), *map(str, start),
                          *map(str, goal), str(repeats)], check=True, capture_output=True, text=True)
    cost, expanded, seconds = out.stdout.split()
    return float(cost), int(expanded), float(seconds)


def bench_case(label, occ, start, goal, exe, workdir, repeats, hills_seed=1):
    rows, cols = occ.shape
    flat = GridMap.from_occupancy(occ)
    hilly = GridMap.from_occupancy(occ, hills_terrain(rows, cols, amplitude=3.0,
                                                      length_scale=10.0, seed=hills_seed))
    planner = Planner(flat, TRADITIONAL)
    t_trad, t_cpp = float("inf"), float("inf")
    for _ in range(repeats):  # alternate the two, so both get the machine's quiet moments
        t, (_, cost, expanded) = best_of(lambda: planner.search(start, goal), 1)
        t_trad = min(t_trad, t)
        if exe is not None:
            c_cost, c_exp, c_t = run_baseline(exe, occ, start, goal, 1, workdir)
            assert abs(c_cost - cost) <= 1e-9 * cost, (c_cost, cost)
            t_cpp = min(t_cpp, c_t)
    line = f"{label:<22} traditional {1e3 * t_trad:9.2f} ms  {expanded:>9d} expanded"
    if exe is not None:
        line += f"   C++ {1e3 * t_cpp:8.2f} ms ({c_exp} expanded)   ratio {t_trad / t_cpp:4.2f}"
    print(line, flush=True)
    reps = max(1, repeats // 3) if rows * cols > 300_000 else repeats
    t_imp, (_, cost, expanded) = best_of(lambda: Planner(hilly, IMPROVED).search(start, goal), reps)
    print(f"{label:<22} improved    {1e3 * t_imp:9.2f} ms  {expanded:>9d} expanded   "
          f"({expanded / (~occ).sum():.2f} states per free node, 3 m hills)", flush=True)


def bench_paper(repeats: int):
    scenario = load_scenario(REPO / "sim" / "paper_static.toml")
    gm = scenario.grid_map
    start, goal = gm.world_to_node(scenario.start), gm.world_to_node(scenario.goal)
    for name, params in (("traditional", TRADITIONAL), ("improved", IMPROVED)):
        planner = Planner(gm, params)
        times = []
        for _ in range(50 * repeats):
            t0 = time.perf_counter()
            planner.search(start, goal)
            times.append(time.perf_counter() - t0)
        print(f"{'paper 21×21':<22} {name:<11} {1e3 * np.median(times):9.3f} ms median "
              f"({1e3 * min(times):.3f} best) over {len(times)} runs", flush=True)


def bench_cold_start():
    cmd = [sys.executable, "-m", "maapf_mj.cli", "plan", str(REPO / "sim" / "paper_static.toml")]
    subprocess.run(cmd, check=True, capture_output=True)  # make sure the numba cache exists
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        walls.append(time.perf_counter() - t0)
    probe = ("import time; t0 = time.perf_counter(); from maapf_mj.planning import warm_up; "
             "t1 = time.perf_counter(); warm_up(); t2 = time.perf_counter(); "
             "print(f'{t1 - t0:.3f} {t2 - t1:.3f}')")
    imp, load = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True,
                               text=True).stdout.split()
    planned = next(line for line in out.splitlines() if "planning time" in line).split()[2]
    print(f"cold `maapf plan sim/paper_static.toml`: {min(walls):.2f} s wall (best of 3); of it: "
          f"import maapf_mj.planning {imp} s, loading the cached kernels {load} s, "
          f"the plan itself {planned} ms")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("MAAPF_DATA", str(REPO.parent / "shared" / "data")))
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--sizes", default="100,500,1000")
    args = ap.parse_args()
    warm_up()
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        exe = compile_baseline(workdir)
        for n in (int(s) for s in args.sizes.split(",")):
            bench_case(f"random {n}²", random_grid(n), (0, 0), (n - 1, n - 1), exe, workdir,
                       args.repeats)
        maze = Path(args.data) / "movingai" / "maze512-32-9.map"
        if maze.exists():
            from maapf_mj.movingai import load_map, load_scen
            bench_map = load_map(maze)
            longest = max(load_scen(maze.with_name(maze.name + ".scen")), key=lambda q: q.optimal)
            bench_case("maze512-32-9 longest", bench_map.blocked, longest.start, longest.goal,
                       exe, workdir, args.repeats)
        else:
            print(f"{maze} not found: maze512 case skipped")
    bench_paper(args.repeats)
    bench_cold_start()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except DataError as exc:
        sys.exit(f"bench_astar: {exc}")
