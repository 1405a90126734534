"""The MuJoCo plant: scene from a scenario (MjSpec), robot, movers, sensing (:class:`World`),
and the plant the episode loop runs (:class:`~maapf_mj.mujoco_sim.plant.MujocoPlant`)."""

from maapf_mj.mujoco_sim.plant import MujocoPlant, MujocoRunConfig
from maapf_mj.mujoco_sim.scene import ROBOT_XML, SceneConfig, build_spec, export_scene
from maapf_mj.mujoco_sim.world import World

__all__ = ["ROBOT_XML", "MujocoPlant", "MujocoRunConfig", "SceneConfig", "World", "build_spec",
           "export_scene"]
