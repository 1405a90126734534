"""``maapf figures`` and the docs' images: every image a page embeds exists, every committed
figure is embedded, each is one the command writes, and the command writes real pictures."""

from __future__ import annotations

import re

import pytest

from conftest import REPO
from maapf_mj.cli import main
from plotting import assert_picture

PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
FIGURES = REPO / "docs" / "figures"
WITH_FIGURES = ("README.md", "benchmark.md", "controllers.md", "inspecting.md", "local.md",
                "mujoco.md", "notebook.md", "planning.md", "prediction.md", "scenario.md")
"""The pages that show what they describe."""


def embedded() -> dict[str, set[str]]:
    """Image file → the pages that embed it."""
    out: dict[str, set[str]] = {}
    for page in PAGES:
        for target in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text(encoding="utf-8")):
            out.setdefault((page.parent / target).resolve().relative_to(REPO).as_posix(),
                           set()).add(page.name)
    return out


def test_every_embedded_image_exists_and_every_figure_is_embedded():
    images = embedded()
    for image, pages in images.items():
        assert (REPO / image).is_file(), f"{sorted(pages)} embed {image}, which does not exist"
    committed = {p.relative_to(REPO).as_posix() for p in FIGURES.glob("*.png")}
    assert committed, "no figures in docs/figures"
    assert committed <= set(images), f"not embedded anywhere: {sorted(committed - set(images))}"
    for name in WITH_FIGURES:
        assert any(name in pages for pages in images.values()), f"{name} has no figure"
    total = sum((REPO / p).stat().st_size for p in committed)
    assert total < 4 * 2**20, f"docs/figures holds {total / 2**20:.1f} MiB"


def test_figures_command_writes_the_committed_figures(tmp_path, capsys, monkeypatch):
    # Without the data (the ETH/UCY windows are the slow part), every other figure.
    monkeypatch.delenv("MAAPF_DATA", raising=False)
    assert main(["figures", "--out", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    out = captured.out.splitlines()
    assert out[-1].startswith(f"{len(out) - 1} figures, ")
    assert "maapf: ETH/UCY figures skipped (pass --data DIR or set MAAPF_DATA)" in captured.err
    written = {p.name for p in tmp_path.glob("*.png")}
    committed = {p.name for p in FIGURES.glob("*.png")}
    assert committed - {"bench_outcomes.png", "predictors_tracks_eth.png",
                        "predictors_tracks_zara1.png"} == written
    for name in written:
        assert_picture(tmp_path / name)


def test_figures_bench_needs_episodes(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from maapf_mj.commands.figures import _bench

    from maapf_mj.errors import DataError
    with pytest.raises(DataError, match="no benchmark episodes in"):
        _bench(tmp_path, tmp_path)
