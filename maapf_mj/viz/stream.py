"""Where a recording goes: the stream the ``--rrd`` / ``--spawn`` / ``--connect`` options
(:mod:`maapf_mj.viz.options`) ask for, and the :class:`Recording` that owns it.

The file is written as ``PATH.partial`` under an exclusive lock and renamed to ``PATH`` when
the recording is closed (:mod:`maapf_mj.viz.rrdfile`), so no two runs share a file and a run
killed outright leaves an obviously partial file that ``maapf recover`` repairs.

A :class:`Recording` is a context manager. While it is open, SIGTERM raises
:class:`KeyboardInterrupt` like SIGINT does, so the episode loop's ``finally`` (which calls the
observer's ``on_end``) and :meth:`Recording.close` still run and the ``.rrd`` file is complete
(``rerun rrd verify`` accepts it) even when the run is stopped midway. Inside
:func:`hold_interrupts` (the logger's ``on_tick``) the interrupt waits for the block to end, so
a recording never holds half a tick.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import sys
import threading
from pathlib import Path
from urllib.parse import urlsplit
from types import FrameType
from typing import Any

import rerun as rr
import rerun.blueprint as rrb

from maapf_mj.viz.options import DEFAULT_URL, RecordingError, wants_recording
from maapf_mj.viz.rrdfile import PartialFile

APPLICATION_ID = "maapf"
FLUSH_TIMEOUT = 30.0
"""s: the longest :meth:`Recording.close` waits for the sinks (a file flushes in well under it)."""


def open_recording(
    args: argparse.Namespace, *, name: str, blueprint: rrb.BlueprintLike | None = None,
    **fields: Any,
) -> Recording | None:
    """The recording the parsed options ask for, or ``None`` when they ask for none.

    ``fields`` fill the placeholders of the default ``--rrd`` path. An unwritable or busy path
    raises :class:`RecordingError` here, before anything runs; on the default path a busy name
    moves on to the next free one (``NAME-2.rrd``…).
    """
    if not wants_recording(args):
        return None
    file = None
    if args.rrd:
        file = PartialFile.acquire(Path(args.rrd.format(**fields)),
                                   next_free=args.rrd == getattr(args, "default_rrd", None))
    try:
        stream = rr.RecordingStream(APPLICATION_ID)
        sinks: list[Any] = [rr.FileSink(str(file.partial))] if file is not None else []
        if args.spawn:
            check_display()
            try:
                rr.spawn(connect=False, recording=stream)  # the stream GrpcSink below feeds
            except Exception as exc:  # rerun raises plain RuntimeError/FileNotFoundError here
                raise RecordingError(f"cannot spawn a rerun viewer: {exc}") from None
        url = args.connect or (DEFAULT_URL if args.spawn else None)
        if url is not None:
            check_reachable(url)
            try:
                sinks.append(rr.GrpcSink(url))
            except Exception as exc:  # a malformed address
                raise RecordingError(f"cannot connect to {url}: {exc}") from None
    except BaseException:
        if file is not None:
            file.abandon()
        raise
    stream.set_sinks(*sinks)
    stream.send_recording_name(name)
    if blueprint is not None:
        stream.send_blueprint(blueprint)
    return Recording(stream, file)


def check_display() -> None:
    """Fail fast (:class:`RecordingError`) when ``--spawn`` cannot show a viewer: no viewer
    listens on the default port already (rerun would reuse it) and there is no display."""
    if sys.platform != "linux" or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    try:
        check_reachable(DEFAULT_URL, timeout=0.5)
    except RecordingError:
        raise RecordingError("cannot spawn a rerun viewer: no display (DISPLAY and WAYLAND_DISPLAY "
                             "are unset); save the recording with --rrd and open it where there "
                             "is one, or --connect to a viewer") from None


def check_reachable(url: str, timeout: float = 2.0) -> None:
    """Fail fast (:class:`RecordingError`) when nothing listens at the viewer address ``url``."""
    parts = urlsplit(url.removeprefix("rerun+"))
    if not parts.hostname:
        raise RecordingError(f"cannot connect to {url}: not a rerun address "
                             f"(expected e.g. {DEFAULT_URL})")
    try:
        with socket.create_connection((parts.hostname, parts.port or 9876), timeout=timeout):
            pass
    except OSError as exc:
        raise RecordingError(f"cannot connect to {url}: no rerun viewer there "
                             f"({exc.strerror or exc}); start one with `rerun` or use --spawn") from None


class Recording:
    """An open ``rr.RecordingStream`` and the file it writes (``file``, or ``None``)."""

    def __init__(self, stream: rr.RecordingStream, file: PartialFile | None) -> None:
        self.stream = stream
        self.file = file
        self.path = file.path if file is not None else None
        """Where the complete recording is once closed (``None``: not saved)."""
        self._previous: Any = None
        self._previous_int: Any = None
        self._closed = False

    def __enter__(self) -> Recording:
        if threading.current_thread() is threading.main_thread():
            self._previous_int = signal.signal(signal.SIGINT, _raise_interrupt)
            self._previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Flush and finish every sink (the file gets its footer and its final name);
        idempotent."""
        if self._closed:
            return
        self._closed = True
        main = threading.current_thread() is threading.main_thread()
        if main:  # a second Ctrl-C or TERM must not cut the file short
            old_int = signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            try:
                self.stream.flush(timeout_sec=FLUSH_TIMEOUT)
            except RuntimeError as exc:  # a viewer that went away: the file sink is unaffected
                print(f"maapf: warning: recording stream: {exc}", file=sys.stderr)
            self.stream.disconnect()
            if self.file is not None:
                self.file.finish()
        finally:
            if main:
                signal.signal(signal.SIGINT, self._previous_int or old_int)
                signal.signal(signal.SIGTERM, self._previous or signal.SIG_DFL)


_held = {"depth": 0, "pending": None}
"""Interrupts held back by :func:`hold_interrupts`: nesting depth and the signal that came."""


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    if _held["depth"]:
        _held["pending"] = signum
        return
    raise KeyboardInterrupt(signal.Signals(signum).name)


class _Hold:
    """The block of :func:`hold_interrupts` (a class, not a generator: it runs every tick)."""

    def __enter__(self) -> None:
        _held["depth"] += 1

    def __exit__(self, *exc: object) -> None:
        _held["depth"] -= 1
        if not _held["depth"] and _held["pending"] is not None:
            signum, _held["pending"] = _held["pending"], None
            raise KeyboardInterrupt(signal.Signals(signum).name)


_HOLD = _Hold()


def hold_interrupts() -> _Hold:
    """Run a block whole: SIGINT/SIGTERM arriving inside it (while a :class:`Recording` is
    open) raise :class:`KeyboardInterrupt` when the block ends, not in its middle."""
    return _HOLD
