"""Strict JSON for every ``--json`` output and log: NaN and ±inf become ``null`` (RFC 8259 has
no NaN/Infinity, and strict parsers reject Python's ``NaN``), tuples become lists and numpy
scalars plain numbers. Documented in ``docs/inspecting.md``."""

from __future__ import annotations

import json
import math
from typing import Any


def json_safe(value: Any) -> Any:
    """``value`` with every non-finite float replaced by ``None``, ready for strict JSON."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()  # numpy scalar
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value: Any, **kwargs: Any) -> str:
    """``json.dumps`` of :func:`json_safe` ``(value)``; never writes NaN or Infinity."""
    return json.dumps(json_safe(value), allow_nan=False, **kwargs)
