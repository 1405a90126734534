"""Benchmark outcomes (``maapf bench``, ``maapf figures --bench DIR``): one figure with a panel
per suite × difficulty × robot, and per method the success, collision, stuck and timeout rates
with their 95 % Wilson intervals."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from maapf_mj.plots import pyplot, save

OUTCOMES: tuple[tuple[str, str, str], ...] = (
    ("success", "success", "tab:green"), ("collided", "collided", "tab:red"),
    ("stuck", "stuck", "tab:orange"), ("timeout", "timeout", "tab:gray"),
)
"""(rate of :class:`~maapf_mj.bench.report.Row`, legend label, colour), in drawing order."""


def outcomes_figure(rows: Sequence[Any]) -> Any:
    """The rates of every row, a panel per suite; bars have ``gid`` ``<rate>:<suite panel>``."""
    plt = pyplot("benchmark figures")
    panels: dict[tuple[str, str, str], list[Any]] = {}
    for r in rows:
        panels.setdefault((r.suite, r.difficulty, r.robot), []).append(r)
    widest = max(len(g) for g in panels.values())
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(7.0, 0.9 * widest + 2.5),
                                                      2.9 * len(panels) + 0.8),
                             squeeze=False, layout="constrained")
    width = 0.8 / len(OUTCOMES)
    for ax, ((suite, diff, robot), group) in zip(axes[:, 0], panels.items()):
        x = np.arange(len(group))
        for k, (key, label, color) in enumerate(OUTCOMES):
            e = [r.rates[key] for r in group]
            val = np.array([v.value for v in e]) * 100
            err = np.array([[v.value - v.low for v in e], [v.high - v.value for v in e]]) * 100
            ax.bar(x + (k - (len(OUTCOMES) - 1) / 2) * width, np.nan_to_num(val), width,
                   yerr=np.nan_to_num(err), capsize=2, color=color, label=label,
                   error_kw={"lw": 0.7, "ecolor": "0.4"}, gid=f"{key}:{suite}/{diff}/{robot}")
        ax.set_xticks(x, [r.label for r in group], rotation=20, ha="right", fontsize=8)
        ax.set_ylim(0, 100)
        ax.set_ylabel("% of episodes")
        ns = sorted({r.n for r in group})
        ax.set_title(f"{suite} ({diff}, {robot} robot), n = {'/'.join(map(str, ns))} per method",
                     fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", frameon=False, title="outcome")
    fig.suptitle("benchmark outcomes (bars: 95 % Wilson intervals)", fontsize=11)
    return fig


def write_outcomes(rows: Sequence[Any], path: str | Path, *, svg: bool = False) -> list[Path]:
    return save(outcomes_figure(rows), path, svg=svg)
