"""MovingAI grid benchmarks (Sturtevant 2012): ``.map`` grids and ``.scen`` query files, and a
check of traditional A* against the optimal lengths they list.

Formats (``shared/data/README.md``): a ``.map`` is ``type octile``, ``height H``, ``width W``,
``map``, then H rows of W characters (``.`` ``G`` ``S`` passable; ``@`` ``O`` ``T`` ``W``
blocked); a ``.scen`` is ``version 1`` then tab-separated
``bucket map W H start_x start_y goal_x goal_y optimal`` with x the column, y the row. The
optimal lengths are for 8-connected moves, diagonal √2, no corner cutting — exactly traditional
A* on :meth:`GridMap.from_occupancy <maapf_mj.gridmap.GridMap.from_occupancy>` of the map.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from maapf_mj.errors import DataError, PlanningError
from maapf_mj.gridmap import GridMap
from maapf_mj.planning import TRADITIONAL, Planner

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
REL_TOL = 1e-4
"""Relative tolerance on the optimal length (old-style ``.scen`` files have 5 decimals)."""


@dataclass(frozen=True, eq=False)
class GridBenchmarkMap:
    """A MovingAI map: ``blocked`` ``(height, width)`` bool, row 0 the file's first map row."""

    name: str
    blocked: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape  # type: ignore[return-value]

    def grid_map(self) -> GridMap:
        """The planning map: flat, spacing 1, the robot a point."""
        return GridMap.from_occupancy(self.blocked)


@dataclass(frozen=True)
class Query:
    """One ``.scen`` line: nodes as (row, col) and the optimal length."""

    bucket: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal: float
    line: int = 0
    """Line number in the ``.scen`` file."""


@dataclass(frozen=True)
class QueryResult:
    query: Query
    length: float
    """Length found (``inf`` if no path)."""
    time_s: float

    @property
    def rel_error(self) -> float:
        return abs(self.length - self.query.optimal) / max(self.query.optimal, 1e-12)

    @property
    def ok(self) -> bool:
        return self.rel_error <= REL_TOL or self.length == self.query.optimal


def _lines(path: Path) -> list[str]:
    try:
        return path.read_text(encoding="ascii").splitlines()
    except FileNotFoundError:
        raise DataError(f"file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"cannot read {path}: {exc}") from None


def load_map(path: str | Path) -> GridBenchmarkMap:
    """Parse a ``.map`` file (LF or CRLF); any deviation from the format is a :class:`DataError`."""
    path = Path(path)
    lines = _lines(path)
    header = {}
    for i, key in enumerate(("type", "height", "width")):
        parts = lines[i].split() if i < len(lines) else []
        if len(parts) != 2 or parts[0] != key:
            raise DataError(f"{path}:{i + 1}: expected '{key} <value>', got {_show(lines, i)}")
        header[key] = parts[1]
    if header["type"] != "octile":
        raise DataError(f"{path}:1: unsupported map type '{header['type']}' (expected octile)")
    try:
        height, width = int(header["height"]), int(header["width"])
    except ValueError:
        raise DataError(f"{path}:2: height and width must be integers") from None
    if height < 1 or width < 1:
        raise DataError(f"{path}:2: height and width must be ≥ 1, got {height}×{width}")
    if len(lines) < 4 or lines[3].strip() != "map":
        raise DataError(f"{path}:4: expected 'map', got {_show(lines, 3)}")
    rows = lines[4:4 + height]
    if len(rows) < height:
        raise DataError(f"{path}: expected {height} map rows, found {len(rows)}")
    blocked = np.zeros((height, width), dtype=bool)
    for r, row in enumerate(rows):
        if len(row) != width:
            raise DataError(f"{path}:{r + 5}: expected {width} characters, got {len(row)}")
        bad = set(row) - PASSABLE - BLOCKED
        if bad:
            raise DataError(f"{path}:{r + 5}: unknown terrain character {sorted(bad)[0]!r}")
        blocked[r] = [ch in BLOCKED for ch in row]
    if any(line.strip() for line in lines[4 + height:]):
        raise DataError(f"{path}:{5 + height}: unexpected text after the {height} map rows")
    return GridBenchmarkMap(path.name, blocked)


def load_scen(path: str | Path, shape: tuple[int, int] | None = None) -> list[Query]:
    """Parse a ``.scen`` file; with ``shape`` (rows, cols), check every line's map size and
    that its nodes are on the map."""
    path = Path(path)
    lines = _lines(path)
    if not lines or lines[0].split()[:1] != ["version"]:
        raise DataError(f"{path}:1: expected 'version 1', got {_show(lines, 0)}")
    queries = []
    for i, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) != 9:
            raise DataError(f"{path}:{i}: expected 9 tab-separated fields, got {len(fields)}")
        try:
            bucket, width, height, sx, sy, gx, gy = (int(f) for f in fields[:1] + fields[2:8])
            optimal = float(fields[8])
        except ValueError:
            raise DataError(f"{path}:{i}: fields 1 and 3–8 must be integers, 9 a number") from None
        if shape is not None:
            if (height, width) != shape:
                raise DataError(f"{path}:{i}: query is for a {height}×{width} map, "
                                f"the map is {shape[0]}×{shape[1]}")
            for x, y in ((sx, sy), (gx, gy)):
                if not (0 <= x < width and 0 <= y < height):
                    raise DataError(f"{path}:{i}: node x={x}, y={y} is off the map")
        queries.append(Query(bucket, (sy, sx), (gy, gx), optimal, i))
    return queries


def _show(lines: list[str], i: int) -> str:
    return repr(lines[i][:40]) if i < len(lines) else "end of file"


def run_queries(bench_map: GridBenchmarkMap, queries: Iterable[Query], *,
                engine: str = "numba") -> list[QueryResult]:
    """Plan every query with traditional A*; a blocked or unreachable endpoint gives ``inf``."""
    planner = Planner(bench_map.grid_map(), TRADITIONAL, engine=engine)
    results = []
    for q in queries:
        t0 = time.perf_counter()
        try:
            _, length, _ = planner.search(q.start, q.goal)
        except PlanningError:
            length = float("inf")
        results.append(QueryResult(q, length, time.perf_counter() - t0))
    return results
