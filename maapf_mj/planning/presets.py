"""Named planners: traditional A* (F1 only) and the ablations of the paper's Fig. 5(c) / Table 2."""

from __future__ import annotations

import dataclasses

from maapf_mj.planning.cost import CostParams

IMPROVED = CostParams()
"""The full cost F1 + F2 + F3 + F4 + F5 with the spec's defaults."""
F1234 = dataclasses.replace(IMPROVED, w_slope=0.0)
F123 = dataclasses.replace(F1234, w_steering=0.0)
F12 = dataclasses.replace(F123, w_smoothness=0.0)
TRADITIONAL = dataclasses.replace(F12, w_proximity=0.0)
"""F1 only: on a flat map this is octile A*."""

PLANNERS: dict[str, CostParams] = {
    "traditional": TRADITIONAL,
    "f12": F12,
    "f123": F123,
    "f1234": F1234,
    "improved": IMPROVED,
}
"""Planner name → cost, in the order of the paper's Table 2 / Fig. 5(c)."""


def with_planner(name: str, base: CostParams) -> CostParams:
    """``base`` (e.g. a scenario's ``[planner]`` settings) with the term weights of planner ``name``.

    The weights a preset switches off stay off; the others keep ``base``'s values, so a
    scenario's tuning of ``k``, ``r``, ``S``… applies to every planner.
    """
    preset = PLANNERS[name]
    return dataclasses.replace(base, **{
        f.name: (0.0 if getattr(preset, f.name) == 0 else getattr(base, f.name))
        for f in dataclasses.fields(CostParams) if f.name.startswith("w_")})
