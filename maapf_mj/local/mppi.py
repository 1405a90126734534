"""Model Predictive Path Integral control (Williams et al. 2017), after Nav2's MPPI controller,
with the movers at their predicted positions: :class:`MppiController`.

The controller keeps a nominal control sequence ``U`` (``time_steps × 2`` twists of ``model_dt``
s each). Every ``model_dt`` s it shifts ``U`` by the steps that have passed (repeating the last),
draws ``batch_size`` noisy sequences ``V_k = clip(U + ε_k)``, ``ε_k ~ N(0, diag(vx_std²,
wz_std²))`` (sample 0 is ``U`` itself), rolls them out with the exact unicycle
(:func:`~maapf_mj.local.rollout.rollout`) and scores each rollout ``x_{k,1..T}``::

    S_k = w_collision · #(steps in contact)/T              static cylinders, map bounds, movers
        + w_obstacle · mean_t p(gap_static(x_t))
        + w_mover    · mean_t p(gap_mover(x_t, t))         movers at their predicted positions
        + w_path     · mean_t d(x_t, path)                 path following (every 4th step)
        + w_goal     · mean_t |x_t − carrot|               the carrot: the path point
                                                           carrot_distance m ahead
        + w_heading  · mean_t max(0, |θ_t − bearing(x_t → carrot)| − max_angle)
        + γ · Σ_t U_tᵀ Σ⁻¹ ε_{k,t}                          the information-theoretic term

with ``p(g) = (1 − g/inflation)²`` inside the inflation distance. The goal critic averages over
the rollout (every 4th step) rather than taking its end: an end-point cost makes the robot
arrive at the goal at the end of every horizon, so it never does. The update is the
exponentially weighted average with temperature λ::

    w_k = exp(−(S_k − min S)/λ) / Σ_j exp(−(S_j − min S)/λ),    U ← clip(U + Σ_k w_k ε_k)

— the unclipped noise, as in Williams et al.: averaging the clipped ``V_k`` instead biases ``U``
away from the limits, so the robot would never reach its top speed. The command is ``U_0``,
held for ``model_dt`` s. A rollout that comes within the goal tolerance of the goal stays there
(the episode ends): without that, every sample that would pass the goal costs its overshoot and
the robot creeps towards the goal without reaching it. The noise comes from a seeded ``np.random.Generator``: the same seed
and inputs give the same commands. The costs run in one compiled pass per sample
(:func:`rollout_costs` is the numpy reference the tests hold it to).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from maapf_mj.local.controller_cfg import MppiCfg, TwistLimits
from maapf_mj.local.localmap import near
from maapf_mj.local.rollout import (
    MoverForecast, PathProgress, TwistCommand, mover_gaps,
    off_map, polyline_distance, proximity, rollout, static_gaps, stop_at_goal, wrap_angle)

_PATH_STRIDE = 4
"""The path critic looks at every this many rollout steps (Nav2 ``trajectory_point_step`` 4)."""


class MppiController:
    """MPPI for one episode (stateful: the nominal sequence, the generator, the progress).

    ``path`` (N, 2): the global path to the goal (its last point); ``statics`` (K, 3): the
    static cylinders; ``robot_radius`` m; ``bounds`` ``((x0, y0), (x1, y1))`` the map's extent;
    a rollout that comes within ``goal_tolerance`` m of the goal stays there (the episode ends);
    ``seed`` seeds the noise.
    """

    def __init__(self, cfg: MppiCfg, limits: TwistLimits, path: np.ndarray, statics: np.ndarray,
                 robot_radius: float, bounds=None, *, goal_tolerance: float = 0.0,
                 seed: int = 0) -> None:
        self.cfg, self.limits = cfg, limits
        self.goal_tolerance = float(goal_tolerance)
        self.statics = np.asarray(statics, dtype=np.float64).reshape(-1, 3)
        self.robot_radius, self.bounds = float(robot_radius), bounds
        self.horizon = cfg.time_steps * cfg.model_dt
        self.reach = max(limits.v_max, -limits.v_min) * self.horizon
        self.progress = PathProgress(path, window=2.0 * (self.reach + cfg.carrot_distance))
        self.rng = np.random.default_rng(seed)
        self.std = np.array([cfg.vx_std, cfg.wz_std])
        self.lo = np.array([limits.v_min, -limits.w_max])
        self.hi = np.array([limits.v_max, limits.w_max])
        self.nominal = np.zeros((cfg.time_steps, 2))
        self.last: TwistCommand | None = None
        self._t = -math.inf

    def command(self, t: float, pose, movers: MoverForecast = MoverForecast.empty()) -> TwistCommand:
        """The twist to hold at time ``t`` (s) from ``pose`` (x, y, θ): a new optimisation when
        ``model_dt`` has passed since the last one, else the last command."""
        cfg = self.cfg
        if not self.due(t):
            return self.last
        if self.last is not None:
            shift = min(cfg.time_steps, max(1, round((t - self._t) / cfg.model_dt)))
            self.nominal = np.vstack([self.nominal[shift:], np.repeat(self.nominal[-1:], shift, 0)])
        pose = np.asarray(pose, dtype=np.float64).reshape(3)
        scene = self.scene(t, pose, movers)
        eps = self.rng.standard_normal((cfg.batch_size, cfg.time_steps, 2)) * self.std
        eps[0] = 0.0
        cost, contact = _costs_kernel(pose, self.nominal, eps, self.lo, self.hi, cfg.model_dt,
                                      *scene.arrays(), _PATH_STRIDE, cfg.inflation, _weights(cfg))
        cost += cfg.gamma * np.einsum("tj,ktj->k", self.nominal / self.std ** 2, eps)
        w = np.exp(-(cost - cost.min()) / cfg.temperature)
        w /= w.sum()
        self.nominal = np.clip(self.nominal + np.tensordot(w, eps, axes=1), self.lo, self.hi)
        plan = stop_at_goal(rollout(pose, self.nominal, cfg.model_dt), scene.goal,
                            scene.goal_tolerance)
        (plan_cost,), (plan_contact,) = _costs_kernel(
            pose, self.nominal, np.zeros((1,) + self.nominal.shape), self.lo, self.hi,
            cfg.model_dt, *scene.arrays(), _PATH_STRIDE, cfg.inflation, _weights(cfg))
        logged = np.clip(self.nominal + eps[:cfg.log_samples], self.lo, self.hi)
        self.last = TwistCommand(float(self.nominal[0, 0]), float(self.nominal[0, 1]), plan,
                                 stop_at_goal(rollout(pose, logged, cfg.model_dt), scene.goal,
                                              scene.goal_tolerance), float(plan_cost),
                                 not plan_contact)
        self._t = t
        return self.last

    def due(self, t: float) -> bool:
        """Whether :meth:`command` at time ``t`` optimises anew (else it repeats the last)."""
        return self.last is None or t >= self._t + self.cfg.model_dt - 1e-9

    def scene(self, t: float, pose: np.ndarray, movers: MoverForecast) -> CostScene:
        """What the rollouts from ``pose`` at time ``t`` are scored against."""
        cfg = self.cfg
        s0 = self.progress.update(pose[:2])
        arcs, pts = self.progress.ahead(self.reach + cfg.carrot_distance)
        times = t + cfg.model_dt * np.arange(1, cfg.time_steps + 1)
        x0, y0, x1, y1 = (-np.inf, -np.inf, np.inf, np.inf) if self.bounds is None else (
            *self.bounds[0], *self.bounds[1])
        return CostScene(
            statics=near(self.statics, pose[:2], self.reach + cfg.inflation + self.robot_radius),
            bounds=np.array([x0, y0, x1, y1], dtype=np.float64), robot_radius=self.robot_radius,
            movers_xy=movers.at(times), mover_radii=movers.radii, path=pts, path_arcs=arcs,
            carrot=self.progress.points(s0 + cfg.carrot_distance), goal=self.progress.path[-1],
            goal_tolerance=self.goal_tolerance,
            heading=bool(np.hypot(*(pose[:2] - self.progress.path[-1])) > cfg.carrot_distance))


@dataclass(frozen=True)
class CostScene:
    """What MPPI scores its rollouts against at one cycle: static cylinders (K, 3), the map's
    ``bounds`` ``(x0, y0, x1, y1)``, the movers' predicted positions ``(M, T, 2)`` at the rollout
    steps and their radii, the path ahead (``path`` (P, 2) at arc lengths ``path_arcs``), the
    carrot (2,), the goal (2,) and the distance to it at which a rollout stops."""

    statics: np.ndarray
    bounds: np.ndarray
    robot_radius: float
    movers_xy: np.ndarray
    mover_radii: np.ndarray
    path: np.ndarray
    path_arcs: np.ndarray
    carrot: np.ndarray
    goal: np.ndarray
    goal_tolerance: float
    heading: bool
    """Whether the heading critic is on (the robot is farther than ``carrot_distance`` from
    the goal)."""

    def arrays(self) -> tuple:
        return (np.ascontiguousarray(self.statics), self.bounds, self.robot_radius,
                np.ascontiguousarray(self.movers_xy), np.ascontiguousarray(self.mover_radii),
                np.ascontiguousarray(self.path), np.ascontiguousarray(self.path_arcs),
                self.carrot, self.goal, self.goal_tolerance, self.heading)


def _weights(cfg: MppiCfg) -> np.ndarray:
    return np.array([cfg.w_collision, cfg.w_obstacle, cfg.w_mover, cfg.w_path, cfg.w_goal,
                     cfg.w_heading, cfg.max_angle])


def rollout_costs(pose, controls: np.ndarray, dt: float, scene: CostScene,
                  cfg: MppiCfg) -> tuple[np.ndarray, np.ndarray]:
    """(cost without the γ term, touches something) of each control sequence ``(K, T, 2)``
    from ``pose``: the critics of the module docstring in numpy, the reference the compiled
    kernel the controller runs is tested against."""
    traj = stop_at_goal(rollout(pose, controls, dt), scene.goal, scene.goal_tolerance)
    xy = traj[:, 1:, :2]
    bounds = ((scene.bounds[0], scene.bounds[1]), (scene.bounds[2], scene.bounds[3]))
    g_static = static_gaps(xy, scene.statics, scene.robot_radius)
    g_mover = mover_gaps(xy, scene.movers_xy, scene.mover_radii, scene.robot_radius)
    contact = (g_static <= 0) | (g_mover <= 0) | off_map(xy, bounds)
    probe = xy[:, _PATH_STRIDE - 1::_PATH_STRIDE]
    path_d, _ = polyline_distance(probe, scene.path_arcs, scene.path)
    cost = (cfg.w_collision * contact.mean(axis=1)
            + cfg.w_obstacle * proximity(g_static, cfg.inflation).mean(axis=1)
            + cfg.w_mover * proximity(g_mover, cfg.inflation).mean(axis=1)
            + cfg.w_path * path_d.mean(axis=1)
            + cfg.w_goal * np.hypot(*(probe - scene.carrot).transpose(2, 0, 1)).mean(axis=1))
    if scene.heading:
        th = traj[:, 1:, 2][:, _PATH_STRIDE - 1::_PATH_STRIDE]
        to = scene.carrot - probe
        err = np.abs(wrap_angle(th - np.arctan2(to[..., 1], to[..., 0])))
        cost = cost + cfg.w_heading * np.maximum(err - cfg.max_angle, 0.0).mean(axis=1)
    return cost, contact.any(axis=1)


@numba.njit(cache=True, nogil=True)
def _prox(gap, inflation):  # pragma: no cover - compiled
    r = min(max(1.0 - gap / inflation, 0.0), 1.0)
    return r * r


@numba.njit(cache=True, nogil=True)
def _costs_kernel(pose, nominal, eps, lo, hi, dt, statics, bounds, rr, movers_xy, mover_r, path,
                  arcs, carrot, goal, tol, heading, stride, inflation, w):  # pragma: no cover
    """:func:`rollout_costs` of ``clip(nominal + eps, lo, hi)`` fused into one pass per sample
    (no (K, T) temporaries)."""
    n, steps = eps.shape[0], eps.shape[1]
    cost = np.empty(n)
    contact = np.zeros(n, dtype=np.bool_)
    n_probe = steps // stride
    for k in range(n):
        x, y, th = pose[0], pose[1], pose[2]
        done = math.hypot(x - goal[0], y - goal[1]) <= tol
        hits = obst = mov = path_d = goal_d = head = 0.0
        for t in range(steps):
            v = min(max(nominal[t, 0] + eps[k, t, 0], lo[0]), hi[0])
            om = min(max(nominal[t, 1] + eps[k, t, 1], lo[1]), hi[1])
            if not done:
                half = 0.5 * om * dt
                sinc = math.sin(half) / half if abs(half) > 1e-12 else 1.0
                mid = th + half
                x += v * dt * sinc * math.cos(mid)
                y += v * dt * sinc * math.sin(mid)
                th += 2.0 * half
                done = math.hypot(x - goal[0], y - goal[1]) <= tol
            d = math.inf
            for i in range(statics.shape[0]):
                d = min(d, math.hypot(x - statics[i, 0], y - statics[i, 1]) - statics[i, 2])
            gs = d - rr
            off = x < bounds[0] or x > bounds[2] or y < bounds[1] or y > bounds[3]
            gm = math.inf
            for m in range(mover_r.shape[0]):
                gm = min(gm, math.hypot(x - movers_xy[m, t, 0], y - movers_xy[m, t, 1])
                         - mover_r[m] - rr)
            if gs <= 0.0 or gm <= 0.0 or off:
                hits += 1.0
            obst += _prox(gs, inflation)
            mov += _prox(gm, inflation)
            if (t + 1) % stride == 0:
                goal_d += math.hypot(x - carrot[0], y - carrot[1])
                if heading:
                    err = th - math.atan2(carrot[1] - y, carrot[0] - x)
                    err = abs((err + math.pi) % (2.0 * math.pi) - math.pi)
                    head += max(err - w[6], 0.0)
                best = math.inf
                for i in range(path.shape[0] - 1):
                    ax, ay = path[i, 0], path[i, 1]
                    bx, by = path[i + 1, 0] - ax, path[i + 1, 1] - ay
                    len2 = max(bx * bx + by * by, 1e-18)
                    u = min(max(((x - ax) * bx + (y - ay) * by) / len2, 0.0), 1.0)
                    best = min(best, (x - ax - u * bx) ** 2 + (y - ay - u * by) ** 2)
                if path.shape[0] == 1:
                    best = (x - path[0, 0]) ** 2 + (y - path[0, 1]) ** 2
                path_d += math.sqrt(best)
        contact[k] = hits > 0
        cost[k] = (w[0] * hits / steps + w[1] * obst / steps + w[2] * mov / steps
                   + w[3] * path_d / max(n_probe, 1) + w[4] * goal_d / max(n_probe, 1)
                   + w[5] * head / max(n_probe, 1))
    return cost, contact
