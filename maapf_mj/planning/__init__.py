"""Global planning: the improved A* of MAAPF and its traditional / ablated variants."""

from maapf_mj.planning.astar import ENGINES, PlanResult, Planner, choose_engine, plan, warm_up
from maapf_mj.planning.cost import CostParams, CostTerms, evaluate_path
from maapf_mj.planning.metrics import PathMetrics, path_metrics, turning_points
from maapf_mj.planning.presets import F12, F123, F1234, IMPROVED, PLANNERS, TRADITIONAL, with_planner

__all__ = [
    "ENGINES", "F12", "F123", "F1234", "IMPROVED", "PLANNERS", "TRADITIONAL", "CostParams",
    "CostTerms", "PathMetrics", "PlanResult", "Planner", "choose_engine", "evaluate_path", "path_metrics", "plan",
    "turning_points", "warm_up", "with_planner",
]
