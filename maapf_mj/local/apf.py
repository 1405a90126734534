"""Artificial potential fields (``docs/spec.md`` §4): improved, conventional, escape-force.

The robot is a point ``P`` in the plane heading for a goal ``P_t``; ``ρ = |P − P_t|``.
Obstacles are cylinders ``(K, 3)`` of ``x, y, radius`` (m). ``D_k`` is the distance from ``P``
to obstacle ``k``'s surface *minus* ``margin`` (the robot's radius, so that ``D_k`` is the gap
between the robot's footprint and the obstacle), clipped below at
:data:`~maapf_mj.gridmap.DMIN_FLOOR`. Only obstacles with ``D_k ≤ r`` act.

Fields (all forces in the potential's units per metre, planar):

- **improved** (eqs. 17–20): ``F_att = ε (P_t − P)`` if ``ρ ≤ l`` else ``l ε (P_t − P)/ρ``;
  ``F_rep,k = η (1/D_k − 1/r) ρ²/D_k² n_k + η (1/D_k − 1/r)² (P_t − P)``, the negative gradient
  of ``U_rep,k = ½ η (1/D_k − 1/r)² ρ²``; both vanish at the goal. The goal-guidance factor
  ``ρ²`` generalises to ``g(ρ) = (ρ/L)^n`` (``goal_exponent`` n, ``goal_length`` L; the
  paper's n = 2, L = 1 m): ``U_rep,k = ½ η (1/D_k − 1/r)² g`` and
  ``F_rep,k = η (1/D_k − 1/r) g/D_k² n_k + ½ η (1/D_k − 1/r)² n (ρ/L)^(n−1)/L (P_t − P)/ρ``,
  still its exact negative gradient; n = 0 is the conventional repulsion.
- **conventional** (Khatib): ``F_att = ε (P_t − P)``, ``F_rep,k = η (1/D_k − 1/r)/D_k² n_k``.
- **escape**: conventional, plus — while the local planner has found itself trapped — a force of
  ``escape_gain · |F_att|`` perpendicular to the attraction (see :func:`plan_local_path`).

:func:`plan_local_path` integrates ``P ← P + λ F/|F|`` into a :class:`LocalPath`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from maapf_mj.gridmap import DMIN_FLOOR
from maapf_mj.methods import FIELD_KINDS
from maapf_mj.planning.presets import PLANNERS
from maapf_mj.validation import require_non_negative, require_positive

FieldKind = Literal["improved", "conventional", "escape"]
PathStatus = Literal["reached", "stuck", "collided", "limit"]
Bounds = tuple[tuple[float, float], tuple[float, float]]
"""``((x_min, y_min), (x_max, y_max))`` of the box a local path must stay in (m)."""


@dataclass(frozen=True, kw_only=True)
class ApfParams:
    """``[local]``: gains and integration settings of the local planner, and the navigator's
    replanning and stuck rules (lengths in m, times in s)."""

    attract_gain: float = 1.0
    """ε (eqs. 17–18)."""
    repulse_gain: float = 1.0
    """η (eqs. 19–20)."""
    influence: float = 1.5
    """Repulsion influence range ``r`` (m), measured from the robot's footprint."""
    attract_threshold: float = 2.0
    """``l``: beyond this distance to the goal the attraction is bounded by ``l·ε``."""
    goal_exponent: float = 2.0
    """``n`` of the goal-guidance factor ``(ρ/L)^n`` of the improved repulsion (eqs. 19–20:
    2). With the local goal ``R_d`` = 5 m away, n = 2 multiplies the static repulsion by up to
    25, which turns the gaps the global path goes through into local minima; n = 0 removes the
    factor (the repulsion is then the conventional one, the attraction stays bounded)."""
    goal_length: float = 1.0
    """``L`` (m) that normalises ``ρ`` in ``(ρ/L)^n`` (the paper: none, i.e. 1 m); e.g. the
    detection radius makes the factor ≤ 1 anywhere on the local map."""
    mover_exponent: float | None = None
    """``n`` of the goal-guidance factor for the predicted footprints alone (``None``:
    ``goal_exponent``, one factor for every obstacle, as the paper has it): e.g. the paper's
    2 for movers with 0 for the static cylinders, a stronger push from people where the
    static gaps stay open. The field is then the sum of the two obstacle sets' fields, each
    the exact gradient of its potential."""
    mover_exponent_movers: Literal["all", "faster"] = "all"
    """Whose footprints take ``mover_exponent``: ``all`` movers', or only those of movers
    ``faster`` than the robot's cruise speed (their detections' velocity; the local plan can
    outrun the others, whose footprints then take ``goal_exponent`` as the static cylinders do)."""
    mover_exponent_holonomic: bool = True
    """Whether ``mover_exponent`` applies on a holonomic plant too (the point robot); false:
    only on a heading-bound one (the MuJoCo differential drive), which has to turn before it
    can step aside and so gains most from an earlier, stronger push."""
    step: float = 0.1
    """λ: integration step (m)."""
    goal_tolerance: float = 0.2
    """A path (and an episode) has reached its goal within this distance (m)."""
    max_steps: int = 2000
    """Step limit of one local path."""
    stuck_window: int = 20
    """``w``: a local path is trapped when its net displacement over the last ``w`` steps …"""
    stuck_displacement: float = 0.25
    """… is below ``δ`` (m) (oscillation or a crawl), or when ``|F|`` is below ``force_floor``."""
    force_floor: float = 1e-6
    """``|F|`` below this is a local minimum (equilibrium of the forces)."""
    escape_gain: float = 1.0
    """Escape force magnitude as a multiple of ``|F_att|``."""
    max_escapes: int = 5
    """Escape manoeuvres one local path may start before it is declared stuck."""
    replan_period: float = 1.0
    """s: while movers are tracked the navigator replans its local path this often (fusion
    methods) — reactive, APF-only methods replan at every sensor scan."""
    track_timeout: float = 1.0
    """s: a mover unseen for this long is dropped (its predictors restart when it reappears)."""
    stuck_time: float = 20.0
    """s: an episode is stuck when the robot's best distance to the goal has not improved …"""
    stuck_progress: float = 0.5
    """… by this much (m) for ``stuck_time`` seconds."""
    # The navigator's mechanisms (issue 10); the defaults are the paper's MAAPF, ``maapf+``
    # sets the improved values (``maapf_mj.methods``), docs/local.md has the numbers.
    stall: Literal["hold", "astar"] = "hold"
    """What the navigator does when a local field path ends trapped: ``hold`` (the paper:
    follow it to its end, re-plan every ``replan_period``; the global path when only static
    obstacles trapped it) or ``astar``: the improved A* on the local map (static cylinders and
    the predicted footprints blocked) to the local goal, ``hold`` when that has no path."""
    stall_planner: str = "f123"
    """Cost preset of the local A* (``maapf_mj.planning.PLANNERS``; f123 = length, proximity,
    smoothness: the node-state kernel, ~4 ms on a 10 m map at 0.1 m, see
    ``benchmarks/bench_local_astar.py``)."""
    stall_spacing: float = 0.1
    """Node spacing (m) of the local A*'s grid."""
    stall_margin: float = 0.0
    """m of clearance the local A* keeps from the static cylinders beyond the robot's radius
    where it can (planned again without it when that leaves no path): room for a tracker
    that does not follow the path exactly (the MuJoCo differential drive's pure pursuit cuts
    corners by a few centimetres), where the robot's radius alone leaves none."""
    rejoin: Literal["progress", "distance"] = "progress"
    """When a local plan hands back to the global path: ``progress`` (the paper, as read: the
    robot's progress index reached the local goal's node) or ``distance``: that, and the robot
    is within ``rejoin_distance`` of the global path."""
    rejoin_distance: float = 1.0
    """m, for ``rejoin = "distance"``."""
    recover_time: float = 0.0
    """s without progress towards the goal after which the navigator plans its global path
    again, from where the robot is, on the static map, with the method's global planner, and
    follows the new one (a recovery: the paper plans once; 0: never). At most once per
    ``recover_time`` s; the stuck clock (``stuck_time``) runs on."""
    local_goal: Literal["nearest", "forward"] = "nearest"
    """Where each local plan's goal lies on the global path: ``nearest`` (the paper, as read:
    the first node past the progress index at ``R_d`` from the robot and outside every
    footprint) or ``forward``: the same, but never behind the last local goal of the same
    excursion from the global path (the first node at ``R_d`` changes as the robot moves about
    off the path, and can be one before the goal it was heading for)."""
    footprints: Literal["chain", "space-time"] = "chain"
    """Which predicted positions become local-map obstacles: ``chain`` (the paper: every one)
    or ``space-time``: only those the robot could be near at their predicted time
    (:func:`maapf_mj.local.localmap.reachable`)."""
    footprint_margin: float = 0.5
    """m added to the robot's reach for ``space-time`` footprints (prediction error)."""
    speed_margin: float = 0.0
    """s: a mover's footprints grow by its predicted speed times this (a fast mover gets a
    wider berth; the paper: 0)."""
    commit: bool = False
    """Keep a local A* path (``stall = "astar"``) until a footprint blocks it (comes within
    ``commit_clearance`` of its rest) or it is done, instead of replacing it every
    ``replan_period`` by another detour (the paper: replace)."""
    commit_clearance: float = 0.1
    """m of clearance below which a footprint blocks the committed local path."""
    commit_shorter: float = 0.0
    """While a committed local path is clear (``commit``), once every ``replan_period`` the
    local A* is run again from the robot to the same local goal among the current footprints;
    when the path it finds is at most this fraction of the committed path's rest, the navigator
    re-plans as it would without ``commit`` (0: never). A detour chosen around movers that
    have since walked on is then dropped; a fraction below 1 keeps the commitment's point: a
    switch at least shortens the way left by that factor, so detours cannot alternate."""
    start: Literal["as-planned", "aligned"] = "as-planned"
    """Where a new local path starts: ``as-planned`` (the paper: the tracker is handed the
    planned points, which may begin behind the robot or at a sharp angle to its heading) or
    ``aligned``: cut to start at the robot's position (the points before its projection dropped)
    and, while the bearing to the point ``align_distance`` along it exceeds ``align_tolerance``,
    turn on the spot towards it first (a twist ``(0, ω)``) — a differential drive's footprint
    then never swings wide of the path (:func:`maapf_mj.local.route.followable_start`)."""
    align_distance: float = 0.8
    """m along the new local path of the point the heading must face (``start = "aligned"``)."""
    align_tolerance: float = 0.35
    """rad, the bearing to that point below which tracking starts (``start = "aligned"``)."""
    give_way: bool = False
    """Give way to movers (the paper: never): every tick, when a tracked mover's forecast comes
    within ``give_way_clearance`` of the robot's planned motion over the next
    ``give_way_horizon`` s, make instead the candidate motion (stop, back off, a straight line in
    some heading or a twist) that keeps that clearance and ends nearest to the planned one
    (:func:`maapf_mj.local.giveway.give_way`)."""
    give_way_horizon: float = 2.0
    """s of the robot's planned motion checked against the movers' forecast (``give_way``)."""
    give_way_clearance: float = 0.2
    """m between the footprints below which a mover threatens the planned motion (``give_way``)."""
    give_way_forecast: Literal["predictor", "latest-velocity"] = "predictor"
    """Where ``give_way`` expects the movers: ``predictor`` (the navigator's forecast: the
    latest observation, then the configured predictor's positions, refreshed once per
    ``[prediction] dt``) or ``latest-velocity``: from the latest observation on at the constant
    velocity fitted to the detections of the last ``give_way_window`` s (at the sensor's rate,
    so a mover that turns is seen to within a scan or two;
    :func:`maapf_mj.local.sampling.latest_velocity_forecast`). The local map and the
    predictors are not affected."""
    give_way_window: float = 0.5
    """s of detections (up to the latest) the ``latest-velocity`` forecast fits a velocity to."""
    give_way_movers: Literal["faster", "all"] = "faster"
    """Which movers ``give_way`` steps aside for: ``faster`` (those forecast faster than the
    robot's cruise speed; the local plan keeps clear of the others) or ``all`` (a slow mover
    too, which walks into a robot that holds or waits in a narrow passage)."""
    give_way_slow_time: float = 0.0
    """s: ``give_way`` also steps aside for a mover slower than the robot when its planned
    motion is forecast to touch it within this time (0: never — slower movers are the local
    plan's; a committed plan is not re-planned while a slow mover closes in from the side)."""
    give_way_brake: bool = False
    """Passive safety while giving way: when every candidate motion, standing still too, is
    forecast to touch a mover (or a cylinder) within ``give_way_brake_time`` s, stand still
    instead of making the least bad one, and stay until a candidate keeps
    ``give_way_clearance`` again — so that a contact the robot cannot avoid finds it at rest
    (a collision while moving is the robot's fault; one at rest is not)."""
    give_way_brake_time: float = 0.5
    """s: how soon a forecast contact on every motion makes ``give_way_brake`` stand still
    (the horizon's motions until then; later ones may still be escaped as forecasts change)."""
    give_way_turns: bool = False
    """A heading-bound plant's (the MuJoCo robot's) ``give_way`` candidates also turn on the
    spot to each of 16 headings and then drive straight (a held twist only reaches the
    headings it sweeps through while it drives); a holonomic plant's are unchanged."""

    def __post_init__(self) -> None:
        require_positive(self, "attract_gain", "repulse_gain", "influence", "attract_threshold",
                         "goal_length", "step", "goal_tolerance", "stuck_displacement", "force_floor",
                         "replan_period", "track_timeout", "stuck_time", "stuck_progress",
                         "max_steps", "stuck_window")
        require_non_negative(self, "escape_gain", "max_escapes", "goal_exponent", "footprint_margin",
                             "speed_margin", "commit_clearance", "give_way_clearance", "stall_margin",
                             "give_way_slow_time", "recover_time", "commit_shorter")
        if self.mover_exponent is not None:
            require_non_negative(self, "mover_exponent")
        require_positive(self, "stall_spacing", "rejoin_distance", "align_distance", "align_tolerance",
                         "give_way_horizon", "give_way_window", "give_way_brake_time")
        for name, allowed in (("stall", ("hold", "astar")), ("rejoin", ("progress", "distance")),
                              ("footprints", ("chain", "space-time")),
                              ("start", ("as-planned", "aligned")),
                              ("give_way_forecast", ("predictor", "latest-velocity")),
                              ("give_way_movers", ("faster", "all")),
                              ("local_goal", ("nearest", "forward")),
                              ("mover_exponent_movers", ("all", "faster"))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        if self.commit_shorter >= 1:
            raise ValueError(f"commit_shorter must be below 1, got {self.commit_shorter!r}")
        if self.stall_planner not in PLANNERS:
            raise ValueError(f"stall_planner must be one of {', '.join(PLANNERS)}, "
                             f"got {self.stall_planner!r}")

    @functools.cached_property
    def _footprint_params(self) -> ApfParams | None:
        """These parameters with ``mover_exponent`` as the goal exponent: the footprints' field
        (``None`` when they share the static obstacles')."""
        n = self.mover_exponent
        if n is None or n == self.goal_exponent:
            return None
        return dataclasses.replace(self, goal_exponent=n, mover_exponent=None)

    @functools.cached_property
    def _kernel_constants(self) -> dict[tuple[bool, float], np.ndarray]:
        """The forces kernel's constants per (improved, margin), filled by :func:`_constants`
        (a memo, not a setting: it takes no part in comparisons or the schema)."""
        return {}


# --------------------------------------------------------------------------- forces


def _obstacle_geometry(p: np.ndarray, obstacles: np.ndarray, margin: float):
    """``D`` (..., K) clipped gaps and unit normals ``n`` (..., K, 2) from each obstacle to ``p``."""
    obs = np.asarray(obstacles, dtype=np.float64).reshape(-1, 3)
    delta = p[..., None, :] - obs[:, :2]
    dist = np.hypot(delta[..., 0], delta[..., 1])
    safe = np.where(dist > 0, dist, 1.0)
    normal = np.where((dist > 0)[..., None], delta / safe[..., None], np.array([1.0, 0.0]))
    gap = np.maximum(dist - obs[:, 2] - margin, DMIN_FLOOR)
    return gap, normal


def attractive_force(p, goal, params: ApfParams, *, bounded: bool = True) -> np.ndarray:
    """``F_att`` (..., 2) at points ``p`` (..., 2); ``bounded`` selects eq. 18 (improved)."""
    to_goal = np.asarray(goal, dtype=np.float64) - np.asarray(p, dtype=np.float64)
    f = params.attract_gain * to_goal
    if not bounded:
        return f
    rho = np.hypot(to_goal[..., 0], to_goal[..., 1])[..., None]
    far = rho > params.attract_threshold
    return np.where(far, params.attract_threshold * f / np.where(far, rho, 1.0), f)


def attractive_potential(p, goal, params: ApfParams, *, bounded: bool = True) -> np.ndarray:
    """``U_att`` (...) (eq. 17 when ``bounded``, else ``½ερ²``)."""
    to_goal = np.asarray(goal, dtype=np.float64) - np.asarray(p, dtype=np.float64)
    rho = np.hypot(to_goal[..., 0], to_goal[..., 1])
    eps, l = params.attract_gain, params.attract_threshold
    quad = 0.5 * eps * rho**2
    if not bounded:
        return quad
    return np.where(rho <= l, quad, l * eps * rho - 0.5 * eps * l**2)


def repulsive_force(p, goal, obstacles, params: ApfParams, *, guided: bool = True,
                    margin: float = 0.0) -> np.ndarray:
    """``Σ_k F_rep,k`` (..., 2) of the obstacles within range; ``guided`` selects eq. 20."""
    p = np.asarray(p, dtype=np.float64)
    gap, normal = _obstacle_geometry(p, obstacles, margin)
    eta, r = params.repulse_gain, params.influence
    excess = np.where(gap <= r, 1.0 / gap - 1.0 / r, 0.0)  # (..., K)
    if not guided:
        return np.einsum("...k,...kd->...d", eta * excess / gap**2, normal)
    to_goal = np.asarray(goal, dtype=np.float64) - p
    rho2 = np.sum(to_goal**2, axis=-1)[..., None]
    guide, slope = _guidance(rho2, params)
    push = np.einsum("...k,...kd->...d", eta * excess * guide / gap**2, normal)
    pull = np.sum(eta * excess**2, axis=-1)[..., None] * slope * to_goal
    return push + pull


def _guidance(rho2: np.ndarray, params: ApfParams) -> tuple[np.ndarray, np.ndarray]:
    """``g = (ρ/L)^n`` and ``½ n ρ^(n−2)/L^n``, the factor of ``(1/D − 1/r)² (P_t − P)`` in
    ``−½ (1/D − 1/r)² ∇g``, from ``ρ²`` (0 at the goal). For the paper's n = 2, L = 1 they are exactly ``ρ²``
    and 1, so its forces are bit for bit those of eqs. 19–20."""
    n, length = params.goal_exponent, params.goal_length
    guide = rho2 ** (0.5 * n) / length**n
    if n == 0:
        return guide, np.zeros_like(rho2)
    safe = np.where(rho2 > 0, rho2, 1.0)
    slope = np.where(rho2 > 0, 0.5 * n * safe ** (0.5 * n - 1.0) / length**n, 0.0)
    return guide, slope


def repulsive_potential(p, goal, obstacles, params: ApfParams, *, guided: bool = True,
                        margin: float = 0.0) -> np.ndarray:
    """``Σ_k U_rep,k`` (...): ``½η(1/D−1/r)²`` times ``ρ²`` when ``guided``."""
    p = np.asarray(p, dtype=np.float64)
    gap, _ = _obstacle_geometry(p, obstacles, margin)
    r = params.influence
    u = 0.5 * params.repulse_gain * np.sum(np.where(gap <= r, (1.0 / gap - 1.0 / r) ** 2, 0.0), axis=-1)
    if not guided:
        return u
    to_goal = np.asarray(goal, dtype=np.float64) - p
    return u * _guidance(np.sum(to_goal**2, axis=-1), params)[0]


@dataclass(frozen=True, slots=True)
class FieldForces:
    """Attractive, repulsive and total force (2,) at one point."""

    attractive: np.ndarray
    repulsive: np.ndarray
    total: np.ndarray


def field_forces(p, goal, obstacles, params: ApfParams, kind: FieldKind = "improved", *,
                 margin: float = 0.0, n_static: int | None = None) -> FieldForces:
    """The forces of field ``kind`` at ``p``; for ``escape`` this is the conventional field
    (the escape force exists only inside :func:`plan_local_path`, where traps are detected).
    ``n_static``: the first rows of ``obstacles`` that are static, the rest predicted
    footprints (a local map's order), for the improved field's ``mover_exponent``."""
    _check_kind(kind)
    improved = kind == "improved"
    movers = params._footprint_params
    if improved and movers is not None and n_static is not None:
        obs = np.asarray(obstacles, dtype=np.float64).reshape(-1, 3)
        fixed = field_forces(p, goal, obs[:n_static], params, kind, margin=margin)
        rep = fixed.repulsive + field_forces(p, goal, obs[n_static:], movers, kind,
                                             margin=margin).repulsive
        return FieldForces(fixed.attractive, rep, fixed.attractive + rep)
    p = np.asarray(p, dtype=np.float64)
    n = params.goal_exponent
    if p.shape == (2,) and (not improved or n in _KERNEL_EXPONENTS):
        # One point (the integration's step, the robot's tick): the kernel, bit for bit
        # attractive_force + repulsive_force (tests/test_apf.py compares them).
        out = _kernels().forces_at(
            p, np.asarray(goal, dtype=np.float64).reshape(2),
            np.ascontiguousarray(obstacles, dtype=np.float64).reshape(-1, 3),
            _constants(params, improved, float(margin)))
        return FieldForces(out[0], out[1], out[2])
    att = attractive_force(p, goal, params, bounded=improved)
    rep = repulsive_force(p, goal, obstacles, params, guided=improved, margin=margin)
    return FieldForces(att, rep, att + rep)


@functools.cache
def _kernels():
    """:mod:`maapf_mj.local.fieldkernel`, imported on first use: loading a scenario (which
    reads :class:`ApfParams`) does not load numba."""
    from maapf_mj.local import fieldkernel

    return fieldkernel


def _constants(params: ApfParams, improved: bool, margin: float) -> np.ndarray:
    """The kernel's ``consts`` for ``params`` (kept on the parameter object,
    :attr:`ApfParams._kernel_constants`: a navigator asks for the same ones at every step)."""
    cache = params._kernel_constants
    consts = cache.get((improved, margin))
    if consts is None:
        n = params.goal_exponent
        consts = cache[improved, margin] = np.array([
            margin, params.attract_gain, params.attract_threshold, params.repulse_gain,
            params.influence, 1.0 if improved else 0.0, n, params.goal_length**n])
    return consts


_KERNEL_EXPONENTS = (0.0, 2.0, 4.0)
"""The goal exponents ``n`` whose powers ``ρ²^(n/2)`` and ``ρ²^(n/2 − 1)`` numpy evaluates by
its fast paths of ``array ** scalar`` (1, x, x·x), which the kernel repeats exactly; numpy's
general power is not the C library's ``pow``, so other exponents take the numpy route."""


def potential(p, goal, obstacles, params: ApfParams, kind: FieldKind = "improved", *,
              margin: float = 0.0, n_static: int | None = None) -> np.ndarray:
    """``U_att + U_rep`` (...) of field ``kind`` at points ``p`` (..., 2), for plots and tests
    (``n_static`` as in :func:`field_forces`)."""
    _check_kind(kind)
    improved = kind == "improved"
    movers = params._footprint_params
    if improved and movers is not None and n_static is not None:
        obs = np.asarray(obstacles, dtype=np.float64).reshape(-1, 3)
        return (potential(p, goal, obs[:n_static], params, kind, margin=margin)
                + repulsive_potential(p, goal, obs[n_static:], movers, margin=margin))
    return (attractive_potential(p, goal, params, bounded=improved)
            + repulsive_potential(p, goal, obstacles, params, guided=improved, margin=margin))


def _check_kind(kind: str) -> None:
    if kind not in FIELD_KINDS:
        raise ValueError(f"unknown potential field {kind!r} (expected one of: {', '.join(FIELD_KINDS)})")


# --------------------------------------------------------------------------- local planner


@dataclass(frozen=True)
class LocalPath:
    """An integrated APF path: ``points`` (N, 2) from the start, and how it ended.

    ``status``: ``reached`` (within ``goal_tolerance`` of the goal; the last point is the goal),
    ``stuck`` (trapped in a local minimum or an oscillation, see :func:`plan_local_path`),
    ``collided`` (the next step would enter an obstacle; the points stop before it), ``limit``
    (the step limit ran out). ``reason`` says which rule fired, ``escapes`` counts escape
    manoeuvres (escape field only).
    """

    points: np.ndarray
    status: PathStatus
    reason: str
    escapes: int = 0

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=np.float64).reshape(-1, 2)
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)

    @property
    def length(self) -> float:
        """Arc length (m)."""
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))


class FieldStepper:
    """The state of the integration ``P ← P + λ F/|F|``: the points so far, trap detection and
    the escape manoeuvre. :func:`plan_local_path` drives one to a goal; a reactive navigator
    keeps one for the whole episode and steps it as the robot advances, among obstacles that
    change between steps.

    Trap detection (every field): a **local minimum** when ``|F| < force_floor``, or an
    **oscillation / crawl** when the net displacement over the last ``stuck_window`` steps is
    below ``stuck_displacement`` — a fixed-step integrator at a minimum of the potential hops
    back and forth around it, so its displacement stays near λ while its travel grows. After a
    trap the window restarts, so a persisting trap is reported every ``stuck_window`` steps.

    With ``bounds`` ``((x_min, y_min), (x_max, y_max))`` every step stays in that box, so a path
    never leaves the map: on the edge the force's component through it is dropped and the path
    slides along the edge (a trap against it is detected as any other).

    The escape field answers a trap by adding ``escape_gain·|F_att|`` perpendicular to the
    attraction, on the side the repulsion already pushes towards (left when it is exactly
    opposed), until the distance to the goal has dropped ``stuck_displacement`` below its value
    when the trap was found; a trap found while escaping flips the side. After
    ``max_escapes`` manoeuvres a trap sets :attr:`exhausted` and the field stays conventional.
    """

    def __init__(self, start, params: ApfParams, kind: FieldKind = "improved", *,
                 margin: float = 0.0, bounds: Bounds | None = None) -> None:
        _check_kind(kind)
        self.params, self.kind, self.margin = params, kind, float(margin)
        self.bounds = None if bounds is None else np.asarray(bounds, dtype=np.float64).reshape(2, 2)
        self._bounds = None if bounds is None else self.bounds.tolist()
        self.points: list[np.ndarray] = [np.asarray(start, dtype=np.float64).reshape(2).copy()]
        self.escapes = 0
        self.exhausted = False
        """A trap was found after ``max_escapes`` manoeuvres (escape field)."""
        self._window_start = 0
        self._side = 0.0
        self._escape_rho = math.inf

    @property
    def point(self) -> np.ndarray:
        return self.points[-1]

    @property
    def escaping(self) -> bool:
        return self._side != 0.0

    def _trap(self, norm: float) -> str:
        p = self.params
        if norm < p.force_floor:
            return f"local minimum: |F| = {norm:.2e} < {p.force_floor:g}"
        w = p.stuck_window
        if len(self.points) - self._window_start > w:
            moved = distance(self.points[-1], self.points[-1 - w])
            if moved < p.stuck_displacement:
                return (f"oscillation: moved {moved:.2f} m in the last {w} steps "
                        f"(< {p.stuck_displacement:g} m)")
        return ""

    def propose(self, goal, obstacles, n_static: int | None = None
                ) -> tuple[np.ndarray, FieldForces, str]:
        """The next point (the current one when the force vanishes), the forces there (escape
        included in ``total``) and the trap found before this step ("" when none). Updates the
        trap and escape state; :meth:`accept` then commits the point. ``n_static``: as in
        :func:`field_forces`."""
        goal = np.asarray(goal, dtype=np.float64).reshape(2)
        p = self.point
        f = field_forces(p, goal, obstacles, self.params, self.kind, margin=self.margin,
                         n_static=n_static)
        trap = self._trap(float(np.hypot(*f.total.tolist())))
        if trap:
            self._window_start = len(self.points) - 1
        total = f.total
        if self.kind == "escape":
            rho = distance(goal, p)
            if self._side and rho < self._escape_rho - self.params.stuck_displacement:
                self._side = 0.0  # progressed: the escape is over
            att_norm = float(np.hypot(*f.attractive))
            left = np.array([-f.attractive[1], f.attractive[0]]) / max(att_norm, 1e-12)
            if trap and self.escapes >= self.params.max_escapes:
                self.exhausted, self._side = True, 0.0
            elif trap:
                self._side = -self._side if self._side else (1.0 if float(left @ f.repulsive) >= 0 else -1.0)
                self._escape_rho, self.escapes = rho, self.escapes + 1
            if self._side:
                total = total + self._side * self.params.escape_gain * att_norm * left
                f = FieldForces(f.attractive, f.repulsive, total)
        # The rest in floats, component by component: the same operations as on the arrays
        # (np.where's 0.0, np.clip's bound on a tie), without numpy's per-call cost.
        (px, py), (tx, ty) = p.tolist(), total.tolist()
        if self.bounds is not None:  # the map's edge is a wall: drop the push through it
            (x0, y0), (x1, y1) = self._bounds
            tx = 0.0 if (px <= x0 and tx < 0) or (px >= x1 and tx > 0) else tx
            ty = 0.0 if (py <= y0 and ty < 0) or (py >= y1 and ty > 0) else ty
        norm = _kernels().hypot(tx, ty)
        if norm < self.params.force_floor:
            return p.copy(), f, trap or f"local minimum: |F| = {norm:.2e}"
        step = self.params.step
        nx, ny = px + step * tx / norm, py + step * ty / norm
        if self.bounds is not None:
            nx, ny = _clip(nx, x0, x1), _clip(ny, y0, y1)
        return np.array([nx, ny]), f, trap

    def accept(self, point) -> None:
        self.points.append(np.asarray(point, dtype=np.float64).reshape(2).copy())


def distance(a: np.ndarray, b: np.ndarray) -> float:
    """``np.hypot(*(a - b))`` of two points (2,), in floats: the same C hypot of the same
    differences, without numpy's per-call cost on two-element arrays."""
    (ax, ay), (bx, by) = a.tolist(), b.tolist()
    return _kernels().hypot(ax - bx, ay - by)


def same_point(a: np.ndarray, b: np.ndarray) -> bool:
    """``np.array_equal`` of two points (2,)."""
    return a.tolist() == b.tolist()


def _clip(x: float, lo: float, hi: float) -> float:
    """``np.clip`` of one float: the bound on a tie (``-0.0`` against ``0.0``), NaN through."""
    x = x if x > lo or x != x else lo
    return x if x < hi or x != x else hi


def plan_local_path(start, goal, obstacles, params: ApfParams, kind: FieldKind = "improved", *,
                    margin: float = 0.0, max_steps: int | None = None,
                    bounds: Bounds | None = None, n_static: int | None = None) -> LocalPath:
    """Integrate ``P ← P + λ F/|F|`` from ``start`` towards ``goal`` among ``obstacles`` (K, 3)
    with a :class:`FieldStepper` (see there for the trap rules).

    The improved and conventional fields end ``stuck`` at their first trap; the escape field
    ends ``stuck`` at a trap after ``max_escapes`` manoeuvres. A step into an obstacle that did
    not already contain the start ends the path ``collided`` (starting inside a predicted
    footprint is allowed: the field pushes the robot out). ``max_steps`` overrides
    ``params.max_steps``; ``bounds`` keeps the path in a box (see :class:`FieldStepper`);
    ``n_static``: the static rows of ``obstacles`` (:func:`field_forces`).
    """
    goal = np.asarray(goal, dtype=np.float64).reshape(2)
    obs = np.ascontiguousarray(obstacles, dtype=np.float64).reshape(-1, 3)
    stepper = FieldStepper(start, params, kind, margin=margin, bounds=bounds)
    limit = params.max_steps if max_steps is None else int(max_steps)
    kernel, grown = _kernels().inside, float(margin)

    def inside(q: np.ndarray) -> np.ndarray:
        return kernel(q, obs, grown)

    def done(status: PathStatus, reason: str) -> LocalPath:
        return LocalPath(np.array(stepper.points), status, reason, stepper.escapes)

    started_inside = inside(stepper.point)
    for _ in range(limit):
        rho = distance(goal, stepper.point)
        if rho <= params.goal_tolerance:
            if rho > 0:
                stepper.accept(goal)
            return done("reached", f"within {params.goal_tolerance:g} m of the goal")
        nxt, _, trap = stepper.propose(goal, obs, n_static)
        if trap and (kind != "escape" or stepper.exhausted):
            extra = f"; {params.max_escapes} escapes did not free it" if kind == "escape" else ""
            return done("stuck", trap + extra)
        if same_point(nxt, stepper.point):
            return done("stuck", trap)
        now_inside = inside(nxt)
        hit = now_inside & ~started_inside
        if hit.any():
            k = int(np.flatnonzero(hit)[0])
            return done("collided", f"the next step enters obstacle {k} at "
                                    f"({obs[k, 0]:.2f}, {obs[k, 1]:.2f})")
        started_inside &= now_inside  # once out of a footprint, re-entering it is a collision
        stepper.accept(nxt)
    return done("limit", f"{limit} steps without reaching the goal")
