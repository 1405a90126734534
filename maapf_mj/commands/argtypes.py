"""Argument types shared by the sub-commands: a bad number is an argparse error (one line
``maapf: error: argument --seed: …``, exit 2) before anything is loaded or run."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from maapf_mj.errors import MaapfError


def _number(text: str, kind: type) -> float:
    try:
        return kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected {'an integer' if kind is int else 'a number'}, got {text!r}") from None


def seed(text: str) -> int:
    """A seed: an integer ≥ 0 (what numpy's generators accept)."""
    value = _number(text, int)
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed must be an integer ≥ 0, got {value}")
    return value


def positive_int(text: str) -> int:
    value = _number(text, int)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be ≥ 1, got {value}")
    return value


def positive_float(text: str) -> float:
    value = _number(text, float)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def non_negative_float(text: str) -> float:
    value = _number(text, float)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number ≥ 0, got {text}")
    return value


def output_dir(path: Path, option: str = "--out") -> Path:
    """Create the folder ``path`` a command writes to, before it computes anything;
    :class:`MaapfError` naming ``option`` when it cannot be (a file in the way, no permission)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise MaapfError(f"cannot write to {option} {path}: it is a file, not a folder") from None
    except OSError as exc:
        raise MaapfError(f"cannot write to {option} {path}: {exc.strerror or exc}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise MaapfError(f"cannot write to {option} {path}: permission denied")
    return path
