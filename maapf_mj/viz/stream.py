"""Where a recording goes: the ``--rrd PATH`` / ``--spawn`` / ``--connect [ADDR]`` options every
command that runs something shares, and the :class:`Recording` that owns the stream.

A :class:`Recording` is a context manager. While it is open, SIGTERM raises
:class:`KeyboardInterrupt` like SIGINT does, so the runner's ``finally`` (which calls the
observer's ``on_end``) and :meth:`Recording.close` still run and the ``.rrd`` file is complete
(``rerun rrd verify`` accepts it) even when the run is stopped midway.
"""

from __future__ import annotations

import argparse
import signal
import threading
from pathlib import Path
from types import FrameType
from typing import Any

import rerun as rr
import rerun.blueprint as rrb

from maapf_mj.errors import MaapfError

APPLICATION_ID = "maapf"
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
"""Where ``--connect`` without an address and ``--spawn`` send the stream (the viewer's default)."""


class RecordingError(MaapfError):
    """A recording cannot be opened (unwritable path, no viewer to spawn, bad address)."""


def add_rerun_args(parser: argparse.ArgumentParser, *, default_rrd: str | None = None) -> None:
    """Add ``--rrd``, ``--spawn`` and ``--connect`` (and ``--no-rrd`` when there is a default).

    ``default_rrd`` may hold ``{fields}`` that :func:`open_recording` fills in (e.g.
    ``runs/{scenario}-{method}-{seed}.rrd``).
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


def wants_recording(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "rrd", None) or getattr(args, "spawn", False)
                or getattr(args, "connect", None))


def open_recording(
    args: argparse.Namespace, *, name: str, blueprint: rrb.BlueprintLike | None = None,
    **fields: Any,
) -> Recording | None:
    """The recording the parsed options ask for, or ``None`` when they ask for none.

    ``fields`` fill the placeholders of the default ``--rrd`` path. An unwritable path raises
    :class:`RecordingError` here, before anything runs.
    """
    if not wants_recording(args):
        return None
    path = Path(args.rrd.format(**fields)) if args.rrd else None
    if path is not None:
        check_writable(path)
    stream = rr.RecordingStream(APPLICATION_ID)
    sinks: list[Any] = []
    if path is not None:
        sinks.append(rr.FileSink(str(path)))
    if args.spawn:
        try:
            rr.spawn(connect=False)
        except Exception as exc:  # rerun raises plain RuntimeError/FileNotFoundError here
            raise RecordingError(f"cannot spawn a rerun viewer: {exc}") from None
    url = args.connect or (DEFAULT_URL if args.spawn else None)
    if url is not None:
        try:
            sinks.append(rr.GrpcSink(url))
        except Exception as exc:
            raise RecordingError(f"cannot connect to {url}: {exc}") from None
    stream.set_sinks(*sinks)
    stream.send_recording_name(name)
    if blueprint is not None:
        stream.send_blueprint(blueprint)
    return Recording(stream, path)


def check_writable(path: Path) -> None:
    """Create ``path``'s folder and the file itself, or raise :class:`RecordingError`."""
    if path.is_dir():
        raise RecordingError(f"cannot write recording {path}: it is a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("ab"):
            pass
    except OSError as exc:
        raise RecordingError(f"cannot write recording {path}: {exc.strerror or exc}") from None


class Recording:
    """An open ``rr.RecordingStream`` and the file it writes (``path``, or ``None``)."""

    def __init__(self, stream: rr.RecordingStream, path: Path | None) -> None:
        self.stream = stream
        self.path = path
        self._previous: Any = None
        self._closed = False

    def __enter__(self) -> Recording:
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Flush and finish every sink (the file gets its footer); idempotent."""
        if self._closed:
            return
        self._closed = True
        main = threading.current_thread() is threading.main_thread()
        if main:  # a second Ctrl-C or TERM must not cut the file short
            old_int = signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            self.stream.flush()
            self.stream.disconnect()
        finally:
            if main:
                signal.signal(signal.SIGINT, old_int)
                signal.signal(signal.SIGTERM, self._previous or signal.SIG_DFL)


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)
