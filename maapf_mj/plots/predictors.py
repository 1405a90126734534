"""The predictor comparison (``maapf predictors --out DIR``): example windows per data set (the
paper's Fig. 2) chosen because they are informative, and the errors and times as bars (Fig. 3)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from maapf_mj.plots import pyplot, rgb, save
from maapf_mj.viz.style import predictor_color

MIN_TRAVEL = 0.5
"""m: windows whose true future moves less than this are not picked as turning examples."""


def window_ade(evaluation: Any) -> np.ndarray:
    """``(P, W)`` mean displacement (m) of each predictor on each window."""
    future = evaluation.windows.future
    return np.stack([np.hypot(*(p - future).transpose(2, 0, 1)).mean(axis=1)
                     for p in evaluation.predictions.values()])


def turning_angle(observed: np.ndarray, future: np.ndarray) -> np.ndarray:
    """``(W,)`` angle (rad, 0–π) between the last observed heading (over the last three steps)
    and the direction of the true future's displacement."""
    a = observed[:, -1] - observed[:, max(-4, -observed.shape[1])]
    b = future[:, -1] - observed[:, -1]
    cos = (a * b).sum(-1) / np.maximum(np.hypot(*a.T) * np.hypot(*b.T), 1e-12)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def informative_windows(evaluation: Any) -> list[tuple[int, str]]:
    """Up to four distinct windows worth drawing, each with why: the largest spread between the
    predictors' errors, the sharpest turn (of windows that move ≥ :data:`MIN_TRAVEL`), the
    hardest (largest mean error) and a typical one (median mean error)."""
    ws = evaluation.windows
    errors = window_ade(evaluation)
    mean = errors.mean(axis=0)
    turn = turning_angle(ws.observed, ws.future)
    moving = np.hypot(*(ws.future[:, -1] - ws.observed[:, -1]).T) >= MIN_TRAVEL
    candidates = [
        (np.ptp(errors, axis=0), "largest error spread"),
        (np.where(moving, turn, -1.0), "sharpest turn"),
        (mean, "hardest"),
        (-np.abs(mean - np.median(mean)), "typical (median error)"),
    ]
    picks: list[tuple[int, str]] = []
    for key, why in candidates:
        for w in np.argsort(-key, kind="stable"):
            if int(w) not in {p for p, _ in picks}:
                picks.append((int(w), why))
                break
    return picks[:ws.n_windows]


def tracks_figure(evaluation: Any) -> Any:
    """One panel per :func:`informative_windows` pick: the observed track, the true future and
    every predictor's forecast, each predicted point marked. Lines have ``gid``
    ``observed:<w>``, ``true:<w>``, ``predicted:<name>:<w>``."""
    plt = pyplot("predictor figures")
    ws = evaluation.windows
    picks = informative_windows(evaluation)
    errors = window_ade(evaluation)
    names = list(evaluation.predictions)
    fig, axes = plt.subplots(1, len(picks), figsize=(3.6 * len(picks) + 0.4, 4.3), squeeze=False,
                             layout="constrained")
    for ax, (w, why) in zip(axes[0], picks):
        obs, fut = ws.observed[w], ws.future[w]
        ax.plot(obs[:, 0], obs[:, 1], "o-", color="0.55", ms=3, lw=1, label="observed",
                gid=f"observed:{w}")
        ax.plot(*np.vstack([obs[-1:], fut]).T, "-", color="black", lw=2.2, label="true future",
                gid=f"true:{w}")
        for name in names:
            pred = evaluation.predictions[name][w]
            ax.plot(*np.vstack([obs[-1:], pred]).T, "--", color=rgb(predictor_color(name)),
                    lw=1.3, marker="x", ms=4, markevery=list(range(1, len(pred) + 1)),
                    label=name, gid=f"predicted:{name}:{w}")
        ax.set_aspect("equal", adjustable="datalim")
        best = names[int(np.argmin(errors[:, w]))]
        ax.set_title(f"#{w}: {why}\nbest {best}, ADE {errors[:, w].min():.2f} m", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8,
               frameon=False)
    fig.suptitle(f"{ws.name}: {ws.n_windows} windows, {ws.observed.shape[1]} observed, "
                 f"{ws.horizon} predicted every {ws.dt:g} s (x: predicted points)", fontsize=10)
    return fig


def _log_ticks(ax: Any) -> None:
    """Readable ticks on a log axis spanning less than a decade: 1, 2, 5 × 10^k as plain numbers."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def errors_figure(evaluations: Sequence[Any], *, seed: int) -> Any:
    """MSE (log scale) and online time per prediction, per data set and predictor; bars have
    ``gid`` ``mse:<name>`` and ``time:<name>``."""
    plt = pyplot("predictor figures")
    names = list(evaluations[0].scores)
    fig, (ax_err, ax_time) = plt.subplots(1, 2, figsize=(12, 4.4), layout="constrained")
    width = 0.8 / len(names)
    for k, name in enumerate(names):
        xs = np.arange(len(evaluations)) + (k - (len(names) - 1) / 2) * width
        color = rgb(predictor_color(name))
        ax_err.bar(xs, [ev.scores[name].mse for ev in evaluations], width, label=name,
                   color=color, gid=f"mse:{name}")
        ax_time.bar(xs, [ev.scores[name].online_time_per_prediction * 1e3 for ev in evaluations],
                    width, label=name, color=color, gid=f"time:{name}")
    for ax, label in ((ax_err, "MSE (m², log scale)"), (ax_time, "online time per prediction (ms)")):
        ax.set_xticks(range(len(evaluations)),
                      [ev.windows.name for ev in evaluations], rotation=30, ha="right")
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    ax_err.set_yscale("log")
    _log_ticks(ax_err)
    handles, labels = ax_err.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", title="predictor", frameon=False)
    n = sum(ev.windows.n_windows for ev in evaluations)
    fig.suptitle(f"predictors on {len(evaluations)} data sets ({n} windows, seed {seed})")
    return fig


def write_figures(evaluations: Sequence[Any], out: Path, *, seed: int = 0) -> list[Path]:
    """``tracks_<dataset>.png`` per data set and ``errors_and_times.png``; the files written."""
    written = []
    for ev in evaluations:
        written += save(tracks_figure(ev), out / f"tracks_{ev.windows.name}.png")
    written += save(errors_figure(evaluations, seed=seed), out / "errors_and_times.png")
    return written
