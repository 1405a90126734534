"""Benchmark: traditional and improved A* (numba kernels) against a compiled C++ A*.

Run by hand (not a test): ``python3 benchmarks/bench_astar.py [--data DIR] [--repeats N]``.

Cases: random 20 %-blocked grids of 100², 500² and 1000² nodes (corner to corner), the
MovingAI maze512-32-9 map (its longest query; needs the data), and the paper's 21×21 scenario.
Traditional A* runs on the flat grid and is compared with ``astar_baseline.cpp`` (the same
algorithm: 8-connected, no corner cutting, octile heuristic, same tie-breaking), compiled here
with ``g++ -O2``; improved A* runs on the same occupancy over 3 m hills (as in docs/spec.md §2's
figures). Times are medians of ``--repeats`` runs (improved A* on maps past 300,000 nodes:
``max(3, repeats // 3)``) of our search alone (kernels loaded), each alternating with one run of
the baseline, a process of its own that times one search (its allocation of the state arrays
included); the ratio is ours over the C++'s median. Finally, the cold-process wall time of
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
OCTILE = Path(__file__).with_name("astar_baseline.cpp")
EXACT = Path(__file__).with_name("astar_exact_baseline.cpp")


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


def compile_baselines(workdir: Path) -> dict[str, Path] | None:
    if shutil.which("g++") is None:
        print("g++ not found: no C++ baselines")
        return None
    exes = {}
    for name, source in (("octile", OCTILE), ("exact", EXACT)):
        exes[name] = workdir / source.stem
        subprocess.run(["g++", "-O2", "-o", str(exes[name]), str(source)], check=True)
    return exes


def run_octile(exe: Path, planner: Planner, start, goal, workdir: Path):
    """The C++ octile A* on the planner's occupancy: ``(cost, expanded, seconds, max RSS KiB)``."""
    grid = workdir / "grid.bin"
    planner._blocked.astype(np.uint8).tofile(grid)
    out = subprocess.run([str(exe), str(grid), *map(str, planner._blocked.shape), *map(str, start),
                          *map(str, goal), "1"], check=True, capture_output=True, text=True)
    cost, expanded, seconds = out.stdout.split()
    return float(cost), int(expanded), float(seconds), 0


def write_exact_input(planner: Planner, workdir: Path) -> Path:
    path = workdir / "exact.bin"
    with open(path, "wb") as fh:
        fh.write(planner._heights.tobytes())
        fh.write(planner._blocked.astype(np.uint8).tobytes())
        fh.write(planner._f2.tobytes())
    return path


def run_exact(exe: Path, planner: Planner, start, goal, data: Path):
    """The C++ exact-F A* on the planner's arrays: ``(cost, expanded, seconds, max RSS KiB)``."""
    p = planner.params
    args = [*map(str, planner._heights.shape), *map(str, start), *map(str, goal),
            repr(planner.grid_map.spacing), *map(repr, p.weights), repr(p.sharp_turn_penalty),
            *(str(int(v)) for v in planner._turn_violates), *map(repr, planner._slope),
            str(int(planner.prune)), "1"]
    out = subprocess.run([str(exe), str(data), *args], check=True, capture_output=True, text=True)
    cost, expanded, _, seconds, rss = out.stdout.split()
    return float(cost), int(expanded), float(seconds), int(rss)


def timed(planner: Planner, start, goal):
    t0 = time.perf_counter()
    _, cost, expanded = planner.search(start, goal)
    return cost, expanded, time.perf_counter() - t0


def compare(label: str, kind: str, planner: Planner, start, goal, baseline, repeats: int) -> dict:
    """``repeats`` searches of ours alternating with the C++ baseline's (``baseline()`` →
    cost, expanded, s, RSS); costs checked equal on every run; medians and their ratio."""
    ours, theirs = [], []
    for _ in range(repeats):  # alternate the two, so both get the machine's quiet and busy moments
        cost, expanded, t = timed(planner, start, goal)
        ours.append(t)
        if baseline is not None:
            c_cost, c_exp, c_t, c_rss = baseline()
            if abs(c_cost - cost) > 1e-9 * max(1.0, cost):
                raise SystemExit(f"{label} {kind}: C++ cost {c_cost!r} != ours {cost!r}")
            theirs.append(c_t)
    row = {"case": label, "kind": kind, "ms": 1e3 * np.median(ours), "expanded": expanded}
    line = f"{label:<22} {kind:<11} {row['ms']:9.2f} ms  {expanded:>9d} expanded"
    if baseline is not None:
        row.update(cpp_ms=1e3 * np.median(theirs), cpp_expanded=c_exp)
        row["ratio"] = row["ms"] / row["cpp_ms"]
        line += (f"   C++ {row['cpp_ms']:9.2f} ms ({c_exp:>9d} expanded)   ratio {row['ratio']:4.2f}"
                 f"   (medians of {repeats}; equal cost {cost:.6f})")
    print(line, flush=True)
    return row


def bench_case(label, occ, start, goal, exes, workdir, repeats, hills_seed=1, improved=True):
    rows, cols = occ.shape
    flat = Planner(GridMap.from_occupancy(occ), TRADITIONAL)
    octile = (lambda: run_octile(exes["octile"], flat, start, goal, workdir)) if exes else None
    compare(label, "traditional", flat, start, goal, octile, repeats)
    if not improved:
        return
    hilly = Planner(GridMap.from_occupancy(occ, hills_terrain(rows, cols, amplitude=3.0,
                                                               length_scale=10.0, seed=hills_seed)),
                    IMPROVED)
    data = write_exact_input(hilly, workdir) if exes else None
    exact = (lambda: run_exact(exes["exact"], hilly, start, goal, data)) if exes else None
    reps = max(3, repeats // 3) if rows * cols > 300_000 else repeats
    compare(label, "improved", hilly, start, goal, exact, reps)


def bench_maze(data: Path, exes, workdir: Path, repeats: int) -> None:
    """The longest query of MovingAI's maze512-32-9, both kinds (skipped without the data)."""
    maze = data / "movingai" / "maze512-32-9.map"
    if not maze.exists():
        print(f"{maze} not found: maze512 case skipped")
        return
    from maapf_mj.movingai import load_map, load_scen
    bench_map = load_map(maze)
    longest = max(load_scen(maze.with_name(maze.name + ".scen")), key=lambda q: q.optimal)
    bench_case("maze512-32-9 longest", bench_map.blocked, longest.start, longest.goal, exes,
               workdir, repeats)


MEMORY_PROBE = """
import sys
sys.path.insert(0, {bench!r})
from bench_astar import random_grid, vm_hwm
from maapf_mj.gridmap import GridMap
from maapf_mj.planning import IMPROVED, Planner, warm_up
from maapf_mj.terrain import hills_terrain
n = {n}
warm_up(IMPROVED)
planner = Planner(GridMap.from_occupancy(random_grid(n), hills_terrain(
    n, n, amplitude=3.0, length_scale=10.0, seed=1)), IMPROVED)
before = vm_hwm()
_, cost, _ = planner.search((0, 0), (n - 1, n - 1))
print(cost, before, vm_hwm())
"""


def vm_hwm() -> int:
    """This process's peak resident memory (KiB): ``VmHWM``, reset at exec (``ru_maxrss`` is not)."""
    with open("/proc/self/status") as fh:
        return next(int(line.split()[1]) for line in fh if line.startswith("VmHWM:"))


def bench_memory(n: int, exes, workdir: Path) -> None:
    """Peak RSS of one improved query at n² in a fresh Python process against the C++ process's."""
    probe = MEMORY_PROBE.format(bench=str(Path(__file__).parent), n=n)
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True)
    cost, before, peak = out.stdout.split()
    line = (f"peak memory, improved {n}²: ours {int(peak) / 1024:.0f} MiB whole process "
            f"({int(before) / 1024:.0f} MiB before the search)")
    if exes:
        occ = random_grid(n)
        hilly = Planner(GridMap.from_occupancy(occ, hills_terrain(
            n, n, amplitude=3.0, length_scale=10.0, seed=1)), IMPROVED)
        c_cost, _, _, rss = run_exact(exes["exact"], hilly, (0, 0), (n - 1, n - 1),
                                      write_exact_input(hilly, workdir))
        assert abs(c_cost - float(cost)) <= 1e-9 * c_cost, (c_cost, cost)
        line += f"; C++ exact-F process {rss / 1024:.0f} MiB; ratio {int(peak) / rss:.2f}"
    print(line, flush=True)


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
    """Whole-process wall time of ``maapf plan sim/paper_static.toml`` with the default engine
    (auto: the Python reference on this 441-node map) and with ``--engine numba`` (warm cache),
    alternately, medians of 5; and where numba's share goes."""
    cmd = [sys.executable, "-m", "maapf_mj.cli", "plan", str(REPO / "sim" / "paper_static.toml")]
    subprocess.run([*cmd, "--engine", "numba"], check=True, capture_output=True)  # the cache exists
    walls = {"auto": [], "numba": []}
    planned = {}
    for _ in range(5):
        for engine in walls:
            t0 = time.perf_counter()
            out = subprocess.run([*cmd, "--engine", engine], check=True, capture_output=True,
                                 text=True).stdout
            walls[engine].append(time.perf_counter() - t0)
            planned[engine] = next(line for line in out.splitlines()
                                   if "planning time" in line).split()[2]
    probe = ("import time; t0 = time.perf_counter(); from maapf_mj.planning import warm_up; "
             "t1 = time.perf_counter(); warm_up(); t2 = time.perf_counter(); "
             "print(f'{t1 - t0:.3f} {t2 - t1:.3f}')")
    imp, load = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True,
                               text=True).stdout.split()
    for engine, w in walls.items():
        print(f"`maapf plan sim/paper_static.toml --engine {engine}`: {np.median(w):.2f} s wall "
              f"(median of 5), the plan itself {planned[engine]} ms")
    print(f"  numba's share: import maapf_mj.planning {imp} s, loading the cached kernels {load} s")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("MAAPF_DATA", str(REPO.parent / "shared" / "data")))
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--sizes", default="100,500,1000,1500")
    ap.add_argument("--memory", type=int, default=1000, help="grid size of the memory probe (0: none)")
    ap.add_argument("--no-startup", action="store_true", help="skip the paper map and start-up")
    ap.add_argument("--memory-only", action="store_true",
                    help="only the memory probe of --memory and its C++ baseline")
    args = ap.parse_args()
    sizes = [] if args.memory_only else [int(s) for s in args.sizes.split(",")]
    print(f"load average {os.getloadavg()[0]:.2f} at start", flush=True)
    warm_up()
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        exes = compile_baselines(workdir)
        for n in sizes:
            bench_case(f"random {n}²", random_grid(n), (0, 0), (n - 1, n - 1), exes, workdir,
                       args.repeats)
        if not args.memory_only:
            bench_maze(Path(args.data), exes, workdir, args.repeats)
        if args.memory:
            bench_memory(args.memory, exes, workdir)
    if not (args.no_startup or args.memory_only):
        bench_paper(args.repeats)
        bench_cold_start()
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except DataError as exc:
        sys.exit(f"bench_astar: {exc}")
