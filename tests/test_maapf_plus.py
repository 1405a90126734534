"""``maapf+`` against the paper's MAAPF on a few seeded benchmark scenes (not timed): at least
as many successes, on development seeds (200–204; the evaluation seeds 1000–1049 are never used
in tests, docs/benchmark.md)."""

from __future__ import annotations

from maapf_mj.bench.suites import make_scenario
from maapf_mj.loop import run_episode
from maapf_mj.methods import (ABLATION, IMPROVEMENTS, MAAPF_PLUS, MAAPF_PLUS_SETTINGS, METHODS,
                              method_spec)

SEEDS = range(200, 205)


def _successes(method: str) -> int:
    wins = 0
    for seed in SEEDS:
        scenario = make_scenario("random", "medium", seed).scenario
        s = run_episode(scenario, plant="point", method=method, seed=seed)
        wins += s.outcome == "reached" and s.collisions == 0
    return wins


def test_maapf_plus_is_at_least_as_good_as_maapf_on_five_seeds():
    plus, paper = _successes("maapf+"), _successes("maapf")
    assert plus >= paper
    assert plus >= 4  # measured in development: 5 of 5, maapf 2 of 5


def test_maapf_plus_is_maapf_with_the_improvements():
    plus, paper = METHODS["maapf+"], METHODS["maapf"]
    assert (plus.global_planner, plus.local, plus.uses_prediction) == (
        paper.global_planner, paper.local, paper.uses_prediction)
    assert not paper.local_overrides
    assert dict(plus.local_overrides) == {k: v for n in MAAPF_PLUS for k, v in IMPROVEMENTS[n].items()}
    assert dict(MAAPF_PLUS_SETTINGS) == dict(plus.local_overrides)
    # every improvement, in the order added (docs/local.md): the fifth sitting's two last
    assert set(IMPROVEMENTS) == set(MAAPF_PLUS) and MAAPF_PLUS[-2:] == ("shorter", "fastpush")
    assert plus.local_overrides["give_way"] and plus.local_overrides["give_way_forecast"] == "latest-velocity"
    assert plus.local_overrides["give_way_brake"]
    assert plus.local_overrides["commit_shorter"] == 0.5
    assert (plus.local_overrides["mover_exponent"], plus.local_overrides["mover_exponent_movers"],
            plus.local_overrides["mover_exponent_holonomic"]) == (2.0, "faster", False)


def test_the_ablation_names_resolve_to_their_changes():
    assert ABLATION[0] == "maapf" and ABLATION[-1] == "maapf+"
    assert dict(method_spec("maapf+stall").local_overrides) == {"stall": "astar"}
    both = method_spec("maapf+rejoin+footprints")
    assert dict(both.local_overrides) == {"rejoin": "distance", "footprints": "space-time"}
    assert method_spec("maapf+" + "+".join(MAAPF_PLUS)) is METHODS["maapf+"]
    without = method_spec("maapf+" + "+".join(n for n in MAAPF_PLUS if n not in ("giveway", "brake")))
    assert dict(without.local_overrides) == {k: v for k, v in MAAPF_PLUS_SETTINGS.items()
                                             if not k.startswith("give_way")}
    # the ablation: the paper's, each of the four fixes alone, the four together, maapf+
    assert ABLATION == ("maapf", "maapf+exponent", "maapf+stall", "maapf+rejoin",
                        "maapf+footprints", "maapf+exponent+stall+rejoin+footprints", "maapf+")
