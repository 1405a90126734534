"""The navigation methods (``--method``): what each is made of, as data. Stdlib only, so the
CLI can list and check methods without loading any algorithm.

A method is a global planner, a local controller and whether the movers' predictions enter
the local map. The navigator (:mod:`maapf_mj.local.navigator`) reads a :class:`MethodSpec`:

- ``global_planner``: ``improved`` / ``traditional`` A* (:mod:`maapf_mj.planning`) plans a
  global path the robot follows; ``none`` makes the method *reactive* (no global path, the
  local controller drives towards the goal for the whole episode).
- ``local``: the local controller, one of :data:`LOCAL_CONTROLLERS`. The three potential fields
  (``improved``, ``conventional``, ``escape``; :data:`FIELD_KINDS`) are integrated into a local
  path the plant tracks; ``none`` follows the global path blindly. ``dwa`` and ``mppi``
  (:data:`TWIST_CONTROLLERS`, :mod:`maapf_mj.local.sampling`) answer a twist ``(v, ω)``
  instead of a path: :attr:`~maapf_mj.local.navigator.NavOutput.twist`.
- ``local_overrides``: ``[local]`` parameters (fields of
  :class:`~maapf_mj.local.apf.ApfParams`) this method sets whatever the scenario says — a
  method that carries its own navigation settings.

Adding a method: one :class:`MethodSpec` in :data:`METHODS` (and, for a new kind of local
controller, its name in :data:`LOCAL_CONTROLLERS` and its strategy in the navigator).
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from maapf_mj.errors import MaapfError

GlobalPlanner = Literal["improved", "traditional", "none"]

FIELD_KINDS: tuple[str, ...] = ("improved", "conventional", "escape")
"""The potential fields of :mod:`maapf_mj.local.apf` (its ``FieldKind``)."""

LOCAL_CONTROLLERS: dict[str, str] = {
    "improved": "the improved APF (bounded attraction, goal-guided repulsion)",
    "conventional": "the conventional (Khatib) APF",
    "escape": "the conventional APF with an escape force out of local minima",
    "none": "no local controller: the global path is followed whatever comes",
    "dwa": "the Dynamic Window Approach (Nav2 DWB) among the predicted movers: a twist",
    "mppi": "Model Predictive Path Integral control (Nav2 MPPI) among the predicted movers: a twist",
}
"""Local controller kind → what it is."""

TWIST_CONTROLLERS: tuple[str, ...] = ("dwa", "mppi")
"""The local controllers that answer a twist ``(v, ω)`` (:mod:`maapf_mj.local.sampling`)."""


class MethodError(MaapfError):
    """An unknown method or predictor name."""


@dataclass(frozen=True, kw_only=True)
class MethodSpec:
    """What a navigation method is made of."""

    name: str
    global_planner: GlobalPlanner
    local: str
    """Kind of local controller: a key of :data:`LOCAL_CONTROLLERS`."""
    uses_prediction: bool
    """Whether the predicted positions of the movers enter the local map."""
    description: str
    local_overrides: Mapping[str, Any] = field(default_factory=lambda: types.MappingProxyType({}))
    """``[local]`` parameters this method sets over the scenario's (field name → value)."""

    def __post_init__(self) -> None:
        if self.local not in LOCAL_CONTROLLERS:
            raise ValueError(f"method {self.name!r}: unknown local controller {self.local!r} "
                             f"(choose from {', '.join(LOCAL_CONTROLLERS)})")
        object.__setattr__(self, "local_overrides", types.MappingProxyType(dict(self.local_overrides)))

    @property
    def reactive(self) -> bool:
        """No global path: the local controller drives towards the goal every tick."""
        return self.global_planner == "none"

    @property
    def field(self) -> str | None:
        """The potential field kind of the local controller (``None`` when it is no field)."""
        return self.local if self.local in FIELD_KINDS else None


def _method(name: str, global_planner: GlobalPlanner, local: str, uses_prediction: bool,
            description: str) -> MethodSpec:
    return MethodSpec(name=name, global_planner=global_planner, local=local,
                      uses_prediction=uses_prediction, description=description)


IMPROVEMENTS: dict[str, Mapping[str, Any]] = {
    "exponent": {"goal_exponent": 0.0},
    "stall": {"stall": "astar"},
    "rejoin": {"rejoin": "distance"},
    "footprints": {"footprints": "space-time"},
    "commit": {"commit": True},
    "start": {"start": "aligned"},
    "giveway": {"give_way": True, "give_way_forecast": "latest-velocity"},
    "brake": {"give_way_brake": True},
    "shorter": {"commit_shorter": 0.5},
    "fastpush": {"mover_exponent": 2.0, "mover_exponent_movers": "faster",
                 "mover_exponent_holonomic": False},
}
"""The changes ``maapf+`` makes to the paper's MAAPF, by name → the ``[local]`` settings of
each (docs/local.md, "maapf+"): no goal-guidance factor in the repulsion (``(ρ/L)^0``); the
local A* when the field stalls; rejoin only within ``rejoin_distance`` of the global path;
space-time footprints; keep a local plan until it is blocked; start each new local path at the
robot, turning on the spot onto it first (added after the first evaluation: docs/benchmark.md);
give way to movers the robot cannot outrun, forecast from their latest detections' velocity
(added after the third); stand still when every motion is forecast into contact within half a
second (passive safety, with giving way; added in the third sitting); drop a committed local
path for a local A* path at most half its rest, and push a heading-bound robot away from the
footprints of movers faster than it with the paper's ``(ρ/L)^2`` (both added in the fifth
sitting). ``maapf bench --ablate`` runs each of the first four alone and all together."""

MAAPF_PLUS: tuple[str, ...] = tuple(IMPROVEMENTS)
"""The :data:`IMPROVEMENTS` ``maapf+`` makes: every one, in the order they were added."""

MAAPF_PLUS_SETTINGS: Mapping[str, Any] = types.MappingProxyType(
    {k: v for name in MAAPF_PLUS for k, v in IMPROVEMENTS[name].items()})
"""``maapf+``'s ``[local]`` overrides: every one of :data:`MAAPF_PLUS`."""


_FIXES = ("exponent", "stall", "rejoin", "footprints")
ABLATION: tuple[str, ...] = ("maapf", *(f"maapf+{n}" for n in _FIXES), "maapf+" + "+".join(_FIXES),
                             "maapf+")
"""``maapf bench --ablate``'s methods: the paper's MAAPF, each of the four fixes alone, the four
together, and ``maapf+`` (the four, commitment, which acts on local A* paths only, and aligned
starts of local paths)."""


def ablation(names: tuple[str, ...]) -> MethodSpec:
    """``maapf`` with the :data:`IMPROVEMENTS` ``names`` only (``maapf+`` with all of them):
    a method called ``maapf+NAME+…`` (``maapf`` when ``names`` is empty); ``method_spec``
    resolves those names too, so ``--methods maapf+stall+rejoin`` works."""
    unknown = [n for n in names if n not in IMPROVEMENTS]
    if unknown:
        raise MethodError(f"unknown improvement {unknown[0]!r} (choose from {', '.join(IMPROVEMENTS)})")
    if not names:
        return METHODS["maapf"]
    if set(names) == set(MAAPF_PLUS):
        return METHODS["maapf+"]
    overrides = {k: v for n in names for k, v in IMPROVEMENTS[n].items()}
    return dataclasses.replace(METHODS["maapf"], name="maapf+" + "+".join(names),
                               description=f"MAAPF with {', '.join(names)} of maapf+",
                               local_overrides=overrides)


METHODS: dict[str, MethodSpec] = {m.name: m for m in (
    _method("maapf", "improved", "improved", True,
            "improved A* + predicted local map + improved APF (the paper's MAAPF)"),
    MethodSpec(name="maapf+", global_planner="improved", local="improved", uses_prediction=True,
               description="MAAPF with the four fixes and six more: no ρ² guidance factor, local "
                           "A* on a stall, rejoin near the path, space-time footprints, committed "
                           "local plans dropped for a much shorter way, turn onto a new local path "
                           "first, give way to fast movers, stand still when contact cannot be "
                           "avoided, ρ² from fast movers on a differential drive",
               local_overrides=MAAPF_PLUS_SETTINGS),
    _method("astar", "improved", "none", False, "improved A* alone: follows its path blindly"),
    _method("apf", "none", "improved", False, "improved APF alone, reactive, towards the goal"),
    _method("apf-conventional", "none", "conventional", False,
            "conventional (Khatib) APF alone, reactive"),
    _method("apf-escape", "none", "escape", False, "APF with escape force alone, reactive"),
    _method("astar+apf", "improved", "conventional", True,
            "improved A* + predicted local map + conventional APF"),
    _method("astar+escape", "improved", "escape", True,
            "improved A* + predicted local map + APF with escape force"),
    _method("trad+apf", "traditional", "improved", True,
            "traditional A* + predicted local map + improved APF"),
    _method("dwa", "improved", "dwa", True,
            "improved A* path + DWA (Nav2 DWB) among the predicted movers"),
    _method("mppi", "improved", "mppi", True,
            "improved A* path + MPPI (Nav2 MPPI) among the predicted movers"),
)}
"""Method name → :class:`MethodSpec`, the ``--method`` choices."""


def with_local(spec: MethodSpec, overrides: Mapping[str, Any]) -> MethodSpec:
    """``spec`` with ``[local]`` ``overrides`` over its own (the command line's ``--stall`` …:
    they beat both the scenario and the method's settings); the name is kept."""
    if not overrides:
        return spec
    return dataclasses.replace(spec, local_overrides={**spec.local_overrides, **overrides})


def method_spec(name: str | MethodSpec) -> MethodSpec:
    """The method called ``name`` (a :class:`MethodSpec` is returned as it is)."""
    if isinstance(name, MethodSpec):
        return name
    if name not in METHODS and name.startswith("maapf+") and all(
            part in IMPROVEMENTS for part in name.split("+")[1:]):
        return ablation(tuple(name.split("+")[1:]))
    try:
        return METHODS[name]
    except KeyError:
        raise MethodError(f"unknown method {name!r} (choose from {', '.join(METHODS)})") from None
