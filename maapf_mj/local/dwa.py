"""The Dynamic Window Approach (Fox, Burgard, Thrun 1997), as Nav2's DWB controller and
PythonRobotics run it, with the movers at their predicted positions: :class:`DwaController`.

Every ``dt`` s the controller samples a grid of ``v_samples × w_samples`` twists in the
**dynamic window** — the twists reachable within one ``dt`` from the current one under the
acceleration limits, intersected with the speed limits::

    [v − a_v dt, v + a_v dt] ∩ [v_min, v_max]  ×  [ω − a_ω dt, ω + a_ω dt] ∩ [−ω_max, ω_max]

rolls each out at constant twist for ``sim_time`` s (:func:`~maapf_mj.local.rollout.rollout`,
steps of ``dt``), drops the rollouts that touch a static cylinder, leave the map or touch a mover
at its **predicted position at that rollout time**, and commands the cheapest of the rest for
the next ``dt`` s. The cost of a rollout ending at pose ``(x_T, θ_T)`` is the sum of critics::

    − w_progress · (s(x_T) − s_robot)                 progress along the global path (m)
    + w_path     · mean_t d(x_t, path)                distance to the path (m)
    + w_heading  · |θ_T − bearing(x_T → carrot)|      heading to the carrot (rad)
    + w_obstacle · max_t p(gap_static(x_t))           static clearance
    + w_mover    · max_t p(gap_mover(x_t, t))         predicted-mover clearance

with ``p(g) = (1 − g/inflation)²`` inside the inflation distance (0 beyond) and the carrot the
path point ``carrot_distance`` m ahead of the robot's progress. When every rollout touches
something the one with the largest smallest gap is taken (the least bad escape).
"""

from __future__ import annotations

import math

import numpy as np

from maapf_mj.local.controller_cfg import DwaCfg, TwistLimits
from maapf_mj.local.localmap import near
from maapf_mj.local.rollout import (
    MoverForecast, PathProgress, TwistCommand, mover_gaps,
    off_map, polyline_distance, proximity, rollout, static_gaps, stop_at_goal, wrap_angle)



def dynamic_window(v: float, w: float, cfg: DwaCfg,
                   limits: TwistLimits) -> tuple[float, float, float, float]:
    """``(v_lo, v_hi, w_lo, w_hi)``: the twists reachable from ``(v, w)`` within ``cfg.dt``
    under the acceleration limits, within the speed limits (a current twist outside the limits
    is first clipped into them)."""
    v, w = (float(a) for a in limits.clip(v, w))
    dv, dw = cfg.acc_v * cfg.dt, cfg.acc_w * cfg.dt
    return (max(limits.v_min, v - dv), min(limits.v_max, v + dv),
            max(-limits.w_max, w - dw), min(limits.w_max, w + dw))


class DwaController:
    """DWA for one episode (stateful: the held twist and the progress along ``path``).

    ``path`` (N, 2): the global path to the goal (its last point); ``statics`` (K, 3): the
    static cylinders; ``robot_radius`` m; ``bounds`` ``((x0, y0), (x1, y1))`` the map's extent;
    a rollout that comes within ``goal_tolerance`` m of the goal stays there (the episode ends).
    """

    def __init__(self, cfg: DwaCfg, limits: TwistLimits, path: np.ndarray, statics: np.ndarray,
                 robot_radius: float, bounds=None, *, goal_tolerance: float = 0.0) -> None:
        self.cfg, self.limits = cfg, limits
        self.goal_tolerance = float(goal_tolerance)
        self.statics = np.asarray(statics, dtype=np.float64).reshape(-1, 3)
        self.robot_radius, self.bounds = float(robot_radius), bounds
        self.reach = limits.v_max * cfg.steps * cfg.dt
        self.progress = PathProgress(path, window=2.0 * (self.reach + cfg.carrot_distance))
        self.last: TwistCommand | None = None
        self._next = -math.inf

    def command(self, t: float, pose, movers: MoverForecast = MoverForecast.empty()) -> TwistCommand:
        """The twist to hold at time ``t`` (s) from ``pose`` (x, y, θ): a new decision when
        ``dt`` has passed since the last one, else the last one."""
        if not self.due(t):
            return self.last
        cfg, lim = self.cfg, self.limits
        pose = np.asarray(pose, dtype=np.float64).reshape(3)
        v0, w0 = (0.0, 0.0) if self.last is None else (self.last.v, self.last.omega)
        v_lo, v_hi, w_lo, w_hi = dynamic_window(v0, w0, cfg, lim)
        vv, ww = np.meshgrid(np.linspace(v_lo, v_hi, cfg.v_samples),
                             np.linspace(w_lo, w_hi, cfg.w_samples), indexing="ij")
        twists = np.stack([vv.ravel(), ww.ravel()], axis=-1)
        traj = stop_at_goal(rollout(pose, np.repeat(twists[:, None, :], cfg.steps, axis=1), cfg.dt),
                            self.progress.path[-1], self.goal_tolerance)
        cost, gap = self._score(t, pose, traj, movers)
        ok = gap > 0
        best = int(np.argmin(np.where(ok, cost, np.inf))) if ok.any() else int(np.argmax(gap))
        logged = np.unique(np.linspace(0, len(traj) - 1, cfg.log_samples).astype(int))
        self.last = TwistCommand(float(twists[best, 0]), float(twists[best, 1]), traj[best],
                                 traj[logged], float(cost[best]), bool(ok[best]))
        self._next = t + cfg.dt
        return self.last

    def due(self, t: float) -> bool:
        """Whether :meth:`command` at time ``t`` decides anew (else it repeats the last)."""
        return self.last is None or t >= self._next - 1e-9

    def _score(self, t, pose, traj, movers: MoverForecast) -> tuple[np.ndarray, np.ndarray]:
        """(cost, smallest gap over the horizon) of each rollout."""
        cfg = self.cfg
        xy = traj[:, 1:, :2]
        s0 = self.progress.update(pose[:2])
        arcs, pts = self.progress.ahead(self.reach + cfg.carrot_distance)
        dist, along = polyline_distance(xy, arcs, pts)
        carrot = self.progress.points(s0 + cfg.carrot_distance)
        end = xy[:, -1]
        bearing = np.arctan2(carrot[1] - end[:, 1], carrot[0] - end[:, 0])
        statics = near(self.statics, pose[:2], self.reach + cfg.inflation + self.robot_radius)
        g_static = np.where(off_map(xy, self.bounds), -np.inf, static_gaps(xy, statics, self.robot_radius))
        times = t + cfg.dt * np.arange(1, cfg.steps + 1)
        g_mover = mover_gaps(xy, movers.at(times), movers.radii, self.robot_radius)
        cost = (-cfg.w_progress * (along[:, -1] - s0)
                + cfg.w_path * dist.mean(axis=1)
                + cfg.w_heading * np.abs(wrap_angle(traj[:, -1, 2] - bearing))
                + cfg.w_obstacle * proximity(g_static, cfg.inflation).max(axis=1)
                + cfg.w_mover * proximity(g_mover, cfg.inflation).max(axis=1))
        return cost, np.minimum(g_static, g_mover).min(axis=1)
