"""The progress bar of a sweep (:mod:`maapf_mj.progress`): episodes done, time left and the
outcomes so far."""

from __future__ import annotations

from typing import IO, Any


class SweepProgress:
    """A ``progress(done, total, record)`` callback for :func:`~maapf_mj.bench.sweep.run_sweep`."""

    def __init__(self, file: IO[str] | None = None) -> None:
        self.file = file
        self.counts: dict[str, int] = {}
        self.bar: Any = None

    def __call__(self, done: int, total: int, record: dict) -> None:
        from maapf_mj.progress import progress

        if self.bar is None:
            self.bar = progress(total=total, desc="bench", unit="episode", file=self.file)
        self.counts[record["outcome"]] = self.counts.get(record["outcome"], 0) + 1
        self.bar.set_postfix_str(" ".join(f"{k} {v}" for k, v in sorted(self.counts.items())),
                                 refresh=False)
        self.bar.update(done - self.bar.n)
        if done == total:
            self.bar.close()
