"""Paired sign tests and failure classes of sweep records."""

from __future__ import annotations

import numpy as np
import pytest

from maapf_mj.bench.compare import failure_class, failures, paired, sign_test


def test_sign_test_agrees_with_statsmodels():
    from statsmodels.stats.descriptivestats import sign_test as sm_sign_test

    rng = np.random.default_rng(3)
    for _ in range(20):
        a, b = rng.random(50) < 0.8, rng.random(50) < 0.5
        t = sign_test(list(a), list(b))
        assert (t.only_a, t.only_b) == (int(np.sum(a & ~b)), int(np.sum(b & ~a)))
        diff = a.astype(int) - b.astype(int)
        _, p = sm_sign_test(diff[diff != 0], 0)
        assert t.p == pytest.approx(p, rel=1e-9)


def test_sign_test_without_discordant_pairs_is_p_1():
    assert sign_test([True, False], [True, False]).p == 1.0
    with pytest.raises(ValueError, match="differ in length"):
        sign_test([True], [])


def _rec(**kw):
    base = {"suite": "barn", "method": "maapf+", "predictor": "ar", "seed": 1, "robot": "point",
            "outcome": "reached", "success": True, "collision_faults": [], "collided_with": []}
    return {**base, **kw}


MOVING = {"robot_moving": True, "closer": "robot"}
AT_REST = {"robot_moving": False, "closer": "obstacle"}


@pytest.mark.parametrize(("record", "expected"), [
    (_rec(), None),
    (_rec(outcome="rejected", success=False), None),
    (_rec(outcome="collided", success=False, collision_faults=[MOVING], collided_with=["ped1"]),
     "hit while moving"),
    (_rec(outcome="collided", success=False, collision_faults=[AT_REST, MOVING],
          collided_with=["ped1", "ped2"]), "hit at rest"),
    (_rec(robot="mujoco", outcome="collided", success=False, collision_faults=[MOVING],
          collided_with=["static4"]), "tracking contact"),
    (_rec(outcome="collided", success=False, collision_faults=[MOVING], collided_with=["static4"]),
     "hit while moving"),
    (_rec(outcome="flipped", success=False), "flipped"),
    (_rec(outcome="stuck", success=False, last_events=["t = 3.0 s: stuck: local plan #2: "
                                                       "oscillation; holding at its end"]),
     "stuck on footprints"),
    (_rec(outcome="stuck", success=False, failure="t = 9.0 s: no progress"), "stuck in static clutter"),
])
def test_failure_classes(record, expected):
    assert failure_class(record) == expected


def test_paired_uses_the_seeds_both_ran():
    recs = [_rec(seed=k, success=True) for k in range(4)]
    recs += [_rec(method="astar", predictor="-", seed=k, success=k == 0,
                  outcome="reached" if k == 0 else "collided") for k in range(3)]
    t = paired(recs, "maapf+")["barn"]["astar"]
    assert (t.n, t.only_a, t.only_b) == (3, 2, 0)
    assert sum(failures(recs)[("barn", "astar")].values()) == 2 and not failures(recs)[("barn", "maapf+ (ar)")]
