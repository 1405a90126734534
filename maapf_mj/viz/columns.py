"""Per-tick rows buffered and sent as columns (``send_columns``): one call per entity per flush
instead of one ``log`` per entity per tick, which keeps logging cheap next to the simulation.

A buffer may *lift* some components: their rows hold planar ``xy`` points and, at send time, one
call turns all of them into ``xyz`` (e.g. onto the terrain), instead of one lookup per tick.

Numeric components given as float arrays — ``(n,)`` values, ``(n, d)`` vectors, ``(n, k, d)``
strips of ``k`` points — go straight into Arrow arrays of the type rerun gives that component
(learnt once per component from rerun's own conversion of one instance): rerun's converters
walk line strips one by one in Python, ~100× slower for thousands of rows. Anything else
(ragged strips, strings) goes through the archetype's ``columns``."""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pyarrow as pa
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
    offsets = None if lengths is None else np.concatenate(
        ([0], np.cumsum(lengths, dtype=np.int32))).astype(np.int32)
    columns, slow = [], {}
    for name, value in data.items():
        array = arrow_component(archetype, name, value)
        if array is None:
            slow[name] = value
        else:
            descriptor, batch = array
            columns.append(rr.ComponentColumn(descriptor, batch, offsets=offsets))
    if slow:
        rest = archetype.columns(**slow)
        columns.extend(rest if offsets is None else rest.partition(np.diff(offsets)))
    rec.send_columns(path, indexes=[
        rr.TimeColumn(STEP, sequence=np.asarray(steps, dtype=np.int64)),
        rr.TimeColumn(SIM_TIME, duration=np.asarray(times, dtype=np.float64)),
    ], columns=columns)


class _Arrow:
    """A ready Arrow array as the component batch a ``rr.ComponentColumn`` reads."""

    __slots__ = ("array",)

    def __init__(self, array: pa.Array) -> None:
        self.array = array

    def as_arrow_array(self) -> pa.Array:
        return self.array


def arrow_component(archetype: type, name: str, value: Any) -> tuple[Any, _Arrow] | None:
    """``(descriptor, batch)`` of component ``name`` of ``archetype`` built straight from the
    float array ``value`` (or a list of ``(k_i, d)`` float arrays: strips of different
    lengths), or ``None`` when ``value`` is neither (rerun converts it then)."""
    if isinstance(value, list) and value and all(
            isinstance(v, np.ndarray) and v.ndim == 2 and v.dtype.kind == "f"
            and v.shape[1] == value[0].shape[1] for v in value):
        descriptor, dtype = _component_type(archetype, name, (2, value[0].shape[1]))
        if not pa.types.is_list(dtype):
            return None
        points = _to_arrow(np.concatenate(value), dtype.value_type)
        offsets = np.concatenate(([0], np.cumsum([len(v) for v in value]))).astype(np.int32)
        return (descriptor, _Arrow(pa.ListArray.from_arrays(pa.array(offsets), points, type=dtype))
                if points is not None else None)
    if not isinstance(value, np.ndarray) or value.dtype.kind != "f" or value.ndim > 3:
        return None
    descriptor, dtype = _component_type(archetype, name, value.shape[1:])
    array = _to_arrow(value, dtype)
    return None if array is None else (descriptor, _Arrow(array))


@functools.cache
def _component_type(archetype: type, name: str, shape: tuple[int, ...]) -> tuple[Any, pa.DataType]:
    """The descriptor and per-instance Arrow type rerun gives component ``name`` of
    ``archetype`` for instances of ``shape``, from its conversion of one such instance."""
    (column,) = [c for c in archetype.columns(**{name: np.zeros((1, *shape))})
                 if c.component_descriptor().component == f"{archetype.__name__}:{name}"]
    return column.component_descriptor(), column.as_arrow_array().type.value_type


def _to_arrow(value: np.ndarray, dtype: pa.DataType) -> pa.Array | None:
    """``value`` as an Arrow array of ``dtype``: floats ``(n,)``, fixed-size vectors ``(n, d)`` or
    lists of them ``(n, k, d)``; ``None`` for any other type or shape."""
    if pa.types.is_floating(dtype) and value.ndim == 1:
        return pa.array(value.astype(dtype.to_pandas_dtype(), copy=False))
    if pa.types.is_fixed_size_list(dtype) and value.ndim == 2 and value.shape[1] == dtype.list_size:
        flat = np.ascontiguousarray(value, dtype=dtype.value_type.to_pandas_dtype()).ravel()
        return pa.FixedSizeListArray.from_arrays(pa.array(flat), type=dtype)
    if pa.types.is_list(dtype) and value.ndim == 3:
        n, k, d = value.shape
        points = _to_arrow(value.reshape(n * k, d), dtype.value_type)
        if points is not None:
            offsets = pa.array(np.arange(0, n * k + 1, k, dtype=np.int32))
            return pa.ListArray.from_arrays(offsets, points, type=dtype)
    return None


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
