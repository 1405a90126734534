"""This code's benchmark sweep against an earlier commit's: the same ``maapf bench all`` run by
both trees, alternately, with identical records required.

    python benchmarks/bench_sweep_baseline.py [--against 3b2d6a7] [--n 2] [--rounds 2]
                                              [--workers 2] [--methods M ...] [--data DIR]

Checks ``--against`` out into a temporary git worktree (detached) and runs, with each tree first
on ``PYTHONPATH``::

    maapf bench all --difficulty medium --n N --robot point --workers W --methods M \\
        --data DIR --no-plots --json --out OUT

old and new alternately (``--rounds`` pairs, after one warm-up episode in each tree so that both
load their numba caches instead of compiling). Prints each run's wall time and CPU time (user +
system of the command and of its pool workers, which a shared machine's load inflates far less
than the wall), the ratios of the medians (issue 13's goal: ≥ 3× faster) and whether every
episode record is identical to the old one's, field for field, minus the wall-clock fields.
The default methods are those of 3b2d6a7 (it has no dwa, mppi or maapf+): the issue's figure,
``maapf bench all --difficulty medium --n 50 --robot point --workers 2``, ran exactly these.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from maapf_mj.bench.metrics import TIMING_FIELDS  # noqa: E402

METHODS_3B2D6A7 = ["maapf", "astar", "apf", "apf-conventional", "apf-escape", "astar+apf",
                   "astar+escape", "trad+apf"]


def _run(tree: Path, argv: list[str]) -> tuple[float, float]:
    """(wall s, CPU s of the process and its children) of ``python -m maapf_mj ARGV`` in ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "maapf_mj", *argv], cwd=tree, env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode:
        sys.exit(f"{tree}: maapf {' '.join(argv)} failed:\n{done.stderr[-2000:]}")
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _records(out: Path) -> dict[str, dict]:
    records = {}
    for line in (out / "episodes.jsonl").read_text().splitlines():
        r = json.loads(line)
        records[r["key"]] = {k: v for k, v in r.items() if k not in TIMING_FIELDS}
    return records


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", default="3b2d6a7", help="the commit to compare with")
    ap.add_argument("--n", type=int, default=2, help="seeds per suite")
    ap.add_argument("--rounds", type=int, default=2, help="old/new pairs")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--methods", nargs="+", default=METHODS_3B2D6A7)
    ap.add_argument("--data", default=os.environ.get("MAAPF_DATA", str(REPO.parent / "shared" / "data")))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(old), args.against],
                       check=True, capture_output=True)
        try:
            trees = {"old": old, "new": REPO}
            for tree in trees.values():  # warm-up: build or load each tree's numba cache
                _run(tree, ["run", "sim/paper_table4.toml", "--robot", "point", "--no-rrd"])
            times: dict[str, list[tuple[float, float]]] = {"old": [], "new": []}
            records: dict[str, list[dict]] = {"old": [], "new": []}
            print(f"maapf bench all --difficulty medium --n {args.n} --robot point --workers "
                  f"{args.workers} --methods {' '.join(args.methods)}; {args.against} against this "
                  f"tree, {args.rounds} rounds, {os.cpu_count()} CPUs")
            for k in range(args.rounds):
                for name, tree in trees.items():
                    out = Path(tmp) / f"{name}{k}"
                    load = os.getloadavg()[0]
                    wall, cpu = _run(tree, [
                        "bench", "all", "--difficulty", "medium", "--n", str(args.n), "--robot",
                        "point", "--workers", str(args.workers), "--methods", *args.methods,
                        "--data", args.data, "--no-plots", "--json", "--out", str(out)])
                    times[name].append((wall, cpu))
                    records[name].append(_records(out))
                    print(f"{name} ({args.against if name == 'old' else 'this tree'}): wall "
                          f"{wall:7.1f} s  CPU {cpu:7.1f} s  load average at start {load:.1f}")
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(old)],
                           check=False, capture_output=True)
    med = {name: [statistics.median(v[i] for v in times[name]) for i in (0, 1)] for name in times}
    reference = records["old"][0]
    print(f"episodes per run: {len(reference)}; records compared with {args.against}'s first run "
          f"on the fields it has, minus {', '.join(TIMING_FIELDS)}: {_compare(reference, records)}")
    print(f"medians: old wall {med['old'][0]:.1f} s, CPU {med['old'][1]:.1f} s; new wall "
          f"{med['new'][0]:.1f} s, CPU {med['new'][1]:.1f} s")
    print(f"new vs old: {med['old'][0] / med['new'][0]:.2f}× faster by wall, "
          f"{med['old'][1] / med['new'][1]:.2f}× less CPU (goal ≥ 3×)")


def _compare(reference: dict[str, dict], records: dict[str, list[dict]]) -> str:
    """"identical" or what differs, on the fields of ``reference``'s records (later commits
    add fields, which an earlier commit cannot be compared on; they are named)."""
    differ: dict[str, set[str]] = {}
    added: set[str] = set()
    for runs in records.values():
        for run in runs:
            if sorted(run) != sorted(reference):
                return f"different episodes ({len(run)} against {len(reference)})"
            for key, want in reference.items():
                got = run[key]
                added |= set(got) - set(want)
                bad = {f for f in want if json.dumps(got.get(f), sort_keys=True)
                       != json.dumps(want[f], sort_keys=True)}
                if bad:
                    differ.setdefault(key, set()).update(bad)
    verdict = "identical" if not differ else "DIFFERENT: " + "; ".join(
        f"{key} ({', '.join(sorted(fields))})" for key, fields in sorted(differ.items()))
    return verdict + (f" (fields only the new tree records: {', '.join(sorted(added))})"
                      if added else "")

if __name__ == "__main__":
    main()
