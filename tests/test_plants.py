"""Conformance of every plant in the registry (the Gymnasium / mjlab way: one test, parametrised
over :data:`~maapf_mj.plant.PLANTS`): the same short scenarios, the loop's invariants, and
same-seed determinism per plant."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from maapf_mj.loop import _moved_and_gap, run_episode
from maapf_mj.methods import MethodSpec
from maapf_mj.plant import PLANTS, Clock, make_plant
from maapf_mj.scenario import parse_scenario

CROSSING = {
    "name": "crossing", "map": {"rows": 11, "cols": 21}, "start": [1.0, 5.0], "goal": [19.0, 5.0],
    "sim": {"duration": 50.0},
    "movers": [{"name": "walker", "radius": 0.4, "motion": {
        "kind": "linear", "start": [10.0, -0.4], "velocity": [0.0, 0.3]}}],
}
"""A flat corridor whose straight route a mover crosses just when the robot gets there."""


class Recorder:
    def __init__(self):
        self.starts, self.ticks, self.ends = [], [], []

    def on_start(self, start):
        self.starts.append(start)

    def on_tick(self, state):
        self.ticks.append(state)

    def on_end(self, summary):
        self.ends.append(summary)


def _fields(summary) -> dict:
    d = summary.as_dict(include_events=True)
    d.pop("wall_time"), d.pop("real_time_factor")
    return d


@pytest.fixture(scope="module", params=list(PLANTS))
def plant(request):
    return request.param


@pytest.fixture(scope="module")
def crossing():
    return parse_scenario(CROSSING)


@pytest.fixture(scope="module")
def blind(plant, crossing):
    rec = Recorder()
    return run_episode(crossing, plant=plant, method="astar", seed=0, observer=rec), rec


def test_the_plant_is_built_by_the_registry(plant, crossing):
    p = make_plant(plant, crossing, seed=0)
    assert p.name == plant and isinstance(p.clock, Clock)
    c = p.clock
    assert c.scan_every % c.nav_every == 0 and c.n_ticks * c.dt >= crossing.sim.duration - 1e-9
    assert p.scenario.robot.radius >= crossing.robot.radius


def test_blind_astar_hits_the_crossing_mover_once_and_the_event_names_it(blind):
    s, _ = blind
    assert (s.outcome, s.end, s.collided_with) == ("collided", "reached", ("walker",)), s.as_dict()
    hits = [e for e in s.events if e.kind == "collision"]
    assert len(hits) == 1 and hits[0].mover == "walker" and hits[0].t == s.first_collision_t
    assert s.min_clearance < 0 and s.events[-1].kind == "reached"


def test_a_static_obstacle_hit_is_named_on_every_plant(plant):
    # A thin post between two free nodes, on the traditional (length-only) path: the planner's
    # blocked mask is of nodes, so the blind path runs into it. (Before the one loop the MuJoCo
    # robot's collision event named no obstacle here.)
    post = parse_scenario({**CROSSING, "movers": [], "sim": {"duration": 25.0},
                           "map": {**CROSSING["map"], "obstacles": {"cylinders": [[10.5, 5.0, 0.05]]}}})
    blind = MethodSpec(name="traditional-blind", global_planner="traditional", local="none",
                       uses_prediction=False, description="traditional A* alone")
    s = run_episode(post, plant=plant, method=blind, seed=0)
    assert (s.outcome, s.collided_with) == ("collided", ("static0",)), s.as_dict()
    [hit] = [e for e in s.events if e.kind == "collision"]
    assert hit.mover == "static0" and hit.message.startswith("collision with static0 at (10.")


def test_the_loop_invariants_hold_on_every_plant(blind, plant, crossing):
    s, rec = blind
    [start] = rec.starts
    assert rec.ends == [s] and start.plant == plant == s.robot
    assert start.scenario.robot.radius == (s.robot_radius or crossing.robot.radius)
    np.testing.assert_array_equal(start.global_path[[0, -1]], [crossing.start, crossing.goal])
    dt = make_plant(plant, crossing, seed=0).clock.dt
    assert [t.step for t in rec.ticks] == list(range(len(rec.ticks)))
    assert [t.t for t in rec.ticks] == [k * dt for k in range(len(rec.ticks))]
    assert rec.ticks[-1].t == pytest.approx(s.time)
    assert [e for t in rec.ticks for e in t.events] == list(s.events)
    assert min(t.clearance for t in rec.ticks) == s.min_clearance
    final = rec.ticks[-1].robot_xyz[:2]
    np.testing.assert_array_equal(final, s.final_xy)
    assert s.path_length >= math.dist(crossing.start, final) - 1e-9
    assert math.dist(final, crossing.goal) <= crossing.local.goal_tolerance
    # every new prediction was scored once, against the mover's true future at its times
    scored = [sp for t in rec.ticks for sp in t.scored]
    for name, err in s.predictor_errors.items():
        mine = [sp for sp in scored if sp.predictor == name]
        assert err.n == len(mine) > 0
        assert err.ade == pytest.approx(np.mean([sp.ade for sp in mine]), rel=1e-12)
    sp = scored[0]
    np.testing.assert_array_equal(sp.truth, crossing.movers[0].position(sp.times))


def test_maapf_avoids_the_mover_the_blind_method_hits(plant, crossing):
    s = run_episode(crossing, plant=plant, method="maapf", seed=0)
    assert (s.outcome, s.collisions) == ("reached", 0), s.as_dict()
    assert s.min_clearance > 0 and s.local_plans > 0


def test_same_seed_same_summary_other_seed_other_noise(plant, crossing):
    short = crossing.with_overrides(sim=dataclasses.replace(crossing.sim, duration=20.0))
    a, b, c = (run_episode(short, plant=plant, method="maapf", predictor="pf", seed=k)
               for k in (3, 3, 4))
    assert _fields(a) == _fields(b)
    assert a.predictor_errors["pf"].ade != c.predictor_errors["pf"].ade


def test_the_loops_geometry_kernel_is_its_numpy_formula_bit_for_bit():
    # The distance travelled over a tick and the clearance to the nearest cylinder or mover:
    # np.hypot of the differences (as apf.distance), the smallest surface distance.
    rng = np.random.default_rng(31)
    for _ in range(2000):
        k, m = (int(n) for n in rng.integers(0, 6, 2))
        statics, movers = rng.uniform(-10.0, 10.0, (k, 3)), rng.uniform(-10.0, 10.0, (m, 3))
        statics[:, 2], movers[:, 2] = np.abs(statics[:, 2]) / 5, np.abs(movers[:, 2]) / 5
        xy, prev = rng.uniform(-10.0, 10.0, 2), rng.uniform(-10.0, 10.0, 2)
        if rng.random() < 0.2:
            prev = xy + rng.normal(0.0, 1e-3, 2)  # a short step, as at 50 Hz
        moved, gap = _moved_and_gap(np.ascontiguousarray(statics[:, :2]), statics[:, 2].copy(),
                                    np.ascontiguousarray(movers[:, :2]), movers[:, 2].copy(),
                                    *xy.tolist(), *prev.tolist())
        cyl = np.vstack([statics, movers])
        want = np.min(np.hypot(*(cyl[:, :2] - xy).T) - cyl[:, 2]) if len(cyl) else np.inf
        assert np.float64(moved).tobytes() == np.float64(np.hypot(*(xy - prev))).tobytes()
        assert np.float64(gap).tobytes() == np.float64(want).tobytes()
