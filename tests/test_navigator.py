"""The MAAPF navigator, driven tick by tick without any plant: events, modes, predictions,
the method registry and the stuck rule."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from maapf_mj.gridmap import Cylinder, GridMap
from maapf_mj.local.apf import ApfParams, LocalPath
from maapf_mj.local.giveway import give_way
from maapf_mj.local.localmap import build_local_map
from maapf_mj.local.navigator import Navigator
from maapf_mj.local.params import NavParams
from maapf_mj.local.controller_cfg import TwistLimits
from maapf_mj.local.rollout import MoverForecast, rollout
from maapf_mj.local.route import advance_along, followable_start
from maapf_mj.local.sampling import latest_velocity_forecast
from maapf_mj.local.tracks import TrackBank
from maapf_mj.methods import METHODS, MethodError, with_local
from maapf_mj.motion import Linear, Waypoints
from maapf_mj.prediction.config import PREDICTOR_NAMES
from maapf_mj.terrain import flat_terrain

DT, SPEED, RADIUS = 0.02, 0.5, 0.2
PATH = np.column_stack([np.arange(11.0), np.full(11, 5.0)])  # (0, 5) → (10, 5)
CROSSER = Linear(start=(5.0, 9.0), velocity=(0.0, -0.35))
"""Crosses the path where a blind robot would be at t ≈ 10.5 s."""


def _drive(nav: Navigator, mover=CROSSER, mover_radius=0.4, duration=30.0, start=(0.0, 5.0)):
    """Run ``nav`` with a point robot; returns events, positions, outputs' modes and min gap."""
    robot = np.array(start, dtype=float)
    events, modes, gaps, outputs = [], [], [], []
    for step in range(int(duration / DT)):
        t = step * DT
        obs = {}
        if mover is not None and step % 5 == 0:
            xy = mover.position(t)
            if np.hypot(*(xy - robot)) <= nav.detection_radius:
                obs["m"] = (xy, mover_radius)
        out = nav.update(t, robot, obs)
        events += out.events
        modes.append(out.mode)
        outputs.append(out)
        if mover is not None:
            gaps.append(np.hypot(*(mover.position(t) - robot)) - mover_radius - RADIUS)
        if np.hypot(*(robot - nav.goal)) < 0.2 or out.stuck:
            break
        robot = advance_along(out.reference_path, robot, SPEED * DT)
    return events, robot, modes, min(gaps) if gaps else np.inf, outputs


def _navigator(method="maapf", static=(), apf=ApfParams(), path=PATH, goal=(10.0, 5.0)):
    gm = GridMap.from_cylinders(flat_terrain(11, 11), static, RADIUS)
    return Navigator(gm, None if METHODS[method].reactive else path, goal, method=method,
                     params=NavParams(local=apf, detection_radius=5.0))


def test_maapf_detects_plans_locally_rejoins_and_avoids_the_crossing_mover():
    events, robot, modes, gap, outputs = _drive(_navigator("maapf"))
    kinds = [e.kind for e in events]
    assert kinds[0] == "detected" and events[0].mover == "m"
    first_plan = kinds.index("local_plan")
    assert first_plan >= 1
    assert events[first_plan].t == pytest.approx(events[0].t + 0.1)  # at the second sighting
    assert "rejoined" in kinds[first_plan:]
    assert kinds.count("detected") == 1
    assert np.hypot(*(robot - [10.0, 5.0])) < 0.2
    assert gap > 0  # never touched the mover
    assert "local" in modes and modes[-1] == "global"
    # while it was tracked, every predictor predicted the mover, the configured one drove
    with_predictions = [o for o in outputs if o.predictions["ar"]]
    assert with_predictions
    for o in with_predictions[-1:]:
        assert set(o.predictions) == set(PREDICTOR_NAMES)
        for name in PREDICTOR_NAMES:
            assert o.predictions[name]["m"].shape == (9, 2)
            assert o.prediction_times[name]["m"].shape == (9,)


def test_local_plan_output_is_consistent():
    _, _, _, _, outputs = _drive(_navigator("maapf"))
    local = [o for o in outputs if o.mode == "local"]
    o = local[0]
    assert o.local_status == "reached"
    np.testing.assert_allclose(o.local_path[-1], o.local_goal)
    # the reference is the local path followed by the rest of the global path
    np.testing.assert_allclose(o.reference_path[:len(o.local_path)], o.local_path)
    np.testing.assert_allclose(o.reference_path[-1], PATH[-1])
    # the first plan already has the mover's prediction: its current and predicted footprints
    assert o.local_obstacles.shape[1] == 3 and len(o.local_obstacles) > 1
    np.testing.assert_allclose(o.local_obstacles[:, 2], 0.4)
    np.testing.assert_allclose(o.forces.total, o.forces.attractive + o.forces.repulsive)


def test_astar_alone_follows_its_path_into_the_mover():
    events, _, modes, gap, outputs = _drive(_navigator("astar"))
    assert [e.kind for e in events][:1] == ["detected"]
    assert "local_plan" not in [e.kind for e in events]
    assert set(modes) == {"global"}
    assert gap < 0  # it drove through the mover
    assert all(o.local_path is None and o.forces is None for o in outputs)


def test_a_mover_out_of_sight_is_forgotten_and_detected_again():
    nav = _navigator("maapf")
    nav.update(0.0, [0.0, 5.0], {"m": ([3.0, 5.0], 0.4)})
    nav.update(0.1, [0.0, 5.0], {"m": ([3.0, 4.97], 0.4)})
    out = nav.update(0.5, [0.0, 5.0], {})
    assert set(out.predictions["cv"]) == {"m"}  # still tracked, predicted from two sightings
    out = nav.update(1.2, [0.0, 5.0], {})  # unseen for longer than track_timeout (1 s)
    assert out.predictions["cv"] == {}
    out = nav.update(1.3, [0.0, 5.0], {"m": ([3.0, 4.6], 0.4)})
    assert [e.kind for e in out.events][0] == "detected"


def test_reactive_apf_in_a_trap_gives_up_after_stuck_time():
    # a cup of cylinders facing the robot, the goal straight behind it
    cup = [Cylinder(6.0, 5.0 + dy, 0.3) for dy in (-1.2, -0.6, 0.0, 0.6, 1.2)]
    cup += [Cylinder(5.4, 3.8, 0.3), Cylinder(5.4, 6.2, 0.3)]
    apf = dataclasses.replace(ApfParams(), stuck_time=10.0)
    nav = _navigator("apf-conventional", static=cup, apf=apf)
    events, robot, modes, _, outputs = _drive(nav, mover=None, duration=60.0)
    assert outputs[-1].stuck
    assert events[-1].kind == "stuck"
    assert events[-1].message == "no progress of 0.5 m towards the goal in 10 s"
    assert robot[0] < 6.0
    assert set(modes) == {"local"}


def test_the_escape_force_gets_out_of_the_same_trap():
    cup = [Cylinder(6.0, 5.0 + dy, 0.3) for dy in (-1.2, -0.6, 0.0, 0.6, 1.2)]
    cup += [Cylinder(5.4, 3.8, 0.3), Cylinder(5.4, 6.2, 0.3)]
    nav = _navigator("apf-escape", static=cup)
    events, robot, _, _, outputs = _drive(nav, mover=None, duration=80.0)
    assert not outputs[-1].stuck
    assert np.hypot(*(robot - [10.0, 5.0])) < 0.2
    assert any(e.kind == "stuck" and e.message.endswith(", escaping") for e in events)


def test_method_registry():
    assert {"maapf", "astar", "apf", "astar+apf", "astar+escape", "trad+apf"} <= set(METHODS)
    m = METHODS["astar+apf"]
    assert (m.global_planner, m.local, m.uses_prediction) == ("improved", "conventional", True)
    m = METHODS["trad+apf"]
    assert (m.global_planner, m.local) == ("traditional", "improved")
    assert METHODS["apf"].reactive and not METHODS["maapf"].reactive
    assert METHODS["astar"].local == "none" and METHODS["astar"].field is None


def test_unknown_method_and_predictor():
    gm = GridMap.from_cylinders(flat_terrain(11, 11), (), RADIUS)
    with pytest.raises(MethodError) as exc:
        Navigator(gm, PATH, (10, 5), method="rrt")
    assert str(exc.value).startswith("unknown method 'rrt' (choose from maapf, maapf+, astar, apf, ")
    with pytest.raises(MethodError) as exc:
        Navigator(gm, PATH, (10, 5), predictor="lstm")
    assert str(exc.value) == "unknown predictor 'lstm' (choose from ar, kf, pf, cv)"
    with pytest.raises(MethodError) as exc:
        Navigator(gm, None, (10, 5), method="maapf")
    assert str(exc.value) == "method 'maapf' needs a global path"


def test_a_global_path_leading_away_from_the_goal_is_progress():
    detour = np.array([[5.0, 9.0], [5.0, 0.0], [9.0, 0.0], [9.0, 10.0], [5.0, 10.0]])
    apf = dataclasses.replace(ApfParams(), stuck_time=10.0)  # the first leg takes 18 s
    nav = _navigator("astar", apf=apf, path=detour, goal=(5.0, 10.0))
    events, robot, _, _, outputs = _drive(nav, mover=None, duration=80.0, start=(5.0, 9.0))
    assert not any(o.stuck for o in outputs)
    assert np.hypot(*(robot - [5.0, 10.0])) < 0.2


def _in_local_mode_past_its_goal(nav: Navigator, goal_index: int = 5) -> None:
    """Put the fusion in the state where a local plan has brought the robot's progress past its
    local goal node (the progress index advances to the nearest node even off the path)."""
    st = nav.strategy
    st.state.mode, st._goal_index = "local", goal_index
    st.state.local = LocalPath(np.array([[4.0, 5.0], [5.0, 8.0], [PATH[goal_index][0], 5.0]]),
                               "reached", "test")
    st.state.local_goal = PATH[goal_index]
    st.state.local_map = build_local_map((4.0, 5.0), 5.0, np.empty((0, 3)), {})
    nav.route.progress = goal_index + 1


@pytest.mark.parametrize(("rule", "robot", "rejoins"), [
    ("progress", (6.0, 8.0), True),    # the paper: 3 m off the path, it drives to node 6 straight
    ("distance", (6.0, 8.0), False),   # refused: the robot is 3 m from the path
    ("distance", (6.0, 5.8), True),    # 0.8 m ≤ rejoin_distance = 1 m
    ("distance", (2.0, 5.5), False),   # near the path, but 4 m before node 6 it would drive to
])
def test_rejoin_is_refused_while_far_off_the_path(rule, robot, rejoins):
    nav = _navigator("maapf", apf=ApfParams(rejoin=rule))
    nav.update(0.0, (4.0, 5.0), {})
    _in_local_mode_past_its_goal(nav)
    out = nav.update(0.02, robot, {})
    assert ("rejoined" in [e.kind for e in out.events]) is rejoins
    assert out.mode == ("global" if rejoins else "local")


@pytest.mark.parametrize(("rule", "last_goal", "expected"), [
    ("nearest", 8, 6),   # the paper: node 6 is the first at R_d = 5 m from (3, 9), behind node 8
    ("forward", 8, 8),   # never behind this excursion's last local goal
    ("forward", None, 6),  # a new excursion (after a rejoin): the same as the paper's
])
def test_a_forward_local_goal_never_turns_back_along_the_path(rule, last_goal, expected):
    """The robot 4 m off the path above node 3, its progress index at node 2 and its last local
    goal node 8: the next local plan's goal."""
    nav = _navigator("maapf", apf=ApfParams(local_goal=rule))
    st = nav.strategy
    st.state.mode, st._goal_index, nav.route.progress = "local", last_goal, 2
    st._plan_local(0.0, np.array([3.0, 9.0]), [])
    assert st._goal_index == expected
    assert np.array_equal(st.state.local_goal, PATH[expected])


def test_a_stall_among_static_cylinders_is_resolved_by_the_local_astar():
    # a cup across the path that the improved field (n = 2) is trapped in; the mover makes
    # the navigator plan locally right in front of it
    cup = [Cylinder(6.0 + 0.5 * np.cos(a), 5.0 + 2.0 * np.sin(a), 0.3) for a in np.linspace(-1.3, 1.3, 8)]
    far = Linear(start=(5.0, 9.8), velocity=(0.0, 0.0))  # seen from x ≈ 1.8, never in the way
    paper = _drive(_navigator("maapf", static=cup), mover=far, duration=60.0)
    fixed = _drive(_navigator("maapf", static=cup, apf=ApfParams(stall="astar")), mover=far,
                   duration=60.0)
    assert any("local A*" in e.message for e in fixed[0])
    assert np.hypot(*(fixed[1] - [10.0, 5.0])) < 0.2
    assert not any("local A*" in e.message for e in paper[0])


@pytest.mark.parametrize("recover_time", [0.0, 5.0])
def test_a_recovery_plans_the_global_path_again_from_where_the_robot_is(recover_time):
    """The paper's navigator, handed a straight global path through a wall, with a mover standing
    behind the wall on it, holds in front of the wall; with ``recover_time`` = 5 s it plans
    its global path again, every 5 s without progress, from where it stands, on the map: around
    the wall."""
    wall = [Cylinder(6.0, y, 0.3) for y in np.arange(3.5, 6.6, 0.5)]
    gm = GridMap.from_cylinders(flat_terrain(41, 41, 0.25), wall, RADIUS)
    nav = Navigator(gm, PATH, (10.0, 5.0), method="maapf", params=NavParams(
        local=ApfParams(recover_time=recover_time), detection_radius=5.0))
    events, robot, _, _, outputs = _drive(nav, mover=Linear(start=(8.0, 5.0), velocity=(0.0, 0.0)),
                                          duration=60.0)
    assert outputs[-1].stuck  # the paper's field stays trapped by the wall either way
    again = [e for e in events if "planned the global path again" in e.message]
    if not recover_time:
        assert not again and np.array_equal(nav.path, PATH)
        return
    assert [round(e.t, 1) for e in again] == [13.1, 18.1, 23.1]  # its last progress at 8.1 s
    last = [float(v) for v in again[-1].message.split("from (")[1].split(")")[0].split(", ")]
    assert np.allclose(nav.path[0], last, atol=0.005)
    assert np.array_equal(nav.path[-1], [10.0, 5.0])
    wall_xy = np.array([(c.x, c.y) for c in wall])
    gaps = np.hypot(*(nav.path[:, None] - wall_xy[None]).transpose(2, 0, 1)) - 0.3 - RADIUS
    assert gaps.min() >= 0  # the nodes keep the robot clear of the wall; PATH runs through it


def test_a_committed_local_astar_path_is_kept_while_it_is_clear():
    """A slow mover beside the path keeps the footprints within range of the path ahead, so the
    paper's navigator replans every second; committed, the local A* detour is kept."""
    cup = [Cylinder(6.0 + 0.5 * np.cos(a), 5.0 + 2.0 * np.sin(a), 0.3) for a in np.linspace(-1.3, 1.3, 8)]
    beside = Linear(start=(3.0, 7.0), velocity=(0.05, 0.0))
    runs = [_drive(_navigator("maapf", static=cup, apf=ApfParams(stall="astar", commit=c)),
                   mover=beside, duration=60.0) for c in (False, True)]
    plans = [sum(e.kind == "local_plan" for e in run[0]) for run in runs]
    assert plans[1] * 2 < plans[0]
    for _, robot, _, gap, _ in runs:
        assert np.hypot(*(robot - [10.0, 5.0])) < 0.2 and gap > 0


class _Leaves:
    """Stands at ``at`` until ``until`` s, then is gone (far out of sight)."""

    def __init__(self, at, until):
        self.at, self.until = np.asarray(at, dtype=float), until

    def position(self, t):
        return self.at if t < self.until else np.array([100.0, 100.0])


@pytest.mark.parametrize("shorter", [0.0, 0.5])
def test_a_committed_detour_is_dropped_for_a_much_shorter_way_once_its_cause_has_gone(shorter):
    """A wall across the path with a gap where the path crosses it; a mover standing in the gap
    when the robot first sees it makes the local A* detour round the end of the wall, and the
    mover is gone a second later. Committed, the robot drives the whole detour; with
    ``commit_shorter`` the check after the mover's track is dropped finds the way through the
    gap, at most that fraction of the detour's rest, and the robot re-plans through it."""
    wall = [Cylinder(6.0, y, 0.3) for y in (*np.arange(6.0, 9.1, 0.5), *np.arange(11.0, 14.1, 0.5))]
    path = np.column_stack([np.arange(13.0), np.full(13, 10.0)])  # (0, 10) → (12, 10)
    gm = GridMap.from_cylinders(flat_terrain(21, 21), wall, RADIUS)
    nav = Navigator(gm, path, (12.0, 10.0), method="maapf", params=NavParams(
        local=ApfParams(goal_exponent=0.0, stall="astar", commit=True, commit_shorter=shorter),
        detection_radius=5.0))
    events, robot, _, _, outputs = _drive(nav, mover=_Leaves((6.0, 10.0), 2.5), duration=60.0,
                                          start=(0.0, 10.0))
    assert np.hypot(*(robot - [12.0, 10.0])) < 0.2
    detours = [e for e in events if "local A*" in e.message]
    assert detours and detours[0].t < 2.5  # planned round the wall while the mover stood there
    assert (len(outputs) * DT < 30.0) == bool(shorter)  # 24.8 s through the gap, 38.7 s round
    switches = [e for e in events if "re-planning" in e.message]
    if not shorter:
        assert not switches
        return
    assert len(switches) == 1 and switches[0].t > 3.5  # after the track's timeout (1 s)
    found, left = (float(w) for w in re.findall(r"([\d.]+) m", switches[0].message))
    assert found <= shorter * left


@pytest.mark.parametrize("movers, holonomic, split", [
    ("faster", False, "fast"), ("all", False, "all"), ("faster", True, None)])
def test_the_mover_exponent_applies_to_the_footprints_it_is_set_for(movers, holonomic, split):
    """``mover_exponent_movers = "faster"``: the field takes the footprints of a mover faster
    than the robot's cruise speed (0.5 m/s) apart, with ``mover_exponent``, and a slower one's
    with the static cylinders; ``all``: every footprint apart; on a holonomic plant without
    ``mover_exponent_holonomic``, none (the field's single sum)."""
    apf = ApfParams(goal_exponent=0.0, mover_exponent=2.0, mover_exponent_movers=movers,
                    mover_exponent_holonomic=False)
    gm = GridMap.from_cylinders(flat_terrain(11, 11), [Cylinder(3.0, 3.0, 0.3)], RADIUS)
    nav = Navigator(gm, PATH, (10.0, 5.0), method="maapf", params=NavParams(
        local=apf, detection_radius=5.0, holonomic=holonomic, limits=TwistLimits(v_max=0.5)))
    fast, slow = Linear(start=(4.0, 8.0), velocity=(1.5, 0.0)), Linear(start=(2.0, 2.0), velocity=(0.2, 0.0))
    for step in range(6):
        t = 0.1 * step
        nav.update(t, np.array([1.0, 5.0]), {"fast": (fast.position(t), 0.3), "slow": (slow.position(t), 0.3)})
    lm = build_local_map(np.array([1.0, 5.0]), 5.0, nav.static, nav.footprints())
    obstacles, n_plain = nav.field_obstacles(lm)
    if split is None:
        assert n_plain is None and obstacles is lm.obstacles
        return
    owners = np.array(lm.owners)
    apart = lm.predicted if split == "all" else lm.predicted[owners == "fast"]
    assert len(apart) and len(apart) < len(lm.predicted) or split == "all"
    assert np.array_equal(obstacles[n_plain:], apart)
    assert sorted(map(tuple, obstacles[:n_plain])) == sorted(
        map(tuple, np.concatenate([lm.obstacles[:lm.n_static], lm.predicted[owners != "fast"]]))
        if split == "fast" else map(tuple, lm.obstacles[:lm.n_static]))


@pytest.mark.parametrize("yaw", [0.0, 1.2, -2.5, np.pi])
def test_a_new_local_path_starts_at_the_robot_and_its_first_segment_is_followable(yaw):
    """``followable_start``: the points behind the robot are dropped, the cut path starts at
    the robot and runs on along the planned points; turning by the angle it returns puts the
    point ``distance`` along the cut path straight ahead."""
    path = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 3.0]])
    robot = np.array([1.5, 0.1])  # beside the second segment: [0, 0] and [1, 0] lie behind it
    cut, turn = followable_start(path, robot, yaw, 0.8)
    np.testing.assert_array_equal(cut[0], robot)
    np.testing.assert_array_equal(cut[1:], path[2:])
    aim = advance_along(cut, robot, 0.8)
    heading = yaw + turn
    assert np.allclose(aim - robot, np.hypot(*(aim - robot)) * np.array([np.cos(heading), np.sin(heading)]))
    assert -np.pi < turn <= np.pi


def test_an_aligned_local_path_turns_on_the_spot_then_is_tracked_facing_its_first_segment():
    """``[local] start = "aligned"``: the robot faces away from the mover's detour (yaw = π);
    the navigator hands a turn-on-the-spot twist until the first segment of the new local path
    lies within ``align_tolerance`` of the heading, then the path (starting at the robot)."""
    apf = ApfParams(start="aligned")
    nav = _navigator("maapf", apf=apf)
    robot, yaw = np.array([3.0, 5.0]), np.pi
    turned, out = [], None
    for step in range(400):
        obs = {"m": (CROSSER.position(10.0), 0.4)} if step % 5 == 0 else {}
        out = nav.update(step * DT, robot, obs, yaw=yaw)
        if out.mode == "local" and out.twist is None:
            break
        if out.twist is not None:
            v, w = out.twist
            assert v == 0.0 and abs(w) <= nav.params.limits.w_max
            turned.append(w)
            yaw += w * DT
    assert turned and out.mode == "local" and out.twist is None
    np.testing.assert_array_equal(out.reference_path[0], robot)
    aim = advance_along(out.reference_path, robot, apf.align_distance)
    bearing = np.remainder(np.arctan2(*(aim - robot)[::-1]) - yaw + np.pi, 2 * np.pi) - np.pi
    assert abs(bearing) <= apf.align_tolerance


@pytest.mark.parametrize("start, holonomic", [("as-planned", False), ("aligned", True)])
def test_the_default_start_or_a_holonomic_robot_gets_the_planned_path_unchanged(start, holonomic):
    """``as-planned`` (the paper), or any start on a robot that follows a path in any
    direction (the point plant): no twist, the reference begins with the planned points."""
    gm = GridMap.from_cylinders(flat_terrain(11, 11), (), RADIUS)
    nav = Navigator(gm, PATH, (10.0, 5.0), method="maapf", params=NavParams(
        local=ApfParams(start=start), detection_radius=5.0, holonomic=holonomic))
    robot = np.array([3.0, 5.0])
    for step in range(50):
        obs = {"m": (CROSSER.position(10.0), 0.4)} if step % 5 == 0 else {}
        out = nav.update(step * DT, robot, obs, yaw=np.pi)
        assert out.twist is None
        if out.mode == "local":
            np.testing.assert_array_equal(out.reference_path[:len(out.local_path)], out.local_path)
            return
    pytest.fail("no local plan")


FAST_CROSSER = Linear(start=(2.0, 13.0), velocity=(0.0, -2.0))
"""4× the robot's speed, across the path at x = 2 m at t = 4 s — where the robot is then."""


@pytest.mark.parametrize("give_way", [False, True])
def test_maapf_plus_gives_way_to_a_mover_it_cannot_outrun(give_way):
    gm = GridMap.from_cylinders(flat_terrain(11, 11), (), RADIUS)
    method = with_local(METHODS["maapf+"], {"give_way": give_way})
    nav = Navigator(gm, PATH, (10.0, 5.0), method=method,
                    params=NavParams(detection_radius=5.0, holonomic=True))
    events, robot, _, gap, _ = _drive(nav, mover=FAST_CROSSER, mover_radius=0.3)
    given = [e for e in events if e.kind == "give_way"]
    assert np.hypot(*(robot - [10.0, 5.0])) < 0.2
    if give_way:  # it steps out of the mover's way, and the footprints never touch
        assert given and given[0].mover == "m" and gap > 0.2
    else:  # the local plan among its footprints alone walks into it
        assert not given and gap < 0


TURNER = Waypoints(points=((-5.45, 2.5), (2.65, 2.5), (2.65, 12.0)), speed=2.0)
"""4× the robot's speed, 2.5 m beside the path and parallel to it, then at t = 4.05 s (x =
2.65 m) it turns straight across it, where the robot is 1.25 s later."""


@pytest.mark.parametrize("forecast", ["predictor", "latest-velocity"])
def test_give_way_on_the_latest_velocity_sees_a_mover_turn_within_a_few_scans(forecast):
    gm = GridMap.from_cylinders(flat_terrain(11, 11), (), RADIUS)
    method = with_local(METHODS["maapf+"], {"give_way": True, "give_way_forecast": forecast})
    nav = Navigator(gm, PATH, (10.0, 5.0), method=method,
                    params=NavParams(detection_radius=5.0, holonomic=True))
    events, _, _, gap, _ = _drive(nav, mover=TURNER, mover_radius=0.3, duration=12.0)
    given = [e.t for e in events if e.kind == "give_way"]
    assert given and given[0] > 4.05  # no false alarm while it walks beside the path
    if forecast == "latest-velocity":  # within four scans of the turn; the footprints never touch
        assert given[0] <= 4.05 + 0.4 and gap > 0
    else:  # the 1 Hz prediction learns of the turn at its next refresh: too late
        assert given[0] >= 4.05 + 0.7 and gap < 0


def test_track_velocity_is_the_least_squares_slope_of_the_recent_detections():
    bank = TrackBank(NavParams().prediction, timeout=1.0, recent=0.3)
    rng = np.random.default_rng(0)
    times = np.arange(0.0, 2.0, 0.1)
    xy = np.column_stack([np.minimum(times, 1.0) * 2.0, np.maximum(times - 1.0, 0.0) * -1.5])
    xy += rng.normal(0.0, 0.02, xy.shape)
    for t, p in zip(times, xy):
        bank.observe(t, {"m": (p, 0.3)}, [])
    recent = times >= times[-1] - 0.3 - 1e-9
    assert recent.sum() == 4 and len(bank.tracks["m"].seen) == 4
    np.testing.assert_allclose(bank.velocity("m"), np.polyfit(times[recent], xy[recent], 1)[0])
    fresh = TrackBank(NavParams().prediction, timeout=1.0, recent=0.3)
    fresh.observe(0.0, {"m": (xy[0], 0.3)}, [])
    assert fresh.velocity("m") is None  # one detection: no velocity
    forecast = latest_velocity_forecast(bank, 3.0)  # straight on from the latest detection
    v = bank.velocity("m")
    np.testing.assert_allclose(forecast.at(np.array([times[-1], 2.5, 3.0, 4.0]))[0],
                               xy[-1] + np.outer([0.0, 2.5 - times[-1], 3.0 - times[-1],
                                                  3.0 - times[-1]], v))


def _head_on(speed: float, offset: float = 0.0, ahead: float = 4.0):
    """A mover of radius 0.3 m ``ahead`` m ahead of the robot (at the origin, heading +x, its
    planned path straight ahead), coming at ``speed`` m/s, ``offset`` m to the side."""
    times = np.arange(1.0, 10.0)
    xy = np.array([ahead, offset])
    positions = xy + np.outer(times, [-speed, 0.0])
    return MoverForecast.from_tracks([("m", 0.3, 0.0, xy, times, positions)])


@pytest.mark.parametrize("holonomic", [True, False])
def test_give_way_keeps_the_clearance_from_a_fast_mover_head_on(holonomic):
    reference = np.array([[0.0, 0.0], [10.0, 0.0]])
    limits = TwistLimits(v_max=0.5, w_max=2.0)
    ev = give_way(0.0, np.zeros(2), 0.0, reference, None, _head_on(2.0), np.empty((0, 3)),
                  limits=limits, holonomic=holonomic, robot_radius=RADIUS, horizon=2.0,
                  clearance=0.2)
    assert ev is not None and ev.threat == "m" and ev.planned_gap < 0
    assert ev.at == pytest.approx(1.5, abs=0.11)  # 4 m closed at 2.5 m/s, less both radii
    # what the mover's forecast says of the chosen motion, recomputed here
    tau = np.arange(0.0, 2.0 + 1e-9, 0.1)
    mover = np.column_stack([4.0 - 2.0 * tau, np.zeros_like(tau)])
    gap = np.hypot(*(ev.positions - mover).T) - 0.3 - RADIUS
    assert gap.min() == pytest.approx(ev.clearance)
    if holonomic:  # sideways at once, the clearance kept; a straight path to the motion's end
        assert ev.clearance >= 0.2
        assert ev.twist is None and np.allclose(ev.reference, ev.positions[[0, -1]])
    else:  # a differential drive turns away: not 0.2 m in 1.5 s, but no contact
        assert 0 < ev.clearance < 0.2 and ev.twist is not None  # a twist held for the horizon
        assert np.allclose(ev.positions, rollout(np.zeros(3), np.tile(ev.twist, (20, 1)), 0.1)[:, :2])


def test_a_differential_drive_that_turns_on_the_spot_first_keeps_more_clearance_head_on():
    """The 2 m/s mover head-on from 4 m (the test above): the best held twist keeps 0.07 m;
    with ``turns`` turning on the spot to 90° and then driving straight keeps more. A holonomic
    plant's candidates are the same either way."""
    reference = np.array([[0.0, 0.0], [10.0, 0.0]])
    kw = dict(limits=TwistLimits(v_max=0.5, w_max=2.0), robot_radius=RADIUS, horizon=2.0,
              clearance=0.2)
    held = give_way(0.0, np.zeros(2), 0.0, reference, None, _head_on(2.0), np.empty((0, 3)),
                    holonomic=False, **kw)
    turned = give_way(0.0, np.zeros(2), 0.0, reference, None, _head_on(2.0), np.empty((0, 3)),
                      holonomic=False, turns=True, **kw)
    assert held.name.startswith("twist") and turned.name == "turn to 90° then go"
    assert held.clearance < turned.clearance < 0.2
    assert turned.twist == (0.0, 2.0)  # the plant is handed the first step: on the spot, left
    # still while it turns π/2 at 2 rad/s (the last 0.1 s step only the rest of the angle),
    # then straight along +y at 0.5 m/s from 0.8 s
    tau = np.arange(0.0, 2.0 + 1e-9, 0.1)
    expected = np.column_stack([np.zeros_like(tau), 0.5 * np.clip(tau - 0.8, 0.0, None)])
    np.testing.assert_allclose(turned.positions, expected, atol=1e-12)
    point = [give_way(0.0, np.zeros(2), 0.0, reference, None, _head_on(2.0), np.empty((0, 3)),
                      holonomic=True, turns=turns, **kw) for turns in (False, True)]
    assert point[0].name == point[1].name and np.array_equal(point[0].positions, point[1].positions)


@pytest.mark.parametrize("speed, offset", [(0.4, 0.0), (2.0, 1.5), (2.0, -1.5)])
def test_give_way_leaves_a_slow_mover_and_a_passing_one_to_the_plan(speed, offset):
    reference = np.array([[0.0, 0.0], [10.0, 0.0]])
    assert give_way(0.0, np.zeros(2), 0.0, reference, None, _head_on(speed, offset),
                    np.empty((0, 3)), limits=TwistLimits(), holonomic=True, robot_radius=RADIUS,
                    horizon=2.0, clearance=0.2) is None


def test_give_way_to_every_mover_steps_aside_for_a_slow_one_head_on():
    reference = np.array([[0.0, 0.0], [10.0, 0.0]])
    slow = _head_on(0.4, ahead=2.0)
    kw = dict(limits=TwistLimits(), holonomic=True, robot_radius=RADIUS, horizon=2.0, clearance=0.2)
    assert give_way(0.0, np.zeros(2), 0.0, reference, None, slow, np.empty((0, 3)), **kw) is None
    ev = give_way(0.0, np.zeros(2), 0.0, reference, None, slow, np.empty((0, 3)), **kw,
                  every_mover=True)
    assert ev is not None and ev.threat == "m" and ev.clearance >= 0.2
    # at 2 s the robot is at x = 1 m, the mover at 1.2 m: 0.2 m between centres, -0.3 m of gap
    assert ev.planned_gap == pytest.approx(-0.3) and ev.at == pytest.approx(2.0)


def test_give_way_never_steps_into_a_static_cylinder():
    # walls of cylinders on both sides, 0.6 m from the path: only stopping or backing off is left
    wall = [(x, y, 0.2) for x in np.arange(-1.0, 3.0, 0.3) for y in (0.8, -0.8)]
    ev = give_way(0.0, np.zeros(2), 0.0, np.array([[0.0, 0.0], [10.0, 0.0]]), None,
                  _head_on(2.0), np.array(wall), limits=TwistLimits(), holonomic=True,
                  robot_radius=RADIUS, horizon=2.0, clearance=0.2)
    assert ev is not None
    static_gap = np.hypot(ev.positions[:, None, 0] - np.array(wall)[None, :, 0],
                          ev.positions[:, None, 1] - np.array(wall)[None, :, 1]) - 0.2 - RADIUS
    assert static_gap.min() > 0 and ev.positions[-1, 0] <= 0.0


@pytest.mark.parametrize("ahead, brake, braked", [(2.0, False, False), (2.0, True, True),
                                                  (4.0, True, False)])
def test_give_way_brakes_when_every_motion_is_forecast_to_touch_soon(ahead, brake, braked):
    """Walls on both sides and a mover at 3 m/s head-on: every candidate, backing off and
    standing still too, is forecast into contact within the horizon. From 2 m, within a second
    on every one: with ``brake`` the robot stands still (hit at rest), without it it backs off,
    the least bad motion (hit while moving). From 4 m the contacts are over a second away: it
    backs off either way, as forecasts may change before then."""
    wall = np.array([(x, y, 0.2) for x in np.arange(-3.0, 3.0, 0.3) for y in (0.8, -0.8)])
    ev = give_way(0.0, np.zeros(2), 0.0, np.array([[0.0, 0.0], [10.0, 0.0]]), None,
                  _head_on(3.0, ahead=ahead), wall, limits=TwistLimits(), holonomic=True,
                  robot_radius=RADIUS, horizon=2.0, clearance=0.2, brake=brake, brake_time=1.0)
    assert ev is not None and ev.clearance < 0 and ev.braked == braked
    if braked:
        assert ev.name == "stop" and np.array_equal(ev.reference, np.zeros((1, 2)))
        assert np.array_equal(ev.positions, np.zeros_like(ev.positions))
    else:
        assert ev.name.startswith("heading") and ev.positions[-1, 0] < -0.5  # backing off
        assert np.hypot(*ev.positions[-1]) == pytest.approx(1.0)  # at 0.5 m/s for 2 s


def test_a_braked_robot_stays_still_until_a_motion_keeps_the_clearance():
    wall = np.array([(x, y, 0.2) for x in np.arange(-3.0, 3.0, 0.3) for y in (0.8, -0.8)])
    kw = dict(limits=TwistLimits(), holonomic=True, robot_radius=RADIUS, horizon=2.0,
              clearance=0.2, brake=True, brake_time=1.0)
    far = _head_on(3.0, ahead=4.0)  # alone it would not brake (the test above)
    ev = give_way(0.0, np.zeros(2), 0.0, np.array([[0.0, 0.0], [10.0, 0.0]]), None, far, wall,
                  **kw, braked=True)
    assert ev.braked and ev.name == "stop"
    aside = _head_on(3.0, offset=2.0)  # passing 2 m to the side: the plan keeps the clearance
    assert give_way(0.0, np.zeros(2), 0.0, np.array([[0.0, 0.0], [10.0, 0.0]]), None, aside,
                    np.empty((0, 3)), **kw, braked=True) is None

@pytest.mark.parametrize("ahead, slow_time, gives_way", [(1.2, 0.0, False), (1.2, 1.0, True),
                                                          (2.0, 1.0, False)])
def test_give_way_to_a_slow_mover_only_when_the_plan_touches_it_soon(ahead, slow_time, gives_way):
    """A 0.4 m/s mover head-on: 1.2 m away the planned motion touches it in 0.78 s (0.7 m of
    gap closed at 0.9 m/s), 2 m away in 1.67 s; ``slow_time`` = 1 s steps aside for the first."""
    ev = give_way(0.0, np.zeros(2), 0.0, np.array([[0.0, 0.0], [10.0, 0.0]]), None,
                  _head_on(0.4, ahead=ahead), np.empty((0, 3)), limits=TwistLimits(),
                  holonomic=True, robot_radius=RADIUS, horizon=2.0, clearance=0.2,
                  slow_time=slow_time)
    assert (ev is not None) == gives_way
    if gives_way:
        assert ev.threat == "m" and ev.planned_gap < 0 and ev.clearance >= 0.2
