"""MAAPF on a MuJoCo differential-drive robot.

Pure algorithms (terrain, A*, predictors, potential fields, local map, the navigator, tracking
control) live in modules that import neither ``mujoco`` nor ``rerun``; one episode loop
(``maapf_mj.loop``) runs them on a plant (``maapf_mj.plant``: the point robot or the MuJoCo
robot of ``maapf_mj.mujoco_sim``); the rerun logging is ``maapf_mj.viz``.
"""

__version__ = "0.1.0"

_API = ("Trace", "load_scenario", "make_scenario", "read_tables", "run_episode")


def __getattr__(name: str):
    """The notebook API (:mod:`maapf_mj.api`), imported on first use so that ``import maapf_mj``
    stays light."""
    if name in _API:
        from maapf_mj import api

        return getattr(api, name)
    raise AttributeError(f"module 'maapf_mj' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_API])
