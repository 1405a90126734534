"""rerun logging at the edge: an episode observer, the static scene, the blueprint and the
``--rrd/--spawn/--connect`` options. Nothing outside this package imports ``rerun``."""

from maapf_mj.viz.blueprint import episode_blueprint
from maapf_mj.viz.logger import LoggerConfig, RerunLogger
from maapf_mj.viz.stream import Recording, RecordingError, add_rerun_args, open_recording

__all__ = ["LoggerConfig", "Recording", "RecordingError", "RerunLogger", "add_rerun_args",
           "episode_blueprint", "open_recording"]
