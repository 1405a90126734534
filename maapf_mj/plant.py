"""The plants an episode runs on, behind one protocol (:class:`Plant`), and their registry
(:data:`PLANTS`, lazy: naming the MuJoCo plant loads MuJoCo, importing this module does not).

The episode loop (:func:`maapf_mj.loop.run_episode`) owns the clock, the movers' motions, the
navigator and the bookkeeping; a plant owns the robot's body and senses:

- :meth:`~Plant.reset` puts the robot at the start, facing ``yaw``, and takes the movers'
  true positions at every tick (the loop computes them once from their motions);
- every tick the loop calls :meth:`~Plant.show_movers`, reads :meth:`~Plant.pose`, asks for
  :meth:`~Plant.scan` (on scan ticks) and :meth:`~Plant.contacts`, turns the navigator's
  :class:`Command` into a :class:`Control` (:meth:`~Plant.control`) and, unless the episode
  ends at this tick, :meth:`~Plant.apply`\\ s it and :meth:`~Plant.step`\\ s to the next tick;
- :meth:`~Plant.warnings` (checked on scan ticks) ends the episode as ``error``.

:class:`Clock` says how often the loop senses and updates the navigator: the point plant
updates the navigator every control tick, the MuJoCo plant only on scan ticks (there the
navigator would cost more than the physics).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

from maapf_mj.errors import MaapfError

if TYPE_CHECKING:
    import numpy as np

    from maapf_mj.scenario import Scenario


class Pose(NamedTuple):
    """The robot base's pose: ``xyz`` (m), ``quat`` (w, x, y, z), ``yaw``/``pitch``/``roll`` (rad,
    pitch > 0 nose up), ``up_z``: z component of the base's up axis (1 upright, < 0 upside down).

    This and the loop's other per-tick records (:class:`Command`, :class:`Control`,
    :class:`~maapf_mj.control.TrackCommand`, :class:`~maapf_mj.local.navigator.NavOutput`,
    :class:`~maapf_mj.episode.TickState`) are named tuples: immutable like a frozen dataclass,
    built some 0.5–2 µs faster (a frozen dataclass sets each field by ``object.__setattr__``),
    which is 2–4 % of a point-robot tick."""

    xyz: np.ndarray
    quat: np.ndarray
    yaw: float
    pitch: float
    roll: float
    up_z: float


@dataclass(frozen=True, kw_only=True)
class Clock:
    """A plant's control clock: tick ``k`` is at ``k · dt`` s, ``0 ≤ k ≤ n_ticks``."""

    dt: float
    """s per control tick."""
    n_ticks: int
    """The last tick (the episode's ``duration`` rounded up to whole ticks)."""
    scan_every: int
    """Control ticks per sensor scan (scan ticks: ``k % scan_every == 0``)."""
    nav_every: int
    """Control ticks per navigator update (it divides ``scan_every``)."""


class Command(NamedTuple):
    """What the navigator asks of the plant at one tick: track ``path`` (K, 2) xy (m) — or,
    when ``twist`` is given, apply the planar twist ``(v m/s, ω rad/s)`` directly (``path``
    is then only the reference the cross-track error is measured against)."""

    path: np.ndarray
    twist: tuple[float, float] | None = None


class Control(NamedTuple):
    """A command turned into the plant's actuation: ``actuation`` is the point robot's next
    position (2,) — its next pose ``(x, y, yaw)`` (3,) under a twist — or the MuJoCo robot's
    wheel-speed targets (2,) rad/s."""

    actuation: np.ndarray
    cross_track_error: float
    """m, distance from the robot to the commanded path."""


class Plant(Protocol):
    """A robot the episode loop can run (see the module docstring for the call order)."""

    name: str
    scenario: Scenario
    """The scenario as this plant runs it (the MuJoCo plant raises the robot's radius to its
    model's footprint)."""
    clock: Clock
    contact_gap: float
    """s without contact before touching the same obstacle counts as a new collision."""
    holonomic: bool
    """The robot follows a path in any direction (the point robot), not along its heading: the
    navigator's ``[local] start = "aligned"`` then does nothing (:class:`~maapf_mj.local.params.NavParams`)."""

    def reset(self, yaw: float, movers_xy: np.ndarray) -> None:
        """Robot at the start facing ``yaw`` (rad), at rest; ``movers_xy`` (T, W, 2) are the
        movers' true positions at ticks ``0 … n_ticks``."""

    def show_movers(self, step: int) -> None:
        """Put the movers where they are at tick ``step``."""

    def pose(self) -> Pose: ...

    def speed(self) -> float:
        """m/s, planar: the robot's speed now (the point robot: of its applied command)."""

    def velocity(self) -> np.ndarray:
        """(2,) m/s, planar: the robot's velocity now (the point robot: of its applied command;
        the MuJoCo robot: of its base, which the control just applied has not changed yet)."""

    def scan(self, step: int) -> dict[str, tuple[np.ndarray, float]]:
        """The movers the sensor sees at tick ``step``: ``name → (noisy xy (2,), radius)``."""

    def contacts(self, step: int) -> set[str]:
        """Names of the obstacles (``static{i}``) and movers touching the robot now (the loop
        asks only while the geometric clearance is below ``loop.CONTACT_CHECK_GAP``)."""

    def control(self, command: Command, pose: Pose) -> Control: ...

    def apply(self, control: Control) -> None: ...

    def step(self) -> None:
        """Advance to the next control tick."""

    def warnings(self) -> dict[str, int]:
        """Simulator warnings so far, name → count (empty when none)."""

    def handles(self) -> Mapping[str, Any]:
        """Static handles for observers (:attr:`~maapf_mj.episode.EpisodeStart.world`)."""

    def summary_fields(self) -> dict[str, Any]:
        """The plant's fields of :class:`~maapf_mj.episode.EpisodeSummary` (``cruise_speed``,
        and ``robot_radius``, ``timestep``, ``mujoco_warnings`` where they apply)."""


@dataclass(frozen=True, kw_only=True)
class PlantInfo:
    """A registered plant: ``factory`` (``module:attribute``) is called as
    ``factory(scenario, seed=..., config=...)`` (``config=None``: its defaults)."""

    name: str
    description: str
    factory: str

    def build(self, scenario: Scenario, *, seed: int, config: Any = None) -> Plant:
        module, attr = self.factory.split(":")
        cls = getattr(importlib.import_module(module), attr)
        return cls(scenario, seed=seed) if config is None else cls(scenario, seed=seed, config=config)


PLANTS: dict[str, PlantInfo] = {p.name: p for p in (
    PlantInfo(name="point", description="the paper's point robot, without physics",
              factory="maapf_mj.pointsim:PointPlant"),
    PlantInfo(name="mujoco", description="the MuJoCo differential-drive robot",
              factory="maapf_mj.mujoco_sim.plant:MujocoPlant"),
)}
"""Plant name → :class:`PlantInfo`, the ``--robot`` choices."""


def make_plant(name: str, scenario: Scenario, *, seed: int, config: Any = None) -> Plant:
    """Plant ``name`` for ``scenario``; its sensor is seeded with ``seed``."""
    try:
        info = PLANTS[name]
    except KeyError:
        raise MaapfError(f"unknown robot {name!r} (choose from {', '.join(PLANTS)})") from None
    return info.build(scenario, seed=seed, config=config)
