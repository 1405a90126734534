"""The progress line of a sweep."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressLine:
    """A one-line progress report on stderr: redrawn in place on a terminal, else every 5 %."""

    def __init__(self, stream: TextIO = sys.stderr) -> None:
        self.stream = stream
        self.t0 = time.perf_counter()
        self.counts: dict[str, int] = {}
        self.last_pct = -5.0

    def __call__(self, done: int, total: int, record: dict) -> None:
        self.counts[record["outcome"]] = self.counts.get(record["outcome"], 0) + 1
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / done * (total - done)
        outcomes = " ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        line = (f"bench {done}/{total} {100 * done / total:5.1f}%  {elapsed:5.0f} s elapsed, "
                f"~{eta:4.0f} s left  [{outcomes}]")
        tty = self.stream.isatty()
        pct = 100 * done / total
        if tty:
            self.stream.write("\r" + line + ("\n" if done == total else ""))
        elif pct - self.last_pct >= 5 or done == total:
            self.stream.write(line + "\n")
            self.last_pct = pct
        self.stream.flush()
