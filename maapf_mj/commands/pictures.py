"""``maapf run``'s ``--plot`` and ``--video`` options: checked before the run (a missing extra,
a bad format or an unusable ``MUJOCO_GL`` fail before any file is written), drawn after it from
the episode's :class:`~maapf_mj.trace.Trace`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from maapf_mj.errors import MaapfError

VIEWS = ("top", "chase")


def add_picture_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("figures and videos (the plots extra)")
    g.add_argument("--plot", metavar="FILE", type=Path, default=None,
                   help="draw the episode to FILE (PNG): top view with the trails coloured by "
                        "time, collisions, and snapshots of the local map at local plans")
    g.add_argument("--plot-every", metavar="S", type=float, default=None,
                   help="with --plot: a local-plan snapshot at most every S s of simulated time "
                        "(default: up to six spread over the episode)")
    g.add_argument("--svg", action="store_true", help="with --plot, also write FILE as .svg")
    g.add_argument("--video", metavar="FILE", type=Path, default=None,
                   help="animate the episode to FILE.mp4 or FILE.gif")
    g.add_argument("--video-view", choices=VIEWS, default="top",
                   help="top: the map from above (either robot; default); chase: the MuJoCo "
                        "chase camera (needs MUJOCO_GL=egl or osmesa on a headless machine)")


def wants_trace(args: argparse.Namespace) -> bool:
    return args.plot is not None or (args.video is not None and args.video_view == "top")


def check(args: argparse.Namespace) -> None:
    """Everything that can be refused before the episode runs."""
    if args.plot is None and args.video is None:
        return
    from maapf_mj.plots import pyplot

    pyplot("--plot and --video")  # the extra is there (MissingExtraError otherwise)
    if args.plot_every is not None and not args.plot_every > 0:
        raise MaapfError(f"--plot-every must be > 0 s, got {args.plot_every:g}")
    if args.video is None:
        return
    from maapf_mj.plots.video import check_video_path, imageio_v2

    check_video_path(args.video)
    imageio_v2()
    if args.video_view == "chase":
        if args.robot != "mujoco":
            raise MaapfError(f"--video-view chase needs the MuJoCo robot (--robot mujoco), "
                             f"not {args.robot!r}")
        from maapf_mj.viz.options import check_offscreen_gl

        check_offscreen_gl("--video-view chase")


def observers(args: argparse.Namespace) -> tuple[Any, Any]:
    """``(trace recorder or None, chase-camera video observer or None)`` for the run."""
    recorder = None
    if wants_trace(args):
        from maapf_mj.trace import TraceRecorder

        recorder = TraceRecorder()
    chase = None
    if args.video is not None and args.video_view == "chase":
        from maapf_mj.plots.chase import ChaseVideo

        chase = ChaseVideo(args.video)
    return recorder, chase


def draw(args: argparse.Namespace, recorder: Any, chase: Any) -> None:
    """Write the figure and the video the options ask for; say where on stderr."""
    trace = recorder.trace() if recorder is not None else None
    if args.plot is not None:
        from maapf_mj.plots import save
        from maapf_mj.plots.episode import episode_figure

        for path in save(episode_figure(trace, every=args.plot_every), args.plot, svg=args.svg):
            print(f"figure: {path}", file=sys.stderr)
    if args.video is not None and chase is None:
        from maapf_mj.plots.video import write_top_view_video

        video = write_top_view_video(trace, args.video)
        print(f"video: {video['path']} ({video['frames']} frames)", file=sys.stderr)
    elif chase is not None:
        print(f"video: {chase.path} ({chase.frames} frames)", file=sys.stderr)
