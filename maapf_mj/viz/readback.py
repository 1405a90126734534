"""Reading a recording back: rows per entity straight from an ``.rrd`` file with
``rerun.chunk.RrdReader``, for tests, benchmarks and offline analysis of runs."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
from rerun.chunk import RrdReader

from maapf_mj.viz.rrdfile import verify  # noqa: F401 - part of this module's API


def _chunks(path: Path) -> Iterator[tuple[str, bool, dict[str, pa.Array]]]:
    """``(entity path, static, columns)`` per chunk of the file; ``sim_time`` in seconds."""
    for chunk in RrdReader(str(path)).store().stream():
        batch = chunk.to_record_batch()
        cols = {name: batch.column(name) for name in batch.schema.names if name != "rerun.controls.RowId"}
        if "sim_time" in cols:
            cols["sim_time"] = pc.divide(cols["sim_time"].cast(pa.int64()), 1e9)
        yield chunk.entity_path.lstrip("/"), chunk.is_static, cols


def read_rows(path: Path) -> tuple[dict[str, list[dict]], dict[str, list[dict]]]:
    """``(static, temporal)``: entity path (as in :mod:`maapf_mj.viz.entities`) → rows, each a
    dict of column name (``"Transform3D:translation"``…) → value; temporal rows are sorted by
    ``step`` and carry ``sim_time`` in seconds."""
    static: dict[str, list[dict]] = defaultdict(list)
    temporal: dict[str, list[dict]] = defaultdict(list)
    for entity, is_static, cols in _chunks(path):
        data = {k: v.to_pylist() for k, v in cols.items()}
        n = len(next(iter(data.values()))) if data else 0
        target = static if is_static else temporal
        for i in range(n):
            target[entity].append({k: v[i] for k, v in data.items()})
    for rows in temporal.values():
        rows.sort(key=lambda r: r.get("step", -1))
    return dict(static), dict(temporal)


def read_tables(path: Path) -> tuple[dict[str, pa.Table], dict[str, pa.Table]]:
    """``(static, temporal)``: entity path → one ``pyarrow.Table`` of all its chunks (columns
    missing from a chunk are null there); temporal tables are sorted by ``step`` and have
    ``sim_time`` in seconds. ``table.column("sim_time").to_numpy()`` gives an array."""
    parts: dict[tuple[str, bool], list[pa.Table]] = defaultdict(list)
    for entity, is_static, cols in _chunks(path):
        parts[(entity, is_static)].append(pa.table(cols))
    static, temporal = {}, {}
    for (entity, is_static), tables in parts.items():
        table = pa.concat_tables(tables, promote_options="permissive")
        if is_static:
            static[entity] = table
        else:
            temporal[entity] = table.sort_by("step") if "step" in table.column_names else table
    return static, temporal
