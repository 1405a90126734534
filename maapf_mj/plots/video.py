"""Animated top view of an episode (``maapf run … --video FILE.mp4|.gif``): the map, the global
path, the robot and the movers with their recent trails, the local path and predicted footprints
of the moment, and the time. MP4 goes through imageio's ffmpeg (the binary ships in the
``imageio-ffmpeg`` wheel), GIF through pillow; both are in the ``plots`` extra."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from maapf_mj.errors import MaapfError, MissingExtraError
from maapf_mj.plots import EXTRA_HINT, pyplot, rgb
from maapf_mj.plots.planning import draw_endpoints, draw_map
from maapf_mj.viz.style import COLORS

FORMATS = (".mp4", ".gif")
TRAIL_S = 10.0
"""s of trail drawn behind the robot and each mover."""


def check_video_path(path: str | Path) -> Path:
    """The path if its suffix is a format we write, else :class:`MaapfError` (before the run)."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise MaapfError(f"--video: unsupported format {path.suffix or '(none)'!r} "
                         f"(use {' or '.join(FORMATS)})")
    return path


def imageio_v2() -> Any:
    """``imageio.v2``; :class:`MissingExtraError` naming the plots extra without it."""
    try:
        import imageio.v2 as imageio
    except ImportError:
        raise MissingExtraError(f"videos need imageio: {EXTRA_HINT}") from None
    return imageio


def open_writer(path: Path, fps: float) -> Any:
    """An imageio writer for ``path`` (``.mp4`` with libx264, ``.gif`` looping)."""
    imageio = imageio_v2()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix.lower() == ".gif":
            return imageio.get_writer(path, mode="I", duration=1000.0 / fps, loop=0)
        return imageio.get_writer(path, fps=fps, codec="libx264", quality=7,
                                  macro_block_size=8, ffmpeg_log_level="error")
    except (OSError, ValueError, RuntimeError) as exc:
        raise MaapfError(f"cannot write video {path}: {exc}") from None


def frame_times(t: np.ndarray, *, fps: float, speed: float) -> np.ndarray:
    """Tick indices of the frames: one per ``speed / fps`` s of simulated time, plus the last."""
    if len(t) == 0:
        return np.zeros(0, dtype=np.intp)
    wanted = np.arange(t[0], t[-1], speed / fps)
    idx = np.unique(np.searchsorted(t, wanted).clip(0, len(t) - 1))
    return np.append(idx[idx < len(t) - 1], len(t) - 1)


def write_top_view_video(trace: Any, path: str | Path, *, fps: float = 15.0,
                         speed: float = 4.0, dpi: int = 80) -> dict[str, Any]:
    """Encode the animated top view of ``trace``; returns ``frames``, ``ticks`` (the tick of each
    frame) and ``path``. ``speed`` is simulated seconds per second of video."""
    from maapf_mj.progress import progress

    plt = pyplot("videos")
    path = check_video_path(path)
    scenario = trace.scenario
    ticks = frame_times(trace.t, fps=fps, speed=speed)
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=dpi, layout="constrained")
    draw_map(ax, scenario.grid_map, colorbar=False, muted=True)
    if len(trace.global_path):
        ax.plot(*trace.global_path.T, "--", color="black", lw=1.0, label="global path")
    draw_endpoints(ax, scenario.start, scenario.goal)
    robot_trail, = ax.plot([], [], "-", color=rgb(COLORS["robot"]), lw=2.5, label="robot")
    robot_dot, = ax.plot([], [], "o", ms=8, mfc=rgb(COLORS["robot"]), mec="white")
    local_path, = ax.plot([], [], "-", color="tab:cyan", lw=2.0, label="local path")
    local_goal, = ax.plot([], [], "*", ms=12, mfc=rgb(COLORS["local_goal"]), mec="black")
    mover_trails = {n: ax.plot([], [], "-", color=rgb(COLORS["mover"]), lw=1.2)[0]
                    for n in trace.movers}
    radii = {m.name: m.radius for m in scenario.movers}
    mover_discs = {n: ax.add_patch(plt.Circle((np.nan, np.nan), radii[n], fc=rgb(COLORS["mover"]),
                                              alpha=0.7)) for n in trace.movers}
    footprints: list[Any] = []
    clock = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", fontsize=10,
                    bbox={"fc": "white", "alpha": 0.8, "ec": "none"})
    ax.legend(loc="lower right", fontsize=7, framealpha=0.8)
    s = trace.summary
    ax.set_title(f"{scenario.name}: {s.method if s else ''} ({trace.robot} robot), "
                 f"{speed:g}× real time", fontsize=10)
    plans = trace.local_plans
    plan_times = np.array([p.t for p in plans])
    statics = {(c.x, c.y, c.radius) for c in scenario.obstacles}
    dynamic = [robot_trail, robot_dot, local_path, local_goal, *mover_trails.values(),
               *mover_discs.values(), clock]
    for artist in dynamic:
        artist.set_animated(True)
    fig.canvas.draw()  # the static background once; each frame redraws only what moves
    background = fig.canvas.copy_from_bbox(fig.bbox)
    writer = open_writer(path, fps)
    try:
        with progress(ticks, desc=f"video {path.name}", unit="frame") as bar:
            for k in bar:
                t = trace.t[k]
                lo = int(np.searchsorted(trace.t, t - TRAIL_S))
                robot_trail.set_data(*trace.robot_xy[lo:k + 1].T)
                robot_dot.set_data([trace.robot_xy[k, 0]], [trace.robot_xy[k, 1]])
                for n, xy in trace.movers.items():
                    mover_trails[n].set_data(*xy[lo:k + 1].T)
                    mover_discs[n].center = tuple(xy[k])
                footprints.clear()
                plan = None
                if trace.mode[k] == "local" and len(plans):
                    i = int(np.searchsorted(plan_times, t, side="right")) - 1
                    plan = plans[i] if i >= 0 else None
                if plan is not None and len(plan.path):
                    local_path.set_data(*plan.path.T)
                    local_goal.set_data([plan.goal[0]], [plan.goal[1]])
                    for x, y, r in plan.obstacles:
                        if (x, y, r) not in statics:
                            footprints.append(plt.Circle(
                                (x, y), r, fc=(*rgb(COLORS["local_map"]), 0.25), ec="none",
                                transform=ax.transData, figure=fig))
                else:
                    local_path.set_data([], [])
                    local_goal.set_data([], [])
                clock.set_text(f"t = {t:5.1f} s   {trace.mode[k]}   "
                               f"{trace.speed[k]:.2f} m/s")
                fig.canvas.restore_region(background)
                for artist in (*footprints, *dynamic):
                    ax.draw_artist(artist)
                writer.append_data(np.asarray(fig.canvas.buffer_rgba())[..., :3])
    except OSError as exc:
        raise MaapfError(f"cannot write video {path}: {exc}") from None
    finally:
        writer.close()
        plt.close(fig)
    return {"path": path, "frames": len(ticks), "ticks": ticks}
