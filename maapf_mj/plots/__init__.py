"""Figures, drawn with matplotlib (the ``plots`` extra). Nothing outside this package imports
matplotlib, and this package imports it only when a figure is drawn, so commands run without
``--plot`` never load it.

One module per kind of figure: :mod:`~maapf_mj.plots.planning` (the static map and the planners'
paths, paper Figs. 5–6), :mod:`~maapf_mj.plots.episode` (a closed-loop run, Figs. 7–12),
:mod:`~maapf_mj.plots.predictors` (the predictor comparison, Figs. 2–3),
:mod:`~maapf_mj.plots.bench` (benchmark rates), :mod:`~maapf_mj.plots.video` (the animated top
view) and :mod:`~maapf_mj.plots.chase` (the MuJoCo chase camera as a video, from the plant's
handles; it imports mujoco, the only module here that does).
Every drawing function returns the :class:`matplotlib.figure.Figure`; its artists carry a ``gid``
naming what they show (``path:improved``, ``trail:robot``…) so tests can read the plotted data.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from maapf_mj.errors import MaapfError, MissingExtraError

EXTRA_HINT = "install the plots extra: pip install 'maapf_mj[plots]'"
DPI = 100
"""Resolution of the PNGs (figure sizes are chosen in inches for this)."""


def pyplot(what: str = "figures") -> Any:
    """``matplotlib.pyplot`` on the headless Agg backend; :class:`MissingExtraError` without it."""
    try:
        import matplotlib
    except ImportError:
        raise MissingExtraError(f"{what} need matplotlib: {EXTRA_HINT}") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig: Any, path: str | Path, *, svg: bool = False) -> list[Path]:
    """Write ``fig`` to ``path`` (PNG, or whatever its suffix says) and, with ``svg``, beside it
    as ``.svg``; close it and return the files written."""
    plt = pyplot()
    path = Path(path)
    written = [path]
    if svg and path.suffix.lower() != ".svg":
        written.append(path.with_suffix(".svg"))
    try:
        for file in written:
            try:
                file.parent.mkdir(parents=True, exist_ok=True)
                fig.savefig(file, dpi=DPI)
            except (OSError, ValueError) as exc:
                raise MaapfError(f"cannot write figure {file}: {exc}") from None
    finally:
        plt.close(fig)
    return written


def rgb(color: tuple[int, int, int]) -> tuple[float, float, float]:
    """A 0–255 colour of :mod:`maapf_mj.viz.style` as matplotlib's 0–1 triple."""
    return tuple(c / 255 for c in color)  # type: ignore[return-value]
