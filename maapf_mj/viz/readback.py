"""Reading a recording back: rows per entity straight from an ``.rrd`` file with
``rerun.chunk.RrdReader``, for tests, benchmarks and offline analysis of runs."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
from rerun.chunk import RrdReader

from maapf_mj.viz.rrdfile import verify  # noqa: F401 - part of this module's API


def read_rows(path: Path) -> tuple[dict[str, list[dict]], dict[str, list[dict]]]:
    """``(static, temporal)``: entity path (as in :mod:`maapf_mj.viz.entities`) → rows, each a
    dict of column name (``"Transform3D:translation"``…) → value; temporal rows are sorted by
    ``step`` and carry ``sim_time`` in seconds."""
    static: dict[str, list[dict]] = defaultdict(list)
    temporal: dict[str, list[dict]] = defaultdict(list)
    for chunk in RrdReader(str(path)).store().stream():
        batch = chunk.to_record_batch()
        cols = {name: batch.column(name) for name in batch.schema.names if name != "rerun.controls.RowId"}
        if "sim_time" in cols:
            cols["sim_time"] = pc.divide(cols["sim_time"].cast(pa.int64()), 1e9)
        data = {k: v.to_pylist() for k, v in cols.items()}
        target = static if chunk.is_static else temporal
        for i in range(chunk.num_rows):
            target[chunk.entity_path.lstrip("/")].append({k: v[i] for k, v in data.items()})
    for rows in temporal.values():
        rows.sort(key=lambda r: r.get("step", -1))
    return dict(static), dict(temporal)

