"""The MAAPF navigator (``docs/spec.md`` §5, paper §2.4, Fig. 4) as a simulator-independent
component: :class:`Navigator`.

The episode loop (:mod:`maapf_mj.loop`) calls :meth:`Navigator.update` with the time, the
robot's position and the movers its sensor saw at this tick; the navigator answers what the
plant should do (:class:`NavOutput`: the path to track, or a twist). What it does depends on
the method's local controller (:mod:`maapf_mj.methods`), one strategy each:

- **global planner + local field** (``maapf``, ``astar+apf``, ``astar+escape``, ``trad+apf``;
  :class:`FusionStrategy`): follow the global path. When a mover is detected (as soon as its
  predictor has two sightings), and again every ``replan_period`` while a tracked mover's
  footprint reaches the path ahead, predict every tracked mover, build the local map
  (:mod:`~maapf_mj.local.localmap`), pick the local goal, integrate the field from the robot to
  it and track that local path; at the local goal rejoin the global path. A local path trapped
  by static obstacles alone (no footprint near the path ahead) hands back to the global path; a
  trapped one among footprints is followed to its end and replanned every ``replan_period``.
- **global planner only** (``astar``; :class:`FollowPathStrategy`): follow the global path
  whatever comes.
- **field only** (``apf``, ``apf-conventional``, ``apf-escape``; :class:`ReactiveStrategy`): the
  paper's APF, reactive: one integration ``P ← P + λF/|F|`` towards the goal runs for the whole
  episode (:class:`~maapf_mj.local.apf.FieldStepper`, so trap detection and the escape manoeuvre
  see the robot's real history); it takes a step, among the static obstacles within ``R_d`` and
  the movers where they were last seen, whenever the robot has come within λ of its head.
- **twist controllers** (``dwa``, ``mppi``; :class:`~maapf_mj.local.sampling.TwistStrategy`):
  the controller samples twists along the global path among the predicted movers and hands the
  plant a twist ``(v, ω)``.

Every mover gets one online predictor per predictor name (:mod:`~maapf_mj.local.tracks`). The
navigator also declares the episode **stuck** when the robot's best distance to the goal has not
improved by ``stuck_progress`` in ``stuck_time`` seconds.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Literal, NamedTuple

import numpy as np

from maapf_mj.episode import Event
from maapf_mj.errors import PlanningError
from maapf_mj.gridmap import GridMap, cylinder_array
from maapf_mj.local.apf import (FieldForces, FieldStepper, LocalPath, distance, field_forces,
                                plan_local_path, same_point)
from maapf_mj.local.fieldkernel import hypot
from maapf_mj.local.giveway import Evasion, give_way
from maapf_mj.local.localmap import (LocalMap, build_local_map, comes_within,
                                     footprint_cylinders, local_goal, reachable)
from maapf_mj.local.params import NavParams
from maapf_mj.local.local_astar import plan_local_astar_clear
from maapf_mj.local.route import Route, followable_start, plan_global_path, project_on_path
from maapf_mj.local.sampling import TwistStrategy, forecast, latest_velocity_forecast
from maapf_mj.local.tracks import TrackBank
from maapf_mj.methods import TWIST_CONTROLLERS, MethodError, MethodSpec, method_spec
from maapf_mj.planning.presets import with_planner
from maapf_mj.prediction.config import PREDICTOR_NAMES

_MAX_STEPS_PER_TICK = 10
_ALIGN_GAIN = 2.5
"""1/s: yaw rate per rad of bearing while turning onto a new local path (``[local] start =
"aligned"``; the tracker's ``heading_gain``), within the twist limits' ``w_max``."""
_TRAIL = 200
"""Reactive methods report the last this many integration points as their local path."""


class NavOutput(NamedTuple):
    """What the navigator wants at one tick (a named tuple, as :class:`~maapf_mj.plant.Pose`).
    Arrays in metres, xy.

    ``reference_path`` (K, 2) is the path to track from the robot on (the global path's
    remainder, or the local path followed by the global path after the local goal).
    ``twist``, when not ``None``, is a direct command ``(v m/s, ω rad/s)`` the plant applies
    instead of tracking ``reference_path`` (a local controller that outputs velocities).
    ``predictions`` / ``prediction_times``: predictor → mover → ``(H, 2)`` positions /
    ``(H,)`` absolute times of the latest prediction of each tracked mover.
    """

    mode: Literal["global", "local"]
    reference_path: np.ndarray
    local_goal: np.ndarray | None
    local_path: np.ndarray | None
    local_obstacles: np.ndarray | None
    """(K, 3) x, y, radius of the local map's cylinders (static + predicted)."""
    forces: FieldForces | None
    predictions: Mapping[str, Mapping[str, np.ndarray]]
    events: tuple[Event, ...]
    prediction_times: Mapping[str, Mapping[str, np.ndarray]] = MappingProxyType({})
    local_status: str | None = None
    """Status of the current local path (reached / stuck / collided / limit), if any."""
    stuck: bool = False
    """The navigator gave up: no progress towards the goal for ``stuck_time``."""
    twist: tuple[float, float] | None = None
    """``(v, ω)`` to apply directly, or ``None`` to track ``reference_path``."""
    rollout: np.ndarray | None = None
    """(T + 1, 3) poses ``(x, y, θ)`` of the twist controller's chosen rollout (its plan)."""
    rollouts: np.ndarray | None = None
    """(S, T + 1, 3) a sample of the rollouts it evaluated (MPPI: ``log_samples`` of its
    noisy sequences; DWA: every twist of the window)."""


@dataclass
class LocalState:
    """What a strategy leaves for the output after a tick."""

    mode: Literal["global", "local"]
    reference: np.ndarray
    local: LocalPath | None = None
    local_map: LocalMap | None = None
    local_goal: np.ndarray | None = None
    twist: tuple[float, float] | None = None
    rollout: np.ndarray | None = None
    rollouts: np.ndarray | None = None


class Navigator:
    """The MAAPF navigator for one episode (stateful; build a new one per episode).

    ``global_path`` (K, 2) xy (m) from the start to ``goal`` — ``None`` for a reactive method.
    ``method``'s ``local_overrides`` are applied over ``params.local``. ``predictor`` names the
    predictor that drives the local map (default: ``params.prediction.predictor``). ``seed``
    seeds the stochastic predictors.
    """

    def __init__(self, grid_map: GridMap, global_path: np.ndarray | None, goal, *,
                 method: str | MethodSpec = "maapf", params: NavParams = NavParams(),
                 predictor: str | None = None, seed: int = 0) -> None:
        self.method = method_spec(method)
        self.predictor = predictor or params.prediction.predictor
        if self.predictor not in PREDICTOR_NAMES:
            raise MethodError(f"unknown predictor {self.predictor!r} (choose from "
                              f"{', '.join(PREDICTOR_NAMES)})")
        self.apf = (dataclasses.replace(params.local, **self.method.local_overrides)
                    if self.method.local_overrides else params.local)
        self.params = dataclasses.replace(params, local=self.apf)
        self.detection_radius = params.detection_radius
        self.seed = seed
        self.grid_map = grid_map
        self.margin = grid_map.robot_radius
        self.static = cylinder_array(grid_map.obstacles)
        sx, sy = grid_map.terrain.size_xy
        self.bounds = ((0.0, 0.0), (sx, sy))
        """Local paths stay on the map (the node grid's extent, where goals may lie)."""
        self.goal = np.asarray(goal, dtype=np.float64).reshape(2)
        self.route: Route | None = None
        if not self.method.reactive:
            if global_path is None or len(global_path) < 1:
                raise MethodError(f"method {self.method.name!r} needs a global path")
            window = max(2, int(math.ceil(2 * params.detection_radius / grid_map.spacing)))
            self.route = Route(global_path, window)
        self.tracks = TrackBank(params.prediction, timeout=self.apf.track_timeout, seed=seed,
                                recent=self.apf.give_way_window)
        self._best_left = [math.inf, math.inf]
        """The best straight and along-the-path distances (m) to the goal so far."""
        self._improved_at = 0.0
        self._recovered_at = 0.0
        """When the last recovery (``[local] recover_time``) planned the global path again."""
        self._stuck = False
        self.yaw = 0.0
        """rad, the robot's heading at the last update."""
        self._t, self._robot = 0.0, np.zeros(2)
        self.evasion: Evasion | None = None
        """The motion made instead of the planned one at the last update (``[local] give_way``)."""
        self._footprints: tuple[dict[str, tuple[np.ndarray, float]], np.ndarray | None] | None = None
        """This update's :meth:`footprints` and :meth:`nearby_footprints` (the tracks, the time and
        the robot change only at an update)."""
        self._field_split: tuple[LocalMap | None, tuple[np.ndarray, int | None]] = (None, (np.empty((0, 3)), None))
        """The last local map and its :meth:`field_obstacles`."""
        self.strategy = _strategy(self)

    @property
    def path(self) -> np.ndarray | None:
        """The global path (K, 2), ``None`` for a reactive method."""
        return None if self.route is None else self.route.path

    @property
    def local_plans(self) -> int:
        """How many local paths were planned so far."""
        return getattr(self.strategy, "local_plans", 0)

    def footprints(self) -> dict[str, tuple[np.ndarray, float]]:
        """Mover → (positions, radius) the local map treats as static cylinders: where it was
        last seen and its predicted positions, with ``[local] speed_margin`` (a fast mover's
        footprints grown by its speed) and ``footprints = "space-time"`` (only the positions
        the robot could be near at their time, :func:`~maapf_mj.local.localmap.reachable`)."""
        if self._footprints is None:
            self._footprints = self._compute_footprints(), None
        return self._footprints[0]

    def nearby_footprints(self) -> np.ndarray:
        """The :meth:`footprints` as cylinders ``(K, 3)`` that reach into the detection disc
        around the robot (:func:`~maapf_mj.local.localmap.footprint_cylinders`)."""
        fps, near = self._footprints if self._footprints is not None else (self.footprints(), None)
        if near is None:
            near = footprint_cylinders(self._robot, self.detection_radius, fps)[0]
            self._footprints = fps, near
        return near

    def field_obstacles(self, local_map: LocalMap) -> tuple[np.ndarray, int | None]:
        """The local map's cylinders as the local field takes them, and how many of the first
        take ``goal_exponent`` (the rest ``[local] mover_exponent``; ``None``: every one, the
        field's single sum): the static cylinders, then, with ``mover_exponent_movers =
        "faster"``, the footprints of the movers whose velocity (:meth:`TrackBank.velocity`) is
        not above the robot's cruise speed, then the others. Every footprint takes
        ``goal_exponent`` where ``mover_exponent`` does not apply (unset, or a holonomic plant
        without ``mover_exponent_holonomic``)."""
        apf, lm = self.apf, local_map
        if apf.mover_exponent is None or (self.params.holonomic and not apf.mover_exponent_holonomic):
            return lm.obstacles, None
        if apf.mover_exponent_movers == "all":
            return lm.obstacles, lm.n_static
        if self._field_split[0] is not lm:  # split once per local map, as it was planned
            v_max, tracks = self.params.limits.v_max, self.tracks
            fast = np.array([name in tracks.tracks and (v := tracks.velocity(name)) is not None
                             and hypot(v[0], v[1]) > v_max for name in lm.owners], dtype=bool)
            fp = lm.predicted
            self._field_split = lm, (np.concatenate([lm.obstacles[:lm.n_static], fp[~fast], fp[fast]]),
                                     lm.n_static + int(np.count_nonzero(~fast)))
        return self._field_split[1]

    def _compute_footprints(self) -> dict[str, tuple[np.ndarray, float]]:
        fps = self.tracks.footprints(self.predictor if self.method.uses_prediction else None)
        apf = self.apf
        if apf.footprints == "chain" and apf.speed_margin == 0 or not self.method.uses_prediction:
            return fps
        out = {}
        for name, (positions, radius) in fps.items():
            track = self.tracks.tracks[name]
            pred = track.predictions.get(self.predictor) or track.predictions.get("cv")
            if pred is not None and len(positions) > 1:
                if apf.speed_margin > 0 and len(pred.positions) > 1:
                    speed = float(np.hypot(*(pred.positions[1] - pred.positions[0]))) / float(
                        pred.times[1] - pred.times[0])
                    radius += apf.speed_margin * speed
                if apf.footprints == "space-time":
                    times = np.concatenate([[track.last_seen], pred.times]) - self._t
                    positions = positions[reachable(
                        positions, times, radius, self._robot, speed=self.params.limits.v_max,
                        robot_radius=self.margin, margin=apf.footprint_margin)]
            out[name] = (positions, radius)
        return out

    # ----------------------------------------------------------------------- the tick

    def update(self, t: float, robot_xy, observations: Mapping[str, tuple[Any, float]], *,
               yaw: float = 0.0) -> NavOutput:
        """Advance to time ``t`` (s) with the robot at ``robot_xy`` (m) heading ``yaw`` (rad; the
        twist controllers need it) and the movers seen at this tick, ``name → (xy (2,),
        radius)`` (empty when nothing was seen or no scan ran)."""
        robot = np.asarray(robot_xy, dtype=np.float64).reshape(2)
        self.yaw = float(yaw)
        self._t, self._robot, self._footprints = t, robot, None
        events: list[Event] = []
        self.tracks.observe(t, observations, events)
        self.tracks.predict()
        if self.route is not None:
            self.route.advance(robot)
        self._check_progress(t, robot, events)
        if not self._stuck:
            self.strategy.update(t, robot, events)
            self._give_way(t, robot, events)
        return self._output(robot, events)

    def _give_way(self, t, robot, events) -> None:
        """``[local] give_way``: replace the planned motion by an evasive one while a mover's
        forecast (``give_way_forecast``) threatens it (:func:`~maapf_mj.local.giveway.give_way`);
        one event when it starts."""
        apf = self.apf
        if not apf.give_way or self.method.local in TWIST_CONTROLLERS or not self.tracks.tracks:
            self.evasion = None
            return
        st = self.strategy.state
        movers = (forecast(self) if apf.give_way_forecast == "predictor"
                  else latest_velocity_forecast(self.tracks, t + apf.give_way_horizon))
        was, self.evasion = self.evasion, give_way(
            t, robot, self.yaw, st.reference, st.twist, movers, self.static,
            limits=self.params.limits, holonomic=self.params.holonomic, robot_radius=self.margin,
            horizon=apf.give_way_horizon, clearance=apf.give_way_clearance, bounds=self.bounds,
            brake=apf.give_way_brake, brake_time=apf.give_way_brake_time,
            every_mover=apf.give_way_movers == "all",
            braked=self.evasion is not None and self.evasion.braked,
            slow_time=apf.give_way_slow_time, turns=apf.give_way_turns)
        ev = self.evasion
        if ev is not None and (was is None or ev.braked and not was.braked):
            events.append(Event(t, "give_way", f"{ev.threat} forecast {ev.planned_gap:.2f} m from "
                                f"the planned motion in {ev.at:.1f} s: {ev.name} (clearance "
                                f"{ev.clearance:.2f} m){', braking' if ev.braked else ''}",
                                ev.threat))

    def _check_progress(self, t, robot, events) -> None:
        """Progress is getting ``stuck_progress`` closer to the goal, straight or along the
        global path (which may lead away from it for a while)."""
        rho = hypot(self.goal[0] - robot[0], self.goal[1] - robot[1])
        best, improved = self._best_left, False
        for i, left in enumerate((rho, self.route.left if self.route is not None else rho)):
            if not math.isfinite(best[i]) or left <= best[i] - self.apf.stuck_progress:
                best[i], improved = left, True
        if improved:
            self._improved_at = t
        elif (self.apf.recover_time > 0 and isinstance(self.strategy, FusionStrategy)
              and t - max(self._improved_at, self._recovered_at) > self.apf.recover_time):
            self._recover(t, robot, events)
        if not improved and not self._stuck and t - self._improved_at > self.apf.stuck_time:
            self._stuck = True
            events.append(Event(t, "stuck", f"no progress of {self.apf.stuck_progress:g} m "
                                f"towards the goal in {self.apf.stuck_time:g} s"))

    def _recover(self, t, robot, events) -> None:
        """``[local] recover_time``: plan the global path again from ``robot`` and follow it."""
        self._recovered_at = t
        try:
            path = plan_global_path(self.grid_map, robot, self.goal, self.params.planner,
                                    self.method.global_planner)
        except PlanningError:
            events.append(Event(t, "stuck", f"no progress in {self.apf.recover_time:g} s and no "
                                "global path from here: keeping the old one"))
            return
        self.route = Route(path, self.route.window)
        self.strategy.follow(self.route)
        events.append(Event(t, "stuck", f"no progress in {self.apf.recover_time:g} s: planned "
                            f"the global path again from ({robot[0]:.2f}, {robot[1]:.2f}), "
                            f"{len(path)} nodes"))

    def _output(self, robot, events) -> NavOutput:
        predictions, times = self.tracks.latest()
        st = self.strategy.state
        local_goal_xy = forces = None
        if st.local is not None:
            local_goal_xy = st.local_goal
            obstacles, n_plain = self.field_obstacles(st.local_map)
            forces = field_forces(robot, local_goal_xy, obstacles, self.apf, self.method.field,
                                  margin=self.margin, n_static=n_plain)
        ev = self.evasion
        return NavOutput(
            mode=st.mode, reference_path=st.reference if ev is None else ev.reference,
            local_goal=local_goal_xy,
            local_path=None if st.local is None else st.local.points,
            local_obstacles=None if st.local_map is None else st.local_map.obstacles,
            forces=forces, predictions=predictions, events=tuple(events),
            prediction_times=times,
            local_status=None if st.local is None else st.local.status, stuck=self._stuck,
            twist=st.twist if ev is None else ev.twist, rollout=st.rollout, rollouts=st.rollouts)


# --------------------------------------------------------------------------- strategies


def _strategy(nav: Navigator) -> FollowPathStrategy | ReactiveStrategy | FusionStrategy | TwistStrategy:
    """The strategy of ``nav``'s method's local controller."""
    if nav.method.local == "none":
        return FollowPathStrategy(nav)
    if nav.method.local in TWIST_CONTROLLERS:
        return TwistStrategy(nav)
    if nav.method.field is None:
        raise MethodError(f"method {nav.method.name!r}: the navigator has no strategy for the "
                          f"local controller {nav.method.local!r}")
    return ReactiveStrategy(nav) if nav.method.reactive else FusionStrategy(nav)


class FollowPathStrategy:
    """No local controller: the reference is the whole global path (or the goal)."""

    def __init__(self, nav: Navigator) -> None:
        self.state = LocalState("local" if nav.route is None else "global",
                                nav.path if nav.route is not None else nav.goal[None])

    def update(self, t, robot, events) -> None:
        pass


class ReactiveStrategy:
    """The paper's APF: one persistent integration whose head the robot chases; a step is
    taken (among the obstacles as they are now) whenever the robot has come within λ of it."""

    def __init__(self, nav: Navigator) -> None:
        self.nav = nav
        self.state = LocalState("local", nav.goal[None])
        self._stepper: FieldStepper | None = None
        self._trap_at: np.ndarray | None = None
        self._trail_of = 0
        """How many integration points the current ``state.local`` shows."""

    def update(self, t, robot, events) -> None:
        nav, apf, st = self.nav, self.nav.apf, self.state
        kind = nav.method.field
        if self._stepper is None:
            self._stepper = FieldStepper(robot, apf, kind, margin=nav.margin, bounds=nav.bounds)
        stepper, goal, tol = self._stepper, nav.goal, apf.goal_tolerance
        if distance(stepper.point, robot) < apf.step and distance(goal, stepper.point) > tol:
            st.local_map = build_local_map(robot, nav.detection_radius, nav.static, nav.footprints())
        for _ in range(_MAX_STEPS_PER_TICK):
            head = stepper.point
            if distance(head, robot) >= apf.step or distance(goal, head) <= tol:
                break
            nxt, _, trap = stepper.propose(goal, st.local_map.obstacles)
            if trap and (self._trap_at is None
                         or distance(head, self._trap_at) > 2 * apf.stuck_displacement):
                self._trap_at = head  # one event per trap, not one per stuck_window steps in it
                events.append(Event(t, "stuck", f"{kind} APF: {trap}"
                                    + (", escaping" if stepper.escaping else "")))
            if same_point(nxt, head):
                break
            stepper.accept(nxt)
        if distance(goal, stepper.point) <= tol and not same_point(stepper.point, goal):
            stepper.accept(goal)
        if st.local is None or len(stepper.points) != self._trail_of:  # a step was taken
            trail = np.array(stepper.points[-_TRAIL:])
            st.local = LocalPath(trail, "reached" if same_point(stepper.point, goal)
                                 else "limit", "reactive integration")
            self._trail_of = len(stepper.points)
        st.local_goal = goal
        st.reference = np.vstack([robot, stepper.point])


class FusionStrategy:
    """Global path + local field among the predicted movers (the MAAPF fusion)."""

    def __init__(self, nav: Navigator) -> None:
        self.nav = nav
        self.route = nav.route
        self.state = LocalState("global", nav.path)
        self._goal_index: int | None = None
        self._last_plan = -math.inf
        self._last_check = -math.inf
        """When ``[local] commit_shorter`` last looked for a shorter path than the committed one."""
        self._from_astar = False
        """The current local path is a local A* path (``[local] stall = "astar"``)."""
        self._aligning = False
        """Turning on the spot onto the new local path (``[local] start = "aligned"``)."""
        self.local_plans = 0

    def follow(self, route: Route) -> None:
        """Drop the local plan and follow the global path ``route`` from its start."""
        self.route = route
        self._to_global()

    def _to_global(self) -> None:
        st = self.state
        st.mode, st.local, st.local_map, st.local_goal = "global", None, None, None
        self._goal_index, self._from_astar = None, False
        self._aligning, st.twist = False, None
        st.reference = self.route.ahead()

    def update(self, t, robot, events) -> None:
        nav, route, st = self.nav, self.route, self.state
        if st.mode == "local" and self._goal_index is not None and (
                route.progress >= self._goal_index
                or distance(route.path[self._goal_index], robot) <= nav.apf.goal_tolerance) and (
                nav.apf.rejoin == "progress" or self._off_path(robot) <= nav.apf.rejoin_distance):
            route.progress = max(route.progress, self._goal_index)
            x, y = route.path[self._goal_index]
            index = self._goal_index
            self._to_global()
            events.append(Event(t, "rejoined", f"rejoined the global path at node "
                                f"{index} ({x:.2f}, {y:.2f})"))
        tracks = nav.tracks.tracks
        fresh = [tr for tr in tracks.values() if not tr.answered]
        due = t - self._last_plan >= nav.apf.replan_period - 1e-9
        committed = self._committed()
        blocked = committed and self._blocked(robot)
        if nav.method.uses_prediction and any(not tr.predictions for tr in fresh):
            pass  # a new detection is answered once its prediction exists (second sighting)
        elif committed and not blocked:
            for track in fresh:
                track.answered = True  # the plan in hand is clear of every footprint: keep it
            if (nav.apf.commit_shorter > 0
                    and t - max(self._last_plan, self._last_check) >= nav.apf.replan_period - 1e-9):
                self._last_check = t
                if self._shorter(t, robot, events):
                    self._plan_local(t, robot, events)
        elif fresh or (due and tracks and self._threatened(robot)) or (
                due and st.local is not None and st.local.status != "reached") or (due and blocked):
            self._plan_local(t, robot, events)
        if st.mode == "global":
            st.reference = route.ahead()
        elif self._aligning:
            self._align(robot)

    def _align(self, robot) -> None:
        """``[local] start = "aligned"``: turn on the spot (``(0, ω)``) until the point
        ``align_distance`` along the local path lies within ``align_tolerance`` of the heading,
        then hand the path to the tracker."""
        nav, st = self.nav, self.state
        _, turn = followable_start(st.reference, robot, nav.yaw, nav.apf.align_distance)
        if abs(turn) > nav.apf.align_tolerance:
            w_max = nav.params.limits.w_max
            st.twist = (0.0, float(np.clip(_ALIGN_GAIN * turn, -w_max, w_max)))
        else:
            st.twist, self._aligning = None, False

    def _off_path(self, robot) -> float:
        """Distance (m) from the robot to the global path where it would rejoin it: the segments
        into and out of the progress node (not the whole window around it: the progress index
        can jump ahead while the robot is near an earlier stretch of the path, and the reference
        then leads straight from the robot to that node)."""
        route = self.route
        lo = max(route.progress - 1, 0)
        return project_on_path(route.path[lo:route.progress + 2], robot)[2]

    def _committed(self) -> bool:
        """``[local] commit``: a local A* path is kept until it is blocked or done, instead of
        being replaced every ``replan_period`` by another detour (a live-lock). Field paths are
        replanned as the paper does: one that ended trapped and oscillated before it got free
        can loop back on itself, and a path follower on it goes round in circles."""
        st = self.state
        return bool(self.nav.apf.commit and st.mode == "local" and self._from_astar)

    def _blocked(self, robot) -> bool:
        """Whether a current footprint comes within ``commit_clearance`` of the rest of the
        local path (from the robot's projection on)."""
        nav = self.nav
        fp = nav.nearby_footprints()
        if not len(fp):
            return False
        pts = self.state.local.points
        rest = pts[project_on_path(pts, robot)[0]:]
        return comes_within(rest, fp, nav.margin, nav.apf.commit_clearance)

    def _shorter(self, t, robot, events) -> bool:
        """``[local] commit_shorter``: whether the local A* from ``robot`` to the local goal
        among the current footprints finds a path of at most ``commit_shorter`` × the length of
        the committed path's rest (an event says so)."""
        nav, st = self.nav, self.state
        pts, goal = st.local.points, st.local_goal
        rest = np.vstack([robot, pts[project_on_path(pts, robot)[0] + 1:]])
        left = float(np.sum(np.hypot(*np.diff(rest, axis=0).T)))
        if hypot(goal[0] - robot[0], goal[1] - robot[1]) > nav.apf.commit_shorter * left + 1e-9:
            return False  # a local A* path runs from the robot to the goal: none is that short
        predicted = footprint_cylinders(robot, nav.detection_radius, nav.footprints())[0]
        found = self._local_astar(robot, goal, predicted)
        if found is None or found.length > nav.apf.commit_shorter * left:
            return False
        events.append(Event(t, "local_plan", f"a local path of {found.length:.2f} m to the local "
                            f"goal, where the committed one has {left:.2f} m left: re-planning"))
        return True

    def _threatened(self, robot) -> bool:
        """Whether a footprint reaches within the influence range of the path ahead (up to the
        current local goal, or one detection radius of it)."""
        nav, route = self.nav, self.route
        fp = nav.nearby_footprints()
        if not len(fp):
            return False
        end = self._goal_index if self._goal_index is not None else local_goal(
            route.path, route.progress, robot, nav.detection_radius, np.empty((0, 3)))
        return comes_within(route.path[route.progress:end + 1], fp, nav.margin, nav.apf.influence)

    def _plan_local(self, t, robot, events) -> None:
        nav, route, st = self.nav, self.route, self.state
        for track in nav.tracks.tracks.values():
            track.answered = True
        rd = nav.detection_radius
        st.local_map = build_local_map(robot, rd, nav.static, nav.footprints())
        first = route.progress
        if nav.apf.local_goal == "forward" and self._goal_index is not None:
            first = max(first, self._goal_index)  # not behind this excursion's last local goal
        self._goal_index = local_goal(route.path, first, robot, rd, st.local_map.predicted,
                                      nav.margin)
        target = route.path[self._goal_index]
        obstacles, n_plain = nav.field_obstacles(st.local_map)
        lp = st.local = plan_local_path(robot, target, obstacles, nav.apf, nav.method.field,
                                        margin=nav.margin, bounds=nav.bounds, n_static=n_plain)
        self._from_astar = False
        if lp.status != "reached" and nav.apf.stall == "astar":
            found = self._local_astar(robot, target, st.local_map.predicted)
            if found is not None:
                events.append(Event(t, "local_plan", f"local field {lp.status} ({lp.reason}); "
                                    f"{found.reason}"))
                lp = st.local = found
                self._from_astar = True
        st.local_goal = target
        self._last_plan, st.mode = t, "local"
        self.local_plans += 1
        events.append(Event(t, "local_plan", (
            f"local plan #{self.local_plans} to node {self._goal_index} ({target[0]:.2f}, {target[1]:.2f}) "
            f"among {len(st.local_map.obstacles)} cylinders ({st.local_map.n_static} static): "
            f"{lp.status}, {lp.length:.2f} m")))
        start = lp.points
        if nav.apf.start == "aligned" and not nav.params.holonomic:
            start = followable_start(lp.points, robot, nav.yaw, nav.apf.align_distance)[0]
            self._aligning = True
        if lp.status == "reached":
            st.reference = np.vstack([start, route.path[self._goal_index + 1:]])
        elif self._threatened(robot):
            events.append(Event(t, "stuck", f"local plan #{self.local_plans}: {lp.reason}; "
                                "holding at its end"))
            st.reference = start
        else:  # the field is trapped by static obstacles only: the global path is safe
            events.append(Event(t, "stuck", f"local plan #{self.local_plans}: {lp.reason}; no "
                                "footprint near the global path ahead, following it"))
            self._to_global()

    def _local_astar(self, robot, target, predicted: np.ndarray) -> LocalPath | None:
        """``[local] stall = "astar"``: the improved A* (preset ``stall_planner``) from the robot
        to the local goal among every static cylinder (its grid may reach past the detection
        disc: the local goal lies at ≥ ``R_d``) and the ``predicted`` footprints (K, 3),
        ``stall_margin`` further from the static ones where that leaves a path."""
        nav, apf = self.nav, self.nav.apf
        return plan_local_astar_clear(robot, target, nav.static, predicted,
                                      nav.grid_map.terrain, nav.margin,
                                      with_planner(apf.stall_planner, nav.params.planner),
                                      margin=apf.stall_margin, radius=nav.detection_radius,
                                      spacing=apf.stall_spacing, bounds=nav.bounds)
