"""A sweep's ``episodes.jsonl``: one record per line, resumable after an interrupt."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, TextIO


class EpisodeLog:
    """The sweep's ``episodes.jsonl``: one record per line, appended and flushed as they come."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)

    def records(self) -> list[dict[str, Any]]:
        """Every complete record (a torn last line from an interrupted write is ignored); for a
        key written twice, the later record."""
        if not self.path.exists():
            return []
        out: dict[str, dict[str, Any]] = {}
        with self.path.open(encoding="utf-8") as fh:
            for line in fh:
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(rec, dict) and "key" in rec:
                    out[rec["key"]] = rec
        return list(out.values())

    def done_keys(self) -> set[str]:
        return {r["key"] for r in self.records()}

    def open_for_append(self) -> TextIO:
        """Open for appending, first cutting a torn last line so the next record starts clean."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.exists() and self.path.stat().st_size:
            with self.path.open("rb+") as fh:
                data = fh.read()
                if not data.endswith(b"\n"):
                    fh.truncate(data.rfind(b"\n") + 1)
        return self.path.open("a", encoding="utf-8")
