"""Where the external data sets live: ``--data DIR`` or the ``MAAPF_DATA`` environment variable."""

from __future__ import annotations

import os
from pathlib import Path

from maapf_mj.errors import DataError

DATA_ENV = "MAAPF_DATA"


def data_dir(explicit: str | os.PathLike[str] | None = None, subdir: str | None = None) -> Path:
    """Return the data directory (optionally one sub-folder of it), checking it exists.

    ``explicit`` (the ``--data`` option) wins over ``$MAAPF_DATA``.
    """
    raw = explicit if explicit is not None else os.environ.get(DATA_ENV)
    if raw is None:
        raise DataError(f"no data directory: pass --data DIR or set {DATA_ENV}")
    root = Path(raw)
    path = root / subdir if subdir else root
    if not path.is_dir():
        raise DataError(f"data directory not found: {path}")
    return path
