"""Checks shared by the configuration dataclasses' ``__post_init__`` (messages tests rely on)."""

from __future__ import annotations

from typing import Any


def require_positive(obj: Any, *names: str, unit: str = "") -> None:
    """``ValueError("<name> must be > 0[ unit], got <value>")`` for the first field of ``obj``
    among ``names`` that is not > 0 (NaN included)."""
    for name in names:
        value = getattr(obj, name)
        if not value > 0:
            raise ValueError(f"{name} must be > 0{' ' + unit if unit else ''}, got {value}")


def require_non_negative(obj: Any, *names: str) -> None:
    """``ValueError("<name> must be ≥ 0, got <value>")`` for the first field that is not ≥ 0."""
    for name in names:
        value = getattr(obj, name)
        if not value >= 0:
            raise ValueError(f"{name} must be ≥ 0, got {value}")


def require_non_positive(obj: Any, *names: str) -> None:
    """``ValueError("<name> must be ≤ 0, got <value>")`` for the first field that is not ≤ 0."""
    for name in names:
        value = getattr(obj, name)
        if not value <= 0:
            raise ValueError(f"{name} must be ≤ 0, got {value}")
