"""How a sweep's episodes run: one after the other (``serial``), in a pool of spawned processes
(``process``) or on Ray (``ray``). Each executor yields the record ``run(spec)`` returns, in the
order episodes finish, and ``on_error(spec, exc)`` for an episode whose worker failed outside
``run`` (e.g. died)."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Literal

from maapf_mj.errors import MaapfError

Executor = Literal["process", "ray", "serial"]
EXECUTORS: tuple[str, ...] = ("process", "ray", "serial")
Run = Callable[[Any], dict]
OnError = Callable[[Any, BaseException], dict]


def _serial(specs: Sequence[Any], workers: int, address: str | None, run: Run,
            on_error: OnError) -> Iterator[dict]:
    for spec in specs:
        yield run(spec)


SINGLE_THREAD_ENV = {name: "1" for name in (
    "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}
"""Worker environment: one episode per core, so no library spawns threads of its own (an
OpenBLAS pool per worker would oversubscribe the cores). Variables the user set are kept."""


def _worker_env() -> dict[str, str]:
    return {k: v for k, v in SINGLE_THREAD_ENV.items() if k not in os.environ}


WATCHDOG_PERIOD = 0.25
"""s between a pool worker's checks that the sweep that started it is still alive."""


def _watch_parent(parent: int) -> None:
    """Pool worker initializer: exit at once when the sweep process dies (SIGKILL included,
    which gives the pool no chance to stop its workers), instead of finishing an orphaned
    episode under PID 1; the resource tracker exits with the last worker."""
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCHDOG_PERIOD)
        os._exit(1)

    threading.Thread(target=watch, name="maapf-parent-watchdog", daemon=True).start()


def _process_pool(specs: Sequence[Any], workers: int, address: str | None, run: Run,
                  on_error: OnError) -> Iterator[dict]:
    import multiprocessing as mp

    env = _worker_env()
    os.environ.update(env)  # spawned workers inherit it; this process has its libraries loaded
    try:
        # spawn: workers start clean (no inherited MuJoCo/numba/thread state), as Ray's do.
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                 initializer=_watch_parent, initargs=(os.getpid(),)) as pool:
            pending = {pool.submit(run, s): s for s in specs}
            try:
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        spec = pending.pop(fut)
                        exc = fut.exception()
                        yield on_error(spec, exc) if exc is not None else fut.result()
            finally:
                for fut in pending:
                    fut.cancel()
    finally:
        for k in env:
            os.environ.pop(k, None)


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MaapfError("--executor ray needs Ray: pip install 'maapf_mj[cluster]'") from None
    return ray


def _ray(specs: Sequence[Any], workers: int, address: str | None, run: Run,
         on_error: OnError) -> Iterator[dict]:
    ray = _import_ray()
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else workers,
                 include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": dict(SINGLE_THREAD_ENV)})
    remote = ray.remote(num_cpus=1)(run)
    pending = {remote.remote(s): s for s in specs}
    try:
        while pending:
            finished, _ = ray.wait(list(pending), num_returns=1)
            for ref in finished:
                spec = pending.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - a dead worker is an error record
                    yield on_error(spec, exc)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


EXECUTOR_FUNCTIONS: dict[str, Callable[..., Iterator[dict]]] = {
    "serial": _serial, "process": _process_pool, "ray": _ray,
}
"""Executor name → ``f(specs, workers, address, run, on_error)`` yielding one record per spec,
in the order they finish."""


def check_executor(executor: str) -> None:
    """:class:`MaapfError` for an unknown executor or one whose library is missing (before a
    sweep writes anything)."""
    if executor not in EXECUTOR_FUNCTIONS:
        raise MaapfError(f"unknown executor {executor!r} (choose from {', '.join(EXECUTORS)})")
    if executor == "ray":
        _import_ray()
