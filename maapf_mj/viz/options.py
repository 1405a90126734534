"""The ``--rrd PATH`` / ``--spawn`` / ``--connect [ADDR]`` options every command that runs
something shares (rerun's script conventions), without importing rerun: parsing ``maapf --help``
stays fast. :func:`maapf_mj.viz.stream.open_recording` turns the parsed options into a stream."""

from __future__ import annotations

import argparse
import os

from maapf_mj.commands.argtypes import non_negative_float
from maapf_mj.errors import MaapfError

DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
"""Where ``--connect`` without an address and ``--spawn`` send the stream (the viewer's default)."""


class RecordingError(MaapfError):
    """A recording cannot be opened (unwritable or busy path, no viewer to spawn, bad address)
    or recovered (:mod:`maapf_mj.viz.rrdfile`)."""


GL_BACKENDS = ("egl", "osmesa", "glfw")
"""The values of ``MUJOCO_GL`` MuJoCo knows."""


def check_offscreen_gl(option: str) -> None:
    """Refuse ``option`` (which renders MuJoCo frames) up front, before any file is written, when
    no OpenGL can work: ``MUJOCO_GL`` unset on a machine without a display, or not a backend."""
    backend = os.environ.get("MUJOCO_GL")
    if backend is None:
        if os.environ.get("DISPLAY"):
            return
        raise RecordingError(f"{option} renders MuJoCo frames off-screen: set MUJOCO_GL=egl (GPU) "
                             "or MUJOCO_GL=osmesa (CPU) on a machine without a display")
    if backend.lower() not in GL_BACKENDS:
        raise RecordingError(f"{option}: MUJOCO_GL={backend} is not a MuJoCo OpenGL backend "
                             f"(use {', '.join(GL_BACKENDS)})")


def add_rerun_args(parser: argparse.ArgumentParser, *, default_rrd: str | None = None,
                   camera: bool = False) -> None:
    """Add ``--rrd``, ``--spawn`` and ``--connect`` (and ``--no-rrd`` when there is a default;
    ``--camera HZ`` when the command can render MuJoCo camera frames).

    ``default_rrd`` may hold ``{fields}`` that :func:`~maapf_mj.viz.stream.open_recording`
    fills in (e.g. ``runs/{scenario}-{method}-{seed}.rrd``).
    """
    group = parser.add_argument_group("recording (rerun)")
    default_help = f" (default: {default_rrd})" if default_rrd else ""
    group.add_argument("--rrd", metavar="PATH", default=default_rrd,
                       help=f"save the recording to this .rrd file{default_help}")
    if default_rrd:
        group.add_argument("--no-rrd", dest="rrd", action="store_const", const=None,
                           help="do not save a recording")
    group.add_argument("--spawn", action="store_true",
                       help="start a rerun viewer and stream the recording to it")
    group.add_argument("--connect", metavar="ADDR", nargs="?", const=DEFAULT_URL, default=None,
                       help=f"stream the recording to a running viewer (default ADDR: {DEFAULT_URL})")
    parser.set_defaults(default_rrd=default_rrd)  # a busy default path moves to a free name
    if camera:
        group.add_argument("--camera", metavar="HZ", type=non_negative_float, default=0.0,
                           help="also record the MuJoCo scene camera at this rate (default: off; "
                                "headless machines need MUJOCO_GL=egl or osmesa)")


def wants_recording(args: argparse.Namespace) -> bool:
    """Whether the parsed options ask for any recording at all."""
    return bool(getattr(args, "rrd", None) or getattr(args, "spawn", False)
                or getattr(args, "connect", None))

