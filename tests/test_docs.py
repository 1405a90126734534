"""The docs agree with the program: every synopsis in README.md and docs/ is the command's own
``--help`` usage (at 100 columns), every command has one, and no hand-written synopsis
(``maapf CMD … [--option]``) is left to go stale."""

from __future__ import annotations

import contextlib
import io
import re
import textwrap

import pytest

from conftest import REPO
from maapf_mj.cli import COMMANDS, main

PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
COLUMNS = "100"


def usage(command: str) -> str:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.suppress(SystemExit):
        main([command, "--help"])
    return buf.getvalue().split("\n\n")[0].rstrip("\n")


def synopses() -> list[tuple[str, str, str]]:
    """(page, command, block) for every ``usage: maapf CMD`` block in a fenced code block."""
    found = []
    for page in PAGES:
        for fence in re.findall(r"```[a-z]*\n(.*?)```", page.read_text(encoding="utf-8"), re.S):
            for block in re.split(r"\n\s*\n", textwrap.dedent(fence)):
                m = re.match(r"usage: maapf (\S+)", block)
                if m:
                    found.append((page.name, m.group(1), block.rstrip("\n")))
    return found


@pytest.fixture(autouse=True)
def _columns(monkeypatch):
    monkeypatch.setenv("COLUMNS", COLUMNS)


def test_every_synopsis_is_the_help_usage():
    found = synopses()
    for page, command, block in found:
        assert block == usage(command), (
            f"{page}: the synopsis of `maapf {command}` differs from `COLUMNS={COLUMNS} maapf "
            f"{command} --help`; paste this:\n{usage(command)}")
    missing = sorted(set(COMMANDS) - {c for _, c, _ in found})
    assert not missing, (f"no synopsis in README.md or docs/ for {missing}: paste the first "
                         f"paragraph of `COLUMNS={COLUMNS} maapf COMMAND --help` into its page")


def test_no_hand_written_synopsis():
    for page in PAGES:
        for line in page.read_text(encoding="utf-8").splitlines():
            if line.startswith("usage: ") or line.startswith(" " * 10):
                continue
            assert not re.search(r"maapf [a-z]+ [^`|]*\[--", line), f"{page.name}: {line}"


def test_top_level_help_is_for_users():
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.suppress(SystemExit):
        main(["--help"])
    text = buf.getvalue()
    assert "MAAPF path planning" in text and "examples:" in text
    assert "``" not in text and "Nothing else lives here" not in text
    for command in COMMANDS:
        assert re.search(rf"^    {command}\b", text, re.M), command
