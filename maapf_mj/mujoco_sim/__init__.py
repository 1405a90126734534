"""The MuJoCo plant: scene from a scenario (MjSpec), robot, movers, sensing, episode runner."""

from maapf_mj.mujoco_sim.scene import ROBOT_XML, SceneConfig, build_spec, export_scene

__all__ = ["ROBOT_XML", "SceneConfig", "build_spec", "export_scene"]
