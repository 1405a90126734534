"""The MAAPF fusion (``MAAPF_SPEC.md`` §5, paper §2.4, Fig. 4) as a simulator-independent
component: :class:`Navigator`.

A runner (the point plant, the MuJoCo robot) calls :meth:`Navigator.update` every control tick
with the time, the robot's position and the movers its sensor saw at this tick; the navigator
answers with the path to track (:class:`NavOutput`). What it does depends on the method
(:data:`METHODS`):

- **global planner + local field** (``maapf``, ``astar+apf``, ``astar+escape``, ``trad+apf``):
  follow the global path. When a mover is detected (as soon as its predictor has two
  sightings), and again every ``replan_period`` while a tracked mover's footprint reaches the
  path ahead, predict every tracked mover, build the local map
  (:mod:`~maapf_mj.local.localmap`), pick the local goal, integrate the field from the robot to
  it and track that local path; at the local goal rejoin the global path. A local path trapped
  by static obstacles alone (no footprint near the path ahead) hands back to the global path; a
  trapped one among footprints is followed to its end and replanned every ``replan_period``.
- **global planner only** (``astar``): follow the global path whatever comes.
- **field only** (``apf``, ``apf-conventional``, ``apf-escape``): the paper's APF, reactive: one
  integration ``P ← P + λF/|F|`` towards the goal runs for the whole episode
  (:class:`~maapf_mj.local.apf.FieldStepper`, so trap detection and the escape manoeuvre see the
  robot's real history); it takes a step, among the static obstacles within ``R_d`` and the
  movers where they were last seen, whenever the robot has come within λ of its head.

Every mover gets one online predictor per name in :data:`PREDICTOR_NAMES`: the configured one
drives the local map, the others run in shadow so that every prediction is visible and
comparable (:attr:`NavOutput.predictions`). The navigator also declares the episode **stuck**
when the robot's best distance to the goal has not improved by ``stuck_progress`` in
``stuck_time`` seconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from maapf_mj.episode import Event, Forces
from maapf_mj.errors import MaapfError, PredictionError
from maapf_mj.gridmap import GridMap, cylinder_array
from maapf_mj.local.apf import ApfParams, FieldStepper, LocalPath, field_forces, plan_local_path
from maapf_mj.local.localmap import LocalMap, build_local_map, local_goal
from maapf_mj.prediction.config import PredictionConfig
from maapf_mj.scenario import Scenario, SensorConfig

_MAX_STEPS_PER_TICK = 10
_TRAIL = 200
"""Reactive methods report the last this many integration points as their local path."""

PREDICTOR_NAMES: tuple[str, ...] = ("ar", "kf", "pf", "cv")
"""Every predictor runs on every detected mover; the configured one drives the local map."""


class MethodError(MaapfError):
    """An unknown method or predictor name."""


@dataclass(frozen=True, kw_only=True)
class MethodSpec:
    """What a navigation method is made of."""

    name: str
    global_planner: Literal["improved", "traditional", "none"]
    local_field: Literal["improved", "conventional", "escape", "none"]
    uses_prediction: bool
    description: str

    @property
    def reactive(self) -> bool:
        """Field only: no global path, the field is integrated towards the goal every scan."""
        return self.global_planner == "none"


def _method(name, global_planner, local_field, uses_prediction, description) -> MethodSpec:
    return MethodSpec(name=name, global_planner=global_planner, local_field=local_field,
                      uses_prediction=uses_prediction, description=description)


METHODS: dict[str, MethodSpec] = {m.name: m for m in (
    _method("maapf", "improved", "improved", True,
            "improved A* + predicted local map + improved APF (the paper's MAAPF)"),
    _method("astar", "improved", "none", False, "improved A* alone: follows its path blindly"),
    _method("apf", "none", "improved", False, "improved APF alone, reactive, towards the goal"),
    _method("apf-conventional", "none", "conventional", False,
            "conventional (Khatib) APF alone, reactive"),
    _method("apf-escape", "none", "escape", False, "APF with escape force alone, reactive"),
    _method("astar+apf", "improved", "conventional", True,
            "improved A* + predicted local map + conventional APF"),
    _method("astar+escape", "improved", "escape", True,
            "improved A* + predicted local map + APF with escape force"),
    _method("trad+apf", "traditional", "improved", True,
            "traditional A* + predicted local map + improved APF"),
)}
"""Method name → :class:`MethodSpec`, the ``--method`` choices."""


def method_spec(name: str) -> MethodSpec:
    try:
        return METHODS[name]
    except KeyError:
        raise MethodError(f"unknown method {name!r} (choose from {', '.join(METHODS)})") from None


@dataclass(frozen=True)
class NavOutput:
    """What the navigator wants at one tick. Arrays in metres, xy.

    ``reference_path`` (K, 2) is the path to track from the robot on (the global path's
    remainder, or the local path followed by the global path after the local goal).
    ``predictions`` / ``prediction_times``: predictor → mover → ``(H, 2)`` positions /
    ``(H,)`` absolute times of the latest prediction of each tracked mover.
    """

    mode: Literal["global", "local"]
    reference_path: np.ndarray
    local_goal: np.ndarray | None
    local_path: np.ndarray | None
    local_obstacles: np.ndarray | None
    forces: Forces | None
    predictions: Mapping[str, Mapping[str, np.ndarray]]
    events: tuple[Event, ...]
    prediction_times: Mapping[str, Mapping[str, np.ndarray]] = field(default_factory=dict)
    local_status: str | None = None
    """Status of the current local path (reached / stuck / collided / limit), if any."""
    stuck: bool = False
    """The navigator gave up: no progress towards the goal for ``stuck_time``."""


@dataclass
class _Track:
    """A detected mover: its latest observation and its predictors."""

    radius: float
    last_seen: float
    xy: np.ndarray
    predictors: dict[str, Any]
    predictions: dict[str, Any] = field(default_factory=dict)
    predicted_at: float = -math.inf
    answered: bool = False
    """A local plan has taken this detection into account."""


class Navigator:
    """The MAAPF fusion logic for one episode (stateful; build a new one per episode).

    ``global_path`` (K, 2) xy (m) from the start to ``goal`` — ``None`` for a reactive method.
    ``predictor`` names the predictor that drives the local map (default: the scenario's).
    ``seed`` seeds the stochastic predictors.
    """

    def __init__(self, grid_map: GridMap, global_path: np.ndarray | None, goal, *,
                 method: str = "maapf", apf: ApfParams = ApfParams(),
                 sensor: SensorConfig = SensorConfig(),
                 prediction: PredictionConfig = PredictionConfig(),
                 predictor: str | None = None, seed: int = 0) -> None:
        self.method = method_spec(method)
        self.predictor = predictor or prediction.predictor
        if self.predictor not in PREDICTOR_NAMES:
            raise MethodError(f"unknown predictor {self.predictor!r} (choose from "
                              f"{', '.join(PREDICTOR_NAMES)})")
        self.apf, self.sensor, self.prediction, self.seed = apf, sensor, prediction, seed
        self.grid_map = grid_map
        self.margin = grid_map.robot_radius
        self.static = cylinder_array(grid_map.obstacles)
        sx, sy = grid_map.terrain.size_xy
        self.bounds = ((0.0, 0.0), (sx, sy))
        """Local paths stay on the map (the node grid's extent, where goals may lie)."""
        self.goal = np.asarray(goal, dtype=np.float64).reshape(2)
        if self.method.reactive:
            self.path = None
        else:
            if global_path is None or len(global_path) < 1:
                raise MethodError(f"method {self.method.name!r} needs a global path")
            self.path = np.asarray(global_path, dtype=np.float64).reshape(-1, 2)
            seg = np.hypot(*np.diff(self.path, axis=0).T)
            self._arc_left = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
            """Arc length (m) from each node of the global path to its end."""
        self._tracks: dict[str, _Track] = {}
        self._n_tracked = 0
        self._progress = 0
        self._window = max(2, int(math.ceil(2 * sensor.detection_radius / grid_map.spacing)))
        self._mode: Literal["global", "local"] = "local" if self.method.reactive else "global"
        self._reference = self.path if self.path is not None else self.goal[None]
        self._local: LocalPath | None = None
        self._stepper: FieldStepper | None = None
        self._trap_at: np.ndarray | None = None
        self._local_map: LocalMap | None = None
        self._goal_index: int | None = None
        self._last_plan = -math.inf
        self._best_left = np.full(2, np.inf)
        self._improved_at = 0.0
        self._stuck = False
        self.local_plans = 0

    @classmethod
    def from_scenario(cls, scenario: Scenario, *, method: str = "maapf",
                      predictor: str | None = None, seed: int = 0) -> Navigator:
        """A navigator for ``scenario``; plans the method's global path on its static map."""
        spec = method_spec(method)
        path = None if spec.reactive else global_path(scenario, spec.global_planner)
        return cls(scenario.grid_map, path, scenario.goal, method=method, apf=scenario.local,
                   sensor=scenario.sensor, prediction=scenario.prediction,
                   predictor=predictor, seed=seed)

    # ----------------------------------------------------------------------- the tick

    def update(self, t: float, robot_xy, observations: Mapping[str, tuple[Any, float]]) -> NavOutput:
        """Advance to time ``t`` (s) with the robot at ``robot_xy`` (m) and the movers seen at
        this tick, ``name → (xy (2,), radius)`` (empty when nothing was seen or no scan ran)."""
        robot = np.asarray(robot_xy, dtype=np.float64).reshape(2)
        events: list[Event] = []
        self._observe(t, observations, events)
        self._predict(t)
        if self.path is not None:
            self._advance_progress(robot)
        self._check_progress(t, robot, events)
        if not self._stuck and self.method.local_field != "none":
            if self.method.reactive:
                self._reactive(t, robot, events)
            else:
                self._fusion(t, robot, events)
        return self._output(robot, events)

    def _observe(self, t, observations, events) -> None:
        for name, (xy, radius) in observations.items():
            xy = np.asarray(xy, dtype=np.float64).reshape(2)
            track = self._tracks.get(name)
            if track is None:
                track = self._tracks[name] = _Track(float(radius), t, xy, self._predictors())
                events.append(Event(t, "detected", f"{name} detected at ({xy[0]:.2f}, {xy[1]:.2f})", name))
            track.last_seen, track.xy, track.radius = t, xy, float(radius)
            for p in track.predictors.values():
                p.observe(t, xy)
        for name in [n for n, tr in self._tracks.items() if t - tr.last_seen > self.apf.track_timeout]:
            del self._tracks[name]

    def _predictors(self) -> dict[str, Any]:
        from maapf_mj.prediction.registry import predictor_from_config

        self._n_tracked += 1
        return {name: predictor_from_config(self.prediction, name, seed=int(
            np.random.SeedSequence([self.seed, self._n_tracked, i]).generate_state(1)[0]))
            for i, name in enumerate(PREDICTOR_NAMES)}

    def _predict(self, t: float) -> None:
        for track in self._tracks.values():
            if track.last_seen < track.predicted_at + self.prediction.dt - 1e-9:
                continue  # nothing new enough to refresh the prediction with
            preds = {}
            for name, p in track.predictors.items():
                try:
                    preds[name] = p.predict(self.prediction.horizon)
                except PredictionError:
                    pass  # too few observations yet
            if preds:
                track.predictions, track.predicted_at = preds, track.last_seen

    def _footprints(self) -> dict[str, tuple[np.ndarray, float]]:
        """Mover → (positions, radius) that the local map treats as static cylinders."""
        out = {}
        for name, track in self._tracks.items():
            pos = [track.xy[None]]
            if self.method.uses_prediction:
                pred = track.predictions.get(self.predictor) or track.predictions.get("cv")
                if pred is not None:
                    pos.append(pred.positions)
            out[name] = (np.vstack(pos), track.radius)
        return out

    def _advance_progress(self, robot: np.ndarray) -> None:
        """``_progress``: the nearest node within a window ahead (never decreases);
        ``_path_left``: the arc length (m) from the robot's projection on the path to its end."""
        lo = self._progress
        nodes = self.path[lo:lo + self._window + 1]
        self._progress = lo + int(np.argmin(np.hypot(*(nodes - robot).T)))
        lo = max(self._progress - 1, 0)  # the segments into and out of the progress node on
        nodes = self.path[lo:lo + self._window + 1]
        if len(nodes) < 2:
            self._path_left = 0.0
            return
        a, b = nodes[:-1], nodes[1:]
        ab = b - a
        frac = np.clip(np.sum((robot - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0, 1)
        foot = a + frac[:, None] * ab
        i = int(np.argmin(np.hypot(*(foot - robot).T)))
        self._path_left = float(self._arc_left[lo + i + 1] + np.hypot(*(b[i] - foot[i])))

    def _check_progress(self, t, robot, events) -> None:
        """Progress is getting ``stuck_progress`` closer to the goal, straight or along the
        global path (which may lead away from it for a while)."""
        rho = float(np.hypot(*(self.goal - robot)))
        left = np.array([rho, self._path_left if self.path is not None else rho])
        better = ~np.isfinite(self._best_left) | (left <= self._best_left - self.apf.stuck_progress)
        if better.any():
            self._best_left[better], self._improved_at = left[better], t
        elif not self._stuck and t - self._improved_at > self.apf.stuck_time:
            self._stuck = True
            events.append(Event(t, "stuck", f"no progress of {self.apf.stuck_progress:g} m "
                                f"towards the goal in {self.apf.stuck_time:g} s"))

    # ----------------------------------------------------------------------- the methods

    def _reactive(self, t, robot, events) -> None:
        """The paper's APF: one persistent integration whose head the robot chases; a step is
        taken (among the obstacles as they are now) whenever the robot has come within λ of it."""
        if self._stepper is None:
            self._stepper = FieldStepper(robot, self.apf, self.method.local_field, margin=self.margin,
                                        bounds=self.bounds)
        st = self._stepper
        tol = self.apf.goal_tolerance
        if np.hypot(*(st.point - robot)) < self.apf.step and np.hypot(*(self.goal - st.point)) > tol:
            self._local_map = build_local_map(robot, self.sensor.detection_radius, self.static,
                                              self._footprints())
        for _ in range(_MAX_STEPS_PER_TICK):
            head = st.point
            if np.hypot(*(head - robot)) >= self.apf.step or np.hypot(*(self.goal - head)) <= tol:
                break
            nxt, _, trap = st.propose(self.goal, self._local_map.obstacles)
            if trap and (self._trap_at is None
                         or np.hypot(*(head - self._trap_at)) > 2 * self.apf.stuck_displacement):
                self._trap_at = head  # one event per trap, not one per stuck_window steps in it
                events.append(Event(t, "stuck", f"{self.method.local_field} APF: {trap}"
                                    + (", escaping" if st.escaping else "")))
            if np.array_equal(nxt, head):
                break
            st.accept(nxt)
        if np.hypot(*(self.goal - st.point)) <= tol and not np.array_equal(st.point, self.goal):
            st.accept(self.goal)
        trail = np.array(st.points[-_TRAIL:])
        self._local = LocalPath(trail, "reached" if np.array_equal(st.point, self.goal) else "limit",
                                "reactive integration")
        self._reference = np.vstack([robot, st.point])
        self._goal_index = None

    def _fusion(self, t, robot, events) -> None:
        if self._mode == "local" and self._goal_index is not None and (
                self._progress >= self._goal_index
                or np.hypot(*(self.path[self._goal_index] - robot)) <= self.apf.goal_tolerance):
            self._progress = max(self._progress, self._goal_index)
            self._mode, self._local, self._local_map = "global", None, None
            self._reference = self.path[self._progress:]
            x, y = self.path[self._goal_index]
            events.append(Event(t, "rejoined", f"rejoined the global path at node "
                                f"{self._goal_index} ({x:.2f}, {y:.2f})"))
            self._goal_index = None
        fresh = [tr for tr in self._tracks.values() if not tr.answered]
        due = t - self._last_plan >= self.apf.replan_period - 1e-9
        if self.method.uses_prediction and any(not tr.predictions for tr in fresh):
            pass  # a new detection is answered once its prediction exists (second sighting)
        elif fresh or (due and self._tracks and self._threatened(robot)) or (
                due and self._local is not None and self._local.status != "reached"):
            self._plan_local(t, robot, events)
        if self._mode == "global":
            self._reference = self.path[self._progress:]

    def _threatened(self, robot) -> bool:
        """Whether a footprint reaches within the influence range of the path ahead (up to the
        current local goal, or one detection radius of it)."""
        fp = build_local_map(robot, self.sensor.detection_radius, np.empty((0, 3)),
                             self._footprints()).obstacles
        if not len(fp):
            return False
        end = self._goal_index if self._goal_index is not None else local_goal(
            self.path, self._progress, robot, self.sensor.detection_radius, np.empty((0, 3)))
        ahead = self.path[self._progress:end + 1]
        d = np.hypot(ahead[:, None, 0] - fp[None, :, 0], ahead[:, None, 1] - fp[None, :, 1])
        return bool(np.any(d - fp[None, :, 2] - self.margin <= self.apf.influence))

    def _plan_local(self, t, robot, events) -> None:
        for track in self._tracks.values():
            track.answered = True
        fps = self._footprints()
        rd = self.sensor.detection_radius
        self._local_map = build_local_map(robot, rd, self.static, fps)
        self._goal_index = local_goal(self.path, self._progress, robot, rd,
                                      self._local_map.predicted, self.margin)
        target = self.path[self._goal_index]
        self._local = plan_local_path(robot, target, self._local_map.obstacles, self.apf,
                                      self.method.local_field, margin=self.margin,
                                      bounds=self.bounds)
        self._last_plan, self._mode = t, "local"
        self.local_plans += 1
        lp = self._local
        events.append(Event(t, "local_plan", (
            f"local plan #{self.local_plans} to node {self._goal_index} ({target[0]:.2f}, {target[1]:.2f}) "
            f"among {len(self._local_map.obstacles)} cylinders ({self._local_map.n_static} static): "
            f"{lp.status}, {lp.length:.2f} m")))
        if lp.status == "reached":
            self._reference = np.vstack([lp.points, self.path[self._goal_index + 1:]])
        elif self._threatened(robot):
            events.append(Event(t, "stuck", f"local plan #{self.local_plans}: {lp.reason}; "
                                "holding at its end"))
            self._reference = lp.points
        else:  # the field is trapped by static obstacles only: the global path is safe
            events.append(Event(t, "stuck", f"local plan #{self.local_plans}: {lp.reason}; no "
                                "footprint near the global path ahead, following it"))
            self._mode, self._local, self._local_map, self._goal_index = "global", None, None, None
            self._reference = self.path[self._progress:]

    # ----------------------------------------------------------------------- output

    def _output(self, robot, events) -> NavOutput:
        predictions: dict[str, dict[str, np.ndarray]] = {n: {} for n in PREDICTOR_NAMES}
        times: dict[str, dict[str, np.ndarray]] = {n: {} for n in PREDICTOR_NAMES}
        for mover, track in self._tracks.items():
            for name, pred in track.predictions.items():
                predictions[name][mover] = pred.positions
                times[name][mover] = pred.times
        local_goal_xy = forces = None
        if self._local is not None:
            local_goal_xy = self.goal if self._goal_index is None else self.path[self._goal_index]
            f = field_forces(robot, local_goal_xy, self._local_map.obstacles, self.apf,
                             self.method.local_field, margin=self.margin)
            forces = Forces(f.attractive, f.repulsive, f.total)
        return NavOutput(
            mode=self._mode, reference_path=self._reference, local_goal=local_goal_xy,
            local_path=None if self._local is None else self._local.points,
            local_obstacles=None if self._local_map is None else self._local_map.obstacles,
            forces=forces, predictions=predictions, events=tuple(events),
            prediction_times=times,
            local_status=None if self._local is None else self._local.status, stuck=self._stuck)


def global_path(scenario: Scenario, planner: str) -> np.ndarray:
    """The ``planner`` (improved / traditional) A* path (K, 2) xy (m) of ``scenario``'s static
    map from its start to its goal (exact start and goal points at the ends)."""
    from maapf_mj.planning import plan
    from maapf_mj.planning.presets import with_planner

    gm = scenario.grid_map
    result = plan(gm, gm.world_to_node(scenario.start), gm.world_to_node(scenario.goal),
                  with_planner(planner, scenario.planner))
    xy = np.array(result.xyz[:, :2], dtype=np.float64)
    start, goal = np.asarray(scenario.start), np.asarray(scenario.goal)
    if not np.allclose(xy[0], start):
        xy = np.vstack([start, xy])
    if not np.allclose(xy[-1], goal):
        xy = np.vstack([xy, goal])
    return xy
