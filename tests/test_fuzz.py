"""The fuzz harness (``maapf_mj.bench.fuzz``), small and seeded: 10 mutated ``random`` scenes ×
both plants, 8 s each, methods in turn. No crash, no MuJoCo warning, the loop's clearance equal to
a brute-force recomputation, collisions in agreement with the geometry. The long run is
``benchmarks/fuzz_closed_loop.py`` (figures in docs/benchmark.md)."""

from __future__ import annotations

from maapf_mj.bench.fuzz import MUTATIONS, make_case, run_case
from maapf_mj.methods import METHODS

SEEDS = range(10)


def test_fuzzed_episodes_hold_the_invariants_on_both_plants():
    methods = list(METHODS)
    findings, mutations = [], set()
    for seed in SEEDS:
        case = make_case(seed, duration=8.0)
        assert case is not None, seed
        mutations.update(case.mutations)
        for plant in ("point", "mujoco"):
            findings.append(run_case(case, plant=plant, method=methods[seed % len(methods)]))
    assert len(findings) == 20
    bad = [f for f in findings if not f.ok]
    assert not bad, bad
    assert mutations == set(MUTATIONS)  # every mutation was exercised
    assert any(f.outcome == "collided" for f in findings)  # the collision oracle was exercised
    assert sum(f.refused is not None for f in findings) <= 2  # scenes stay runnable
