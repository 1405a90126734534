"""``plan()``: improved / traditional A* on a :class:`~maapf_mj.gridmap.GridMap`.

The search is exact for ``F`` (``docs/spec.md`` §2) with ``heuristic_weight = 1``. Its
heuristic is ``max(octile distance, 3D distance)`` to the goal — the spec's 3D distance made
stronger by the octile bound every 8-connected path obeys; both are consistent lower bounds on
F1, so optimality is kept and fewer states are expanded.
"""

from __future__ import annotations

import math
import mmap
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from maapf_mj.errors import NoPathError, PlanningError
from maapf_mj.gridmap import GridMap
from maapf_mj.planning import reference
from maapf_mj.planning.cost import ANGLE_TOL, CostParams, CostTerms, evaluate_path

Engine = Literal["numba", "python", "auto"]
ENGINES: tuple[str, ...] = ("numba", "python", "auto")

AUTO_PYTHON_NODES = 1024
"""``engine="auto"`` runs the Python reference on maps of at most this many nodes (32²), numba
on larger ones. Loading numba and one cached kernel costs a process ~0.45 s; the reference's
worst case on a 32² map, an exhaustive improved search, 0.25 s (45²: 0.5 s), its usual query
a few ms (``docs/planning.md``, "Start-up")."""


def choose_engine(engine: Engine, grid_map: GridMap) -> Engine:
    """The engine that answers on ``grid_map``: ``engine`` itself unless it is ``"auto"``."""
    if engine != "auto":
        return engine
    return "python" if grid_map.blocked.size <= AUTO_PYTHON_NODES else "numba"


@dataclass(frozen=True, eq=False)
class PlanResult:
    """One planned path.

    ``nodes`` ``(K, 2)`` int (row, col) from start to goal; ``xyz`` ``(K, 3)`` world points (m);
    ``cost`` the weighted F the search minimised; ``terms`` ``{"F1": …, "F5": …}`` unweighted,
    recomputed on the path by :func:`~maapf_mj.planning.cost.evaluate_path`; ``expanded`` the
    number of states expanded; ``time_s`` the wall time of the search (s), preparation included.
    """

    nodes: np.ndarray
    xyz: np.ndarray
    cost: float
    terms: dict[str, float]
    expanded: int
    time_s: float
    evaluation: CostTerms = field(repr=False)
    """The evaluator's full result (violation counts, weighted total)."""


class Planner:
    """A* on one map with one cost: the per-map arrays are prepared once, then :meth:`plan`
    answers any number of (start, goal) queries (e.g. a MovingAI scenario file)."""

    def __init__(self, grid_map: GridMap, params: CostParams = CostParams(), *,
                 engine: Engine = "numba", prune: bool = True) -> None:
        if engine not in ENGINES:
            raise PlanningError(f"unknown engine {engine!r} (expected one of: {', '.join(ENGINES)})")
        self.grid_map = grid_map
        self.params = params
        self.engine = choose_engine(engine, grid_map)
        self.prune = prune
        self._heights = np.ascontiguousarray(grid_map.terrain.heights, dtype=np.float64)
        self._blocked = np.ascontiguousarray(grid_map.blocked, dtype=np.bool_)
        self._f2 = np.ascontiguousarray(params.proximity(grid_map.dmin)) if params.w_proximity > 0 \
            else np.zeros(grid_map.shape)
        self._turn_violates = np.array(
            [m * math.pi / 4 >= params.max_turn - ANGLE_TOL for m in range(5)], dtype=np.bool_)
        lo, hi = params.slope_bounds
        self._slope = (lo - ANGLE_TOL, hi + ANGLE_TOL)
        self._node_state = params.w_steering == 0 and params.w_slope == 0
        self._flat = bool(np.all(self._heights == self._heights.flat[0]))
        self._masks = None  # the kernels' move masks, built on the first numba search

    def _check(self, node, label: str) -> tuple[int, int]:
        try:
            r, c = (int(v) for v in node)
        except (TypeError, ValueError):
            raise PlanningError(f"{label} must be a (row, col) pair, got {node!r}") from None
        rows, cols = self.grid_map.shape
        if not (0 <= r < rows and 0 <= c < cols):
            raise PlanningError(f"{label} ({r}, {c}) is off the {rows}×{cols} map")
        if self._blocked[r, c]:
            raise PlanningError(f"{label} ({r}, {c}) is blocked by an obstacle")
        return r, c

    def search(self, start_node, goal_node) -> tuple[np.ndarray, float, int]:
        """The raw search: ``(nodes (K, 2), cost, expanded)``; raises :class:`NoPathError`."""
        (sr, sc), (gr, gc) = self._check(start_node, "start"), self._check(goal_node, "goal")
        p = self.params
        spacing = self.grid_map.spacing
        if self.engine == "python":
            nodes, cost, expanded = reference.search(
                self._heights, self._blocked, self._f2, spacing, sr, sc, gr, gc, p.w_length,
                p.w_proximity, p.w_smoothness, p.w_steering, p.w_slope, p.sharp_turn_penalty,
                self._turn_violates, *self._slope, p.heuristic_weight, self.prune)
        else:
            nodes, cost, expanded = self._numba(sr, sc, gr, gc)
        if len(nodes) == 0:
            raise NoPathError(f"no path from ({sr}, {sc}) to ({gr}, {gc})")
        return nodes, float(cost), int(expanded)

    def _numba(self, sr, sc, gr, gc):
        from maapf_mj.planning import kernels
        p = self.params
        _notice_first_build(kernels.search_nodes if self._node_state else kernels.search_states)
        if self._masks is None:
            self._masks = kernels.move_masks(self._blocked)
        nodes = self._blocked.size
        if self._node_state:
            return kernels.search_nodes(
                self._heights, self._masks, self._f2, self.grid_map.spacing, sr, sc, gr, gc,
                p.w_length, p.w_proximity, p.w_smoothness, p.heuristic_weight, self._flat,
                _zeros(nodes, np.float64), _zeros(nodes, np.uint8))
        tb, vb = kernels.state_layout(p.w_steering, p.w_slope)
        states = (nodes << (4 * tb + vb)) + tb
        return kernels.search_states(
            self._heights, self._masks, self._f2, self.grid_map.spacing, sr, sc, gr, gc,
            p.w_length, p.w_proximity, p.w_smoothness, p.w_steering, p.w_slope,
            p.sharp_turn_penalty, self._turn_violates, *self._slope, p.heuristic_weight,
            self.prune, self._flat, tb, vb, _zeros(states, np.float64), _zeros(states, np.uint8))

    def plan(self, start_node, goal_node) -> PlanResult:
        """Plan from ``start_node`` to ``goal_node`` (row, col); see :func:`plan`."""
        t0 = time.perf_counter()
        nodes, cost, expanded = self.search(start_node, goal_node)
        return self._result(nodes, cost, expanded, time.perf_counter() - t0)

    def _result(self, nodes, cost, expanded, time_s) -> PlanResult:
        terms = evaluate_path(self.grid_map, nodes, tuple(nodes[-1]), self.params)
        nodes.setflags(write=False)
        xyz = self.grid_map.node_xyz(nodes)
        xyz.setflags(write=False)
        return PlanResult(nodes, xyz, cost, terms.as_dict(), expanded, time_s, terms)


BUILD_SECONDS = {"search_nodes": 5, "search_states": 6}
"""About how long numba takes to compile each kernel (CPU seconds on the 2-core development
machine, quiet), said in the first-run notice."""


def _notice_first_build(kernel) -> None:
    """One line on stderr when ``kernel`` is about to be compiled because numba's cache on disk
    has no entry for it yet (a fresh install, or the kernels changed): the first search then
    takes seconds instead of milliseconds."""
    if kernel.signatures:  # already loaded or compiled in this process
        return
    try:
        cached = os.path.exists(kernel._cache._cache_file._index_path)
    except AttributeError:  # another numba's cache internals: better no notice than a wrong one
        return
    if not cached:
        print(f"maapf: building the numba cache (first run, ~{BUILD_SECONDS[kernel.__name__]} s)",
              file=sys.stderr, flush=True)


SMALL_BYTES = 256 << 10
"""Below this an array comes from ``np.zeros`` (the allocator's recycled memory, no page faults);
above it from fresh pages (see :func:`_zeros`)."""


def _zeros(n: int, dtype) -> np.ndarray:
    """A zero-filled array; a large one on fresh anonymous pages that are only mapped when first
    written: the search touches a fraction of its states, and a page it never touches costs
    neither time nor memory. (``np.zeros`` would do the same through ``calloc`` but asks for
    transparent huge pages, whose first touches, in random order, cost the 1000² improved search
    ~2× its time; for a small map's arrays its recycled memory is the faster.)"""
    nbytes = n * np.dtype(dtype).itemsize
    if nbytes < SMALL_BYTES:
        return np.zeros(n, dtype)
    return np.frombuffer(mmap.mmap(-1, nbytes), dtype=dtype)


def warm_up(*params: CostParams, engine: Engine = "numba") -> None:
    """Load (or, the first time on a machine, compile and cache) the kernels that ``params``
    use (default: both) with a tiny search, so that ``time_s`` of later plans is search only.
    ``"auto"`` loads the numba kernels (resolve it with :func:`choose_engine` on the map to be
    planned first to load nothing for a small one)."""
    gm = GridMap.from_occupancy(np.zeros((2, 2), dtype=bool))
    for p in params or (CostParams(w_steering=0.0, w_slope=0.0), CostParams()):
        Planner(gm, p, engine="numba" if engine == "auto" else engine).search((0, 0), (1, 1))


def plan(grid_map: GridMap, start_node, goal_node, params: CostParams = CostParams(), *,
         engine: Engine = "numba") -> PlanResult:
    """The path of least ``F`` from ``start_node`` to ``goal_node`` (row, col) on ``grid_map``.

    Raises :class:`~maapf_mj.errors.NoPathError` (``no path from (r, c) to (r, c)``) when the
    goal is unreachable and :class:`~maapf_mj.errors.PlanningError` when the start or the goal
    is off the map or blocked. ``engine="python"`` runs the pure-Python reference, ``"auto"``
    it on small maps (:data:`AUTO_PYTHON_NODES`) and numba on the others.
    ``time_s`` covers preparing the map arrays and the search.
    """
    t0 = time.perf_counter()
    planner = Planner(grid_map, params, engine=engine)
    nodes, cost, expanded = planner.search(start_node, goal_node)
    return planner._result(nodes, cost, expanded, time.perf_counter() - t0)
