"""``maapf scene SCENARIO --out scene.xml``: export a scenario's MuJoCo scene as plain MJCF."""

from __future__ import annotations

import argparse
from pathlib import Path

from maapf_mj.commands import SUMMARIES
from maapf_mj.scenario import load_scenario


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "scene", help=SUMMARIES["scene"],
        description="Build the scenario's MuJoCo scene (terrain heightfield, cylinders, movers "
                    "as mocap bodies, the robot at the start) and write it as MJCF that plain "
                    "MuJoCo loads: python -m mujoco.viewer --mjcf OUT.")
    p.add_argument("scenario", type=Path, metavar="SCENARIO", help="scenario TOML file, or the name of a shipped one (paper_static, "
                        "paper_table3, paper_table4)")
    p.add_argument("--out", type=Path, default=Path("scene.xml"), metavar="FILE",
                   help="MJCF file to write; the heightfield goes beside it as "
                        "<stem>.terrain.bin (default: scene.xml)")
    p.add_argument("--robot", type=Path, default=None, metavar="ROBOT.xml",
                   help="robot MJCF to attach (default: assets/robot.xml)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from maapf_mj.mujoco_sim.scene import SceneConfig, export_scene

    scenario = load_scenario(args.scenario)
    config = SceneConfig() if args.robot is None else SceneConfig(robot_xml=args.robot)
    xml, hfield = export_scene(scenario, args.out, config)
    print(f"wrote {xml} and {hfield} ({scenario.terrain.shape[0]}×{scenario.terrain.shape[1]} "
          f"terrain, {len(scenario.obstacles)} cylinders, {len(scenario.movers)} movers); "
          f"view: python -m mujoco.viewer --mjcf {xml}")
    return 0
