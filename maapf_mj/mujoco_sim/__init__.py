"""The MuJoCo plant: scene from a scenario (MjSpec), robot, movers, sensing, episode runner."""

from maapf_mj.mujoco_sim.runner import MujocoRunConfig, run_mujoco_episode
from maapf_mj.mujoco_sim.scene import ROBOT_XML, SceneConfig, build_spec, export_scene
from maapf_mj.mujoco_sim.world import World

__all__ = ["ROBOT_XML", "MujocoRunConfig", "SceneConfig", "World", "build_spec", "export_scene",
           "run_mujoco_episode"]
