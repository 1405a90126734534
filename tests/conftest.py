"""Shared fixtures. External data comes from ``$MAAPF_DATA`` or ``../shared/data`` beside the repo."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SIM = REPO / "sim"


def _data_root() -> Path | None:
    raw = os.environ.get("MAAPF_DATA")
    root = Path(raw) if raw else REPO.parent / "shared" / "data"
    return root if root.is_dir() else None


@pytest.fixture(scope="session")
def data_root() -> Path:
    """The external data directory; tests using it skip when it is absent."""
    root = _data_root()
    if root is None:
        pytest.skip("external data not found (set MAAPF_DATA or put shared/data beside the repo)")
    return root


@pytest.fixture(scope="session", autouse=True)
def no_process_left_behind():
    """Every process the tests start (viewers, runs, bench workers and their children) is gone
    when the session ends. On Linux the test process is made a child subreaper, so a grandchild
    orphaned by its parent (the `rerun` wrapper's viewer binary was one) is still found here."""
    import sys

    import psutil

    if sys.platform == "linux":
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    yield
    me = psutil.Process()

    def left() -> list[psutil.Process]:
        out = []
        for p in me.children(recursive=True):
            try:
                if p.status() == psutil.STATUS_ZOMBIE:
                    os.waitpid(p.pid, os.WNOHANG)  # an orphan that ended: reap it
                elif "multiprocessing.resource_tracker" not in " ".join(p.cmdline()):
                    out.append(p)  # (this process's own tracker ends with it)
            except (psutil.NoSuchProcess, ChildProcessError):
                pass
        return out

    _, alive = psutil.wait_procs(left(), timeout=10)
    described = [(p.pid, " ".join(p.cmdline())[:120]) for p in alive if p.is_running()]
    for p in alive:
        p.kill()
    assert not described, f"processes left behind by the tests: {described}"
