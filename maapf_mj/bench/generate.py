"""Seeded scenario generation with a feasibility gate, and the ``random`` suite's generator.

Every suite builds a scenario the same way: an *attempt* draws a TOML-shaped dict from a
generator seeded by ``(seed, attempt)``, :func:`~maapf_mj.scenario.parse_scenario` validates it
like a file, and :func:`check_feasible` asks the global planner whether the robot can get from
start to goal — on the static map, and again with every mover that comes to rest as a static
obstacle. A rejected attempt is retried with the next attempt number and its reason is kept
(:attr:`Generated.rejected`); when every attempt fails the suite raises
:class:`InfeasibleScenarioError` with all the reasons. Nothing infeasible is ever run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from maapf_mj.errors import PlanningError, ScenarioError
from maapf_mj.gridmap import Cylinder, GridMap
from maapf_mj.motion import BackAndForth, Linear, Polynomial, Replay, Waypoints
from maapf_mj.scenario import Scenario, parse_scenario

MAX_ATTEMPTS = 25
"""Attempts per scenario before a suite gives up on a seed."""

START_SAFE_TIME = 3.0
"""s: no mover may come near the robot's start before this time (no unavoidable collision)."""


class InfeasibleScenarioError(ScenarioError):
    """A generated scenario cannot be made feasible; the message gives the reason(s)."""


@dataclass(frozen=True)
class Generated:
    """A feasible generated scenario and how it was obtained."""

    scenario: Scenario
    reference_length: float
    """m, planar length of the shortest (traditional A*) path on the static map."""
    attempts: int
    """Attempts drawn, the accepted one included."""
    rejected: tuple[str, ...] = ()
    """Why each earlier attempt was rejected."""
    info: Mapping[str, Any] = field(default_factory=dict)
    """Suite-specific provenance (BARN world index, ETH/UCY scene and frame, …)."""


Attempt = Callable[[np.random.Generator, int], tuple[Scenario, float, dict[str, Any]]]
"""``(rng, attempt) -> (scenario, reference_length, info)``; raises ScenarioError to reject."""


def generate(label: str, seed: int, attempt: Attempt, max_attempts: int = MAX_ATTEMPTS) -> Generated:
    """Run ``attempt`` with generators seeded ``(seed, k)`` until one is accepted."""
    reasons: list[str] = []
    for k in range(max_attempts):
        try:
            scenario, length, info = attempt(np.random.default_rng([seed, k]), k)
        except ScenarioError as exc:
            reasons.append(str(exc))
            continue
        return Generated(scenario, length, k + 1, tuple(reasons), info)
    raise InfeasibleScenarioError(
        f"{label}: no feasible scenario in {max_attempts} attempts; last reason: {reasons[-1]}")


# --------------------------------------------------------------------------- feasibility


def path_length_xy(xyz: np.ndarray) -> float:
    """Planar length (m) of a polyline ``(K, ≥2)``."""
    return float(np.linalg.norm(np.diff(np.asarray(xyz)[:, :2], axis=0), axis=1).sum())


def shortest_path(grid_map: GridMap, start: tuple[float, float], goal: tuple[float, float],
                  where: str) -> np.ndarray:
    """The traditional A* path ``(K, 3)`` between two world points; InfeasibleScenarioError if none."""
    from maapf_mj.planning import TRADITIONAL, plan  # the planner is the judge of reachability

    try:
        s, g = grid_map.world_to_node(start), grid_map.world_to_node(goal)
        return plan(grid_map, s, g, TRADITIONAL).xyz
    except PlanningError as exc:
        raise InfeasibleScenarioError(f"{where}: {exc}") from None


def _resting_position(motion: Any) -> np.ndarray | None:
    """Where a motion comes to rest for good, or None if it keeps moving (or leaves)."""
    if isinstance(motion, Polynomial):
        return motion.position(motion.duration)
    if isinstance(motion, Linear) and motion.duration is not None:
        return motion.position(motion.duration)
    if isinstance(motion, Replay):
        return motion.end
    if isinstance(motion, Waypoints) and not motion.loop:
        return np.asarray(motion.points[-1], dtype=np.float64)
    if isinstance(motion, (Linear, BackAndForth, Waypoints)):
        return None
    raise TypeError(f"unknown motion {type(motion).__name__}")


def check_feasible(scenario: Scenario, *, min_distance: float) -> float:
    """Accept ``scenario`` or raise :class:`InfeasibleScenarioError` saying why.

    Checks: start and goal at least ``min_distance`` m apart; a path on the static map; no mover
    within reach of the start before :data:`START_SAFE_TIME`; no mover resting on the goal; a
    path with every resting mover added as a static cylinder. Returns the reference length (m).
    """
    where = scenario.name
    gap = math.dist(scenario.start, scenario.goal)
    if gap < min_distance:
        raise InfeasibleScenarioError(f"{where}: start and goal are {gap:.2f} m apart, "
                                      f"need ≥ {min_distance:.2f} m")
    length = path_length_xy(shortest_path(scenario.grid_map, scenario.start, scenario.goal, where))
    rr = scenario.robot.radius
    t_early = np.linspace(0.0, START_SAFE_TIME, 31)
    resting = []
    for m in scenario.movers:
        d = np.hypot(*(m.position(t_early) - np.asarray(scenario.start)).T)
        hits = d <= m.radius + rr
        if hits.any():
            raise InfeasibleScenarioError(
                f"{where}: mover '{m.name}' reaches the start at t = {t_early[hits.argmax()]:.1f} s")
        rest = _resting_position(m.motion)
        if rest is None:
            continue
        if math.dist(rest, scenario.goal) <= m.radius + rr:
            raise InfeasibleScenarioError(f"{where}: mover '{m.name}' comes to rest on the goal")
        if scenario.terrain.contains(*rest):
            resting.append(Cylinder(float(rest[0]), float(rest[1]), m.radius))
    if resting:
        gm = GridMap.from_cylinders(scenario.terrain, scenario.obstacles + tuple(resting), rr)
        if gm.clearance_at(np.asarray(scenario.goal)) <= rr:
            raise InfeasibleScenarioError(f"{where}: a mover comes to rest on the goal")
        shortest_path(gm, scenario.start, scenario.goal, f"{where} (movers at rest)")
    return length


# --------------------------------------------------------------------------- movers


def crossing_movers(rng: np.random.Generator, path_xy: np.ndarray, *, count: int,
                    speed: tuple[float, float], kinds: tuple[str, ...], radius: float,
                    robot_speed: float, span: tuple[float, float] = (0.25, 0.85)) -> list[dict]:
    """``[[movers]]`` tables that cross the robot's reference path, DynaBARN-style.

    Each mover is aimed at a point ``p`` of the path (at a fraction in ``span`` of its length)
    and timed to pass near ``p`` about when a robot at ``robot_speed`` gets there, crossing at
    45–135° to the path. Kinds: ``linear`` (straight, forever), ``back_and_forth`` (a 4–8 m
    shuttle through ``p``), ``polynomial`` (a random cubic curve through the crossing, as in
    DynaBARN, coming to rest at its end), ``waypoints`` (a looping 3–4 point patrol around ``p``).
    """
    seg = np.linalg.norm(np.diff(path_xy, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    movers = []
    for i in range(count):
        kind = str(rng.choice(kinds))
        v = float(rng.uniform(*speed))
        s = float(rng.uniform(*span)) * arc[-1]
        j = int(np.clip(np.searchsorted(arc, s), 1, len(arc) - 1))
        p = path_xy[j - 1] + (path_xy[j] - path_xy[j - 1]) * ((s - arc[j - 1]) / max(seg[j - 1], 1e-9))
        tangent = math.atan2(*(path_xy[j] - path_xy[j - 1])[::-1])
        ang = tangent + rng.choice([-1.0, 1.0]) * rng.uniform(math.pi / 4, 3 * math.pi / 4)
        u = np.array([math.cos(ang), math.sin(ang)])
        t_meet = s / robot_speed * float(rng.uniform(0.7, 1.3))
        if kind == "linear":
            motion = {"start": _pt(p - u * v * t_meet), "velocity": _pt(u * v)}
        elif kind == "back_and_forth":
            h = float(rng.uniform(2.0, 4.0))
            motion = {"a": _pt(p - u * h), "b": _pt(p + u * h), "speed": v}
        elif kind == "polynomial":
            motion = _bezier_motion(rng, p, u, v, t_meet)
        elif kind == "waypoints":
            angles = np.sort(rng.uniform(0, 2 * math.pi, int(rng.integers(3, 5))))
            r = rng.uniform(1.5, 3.0, angles.size)
            pts = p + np.stack([np.cos(angles), np.sin(angles)], axis=1) * r[:, None]
            motion = {"points": [_pt(q) for q in pts], "speed": v, "loop": True}
        else:
            raise ScenarioError(f"unknown mover kind {kind!r}")
        movers.append({"name": f"mover{i}", "radius": radius, "motion": {"kind": kind, **motion}})
    return movers


def _bezier_motion(rng: np.random.Generator, p: np.ndarray, u: np.ndarray, v: float,
                   t_meet: float) -> dict:
    """A cubic Bézier from ``p − u·D/2`` to ``p + u·D/2`` in ``T = D/v`` s, as power-basis
    polynomials in t; the inner control points bend it sideways by up to 30 % of ``D``."""
    d = float(np.clip(2 * v * t_meet, 3.0, 40.0))
    n = np.array([-u[1], u[0]])
    p0, p3 = p - u * d / 2, p + u * d / 2
    p1 = p0 + (p3 - p0) / 3 + n * rng.uniform(-0.3, 0.3) * d
    p2 = p0 + 2 * (p3 - p0) / 3 + n * rng.uniform(-0.3, 0.3) * d
    duration = d / v
    tau = np.array([p0, 3 * (p1 - p0), 3 * (p0 - 2 * p1 + p2), -p0 + 3 * p1 - 3 * p2 + p3])
    coeffs = tau / duration ** np.arange(4)[:, None]
    return {"x_coeffs": [float(c) for c in coeffs[:, 0]], "y_coeffs": [float(c) for c in coeffs[:, 1]],
            "duration": float(duration)}


def _pt(p: np.ndarray) -> list[float]:
    return [round(float(p[0]), 6), round(float(p[1]), 6)]


def episode_duration(reference_length: float, cruise_speed: float, factor: float) -> float:
    """Timeout (s): ``factor`` times the time to drive the reference path, plus 15 s."""
    return round(factor * reference_length / cruise_speed + 15.0, 1)


# --------------------------------------------------------------------------- the random suite


@dataclass(frozen=True, kw_only=True)
class RandomSuiteParams:
    """One difficulty level of the ``random`` suite (lengths m, speeds m/s)."""

    rows: int = 21
    cols: int = 21
    spacing: float = 1.0
    terrain_amplitude: float
    """Peak-to-valley height of seeded hills; 0 is flat."""
    terrain_length_scale: float = 3.0
    obstacle_density: float
    """Share of the map's nodes that carry a static cylinder."""
    obstacle_radius: float = 0.3
    movers: int
    mover_speed: tuple[float, float]
    mover_radius: float = 0.4
    motion_kinds: tuple[str, ...]
    min_separation: float = 0.6
    """Start and goal at least this share of the map diagonal apart."""
    time_factor: float = 3.0
    """Timeout = time_factor × reference length / cruise speed + 15 s."""


RANDOM_LEVELS: dict[str, RandomSuiteParams] = {
    "easy": RandomSuiteParams(terrain_amplitude=0.0, obstacle_density=0.08, movers=2,
                              mover_speed=(0.1, 0.3), motion_kinds=("linear", "back_and_forth")),
    "medium": RandomSuiteParams(terrain_amplitude=2.0, obstacle_density=0.15, movers=4,
                                mover_speed=(0.2, 0.5),
                                motion_kinds=("linear", "back_and_forth", "polynomial")),
    "hard": RandomSuiteParams(terrain_amplitude=4.0, obstacle_density=0.21, movers=6,
                              mover_speed=(0.3, 0.7),
                              motion_kinds=("linear", "back_and_forth", "polynomial", "waypoints")),
}


def random_scenario(seed: int, params: RandomSuiteParams, *, name: str = "random",
                    max_attempts: int = MAX_ATTEMPTS) -> Generated:
    """A seeded random scene: hills, random cylinders, movers crossing the reference path."""
    p = params
    sx, sy = (p.cols - 1) * p.spacing, (p.rows - 1) * p.spacing
    diag = math.hypot(sx, sy)
    label = f"{name}-{seed}"

    def attempt(rng: np.random.Generator, k: int):
        flip_x, flip_y = rng.integers(0, 2, size=2)
        corner = rng.uniform(0.5, 2.5, size=(2, 2))
        start = np.array([corner[0, 0], corner[0, 1]])
        goal = np.array([sx - corner[1, 0], sy - corner[1, 1]])
        if flip_x:
            start[0], goal[0] = sx - start[0], sx - goal[0]
        if flip_y:
            start[1], goal[1] = sy - start[1], sy - goal[1]
        terrain = ({"kind": "hills", "amplitude": p.terrain_amplitude,
                    "length_scale": p.terrain_length_scale, "seed": int(rng.integers(2**31))}
                   if p.terrain_amplitude > 0 else {"kind": "flat"})
        raw: dict[str, Any] = {
            "name": f"{label}.{k}", "start": _pt(start), "goal": _pt(goal),
            "map": {"rows": p.rows, "cols": p.cols, "spacing": p.spacing, "terrain": terrain,
                    "obstacles": {"radius": p.obstacle_radius, "random": {
                        "count": round(p.obstacle_density * p.rows * p.cols),
                        "seed": int(rng.integers(2**31)), "keep_clear": 1.5}}},
        }
        static = parse_scenario(raw)
        min_distance = p.min_separation * diag
        path = shortest_path(static.grid_map, static.start, static.goal, static.name)
        raw["movers"] = crossing_movers(
            rng, path[:, :2], count=p.movers, speed=p.mover_speed, kinds=p.motion_kinds,
            radius=p.mover_radius, robot_speed=static.robot.cruise_speed)
        length = path_length_xy(path)
        raw["sim"] = {"duration": episode_duration(length, static.robot.cruise_speed, p.time_factor)}
        scenario = parse_scenario(raw)
        return scenario, check_feasible(scenario, min_distance=min_distance), {}

    return generate(label, seed, attempt, max_attempts)
