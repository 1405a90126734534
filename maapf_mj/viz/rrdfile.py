"""Recording files written safely: under ``NAME.rrd.partial``, held with an exclusive lock while
the run writes, renamed to ``NAME.rrd`` when the recording is complete.

* Two runs never share a file. The partial file is created exclusively and ``flock``-ed; a
  second run asking for the same explicit ``--rrd PATH`` gets a one-line error before it runs;
  one on the default path takes the next free name (``NAME-2.rrd``, ``NAME-3.rrd``…).
* A run killed outright (SIGKILL, a crash, power loss) leaves ``NAME.rrd.partial``: the data
  is there but the file has no footer, so ``rerun rrd verify`` rejects it.
  :func:`recover` (``maapf recover NAME.rrd.partial``) rewrites it with ``rerun rrd merge``
  into ``NAME.rrd`` and checks that with ``rerun rrd verify``.

Imports neither rerun nor mujoco: ``maapf recover`` runs the ``rerun`` command line tool.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
from pathlib import Path

from maapf_mj.viz.options import RecordingError

PARTIAL_SUFFIX = ".partial"
MAX_ALTERNATIVES = 1000
"""Names ``NAME-2.rrd`` … tried for a default path before giving up."""


def partial_path(path: Path) -> Path:
    """Where the recording of ``path`` is written until it is complete."""
    return path.with_name(path.name + PARTIAL_SUFFIX)


class PartialFile:
    """The locked ``PATH.partial`` of a recording on its way to ``PATH`` (:meth:`finish`)."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        """The final file."""
        self.partial = partial_path(path)
        self._fd: int | None = fd

    @classmethod
    def acquire(cls, path: Path, *, next_free: bool = False) -> PartialFile:
        """Create and lock ``path``'s partial file, or raise :class:`RecordingError` saying why
        not. With ``next_free`` (the default path), a busy name moves on to ``NAME-2.rrd``…"""
        check_writable(path)
        candidates = [path] + ([path.with_name(f"{path.stem}-{k}{path.suffix}")
                                for k in range(2, MAX_ALTERNATIVES + 1)] if next_free else [])
        for candidate in candidates:
            try:
                fd, why = _try_lock(partial_path(candidate))
            except OSError as exc:
                raise RecordingError(f"cannot write recording {candidate}: "
                                     f"{exc.strerror or exc}") from None
            if fd is not None:
                return cls(candidate, fd)
            if not next_free:
                raise RecordingError(f"cannot write recording {path}: {why}")
        raise RecordingError(f"cannot write recording {path}: {path.stem}-2 … "
                             f"{path.stem}-{MAX_ALTERNATIVES} are all taken")

    def finish(self) -> None:
        """The recording is complete: rename it into place and release the lock; idempotent."""
        if self._fd is None:
            return
        try:
            os.replace(self.partial, self.path)
        finally:
            os.close(self._fd)
            self._fd = None

    def abandon(self) -> None:
        """Nothing was recorded (the run failed to start): remove the partial file."""
        if self._fd is None:
            return
        try:
            self.partial.unlink(missing_ok=True)
        finally:
            os.close(self._fd)
            self._fd = None


def _try_lock(partial: Path) -> tuple[int | None, str]:
    """``(fd, "")`` holding a new, locked ``partial``, or ``(None, why)``."""
    try:
        fd = os.open(partial, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        return None, _why_taken(partial)
    fcntl.flock(fd, fcntl.LOCK_EX)  # a new file: nobody else holds it
    return fd, ""


def _why_taken(partial: Path) -> str:
    try:
        fd = os.open(partial, os.O_RDONLY)
    except FileNotFoundError:  # finished between our two calls: a run was writing it
        return "another run is writing it"
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return f"another run is writing it ({partial} is locked)"
    finally:
        os.close(fd)
    return (f"{partial} is left from a run that was killed; recover it with "
            f"`maapf recover {partial}` or delete it")


def check_writable(path: Path) -> None:
    """Create ``path``'s folder, or raise :class:`RecordingError` (a directory in the way…)."""
    if path.is_dir():
        raise RecordingError(f"cannot write recording {path}: it is a directory")
    existing = next(a for a in (path.parent, *path.parent.parents) if a.exists())
    if not existing.is_dir():
        raise RecordingError(f"cannot write recording {path}: {existing} is not a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RecordingError(f"cannot write recording {path}: {exc.strerror or exc}") from None
    if not os.access(path.parent, os.W_OK):
        raise RecordingError(f"cannot write recording {path}: {path.parent} is not writable")


def verify(path: Path) -> tuple[bool, str]:
    """Whether ``rerun rrd verify`` accepts the file, and what it said."""
    out = _rerun("rrd", "verify", str(path))
    return out.returncode == 0, (out.stdout + out.stderr).strip()


def recover(partial: Path, out: Path | None = None) -> Path:
    """Rewrite the recording a killed run left in ``partial`` into ``out`` (default: the name
    without ``.partial``) with ``rerun rrd merge``, check it with ``rerun rrd verify``, then
    remove ``partial``. :class:`RecordingError` (and ``partial`` kept) if any step fails."""
    partial = Path(partial)
    if not partial.is_file():
        raise RecordingError(f"cannot recover {partial}: "
                             f"{'not a file' if partial.exists() else 'no such file'}")
    if out is None:
        if not partial.name.endswith(PARTIAL_SUFFIX):
            raise RecordingError(f"cannot recover {partial}: not a {PARTIAL_SUFFIX} file "
                                 f"(give the output with -o OUT)")
        out = partial.with_name(partial.name.removesuffix(PARTIAL_SUFFIX))
    if out.exists():
        raise RecordingError(f"cannot recover {partial}: {out} exists (choose another with -o OUT)")
    lock = os.open(partial, os.O_RDONLY)
    try:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RecordingError(f"cannot recover {partial}: a run is still writing it") from None
        merged = _rerun("rrd", "merge", str(partial), "-o", str(out))
        ok, message = verify(out) if merged.returncode == 0 else (False, "")
        if not ok:
            out.unlink(missing_ok=True)
            detail = (merged.stderr.strip() or message).splitlines()
            raise RecordingError(f"cannot recover {partial}: "
                                 f"{detail[-1] if detail else 'rerun rrd merge failed'}")
        partial.unlink()
    finally:
        os.close(lock)
    return out


def _rerun(*args: str) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(["rerun", *args], capture_output=True, text=True)
    except FileNotFoundError:
        raise RecordingError("the `rerun` command is not on PATH (it comes with rerun-sdk)") from None
