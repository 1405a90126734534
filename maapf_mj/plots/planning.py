"""The static map and the global paths (``maapf plan|planners --plot``): the terrain coloured by
height with the cylinders, each planner's path from above and in 3D (the paper's Fig. 5 a–c) and,
for several planners, the Table 2 metrics as bars (Fig. 6)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from maapf_mj.planning import PathMetrics, PlanResult
from maapf_mj.plots import pyplot

PLANNER_COLORS: dict[str, str] = {
    "traditional": "black", "f12": "tab:blue", "f123": "tab:green", "f1234": "tab:purple",
    "improved": "tab:red",
}
PLANNER_LABELS: dict[str, str] = {
    "traditional": "traditional (F1)", "f12": "F1+F2", "f123": "F1+F2+F3",
    "f1234": "F1+F2+F3+F4", "improved": "improved (F1…F5)",
}
BARS: tuple[tuple[str, str], ...] = (
    ("length", "path length (m)"), ("turning_points", "turning points"),
    ("route_points", "route points"), ("time_ms", "planning time (ms)"),
)
"""Table 2's columns drawn as bars: (PathMetrics field, axis label)."""


def draw_map(ax: Any, grid_map: Any, *, colorbar: bool = True, muted: bool = False) -> None:
    """Terrain heights as an image (metres, origin lower left) and the cylinders to scale;
    ``muted``: the terrain in light grey, under trails that carry their own colours."""
    plt = pyplot()
    s = grid_map.spacing
    sx, sy = grid_map.terrain.size_xy
    image = ax.imshow(grid_map.terrain.heights, origin="lower",
                      cmap="Greys" if muted else "terrain", alpha=0.3 if muted else 1.0,
                      extent=(-s / 2, sx + s / 2, -s / 2, sy + s / 2), interpolation="bilinear")
    image.set_gid("terrain")
    if colorbar:
        ax.figure.colorbar(image, ax=ax, shrink=0.8, label="terrain height (m)")
    for c in grid_map.obstacles:
        ax.add_patch(plt.Circle((c.x, c.y), c.radius, facecolor="0.35", edgecolor="black",
                                lw=0.6, gid="cylinder"))
    ax.set_xlim(-s / 2, sx + s / 2)
    ax.set_ylim(-s / 2, sy + s / 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_endpoints(ax: Any, start: Any, goal: Any) -> None:
    ax.plot(*start[:2], "o", ms=9, mfc="limegreen", mec="black", label="start", gid="start")
    ax.plot(*goal[:2], "*", ms=14, mfc="gold", mec="black", label="goal", gid="goal")


def plan_figure(scenario: Any, results: Mapping[str, PlanResult],
                metrics: Mapping[str, PathMetrics], *, title: str) -> Any:
    """Top view and 3D view of every path in ``results`` (planner name → result) and, with more
    than one planner, the Table 2 metrics as bars. Each path's line has ``gid="path:<name>"``."""
    plt = pyplot("plan figures")
    several = len(results) > 1
    fig = plt.figure(figsize=(13, 9.5 if several else 5.6), layout="constrained")
    grid = fig.add_gridspec(2 if several else 1, 4, height_ratios=[2.3, 1] if several else None)
    top = fig.add_subplot(grid[0, :2])
    view = fig.add_subplot(grid[0, 2:], projection="3d")
    gm = scenario.grid_map
    draw_map(top, gm)
    widths = np.linspace(5.0, 1.6, len(results)) if several else [2.2]
    for width, (name, r) in zip(widths, results.items()):
        # Widest first: where paths coincide, each stays visible as a stripe of the next.
        top.plot(r.xyz[:, 0], r.xyz[:, 1], "-", color=PLANNER_COLORS.get(name, "tab:gray"),
                 lw=width, label=PLANNER_LABELS.get(name, name), gid=f"path:{name}",
                 solid_capstyle="round")
    draw_endpoints(top, scenario.start, scenario.goal)
    top.legend(loc="upper left", bbox_to_anchor=(0, -0.09), ncol=3, fontsize=8, frameon=False)
    top.set_title("top view")

    rows, cols = gm.shape
    yy, xx = np.mgrid[0:rows, 0:cols] * gm.spacing
    z = gm.terrain.heights
    view.plot_surface(xx, yy, z, cmap="terrain", alpha=0.55, linewidth=0, antialiased=True)
    lift = 0.02 * max(float(np.ptp(z)), 1.0)
    for c in gm.obstacles:
        ground = float(gm.terrain.height_at(c.x, c.y))
        view.plot([c.x, c.x], [c.y, c.y], [ground, ground + 1.0], color="0.3", lw=2.5)
    for name, r in results.items():
        view.plot(r.xyz[:, 0], r.xyz[:, 1], r.xyz[:, 2] + lift,
                  color=PLANNER_COLORS.get(name, "tab:gray"), lw=2.0, gid=f"path3d:{name}")
    view.set_xlabel("x (m)")
    view.set_ylabel("y (m)")
    view.set_zlabel("z (m)")
    view.view_init(elev=38, azim=-120)
    view.set_title("3D view (cylinders drawn 1 m tall)")

    if several:
        names = list(results)
        colors = [PLANNER_COLORS.get(n, "tab:gray") for n in names]
        for k, (field, label) in enumerate(BARS):
            ax = fig.add_subplot(grid[1, k])
            values = [getattr(metrics[n], field) for n in names]
            bars = ax.bar(range(len(names)), values, color=colors, gid=f"bars:{field}")
            ax.bar_label(bars, fmt="%.3g" if field != "length" else "%.2f", fontsize=7)
            ax.set_xticks(range(len(names)), [PLANNER_LABELS.get(n, n).split(" ")[0]
                                               for n in names], rotation=30, ha="right",
                          fontsize=8)
            ax.set_title(label, fontsize=10)
            ax.margins(y=0.15)
            if field == "length":
                low = min(values)
                ax.set_ylim(low * 0.97, max(values) * 1.01)
    fig.suptitle(title)
    return fig
