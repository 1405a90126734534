"""Shared fixtures. External data comes from ``$MAAPF_DATA`` or ``../shared/data`` beside the repo."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SIM = REPO / "sim"


def _data_root() -> Path | None:
    raw = os.environ.get("MAAPF_DATA")
    root = Path(raw) if raw else REPO.parent / "shared" / "data"
    return root if root.is_dir() else None


@pytest.fixture(scope="session")
def data_root() -> Path:
    """The external data directory; tests using it skip when it is absent."""
    root = _data_root()
    if root is None:
        pytest.skip("external data not found (set MAAPF_DATA or put shared/data beside the repo)")
    return root
