"""``maapf run SCENARIO``: one episode of a scenario, printed as a summary (or ``--json``)."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path
from typing import Any

from maapf_mj.commands import SUMMARIES, argtypes
from maapf_mj.episode import EpisodeSummary
from maapf_mj.errors import ScenarioError
from maapf_mj.jsonout import dumps
from maapf_mj.methods import METHODS, method_spec, with_local
from maapf_mj.plant import PLANTS
from maapf_mj.prediction.config import PREDICTOR_NAMES
from maapf_mj.resources import resource_dir
from maapf_mj.scenario import Scenario, load_scenario
from maapf_mj.commands import pictures
from maapf_mj.commands.pictures import add_picture_args
from maapf_mj.viz.options import add_rerun_args

DEFAULT_ROBOT = "mujoco"
"""The plant ``--robot`` picks when not given."""
DEFAULT_METHOD = "maapf+"
"""The method ``--method`` picks when not given: MAAPF with the improved settings (``maapf``
is the paper's, unchanged)."""
DEFAULT_SCENARIO: Path = resource_dir("sim") / "paper_table4.toml"
"""The scenario run when none is given."""
DEFAULT_RRD = "runs/{scenario}-{robot}-{method}-{seed}.rrd"
"""Where the recording goes unless ``--rrd PATH`` or ``--no-rrd`` is given."""


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "run", help=SUMMARIES["run"],
        description="Run one episode of a scenario: plan, sense, predict, avoid, until the robot "
                    "reaches the goal, gets stuck or times out; print the outcome, time, path "
                    "length, collisions, minimum clearance and number of local plans.")
    p.add_argument("scenario", type=Path, nargs="?", default=DEFAULT_SCENARIO, metavar="SCENARIO",
                   help=f"scenario TOML file or the name of a shipped one (default: "
                        f"{DEFAULT_SCENARIO.stem})")
    p.add_argument("--robot", choices=tuple(PLANTS), default=DEFAULT_ROBOT,
                   help=f"plant: the paper's point robot or the MuJoCo robot (default: {DEFAULT_ROBOT})")
    p.add_argument("--method", choices=tuple(METHODS), default=DEFAULT_METHOD, metavar="METHOD",
                   help=f"navigation method (default: {DEFAULT_METHOD}): "
                        + "; ".join(f"{k}: {m.description}" for k, m in METHODS.items()))
    p.add_argument("--predictor", choices=PREDICTOR_NAMES, default=None,
                   help="predictor that drives the local map (default: the scenario's "
                        "[prediction] predictor); all of them run and are scored")
    p.add_argument("--seed", type=argtypes.seed, default=None, metavar="N",
                   help="seed of the sensor noise and the particle filter (default: [sim] seed)")
    p.add_argument("--speed", type=float, default=None, metavar="M/S",
                   help="override the robot's cruise speed ([robot] cruise_speed)")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="override the episode timeout ([sim] duration)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--events", action="store_true", help="also list the episode's events")
    add_nav_args(p)
    add_rerun_args(p, default_rrd=DEFAULT_RRD, camera=True)
    add_picture_args(p)
    p.set_defaults(func=_run)


NAV_ARGS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("--goal-exponent", "goal_exponent", {"type": float, "metavar": "N",
                                          "help": "n of the improved repulsion's (ρ/L)^n (paper 2, maapf+ 0)"}),
    ("--goal-length", "goal_length", {"type": float, "metavar": "M",
                                      "help": "L (m) normalising ρ in (ρ/L)^n (paper 1)"}),
    ("--mover-exponent", "mover_exponent", {"type": float, "metavar": "N",
                                            "help": "n of (ρ/L)^n for the predicted footprints "
                                                    "alone (default: --goal-exponent's)"}),
    ("--mover-exponent-movers", "mover_exponent_movers", {
        "choices": ("all", "faster"),
        "help": "whose footprints take --mover-exponent: every mover's or those faster than the robot"}),
    ("--mover-exponent-holonomic", "mover_exponent_holonomic", {
        "choices": ("on", "off"),
        "help": "--mover-exponent on a holonomic robot too (off: the MuJoCo robot only)"}),
    ("--stall", "stall", {"choices": ("hold", "astar"),
                          "help": "when the local field stalls: hold (paper) or the local A*"}),
    ("--rejoin", "rejoin", {"choices": ("progress", "distance"),
                            "help": "rejoin the global path by progress (paper) or only within "
                                    "rejoin_distance of it"}),
    ("--recover-time", "recover_time", {
        "type": float, "metavar": "S",
        "help": "plan the global path again from the robot after S s without progress (0: never)"}),
    ("--local-goal", "local_goal", {
        "choices": ("nearest", "forward"),
        "help": "each local goal the first free node at R_d past the progress index (paper) or "
                "never behind the last one of the same excursion"}),
    ("--footprints", "footprints", {"choices": ("chain", "space-time"),
                                    "help": "predicted footprints: the whole chain (paper) or "
                                            "space-time (only where the robot could be)"}),
    ("--commit", "commit", {"choices": ("on", "off"),
                            "help": "keep a local A* plan until it is blocked (maapf+: on)"}),
    ("--commit-shorter", "commit_shorter", {
        "type": float, "metavar": "F",
        "help": "drop a committed local plan for a local A* path at most F times its rest "
                "(checked every replan_period; 0: never)"}),
    ("--start", "start", {"choices": ("as-planned", "aligned"),
                          "help": "a new local path as planned (paper) or aligned: from the robot, "
                                  "turning onto it first (maapf+)"}),
    ("--give-way", "give_way", {"choices": ("on", "off"),
                                "help": "give way to a mover forecast to come within "
                                        "give_way_clearance of the planned motion"}),
    ("--give-way-forecast", "give_way_forecast", {
        "choices": ("predictor", "latest-velocity"),
        "help": "give_way's forecast of the movers: the predictor's (1 Hz) or the velocity of "
                "their last give_way_window s of detections"}),
    ("--give-way-movers", "give_way_movers", {
        "choices": ("faster", "all"),
        "help": "give way to movers faster than the robot only, or to every mover"}),
    ("--give-way-brake", "give_way_brake", {
        "choices": ("on", "off"),
        "help": "stand still when every evasive motion is forecast to touch a mover "
                "(passive safety)"}),
    ("--give-way-turns", "give_way_turns", {
        "choices": ("on", "off"),
        "help": "a differential drive's evasive motions also turn on the spot to each of 16 "
                "headings, then drive straight"}),
    ("--give-way-slow-time", "give_way_slow_time", {
        "type": float, "metavar": "S",
        "help": "also give way to a slower mover the planned motion touches within S s"}),
    ("--stall-margin", "stall_margin", {"type": float, "metavar": "M",
                                        "help": "m the local A* keeps from static cylinders "
                                                "beyond the robot's radius where it can"}),
    ("--speed-margin", "speed_margin", {"type": float, "metavar": "S",
                                        "help": "grow footprints by the mover's speed × S (s)"}),
)
"""The navigator mechanisms' overrides: flag, ``[local]`` field, argparse settings."""


def add_nav_args(p: argparse.ArgumentParser) -> None:
    """The ``[local]`` mechanism overrides (``--stall`` …) of ``maapf run`` (``maapf bench``
    names mechanisms by method instead: ``maapf+NAME+…``)."""
    g = p.add_argument_group("navigator mechanisms (override the scenario's [local] and the "
                             "method's own settings)")
    for flag, field, kwargs in NAV_ARGS:
        g.add_argument(flag, dest=field, default=None, **kwargs)


def nav_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The ``[local]`` values given on the command line, validated."""
    from maapf_mj.local.apf import ApfParams

    out = {field: getattr(args, field) for _, field, _ in NAV_ARGS if getattr(args, field) is not None}
    for _, field, kwargs in NAV_ARGS:
        if field in out and kwargs.get("choices") == ("on", "off"):
            out[field] = out[field] == "on"
    try:
        dataclasses.replace(ApfParams(), **out)
    except ValueError as exc:
        raise ScenarioError(f"[local] override: {exc}") from None
    return out


def apply_overrides(scenario: Scenario, *, speed: float | None = None,
                    duration: float | None = None) -> Scenario:
    """``scenario`` with the command line's ``--speed`` / ``--duration`` applied."""
    changes = {}
    if speed is not None:
        if not (math.isfinite(speed) and speed > 0):
            raise ScenarioError(f"--speed must be > 0 m/s, got {speed:g}")
        r = scenario.robot
        changes["robot"] = dataclasses.replace(r, cruise_speed=speed, max_speed=max(r.max_speed, speed))
    if duration is not None:
        if not (math.isfinite(duration) and duration > 0):
            raise ScenarioError(f"--duration must be > 0 s, got {duration:g}")
        changes["sim"] = dataclasses.replace(scenario.sim, duration=duration)
    return scenario.with_overrides(**changes) if changes else scenario


def check_plant(scenario: Scenario, robot: str, *, camera: float = 0.0) -> None:
    """:class:`ScenarioError` for what only the MuJoCo robot can do, asked of the point robot
    (it would be ignored silently)."""
    if robot == "mujoco":
        return
    if scenario.sensor.mode == "lidar":
        raise ScenarioError(f"{scenario.source or scenario.name}: [sensor] mode 'lidar' needs the "
                            f"MuJoCo robot (--robot mujoco), not {robot!r}")
    if camera:
        raise ScenarioError(f"--camera needs the MuJoCo robot (--robot mujoco), not {robot!r}")


def format_summary(s: EpisodeSummary, *, events: bool = False) -> str:
    """The human-readable summary ``maapf run`` prints."""
    end = s.end
    lines = [
        f"{s.scenario}: {s.method} ({s.robot} robot, predictor {s.predictor}, seed {s.seed})",
        f"  outcome        {s.outcome}" + (f" (then {end})" if end not in (None, s.outcome) else ""),
        f"  time           {s.time:.2f} s",
        f"  path length    {s.path_length:.2f} m",
        f"  collisions     {s.collisions}"
        + (f" ({', '.join(s.collided_with)})" if s.collisions else ""),
        f"  min clearance  {s.min_clearance:.3f} m",
        f"  local plans    {s.local_plans}",
        f"  final position ({s.final_xy[0]:.2f}, {s.final_xy[1]:.2f})",
    ]
    scored = {k: v for k, v in s.predictor_errors.items() if v.n}
    if scored:
        lines.append("  predictors     " + "; ".join(
            f"{k} ADE {v.ade:.3f} m FDE {v.fde:.3f} m (n={v.n})" for k, v in scored.items()))
    lines.append(f"  wall time      {s.wall_time:.2f} s ({s.real_time_factor:.0f}× real time)")
    if events:
        lines += [f"  {e.t:8.2f} s  {e.kind:<10} {e.message}" for e in s.events]
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    scenario = apply_overrides(load_scenario(args.scenario), speed=args.speed, duration=args.duration)
    check_plant(scenario, args.robot, camera=args.camera)
    from maapf_mj.loop import run_episode
    from maapf_mj.viz.session import episode_session

    from maapf_mj.episode import combine

    seed = scenario.sim.seed if args.seed is None else args.seed
    pictures.check(args)
    recorder, chase = pictures.observers(args)
    method = with_local(method_spec(args.method), nav_overrides(args))
    with episode_session(args, scenario, robot=args.robot, method=args.method, seed=seed) as rec:
        summary = run_episode(scenario, plant=args.robot, method=method,
                              predictor=args.predictor, seed=seed,
                              observer=combine(rec.observer, recorder, chase))
    if args.json:
        print(dumps(summary.as_dict(include_events=args.events)))
    else:
        print(format_summary(summary, events=args.events))
    if rec.path is not None:
        print(f"recording: {rec.path} (open with: rerun {rec.path})",
              file=sys.stderr if args.json else sys.stdout)
    pictures.draw(args, recorder, chase)
    return 0
