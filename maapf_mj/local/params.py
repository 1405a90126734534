"""The navigator's parameters, built by the scenario (:meth:`maapf_mj.scenario.Scenario.nav_params`)
or by hand: ``local/`` depends on these, never on :mod:`maapf_mj.scenario`."""

from __future__ import annotations

from dataclasses import dataclass

from maapf_mj.local.apf import ApfParams
from maapf_mj.local.controller_cfg import DwaCfg, MppiCfg, TwistLimits
from maapf_mj.planning.cost import CostParams
from maapf_mj.prediction.config import PredictionConfig
from maapf_mj.validation import require_positive


@dataclass(frozen=True, kw_only=True)
class NavParams:
    """What the navigator is configured with (a scenario's ``[local]``, ``[sensor]``,
    ``[prediction]``, ``[robot]``, ``[dwa]`` and ``[mppi]`` sections provide them: :meth:`maapf_mj.scenario.Scenario.nav_params`)."""

    local: ApfParams = ApfParams()
    detection_radius: float = 5.0
    """``R_d`` (m): the local map's radius."""
    prediction: PredictionConfig = PredictionConfig()
    limits: TwistLimits = TwistLimits()
    """The twists ``dwa`` and ``mppi`` may command (``[robot] cruise_speed``, ``max_yaw_rate``)."""
    dwa: DwaCfg = DwaCfg()
    mppi: MppiCfg = MppiCfg()
    holonomic: bool = False
    """The robot follows a path in any direction (the point plant): no turning on the spot onto
    a new local path (``[local] start = "aligned"`` acts as ``as-planned``); the loop sets it
    from the plant."""
    planner: CostParams = CostParams()
    """``[planner]``: the cost the local A* (``[local] stall = "astar"``) shares with the global
    planner (its preset ``stall_planner`` switches terms off)."""

    def __post_init__(self) -> None:
        require_positive(self, "detection_radius")
