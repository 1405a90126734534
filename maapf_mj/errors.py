"""Typed exceptions. The CLI turns every :class:`MaapfError` into one line and exit code 2."""


class MaapfError(Exception):
    """Base class of every error this package raises on purpose."""


class ScenarioError(MaapfError):
    """A scenario file is missing, malformed, or describes an impossible setup."""


class MapError(MaapfError):
    """A terrain or grid map is invalid (NaN heights, wrong shape, bad spacing...)."""


class PlanningError(MaapfError):
    """A planner was asked something it cannot answer (start off the map, no path...)."""


class NoPathError(PlanningError):
    """The goal cannot be reached from the start."""


class DataError(MaapfError):
    """An external data file (MovingAI, ETH/UCY, BARN) is missing or does not parse."""


class PredictionError(MaapfError):
    """A predictor got an unusable history or horizon."""


class SimulationError(MaapfError):
    """The simulation cannot be built or run as configured."""


class MissingExtraError(MaapfError):
    """An optional feature's extra (``plots``, ``notebook``, ``cluster``) is not installed."""
