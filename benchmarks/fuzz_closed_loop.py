"""The long fuzz run: ``--n`` mutated ``random`` scenes (``maapf_mj.bench.fuzz``) × both plants,
methods in turn, each checked for crashes, MuJoCo warnings, clearance against a brute-force
recomputation and collision/geometry agreement. Prints the counts, every failing case (seed,
plant, method, mutations, what failed) and the wall time with the load average.

Seeds are ``--seed … --seed + n - 1``, fixed before looking at the results (default 1000…, so
they do not overlap the test's 0–9).

    python benchmarks/fuzz_closed_loop.py [--n 150] [--seed 1000] [--duration 30]
"""

from __future__ import annotations

import argparse
import collections
import os
import time

from maapf_mj.bench.fuzz import make_case, run_case
from maapf_mj.methods import METHODS


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=150, help="scenes (each runs on both plants)")
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=30.0, help="s of simulated time per episode")
    args = ap.parse_args()
    methods = list(METHODS)
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    findings, infeasible = [], 0
    for seed in range(args.seed, args.seed + args.n):
        case = make_case(seed, duration=args.duration)
        if case is None:
            infeasible += 1
            continue
        for plant in ("point", "mujoco"):
            findings.append(run_case(case, plant=plant, method=methods[seed % len(methods)]))
    wall = time.perf_counter() - t0
    outcomes = collections.Counter((f.plant, f.outcome) for f in findings)
    mutations = collections.Counter(m for f in findings for m in f.mutations)
    print(f"{len(findings)} episodes ({args.n} scenes × 2 plants, {infeasible} scenes infeasible; "
          f"seeds {args.seed}–{args.seed + args.n - 1}, {args.duration:g} s each) in {wall:.0f} s; "
          f"load average {load0:.1f} at start, {os.getloadavg()[0]:.1f} at end")
    print(f"  crashes                      {sum(f.crash is not None for f in findings)}")
    print(f"  MuJoCo warnings              {sum(bool(f.warnings) for f in findings)}")
    print(f"  clearance mismatches > 1e-9  {sum(f.clearance_mismatch > 1e-9 for f in findings)} "
          f"(largest {max((f.clearance_mismatch for f in findings), default=0):.1e} m)")
    print(f"  collision/geometry disagreements {sum(bool(f.disagreements) for f in findings)}")
    print(f"  typed refusals               {sum(f.refused is not None for f in findings)}")
    for plant in ("point", "mujoco"):
        free = [f.min_clearance for f in findings if f.plant == plant and not f.collisions
                and f.refused is None and f.crash is None]
        hit = [f.min_clearance for f in findings if f.plant == plant and f.collisions]
        print(f"  {plant:<6} lowest clearance without a collision {min(free, default=float('nan')):+.3f} m "
              f"({len(free)} episodes); highest with one {max(hit, default=float('nan')):+.3f} m "
              f"({len(hit)} episodes)")
    print("  outcomes     " + ", ".join(f"{p} {o} {k}" for (p, o), k in sorted(outcomes.items())))
    print("  mutations    " + ", ".join(f"{m} {k}" for m, k in sorted(mutations.items())))
    for f in findings:
        if not f.ok or f.refused:
            print(f"  seed {f.seed} {f.plant} {f.method} {'+'.join(f.mutations)}: "
                  f"{f.crash or f.refused or f.warnings or f.disagreements or f.clearance_mismatch}")


if __name__ == "__main__":
    main()
