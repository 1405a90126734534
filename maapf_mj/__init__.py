"""MAAPF on a MuJoCo differential-drive robot.

Pure algorithms (terrain, A*, predictors, potential fields, local map, fusion, tracking
control) live in modules that import neither ``mujoco`` nor ``rerun``; the physics side is
``maapf_mj.mujoco_sim`` and the rerun logging is ``maapf_mj.viz``.
"""

__version__ = "0.1.0"
