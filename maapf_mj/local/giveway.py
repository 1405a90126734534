"""Giving way to movers the robot cannot outrun (``[local] give_way``): :func:`give_way`.

The local map treats a mover's predicted positions as static cylinders, and a local path keeps
the robot's radius from them — at the time it is planned. A pedestrian at 2–3 m/s (four to six
times the robot's cruise speed) covers the detection radius in two seconds: it reaches the
robot's path before the next re-plan, and the replayed pedestrians do not react to the robot.

Every navigator tick, :func:`give_way` checks the robot's next ``horizon`` seconds in space and
time: where the robot will be, following its reference path at cruise speed (or turning on the
spot, or applying the twist it was handed), against where every tracked mover will be by the
forecast it is handed (:class:`~maapf_mj.local.rollout.MoverForecast`; ``[local]
give_way_forecast``: the navigator's own — the latest observation and the configured
predictor's positions, nothing predicted again — or the latest detections' velocity,
:func:`~maapf_mj.local.sampling.latest_velocity_forecast`). When the
footprint of a mover the robot cannot outrun — one forecast faster than the robot's cruise
speed over the horizon; slower ones are the local plan's business, unless ``every_mover``
(``[local] give_way_movers = "all"``) or, with ``slow_time`` > 0 (``[local]
give_way_slow_time``), the planned motion is forecast to touch one within ``slow_time`` s (a
collision monitor: the local plan kept clear of it when planned, but a committed plan is not
re-planned while a slow mover closes in from the side) — comes within
``clearance`` of the robot's on that motion, it scores a few candidate
motions over the same horizon by the smallest predicted gap to any mover and any static
cylinder (off the map: no candidate) and picks, among those that keep ``clearance``, the one
that ends nearest to where the planned motion would have taken the robot (stepping aside
rather than back when both are safe); when none keeps it, the one with the largest smallest
gap — or, with ``brake`` (``[local] give_way_brake``), standing still when every candidate
(standing still too) is forecast to touch a mover or a cylinder within ``brake_time`` s: a
contact forecast that soon on every motion then finds the robot at rest
(passive safety: a collision while moving is the robot's fault, one at rest is not). Once
braked, it stays still until a candidate keeps ``clearance`` again (``braked``): a robot that
stops and moves off again, as the forecasts of a closing mover change, is moving when hit. The
candidates are the motions the plant can make at once:

- a plant that follows a path in any direction (``holonomic``, the point robot): a straight
  line at cruise speed in each of ``_DIRECTIONS`` headings, and standing still;
- a heading-bound plant (the MuJoCo differential drive): the twists ``(v, ω)`` of
  ``v ∈ {v_min (if < 0), 0, v_max/2, v_max}`` × ``ω ∈ {−ω_max, −ω_max/2, 0, ω_max/2, ω_max}``
  held for the horizon (``(0, 0)``: stopping); with ``turns`` (``[local] give_way_turns``) also
  turning on the spot at ``ω_max``, the shorter way, to each of the ``_DIRECTIONS`` headings
  and then driving straight at ``v_max`` (the plant is handed the first step's twist: the
  headings are absolute, so the next tick's candidate for the same heading goes on with it).

Pure numpy: no MuJoCo, no rerun.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from maapf_mj.local.controller_cfg import TwistLimits
from maapf_mj.local.localmap import near
from maapf_mj.local.rollout import (MoverForecast, mover_gaps, off_map, rollout, static_gaps,
                                    travelled)
from maapf_mj.local.route import follow

_DT = 0.1
"""s between the sampled times of the horizon."""
_DIRECTIONS = 16
"""Headings of the straight-line candidates of a holonomic plant."""


@dataclass(frozen=True)
class Evasion:
    """A motion chosen to give way: ``name`` (``stop``, ``heading 90°``, ``twist (0.50,
    -1.00)``), its ``positions`` ``(T + 1, 2)`` over the horizon, the smallest predicted gap
    ``clearance`` (m) on it, the mover ``threat`` that came within the clearance on the planned
    motion, the gap on that motion ``planned_gap`` (m) ``at`` s from now; ``braked``:
    standing still by the brake rule. The plant is handed
    the path ``reference`` (``(1, 2)``: stand still) or, when it is not ``None``, the ``twist``
    (``reference`` then the planned one, for the cross-track error)."""

    name: str
    positions: np.ndarray
    clearance: float
    threat: str
    planned_gap: float
    at: float
    reference: np.ndarray
    twist: tuple[float, float] | None
    braked: bool = False
    """Standing still by the brake rule (``brake``), not as the best of the candidates."""


def give_way(t: float, robot: np.ndarray, yaw: float, reference: np.ndarray,
             twist: tuple[float, float] | None, forecast: MoverForecast, static: np.ndarray, *,
             limits: TwistLimits, holonomic: bool, robot_radius: float, horizon: float,
             clearance: float, bounds=None, brake: bool = False,
             brake_time: float = 0.5, every_mover: bool = False,
             braked: bool = False, slow_time: float = 0.0, turns: bool = False
             ) -> Evasion | None:
    """The motion to make instead of the planned one at time ``t`` (s), or ``None`` when the
    planned one keeps ``clearance`` (m) over the next ``horizon`` s from every mover forecast
    faster than ``limits.v_max`` (``every_mover``: from every mover) and does not touch a
    slower one within ``slow_time`` s.

    The planned motion: ``twist`` ``(v, ω)`` held (when the navigator hands the plant one),
    else ``reference`` (K, 2) followed at ``limits.v_max`` (:func:`~maapf_mj.local.route.follow`).
    ``forecast``: the tracked movers; ``static`` (K, 3) cylinders; ``bounds`` the map's box;
    ``brake``: stand still when every candidate is forecast to touch within ``brake_time`` s,
    and go on standing, when the last call ``braked``, until one keeps ``clearance``;
    ``turns``: a heading-bound plant's candidates also turn on the spot, then drive.
    """
    if not len(forecast):
        return None
    tau = np.arange(0.0, horizon + 1e-9, _DT)
    movers = forecast.at(t + tau)
    speed = travelled(movers) / tau[-1]
    # a mover the robot can outrun is the local plan's business (unless every_mover)
    fast = ~(speed <= limits.v_max) | every_mover
    if fast.all() or slow_time <= 0:
        soon = np.zeros(len(tau), dtype=bool)
    else:
        soon = tau <= slow_time
    if not fast.any() and not soon.any():
        return None  # no gap to measure: the planned motion is not needed
    pose = np.array([robot[0], robot[1], yaw])
    if twist is not None:
        planned = rollout(pose, np.tile(twist, (len(tau) - 1, 1)), _DT)[:, :2]
    else:
        planned = follow(np.asarray(reference, dtype=np.float64).reshape(-1, 2), robot,
                         limits.v_max * _DT, len(tau) - 1)
    gaps = np.array([np.hypot(*(planned - movers[m]).T) for m in range(len(forecast))]
                    ) - forecast.radii[:, None] - robot_radius
    threat = np.where(fast[:, None], gaps < clearance, (gaps <= 0.0) & soon)
    if not threat.any():
        return None
    masked = np.where(threat, gaps, np.inf)
    worst = np.unravel_index(np.argmin(masked), gaps.shape)
    names, positions, commands = _candidates(pose, tau, limits, holonomic, turns)
    statics = near(static, robot, limits.v_max * horizon + robot_radius + clearance)
    gap = np.minimum(mover_gaps(positions, movers, forecast.radii, robot_radius),
                     static_gaps(positions, statics, robot_radius))
    off = off_map(positions, bounds).any(axis=1)
    score = np.where(off, -np.inf, gap.min(axis=1))
    safe = score >= clearance
    if safe.any():
        lag = np.hypot(*(positions[:, -1] - planned[-1]).T)
        best = int(np.argmin(np.where(safe, lag, np.inf)))
    else:
        best = int(np.argmax(score))
    braked = brake and not safe.any() and (
        braked or bool((off | (gap[:, tau <= brake_time] <= 0.0).any(axis=1)).all()))
    if braked:
        best = names.index("stop")
    v, w = commands[best]
    if holonomic:
        reference, twist = positions[best, [0, -1]] if v > 0 else robot[None].copy(), None
    else:
        reference, twist = np.asarray(reference, dtype=np.float64), (float(v), float(w))
    return Evasion(names[best], positions[best], float(score[best]), forecast.names[worst[0]],
                   float(gaps[worst]), float(tau[worst[1]]), reference, twist, braked)


def _candidates(pose: np.ndarray, tau: np.ndarray, limits: TwistLimits, holonomic: bool,
                turns: bool = False) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Names, positions ``(C, T + 1, 2)`` at times ``tau`` and commands ``(C, 2)`` of the
    candidate motions from ``pose`` (a holonomic plant's commands: ``(speed, heading)``;
    ``turns``: a heading-bound plant's turn-then-go motions too, :func:`_turn_then_go`)."""
    headings = np.arange(_DIRECTIONS) * (2.0 * math.pi / _DIRECTIONS)
    if holonomic:
        speed = np.append(np.full(_DIRECTIONS, limits.v_max), 0.0)
        heading = np.append(headings, 0.0)
        step = np.column_stack([np.cos(heading), np.sin(heading)]) * speed[:, None]
        positions = pose[:2] + step[:, None, :] * tau[None, :, None]
        names = [f"heading {math.degrees(h):.0f}°" for h in headings] + ["stop"]
        return names, positions, np.column_stack([speed, heading])
    vs = sorted({min(limits.v_min, 0.0), 0.0, 0.5 * limits.v_max, limits.v_max})
    ws = np.array([-1.0, -0.5, 0.0, 0.5, 1.0]) * limits.w_max
    commands = np.array([(v, w) for v in vs for w in ws])
    controls = np.repeat(commands[:, None, :], len(tau) - 1, axis=1)
    names = ["stop" if v == 0 and w == 0 else f"twist ({v:.2f}, {w:.2f})" for v, w in commands]
    if turns:
        controls = np.concatenate((controls, _turn_then_go(pose[2], headings, len(tau) - 1, limits)))
        commands = controls[:, 0]
        names += [f"turn to {math.degrees(h):.0f}° then go" for h in headings]
    positions = rollout(pose, controls, _DT)[..., :2]
    return names, positions, commands


def _turn_then_go(yaw: float, heading: np.ndarray, steps: int, limits: TwistLimits) -> np.ndarray:
    """Controls ``(H, steps, 2)``, ``_DT`` s each: turn on the spot from ``yaw`` at
    ``limits.w_max``, the shorter way, to each ``heading`` (the last turning step only the rest
    of the angle), then ``limits.v_max`` straight."""
    turn = (np.asarray(heading, dtype=np.float64) - yaw + math.pi) % (2.0 * math.pi) - math.pi
    k = np.arange(steps)
    # the angle turned in step k: w_max dt until the turn is done, the rest in the last one
    w = np.clip(np.abs(turn)[:, None] - k * limits.w_max * _DT, 0.0, limits.w_max * _DT) / _DT
    going = np.abs(turn)[:, None] <= k * limits.w_max * _DT
    return np.stack([np.where(going, limits.v_max, 0.0), np.sign(turn)[:, None] * w], axis=-1)
