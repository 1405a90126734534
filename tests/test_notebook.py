"""docs/notebook_example.py: every cell runs, in order, in one namespace (as a notebook would)."""

from __future__ import annotations

import re

from conftest import REPO

EXAMPLE = REPO / "docs" / "notebook_example.py"


def cells() -> list[tuple[str, str]]:
    parts = re.split(r"^# %%(.*)$", EXAMPLE.read_text(encoding="utf-8"), flags=re.M)
    return [(title.strip(), body) for title, body in zip(parts[1::2], parts[2::2])
            if "[markdown]" not in title]


def test_every_cell_runs(capsys):
    namespace = {"__file__": str(EXAMPLE), "__name__": "__notebook__"}
    found = cells()
    assert len(found) >= 6
    for title, body in found:
        exec(compile(body, f"{EXAMPLE.name}: {title}", "exec"), namespace)
    out = capsys.readouterr().out
    assert out.startswith("reached ") and "ar: " in out and "point: " in out and "mujoco: " in out
    assert namespace["robot"].num_rows == len(namespace["ep"].t)
