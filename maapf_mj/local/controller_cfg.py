"""The twist controllers' settings: :class:`TwistLimits` (``[robot]``), :class:`DwaCfg`
(``[dwa]``) and :class:`MppiCfg` (``[mppi]``).

Plain frozen dataclasses beside, not inside, the controllers (:mod:`maapf_mj.local.dwa`,
:mod:`maapf_mj.local.mppi`, :mod:`maapf_mj.local.rollout`), whose modules compile numba
kernels: the scenario schema names these without loading numba (``maapf plan`` never runs a
controller).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from maapf_mj.validation import require_non_negative, require_non_positive, require_positive


@dataclass(frozen=True, kw_only=True)
class TwistLimits:
    """The twists a controller may command: ``v_min ≤ v ≤ v_max``, ``|ω| ≤ w_max``."""

    v_min: float = 0.0
    """m/s; ≤ 0 (0: never reverse)."""
    v_max: float = 0.5
    """m/s."""
    w_max: float = 2.0
    """rad/s."""

    def __post_init__(self) -> None:
        require_positive(self, "v_max", "w_max")
        require_non_positive(self, "v_min")

    def clip(self, v, w) -> tuple[np.ndarray, np.ndarray]:
        """``(v, ω)`` clipped into the limits (element-wise)."""
        return np.clip(v, self.v_min, self.v_max), np.clip(w, -self.w_max, self.w_max)


@dataclass(frozen=True, kw_only=True)
class DwaCfg:
    """``[dwa]``: the DWA controller's samples, horizon, limits and critic weights."""

    v_samples: int = 11
    """Forward-speed samples across the dynamic window (DWB ``vx_samples`` 20)."""
    w_samples: int = 21
    """Yaw-rate samples across the dynamic window (DWB ``vtheta_samples`` 20)."""
    sim_time: float = 2.5
    """s of each rollout (DWB 1.7, PythonRobotics 3.0)."""
    dt: float = 0.1
    """s, the rollout step and the decision period (PythonRobotics 0.1)."""
    acc_v: float = 1.0
    """m/s², forward acceleration limit (DWB ``acc_lim_x`` 2.5)."""
    acc_w: float = 3.0
    """rad/s², yaw acceleration limit (DWB ``acc_lim_theta`` 3.2)."""
    carrot_distance: float = 1.5
    """m ahead of the robot's progress along the global path that the heading critic aims at."""
    inflation: float = 0.5
    """m of clearance below which the obstacle critics start to cost."""
    w_progress: float = 1.0
    w_path: float = 0.6
    w_heading: float = 0.3
    w_obstacle: float = 0.5
    w_mover: float = 1.5
    log_samples: int = 16
    """Rollouts handed on for the viewer each cycle, evenly over the window (0: none)."""

    def __post_init__(self) -> None:
        require_positive(self, "v_samples", "w_samples", "sim_time", "dt", "acc_v", "acc_w",
                         "carrot_distance", "inflation")
        require_non_negative(self, "w_progress", "w_path", "w_heading", "w_obstacle", "w_mover",
                             "log_samples")

    @property
    def steps(self) -> int:
        """Rollout steps: ``sim_time / dt`` rounded up."""
        return max(1, math.ceil(self.sim_time / self.dt - 1e-9))


@dataclass(frozen=True, kw_only=True)
class MppiCfg:
    """``[mppi]``: the MPPI controller's sampling, horizon, noise, temperature and critic weights."""

    batch_size: int = 1000
    """Sampled control sequences per cycle (Nav2 2000)."""
    time_steps: int = 40
    """Steps of each sequence (Nav2 56)."""
    model_dt: float = 0.08
    """s per step, also the re-planning period (Nav2 0.05): 4 ticks of the 50 Hz loop."""
    temperature: float = 0.3
    """λ (Nav2 0.3)."""
    gamma: float = 0.002
    """γ, weight of the control-cost term (Nav2 0.015, against critics ~10× heavier than ours:
    at 0.015 the term holds the robot near 0.3 m/s of its 0.5)."""
    vx_std: float = 0.2
    """m/s, forward-speed noise (Nav2 0.2)."""
    wz_std: float = 0.4
    """rad/s, yaw-rate noise (Nav2 0.4)."""
    carrot_distance: float = 2.0
    """m ahead of the robot's progress along the global path that the goal critic aims at."""
    inflation: float = 0.5
    """m of clearance below which the obstacle critics start to cost."""
    w_collision: float = 10000.0
    w_obstacle: float = 4.0
    w_mover: float = 8.0
    w_path: float = 3.0
    w_goal: float = 5.0
    w_heading: float = 2.0
    """Nav2 ``PathAngleCritic`` (2.0): off while the robot is within ``carrot_distance`` of the
    goal."""
    max_angle: float = 0.785
    """rad of heading error to the carrot the heading critic tolerates (Nav2
    ``max_angle_to_furthest`` 0.785)."""
    log_samples: int = 16
    """Rollouts handed on for the viewer each cycle (0: none)."""

    def __post_init__(self) -> None:
        require_positive(self, "batch_size", "time_steps", "model_dt", "temperature",
                         "vx_std", "wz_std", "carrot_distance", "inflation")
        require_non_negative(self, "gamma", "w_collision", "w_obstacle", "w_mover", "w_path",
                             "w_goal", "w_heading", "max_angle", "log_samples")
