"""Paired comparisons and failure classes of a sweep's records (docs/benchmark.md).

    python -m maapf_mj.bench.compare OUT/episodes.jsonl [--against maapf+] [--robot point]

prints, per suite, the exact sign test of ``--against`` against every other configuration on
the seeds both ran (the scenes where exactly one of the two succeeds; ``scipy.stats.binomtest``,
two-sided), and every configuration's failures by class (:func:`failure_class`).
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

FAILURE_CLASSES: tuple[str, ...] = (
    "stuck in static clutter", "stuck on footprints", "hit while moving", "hit at rest",
    "tracking contact", "flipped", "timeout", "error")


def failure_class(record: dict[str, Any]) -> str | None:
    """The class of a failed episode (``None`` for a success or a rejected scene):

    - a collision: ``tracking contact`` when the MuJoCo robot touched a static cylinder (the
      planners keep every path clear of them; the tracker's error did it), else ``hit while
      moving`` / ``hit at rest`` by the robot's state at the first contact's onset;
    - ``flipped``, ``timeout``, ``error`` as the outcome says;
    - stuck: ``stuck on footprints`` when the navigator's last events hold a local plan among
      predicted footprints (``holding at its end``) or plan around tracked movers, else
      ``stuck in static clutter``.
    """
    if record.get("success") or record["outcome"] == "rejected":
        return None
    faults = record.get("collision_faults") or []
    if faults:
        first, name = faults[0], (record.get("collided_with") or [""])[0]
        if record.get("robot") == "mujoco" and name.startswith("static"):
            return "tracking contact"
        return "hit while moving" if first["robot_moving"] else "hit at rest"
    if record["outcome"] in ("flipped", "timeout", "error"):
        return record["outcome"]
    tail = " ".join(record.get("last_events") or []) + " " + (record.get("failure") or "")
    if "holding at its end" in tail:
        return "stuck on footprints"
    return "stuck in static clutter"


@dataclass(frozen=True)
class SignTest:
    """Paired successes on the same seeds: ``n`` seeds, ``only_a`` / ``only_b`` where just one
    succeeded, ``p`` the two-sided exact sign test on those."""

    n: int
    only_a: int
    only_b: int
    p: float


def sign_test(a: Sequence[bool], b: Sequence[bool]) -> SignTest:
    """The exact two-sided sign test of paired successes ``a`` against ``b``."""
    from scipy.stats import binomtest

    if len(a) != len(b):
        raise ValueError(f"paired samples differ in length: {len(a)} and {len(b)}")
    only_a = sum(x and not y for x, y in zip(a, b))
    only_b = sum(y and not x for x, y in zip(a, b))
    k = only_a + only_b
    p = binomtest(only_a, k, 0.5).pvalue if k else 1.0
    return SignTest(len(a), only_a, only_b, float(p))


def _config(r: dict[str, Any]) -> str:
    return r["method"] if r["predictor"] == "-" else f"{r['method']} ({r['predictor']})"


def paired(records: Iterable[dict[str, Any]], against: str) -> dict[str, dict[str, SignTest]]:
    """Suite → configuration → :class:`SignTest` of ``against`` (a method name) vs it."""
    by: dict[tuple[str, str], dict[int, bool]] = {}
    for r in records:
        if r["outcome"] != "rejected":
            by.setdefault((r["suite"], _config(r)), {})[r["seed"]] = bool(r.get("success"))
    out: dict[str, dict[str, SignTest]] = {}
    for (suite, cfg), ref in by.items():
        if cfg.split(" (")[0] != against:
            continue
        for (s, other), res in by.items():
            if s == suite and other != cfg:
                seeds = sorted(set(ref) & set(res))
                out.setdefault(suite, {})[other] = sign_test([ref[k] for k in seeds],
                                                             [res[k] for k in seeds])
    return out


def failures(records: Iterable[dict[str, Any]]) -> dict[tuple[str, str], Counter]:
    """(suite, configuration) → Counter of failure classes."""
    out: dict[tuple[str, str], Counter] = {}
    for r in records:
        c = failure_class(r)
        counter = out.setdefault((r["suite"], _config(r)), Counter())
        if c is not None:
            counter[c] += 1
    return out


def main(argv: list[str] | None = None) -> None:
    from maapf_mj.bench.log import EpisodeLog

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log")
    parser.add_argument("--against", default="maapf+")
    args = parser.parse_args(argv)
    records = EpisodeLog(args.log).records()
    print(f"| suite | {args.against} vs | seeds | only {args.against} | only the other | p |")
    print("|---|---|---|---|---|---|")
    for suite, tests in paired(records, args.against).items():
        for other, t in tests.items():
            print(f"| {suite} | {other} | {t.n} | {t.only_a} | {t.only_b} | {t.p:.2g} |")
    print()
    print("| suite | method | " + " | ".join(FAILURE_CLASSES) + " |")
    print("|---|---|" + "---|" * len(FAILURE_CLASSES))
    for (suite, cfg), counts in failures(records).items():
        print(f"| {suite} | {cfg} | " + " | ".join(str(counts.get(c, 0)) for c in FAILURE_CLASSES) + " |")


if __name__ == "__main__":
    main()
