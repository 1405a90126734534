"""A fuzz harness for the closed loop: random valid scenes from the ``random`` suite's generator,
mutated towards the hard cases, run on a plant, and checked against independent oracles.

Mutations (each applied with probability ½, at least one per case, all seeded):

* ``terrain`` — the hills replaced by hills of amplitude up to :data:`MAX_AMPLITUDE` (5 m);
* ``touching`` — 1–3 cylinders whose surface touches the global path (or the robot's footprint
  swept along it), so the planner must squeeze past or around them;
* ``crossing_start`` — a mover that passes through the start (from 2–5 m away, 0.5–2 m/s);
* ``fast_movers`` — 1–3 movers at 2–6 m/s across the map (faster than the robot can avoid).

What :func:`run_case` checks, for every episode:

* **no crash**: anything but a :class:`~maapf_mj.errors.MaapfError` (a typed refusal) out of
  the loop is a crash;
* **no MuJoCo warning** (``summary.mujoco_warnings``, MuJoCo plant);
* **clearance**: the loop's per-tick clearance equals a brute-force recomputation from the
  robot's and movers' positions (to 1e-9 m);
* **collisions agree with geometry**: a collision is reported only when the robot was within
  :data:`~maapf_mj.loop.CONTACT_CHECK_GAP` of an obstacle, and the robot never overlapped an
  obstacle by more than the plant's slack (0 for the point robot, whose contacts *are* the
  geometry; :data:`MUJOCO_SLACK` for the MuJoCo robot, whose body sits inside its footprint
  circle) without a collision being reported.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from maapf_mj.bench.generate import InfeasibleScenarioError, shortest_path
from maapf_mj.bench.suites import DIFFICULTIES, make_scenario
from maapf_mj.errors import MaapfError
from maapf_mj.gridmap import Cylinder
from maapf_mj.loop import CONTACT_CHECK_GAP
from maapf_mj.motion import Linear, Mover
from maapf_mj.scenario import Scenario
from maapf_mj.terrain import hills_terrain

MUTATIONS: tuple[str, ...] = ("terrain", "touching", "crossing_start", "fast_movers")
MAX_AMPLITUDE = 5.0
"""m, the largest hill amplitude the ``terrain`` mutation draws."""
FAST_SPEED = (2.0, 6.0)
"""m/s, the ``fast_movers`` speed range."""
MUJOCO_SLACK = 0.05
"""m: how far an obstacle may reach inside the MuJoCo robot's footprint circle without touching
its body (the chassis and wheels sit inside the circle)."""
CLEARANCE_TOL = 1e-9
FUZZ_SALT = 14
"""Mixed into every case's seed, so fuzz cases never reuse a benchmark scene's random stream."""


@dataclass(frozen=True)
class Case:
    """One fuzz case: the mutated scene and how it was made."""

    seed: int
    difficulty: str
    mutations: tuple[str, ...]
    scenario: Scenario


@dataclass(frozen=True)
class Finding:
    """What one episode of a case did, and what the oracles found (empty lists: all held)."""

    seed: int
    plant: str
    method: str
    mutations: tuple[str, ...]
    outcome: str
    crash: str | None = None
    refused: str | None = None
    """A typed refusal (MaapfError): e.g. no path left after the mutations; not a defect."""
    warnings: Mapping[str, int] = field(default_factory=dict)
    clearance_mismatch: float = 0.0
    """m, the largest |loop clearance − recomputed clearance| over the ticks."""
    min_clearance: float = math.inf
    """m, the recomputed clearance's minimum (< 0: an obstacle inside the footprint)."""
    collisions: int = 0
    disagreements: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return (self.crash is None and not self.warnings and self.clearance_mismatch <= CLEARANCE_TOL
                and not self.disagreements)


def make_case(seed: int, *, duration: float | None = None) -> Case | None:
    """The fuzz case of ``seed`` (``None`` when no feasible scene could be made from it);
    ``duration`` (s) shortens the episode."""
    rng = np.random.default_rng([FUZZ_SALT, seed])
    difficulty = str(rng.choice(DIFFICULTIES))
    try:
        scenario = make_scenario("random", difficulty, seed).scenario
    except InfeasibleScenarioError:
        return None
    chosen = [m for m in MUTATIONS if rng.random() < 0.5] or [str(rng.choice(MUTATIONS))]
    applied = []
    for name in chosen:
        try:
            scenario = _MUTATE[name](scenario, rng)
            applied.append(name)
        except (MaapfError, ValueError):  # the mutation made the scene invalid: skip it
            continue
    if duration is not None:
        scenario = scenario.with_overrides(sim=_replace(scenario.sim, duration=duration))
    return Case(seed, difficulty, tuple(applied), scenario)


def _replace(obj: Any, **changes: Any) -> Any:
    import dataclasses

    return dataclasses.replace(obj, **changes)


def _terrain(s: Scenario, rng: np.random.Generator) -> Scenario:
    rows, cols = s.terrain.shape
    terrain = hills_terrain(rows, cols, s.terrain.spacing, amplitude=rng.uniform(0.5, MAX_AMPLITUDE),
                            length_scale=rng.uniform(1.5, 5.0), seed=int(rng.integers(2**31)))
    return s.with_overrides(terrain=terrain)


def _touching(s: Scenario, rng: np.random.Generator) -> Scenario:
    path = shortest_path(s.grid_map, s.start, s.goal, s.name)[:, :2]
    new = []
    for _ in range(int(rng.integers(1, 4))):
        k = int(rng.integers(1, max(2, len(path) - 1)))
        a, b = path[k - 1], path[min(k, len(path) - 1)]
        d = b - a
        norm = math.hypot(*d) or 1.0
        normal = np.array([-d[1], d[0]]) / norm * rng.choice([-1.0, 1.0])
        r = float(rng.uniform(0.2, 0.6))
        reach = r + (s.robot.radius if rng.random() < 0.5 else 0.0)  # the path or the footprint
        c = a + rng.uniform(0, 1) * d + normal * reach
        new.append(Cylinder(float(c[0]), float(c[1]), r))
    return s.with_overrides(obstacles=s.obstacles + tuple(new))


def _crossing_start(s: Scenario, rng: np.random.Generator) -> Scenario:
    angle, distance = rng.uniform(0, 2 * math.pi), rng.uniform(2.0, 5.0)
    u = np.array([math.cos(angle), math.sin(angle)])
    speed = rng.uniform(0.5, 2.0)
    start = np.asarray(s.start) + distance * u
    mover = Mover("fuzz_cross_start", float(rng.uniform(0.2, 0.5)),
                  Linear(start=(float(start[0]), float(start[1])),
                         velocity=(float(-speed * u[0]), float(-speed * u[1]))))
    return s.with_overrides(movers=s.movers + (mover,))


def _fast_movers(s: Scenario, rng: np.random.Generator) -> Scenario:
    sx, sy = s.terrain.size_xy
    movers = []
    for i in range(int(rng.integers(1, 4))):
        a = rng.uniform([0, 0], [sx, sy])
        b = rng.uniform([0, 0], [sx, sy])
        d = b - a
        v = d / (math.hypot(*d) or 1.0) * rng.uniform(*FAST_SPEED)
        movers.append(Mover(f"fuzz_fast{i}", float(rng.uniform(0.2, 0.5)),
                            Linear(start=(float(a[0]), float(a[1])),
                                   velocity=(float(v[0]), float(v[1])))))
    return s.with_overrides(movers=s.movers + tuple(movers))


_MUTATE = {"terrain": _terrain, "touching": _touching, "crossing_start": _crossing_start,
           "fast_movers": _fast_movers}


class _Trace:
    """Observer: the robot's and movers' positions and the loop's clearance at every tick."""

    def __init__(self) -> None:
        self.xy: list[np.ndarray] = []
        self.movers: list[dict[str, np.ndarray]] = []
        self.clearance: list[float] = []
        self.radius = 0.0
        self.scenario: Scenario | None = None

    def on_start(self, start: Any) -> None:
        self.scenario = start.scenario

    def on_tick(self, state: Any) -> None:
        self.xy.append(np.asarray(state.robot_xyz[:2], dtype=float))
        self.movers.append({k: np.asarray(v, dtype=float) for k, v in state.movers_xy.items()})
        self.clearance.append(float(state.clearance))

    def on_end(self, summary: Any) -> None:
        pass


def recomputed_clearance(scenario: Scenario, xy: np.ndarray, movers: Mapping[str, np.ndarray]) -> float:
    """Brute force: the robot footprint's gap to every static cylinder and every mover."""
    gaps = [math.inf]
    for c in scenario.obstacles:
        gaps.append(math.hypot(xy[0] - c.x, xy[1] - c.y) - c.radius)
    radius = {m.name: m.radius for m in scenario.movers}
    for name, p in movers.items():
        gaps.append(math.hypot(xy[0] - p[0], xy[1] - p[1]) - radius[name])
    return min(gaps) - scenario.robot.radius


def run_case(case: Case, *, plant: str, method: str = "maapf", predictor: str | None = None) -> Finding:
    """Run ``case`` on ``plant`` and check the oracles (never raises)."""
    from maapf_mj.loop import run_episode

    trace = _Trace()
    base = dict(seed=case.seed, plant=plant, method=method, mutations=case.mutations)
    try:
        summary = run_episode(case.scenario, plant=plant, method=method, predictor=predictor,
                              seed=case.seed, observer=trace)
    except MaapfError as exc:
        return Finding(**base, outcome="refused", refused=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 - what the harness is looking for
        return Finding(**base, outcome="crash", crash=f"{type(exc).__name__}: {exc}")
    scenario = trace.scenario or case.scenario  # the plant may raise the robot radius
    recomputed = np.array([recomputed_clearance(scenario, xy, mv)
                           for xy, mv in zip(trace.xy, trace.movers)])
    reported = np.array(trace.clearance)
    mismatch = float(np.max(np.abs(recomputed - reported))) if len(reported) else 0.0
    low = float(recomputed.min()) if len(recomputed) else math.inf
    slack = MUJOCO_SLACK if plant == "mujoco" else 0.0
    disagreements = []
    if summary.collisions and not low < CONTACT_CHECK_GAP:
        disagreements.append(f"{summary.collisions} collisions but the robot kept {low:.3f} m away")
    if not summary.collisions and low < -slack:
        disagreements.append(f"no collision but an obstacle reached {-low:.3f} m into the footprint")
    warnings = dict(summary.as_dict().get("mujoco_warnings") or {})
    return Finding(**base, outcome=summary.outcome, warnings=warnings,
                   clearance_mismatch=mismatch, min_clearance=low, collisions=summary.collisions,
                   disagreements=tuple(disagreements))
