"""A closed-loop episode (``maapf run … --plot FILE``), drawn from its :class:`~maapf_mj.trace.Trace`:
the top view of the static map with the global path, the robot's and the movers' trails coloured
by time, collisions marked, snapshots of the local map at local plans — the local goal, the
predicted footprints, the forecasts and the local path (the paper's Figs. 7–12) — and the
clearance over time with the navigator's local-mode stretches shaded."""

from __future__ import annotations

from typing import Any

import numpy as np

from maapf_mj.plots import pyplot, rgb
from maapf_mj.plots.planning import draw_endpoints, draw_map
from maapf_mj.viz.style import COLORS, predictor_color

PANELS = 6
"""Local-plan snapshots drawn when ``every`` is not given (evenly spread over the plans)."""
TIME_CMAP = "viridis"


def pick_plans(plans: tuple[Any, ...], *, every: float | None = None,
               panels: int = PANELS) -> list[int]:
    """Indices of the local plans to draw: with ``every`` (s), the first plan and each next one at
    least ``every`` after the last picked (at most ``panels``); otherwise ``panels`` spread evenly."""
    if not plans:
        return []
    if every is not None:
        picks, last = [], -np.inf
        for i, p in enumerate(plans):
            if p.t >= last + every and len(picks) < panels:
                picks.append(i)
                last = p.t
        return picks
    if len(plans) <= panels:
        return list(range(len(plans)))
    return sorted({round(k * (len(plans) - 1) / (panels - 1)) for k in range(panels)})


def _trail(ax: Any, xy: np.ndarray, t: np.ndarray, norm: Any, *, lw: float, gid: str) -> Any:
    from matplotlib.collections import LineCollection

    segments = np.stack([xy[:-1], xy[1:]], axis=1)
    lines = LineCollection(segments, cmap=TIME_CMAP, norm=norm, linewidths=lw, gid=gid,
                           capstyle="round")
    lines.set_array(t[:-1])
    ax.add_collection(lines)
    return lines


def title_of(trace: Any) -> str:
    s = trace.summary
    if s is None:
        return f"{trace.scenario.name}: interrupted after {trace.t[-1]:.1f} s"
    return (f"{s.scenario}: {s.method} ({s.robot} robot, predictor {s.predictor}, seed {s.seed})\n"
            f"{s.outcome} at {s.time:.1f} s, {s.path_length:.1f} m, {s.collisions} collisions,"
            f" {s.local_plans} local plans")


def draw_top_view(ax: Any, trace: Any, *, colorbar: bool = True) -> None:
    """The static map, the global path, start and goal, and every trail coloured by time."""
    plt = pyplot()
    scenario = trace.scenario
    draw_map(ax, scenario.grid_map, colorbar=False, muted=True)
    if len(trace.global_path):
        ax.plot(*trace.global_path.T, "--", color="black", lw=1.2, label="global path",
                gid="global_path")
    norm = plt.Normalize(float(trace.t[0]), float(max(trace.t[-1], trace.t[0] + 1e-9)))
    for name, xy in trace.movers.items():
        _trail(ax, xy, trace.t, norm, lw=1.4, gid=f"trail:{name}")
        radius = next(m.radius for m in scenario.movers if m.name == name)
        ax.add_patch(plt.Circle(xy[-1], radius, fill=False, ec=rgb(COLORS["mover"]), lw=1.5,
                                gid=f"mover_end:{name}"))
        ax.annotate(name, xy[-1], xytext=(4, 4), textcoords="offset points", fontsize=7,
                    color=rgb(COLORS["mover"]))
    robot = _trail(ax, trace.robot_xy, trace.t, norm, lw=3.2, gid="trail:robot")
    ax.plot(*trace.robot_xy[-1], "o", ms=7, mfc=rgb(COLORS["robot"]), mec="white",
            label="robot (end)", gid="robot_end")
    for k, p in enumerate(trace.local_plans):
        ax.plot(*p.robot_xy, "s", ms=3.5, mfc="none", mec="black", mew=0.7,
                label="local plan" if k == 0 else None, gid="local_plan_at")
    hits = trace.collisions()
    if len(hits):
        ax.plot(*hits.T, "X", ms=11, mfc="red", mec="black", label="collision", gid="collisions")
    draw_endpoints(ax, scenario.start, scenario.goal)
    if colorbar:
        ax.figure.colorbar(robot, ax=ax, shrink=0.75, label="time (s): robot (thick), movers")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.08), ncol=4, fontsize=7, frameon=False)


def draw_local_plan(ax: Any, trace: Any, plan: Any, index: int, *, predictor: str) -> None:
    """One local plan, zoomed to the detection disc: static and predicted cylinders, forecasts,
    the local goal and the local path over the global path."""
    plt = pyplot()
    scenario = trace.scenario
    radius = scenario.sensor.detection_radius
    statics = {(c.x, c.y, c.radius) for c in scenario.obstacles}
    for c in scenario.obstacles:
        ax.add_patch(plt.Circle((c.x, c.y), c.radius, fc="0.6", ec="black", lw=0.5))
    for x, y, r in plan.obstacles:
        if (x, y, r) not in statics:
            ax.add_patch(plt.Circle((x, y), r, fc=(*rgb(COLORS["local_map"]), 0.35),
                                    ec=rgb(COLORS["local_map"]), lw=0.8, gid="footprint"))
    ax.add_patch(plt.Circle(plan.robot_xy, radius, fill=False, ls=":", ec="0.4", lw=0.8))
    if len(trace.global_path):
        ax.plot(*trace.global_path.T, "--", color="black", lw=0.9)
    for xy in plan.predictions.get(predictor, {}).values():
        ax.plot(*np.asarray(xy).T, "x-", color=rgb(predictor_color(predictor)), ms=3, lw=0.8)
    k = int(np.searchsorted(trace.t, plan.t))
    for xy in trace.movers.values():
        ax.plot(*xy[k], "o", ms=4, color=rgb(COLORS["mover"]))
    if len(plan.path):
        ax.plot(*plan.path.T, "-", color="tab:cyan", lw=2.0, gid=f"local_path:{index}")
    if np.all(np.isfinite(plan.goal)):
        ax.plot(*plan.goal, "*", ms=11, mfc=rgb(COLORS["local_goal"]), mec="black")
    ax.plot(*plan.robot_xy, "o", ms=6, mfc=rgb(COLORS["robot"]), mec="white")
    ax.set_xlim(plan.robot_xy[0] - radius, plan.robot_xy[0] + radius)
    ax.set_ylim(plan.robot_xy[1] - radius, plan.robot_xy[1] + radius)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    status = "dropped" if not len(plan.path) else f"{len(plan.path)} points"
    ax.set_title(f"local plan {index + 1} at {plan.t:.1f} s ({status})", fontsize=8)


def draw_timeline(ax: Any, trace: Any, picks: list[int]) -> None:
    """Clearance over time, the navigator's local-mode stretches shaded, collisions and the drawn
    local plans marked (their numbers as in the snapshots)."""
    ax.plot(trace.t, trace.clearance, "-", color="black", lw=1.0, label="clearance",
            gid="clearance")
    local = trace.mode == "local"
    if local.any():
        ax.fill_between(trace.t, 0, 1, where=local, transform=ax.get_xaxis_transform(),
                        color=rgb(COLORS["local_map"]), alpha=0.25, lw=0,
                        label="navigator in local mode", gid="mode")
    for k, e in enumerate(trace.events_of("collision")):
        ax.axvline(e.t, color="red", lw=1.5, label="collision" if k == 0 else None,
                   gid="collision_t")
    for i in picks:
        t = trace.local_plans[i].t
        ax.axvline(t, color="0.4", ls=":", lw=0.8)
        ax.annotate(str(i + 1), (t, 1.0), xycoords=("data", "axes fraction"), ha="center",
                    va="bottom", fontsize=7, color="0.3")
    finite = trace.clearance[np.isfinite(trace.clearance)]
    if len(finite):
        ax.set_ylim(min(0.0, float(finite.min())), float(finite.max()) * 1.05 + 1e-3)
    ax.set_xlim(trace.t[0], trace.t[-1] if trace.t[-1] > trace.t[0] else trace.t[0] + 1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("clearance (m)")
    ax.legend(loc="upper right", fontsize=7, ncol=3, frameon=False)
    ax.grid(alpha=0.3)


def episode_figure(trace: Any, *, every: float | None = None, panels: int = PANELS) -> Any:
    """The top view, with local plans up to ``panels`` snapshots (see :func:`pick_plans`), and
    below them the clearance over time (:func:`draw_timeline`)."""
    plt = pyplot("run figures")
    picks = pick_plans(trace.local_plans, every=every, panels=panels)
    cols = 0 if not picks else (1 if len(picks) <= 2 else 2 if len(picks) <= 4 else 3)
    rows = 0 if not picks else -(-len(picks) // cols)
    fig = plt.figure(figsize=(7.5 + 2.7 * cols, 9.0), layout="constrained")
    outer = fig.add_gridspec(2, 1, height_ratios=[7.4, 1.6])
    grid = outer[0].subgridspec(max(rows, 1), 1 + cols, width_ratios=[7.5] + [2.7] * cols)
    top = fig.add_subplot(grid[:, 0])
    draw_top_view(top, trace)
    draw_timeline(fig.add_subplot(outer[1]), trace, picks)
    predictor = trace.summary.predictor if trace.summary is not None else ""
    for n, i in enumerate(picks):
        ax = fig.add_subplot(grid[n // cols, 1 + n % cols])
        draw_local_plan(ax, trace, trace.local_plans[i], i, predictor=predictor)
    if picks:
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        handles = [Patch(fc=(*rgb(COLORS["local_map"]), 0.35), ec=rgb(COLORS["local_map"]),
                         label="predicted footprint"),
                   Line2D([], [], color=rgb(predictor_color(predictor)), marker="x", ms=3,
                          label=f"forecast ({predictor})"),
                   Line2D([], [], color="tab:cyan", lw=2, label="local path"),
                   Line2D([], [], ls="", marker="*", ms=9, mfc=rgb(COLORS["local_goal"]),
                          mec="black", label="local goal"),
                   Line2D([], [], ls="", marker="o", ms=4, color=rgb(COLORS["mover"]),
                          label="mover (true)")]
        fig.legend(handles=handles, loc="outside lower right", ncol=5, fontsize=7, frameon=False)
    fig.suptitle(title_of(trace), fontsize=10)
    return fig
