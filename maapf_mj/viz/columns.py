"""Per-tick rows buffered and sent as columns (``send_columns``): one call per entity per flush
instead of one ``log`` per entity per tick, which keeps logging cheap next to the simulation.

A buffer may *lift* some components: their rows hold planar ``xy`` points and, at send time, one
call turns all of them into ``xyz`` (e.g. onto the terrain), instead of one lookup per tick."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import rerun as rr

from maapf_mj.viz.entities import SIM_TIME, STEP

_LIST_COMPONENTS = frozenset({"strips", "labels", "text", "level"})
"""Components whose instances are ragged (line strips) or strings: kept as Python lists."""


class ColumnBuffer:
    """Rows of one entity of one archetype, waiting to be sent.

    Each row gives every component as a batch of the same number of instances (possibly 0: an
    empty row hides the entity from that tick on).
    """

    def __init__(self, path: str, archetype: type,
                 lift: Mapping[str, Callable[[np.ndarray], np.ndarray]] | None = None) -> None:
        """``lift``: component → function from points ``(n, 2)`` to ``(n, 3)``."""
        self.path = path
        self.archetype = archetype
        self.lift = dict(lift or {})
        self._steps: list[int] = []
        self._times: list[float] = []
        self._lengths: list[int] = []
        self._data: dict[str, list[Any]] = {}

    def __len__(self) -> int:
        return len(self._steps)

    def add(self, step: int, t: float, **components: Any) -> None:
        """One row; numeric components are ``(k, …)`` array-likes, converted once in :meth:`send`."""
        self._steps.append(step)
        self._times.append(t)
        data, n = self._data, -1
        for name, value in components.items():
            rows = data.get(name)
            if rows is None:
                rows = data[name] = []
            rows.append(value)
            n = len(value)
        self._lengths.append(n)

    def send(self, rec: rr.RecordingStream) -> None:
        if not self._steps:
            return
        data = {name: (_flatten(rows) if name in _LIST_COMPONENTS else np.concatenate(rows))
                for name, rows in self._data.items()}
        for name, fn in self.lift.items():
            if name in data:
                data[name] = _lifted(data[name], fn)
        send_rows(rec, self.path, self.archetype, self._steps, self._times, self._lengths, data)
        self._steps, self._times, self._lengths, self._data = [], [], [], {}


def send_rows(rec: rr.RecordingStream, path: str, archetype: type, steps: Sequence[int],
              times: Sequence[float], lengths: Sequence[int] | None, data: Mapping[str, Any]) -> None:
    """Send rows of ``path`` as columns: ``data`` holds every row's instances in one batch per
    component, ``lengths`` how many instances each row has (``None``: one each)."""
    columns = archetype.columns(**data)
    if lengths is not None and any(n != 1 for n in lengths):
        columns = columns.partition(lengths)
    rec.send_columns(path, indexes=[
        rr.TimeColumn(STEP, sequence=np.asarray(steps, dtype=np.int64)),
        rr.TimeColumn(SIM_TIME, duration=np.asarray(times, dtype=np.float64)),
    ], columns=columns)


def _flatten(rows: list[list[Any]]) -> Any:
    """The instances of every row in one batch; equally long strips as one ``(n, k, d)`` array
    (rows given as ``(m, k, d)`` arrays are joined directly), which rerun converts some 40×
    faster than a list of arrays."""
    if all(isinstance(r, np.ndarray) and r.ndim == 3 and r.shape[1:] == rows[0].shape[1:]
           for r in rows):
        return np.concatenate(rows)
    flat = [x for row in rows for x in row]
    if flat and isinstance(flat[0], np.ndarray) and flat[0].ndim == 2 \
            and all(isinstance(x, np.ndarray) and x.shape == flat[0].shape for x in flat):
        return np.stack(flat)
    return flat


def _lifted(value: Any, fn: Callable[[np.ndarray], np.ndarray]) -> Any:
    """``value`` (points ``(n, 2)``, strips ``(n, k, 2)`` or a list of ``(k, 2)`` strips) in 3D."""
    if isinstance(value, np.ndarray):
        return fn(value.reshape(-1, 2)).reshape(*value.shape[:-1], 3)
    if not value:
        return value
    points = fn(np.concatenate(value))
    return np.split(points, np.cumsum([len(x) for x in value[:-1]]))
