"""Progress bars: plain lines every few percent off a terminal, redrawn in place on one."""

from __future__ import annotations

import io

from maapf_mj.progress import STEP_PERCENT, progress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_off_a_terminal_one_line_per_step():
    out = io.StringIO()
    for _ in progress(range(1000), desc="work", unit="item", file=out):
        pass
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    assert lines[0].startswith("work:   0% (0/1000)") and lines[-1].startswith("work: 100% (1000/1000)")
    assert len(lines) == 100 // STEP_PERCENT + 1
    percents = [int(line.split()[1].rstrip("%")) for line in lines]
    assert percents == sorted(percents)


def test_on_a_terminal_the_bar_redraws_in_place():
    out = _Terminal()
    with progress(total=50, desc="work", file=out) as bar:
        for _ in range(50):
            bar.update()
    text = out.getvalue()
    assert "\r" in text and "50/50" in text


def test_manual_updates_and_postfix():
    out = io.StringIO()
    with progress(total=4, desc="sets", file=out) as bar:
        for name in "abcd":
            bar.set_postfix_str(name, refresh=False)
            bar.update()
    assert out.getvalue().splitlines()[-1].startswith("sets: 100% (4/4)")
    assert out.getvalue().splitlines()[-1].endswith("d")
