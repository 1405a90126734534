"""Entity paths and timelines of a maapf recording, in one place (the logger, the blueprint, the
tests and ``docs/inspecting.md`` all name them from here).

``world/…`` is the 3D scene (metres, z up, x = column·spacing, y = row·spacing as in
:mod:`maapf_mj.terrain`); ``top/…`` is the same run seen from above in 2D (x, y in metres);
``metrics/…`` are scalars; ``events`` is the text log.
"""

from __future__ import annotations

STEP = "step"
"""Sequence timeline: the control tick index."""
SIM_TIME = "sim_time"
"""Duration timeline: simulated seconds."""

# static scene
TERRAIN = "world/terrain"
OBSTACLES = "world/obstacles"
START = "world/start"
GOAL = "world/goal"
GLOBAL_PATH = "world/global_path"

# per tick, 3D
ROBOT = "world/robot"
ROBOT_GEOMS = "world/robot/geoms"
DETECTION_RADIUS = "world/robot/detection_radius"
MOVERS = "world/movers"
DETECTIONS = "world/detections"
TRAILS = "world/trails"
ROBOT_TRAIL = "world/trails/robot"
MOVER_TRAILS = "world/trails/movers"
REFERENCE_PATH = "world/reference_path"
LOCAL_GOAL = "world/local_goal"
LOCAL_PATH = "world/local_path"
LOCAL_OBSTACLES = "world/local_map"
ROLLOUT = "world/rollout"
"""The twist controller's (``dwa``, ``mppi``) chosen rollout."""
FORCES = "world/forces"
"""Three labelled arrows at the robot, in the order of :data:`FORCE_KINDS`."""
PREDICTIONS = "world/predictions"
TRUE_FUTURE = "world/predictions/truth"

# per tick, top-down 2D
TOP = "top"
TOP_OBSTACLES = "top/obstacles"
TOP_LOCAL_MAP = "top/local_map"
TOP_ROBOT = "top/robot"
TOP_ROBOT_TRAIL = "top/trails/robot"
TOP_GLOBAL_PATH = "top/global_path"
TOP_START = "top/start"
TOP_GOAL = "top/goal"
TOP_DETECTIONS = "top/detections"
TOP_DETECTION = "top/detection_radius"
TOP_MOVERS = "top/movers"
TOP_LOCAL_GOAL = "top/local_goal"
TOP_LOCAL_PATH = "top/local_path"
TOP_ROLLOUT = "top/rollout"
TOP_ROLLOUTS = "top/rollouts"
"""A sample of the rollouts the twist controller evaluated."""
TOP_PREDICTIONS = "top/predictions"
TOP_TRUE_FUTURE = "top/predictions/truth"

# scalars and text
METRICS = "metrics"
SPEED = "metrics/speed"
CLEARANCE = "metrics/clearance"
CROSS_TRACK = "metrics/cross_track_error"
PLANNER_TIME = "metrics/planner_time"
MODE = "metrics/mode"
PREDICTION_ERROR = "metrics/prediction_error"
EVENTS = "events"
CAMERA = "camera/image"

FORCE_KINDS = ("attractive", "repulsive", "total")


def prediction(predictor: str, *, top: bool = False) -> str:
    return f"{TOP_PREDICTIONS if top else PREDICTIONS}/{predictor}"


def prediction_error(predictor: str) -> str:
    return f"{PREDICTION_ERROR}/{predictor}"


def true_future(mover: str, *, top: bool = False) -> str:
    return f"{TOP_TRUE_FUTURE if top else TRUE_FUTURE}/{mover}"
