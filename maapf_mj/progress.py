"""Progress bars for long commands (tqdm), always on stderr so stdout stays the result.

On a terminal the bar redraws in place; otherwise (a log file, a pipe, CI) it prints one plain
line each :data:`STEP_PERCENT` % of the work, so a log shows progress without thousands of
carriage returns.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterable
from typing import IO, Any

from tqdm import tqdm

STEP_PERCENT = 5
"""Off a terminal: one line per this many percent of the total."""


_ESCAPES = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
"""Terminal control sequences (tqdm moves the cursor for nested bars)."""


class _Lines:
    """A file for tqdm that turns its carriage-return redraws into whole lines."""

    def __init__(self, stream: IO[str]) -> None:
        self.stream = stream
        self.last = ""

    def write(self, text: str) -> None:
        line = _ESCAPES.sub("", text.replace("\r", "")).strip()
        if line and line != self.last:
            self.stream.write(line + "\n")
            self.last = line

    def flush(self) -> None:
        self.stream.flush()


def progress(iterable: Iterable[Any] | None = None, *, total: int | None = None, desc: str,
             unit: str = "it", file: IO[str] | None = None) -> tqdm:
    """A tqdm bar over ``iterable`` (or ``total`` steps, advanced with ``.update()``) on stderr."""
    stream = sys.stderr if file is None else file
    if total is None and iterable is not None and hasattr(iterable, "__len__"):
        total = len(iterable)  # type: ignore[arg-type]
    if _is_terminal(stream):
        return tqdm(iterable, total=total, desc=desc, unit=unit, file=stream, dynamic_ncols=True)
    every = max(1, math.ceil((total or 1) * STEP_PERCENT / 100))
    return tqdm(iterable, total=total, desc=desc, unit=unit, file=_Lines(stream), ascii=True,
                ncols=80, mininterval=0, miniters=every, maxinterval=math.inf,
                bar_format="{desc}: {percentage:3.0f}% ({n_fmt}/{total_fmt}) "
                           "{elapsed} elapsed, {remaining} left{postfix}")


def _is_terminal(stream: IO[str]) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
