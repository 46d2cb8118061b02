"""The start method of the Monte Carlo's local process pool: a fork server with the engine
loaded.

A pool process started with 'spawn' is a fresh interpreter that imports numpy, scipy and the
engine and loads the compiled kernels: about a second, half the time of the paper study's 600
drops in one process. 'fork' would start it at once but copies a process whose other threads
(a progress bar's monitor, a test runner's, a Dask client's) may hold a lock the child then
waits for forever. The fork server is the safe way to both: a single-threaded server process
imports the engine once (:data:`PRELOAD`) and forks every pool process from itself, ready.
It runs until the process that started it exits, so only a process's first pool waits for it;
:func:`start_pool_server` starts it early (``agas montecarlo`` does, before its own imports),
so that it is ready when the first chunk is handed out. Kept free of heavy imports for that.
"""
from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver
import time

#: Modules the server imports once for all the pool processes it forks.
PRELOAD = ['agas_guidance.montecarlo.runner']
#: Seconds after its start from which the server counts as ready (its imports take ~1 s).
STARTUP_S = 1.0

_started_at: float | None = None
_ready = False


def pool_context() -> multiprocessing.context.BaseContext:
    """The 'forkserver' context with :data:`PRELOAD` (the server starts with the first pool,
    or with :func:`start_pool_server`)."""
    context = multiprocessing.get_context('forkserver')
    context.set_forkserver_preload(PRELOAD)
    return context


def start_pool_server() -> None:
    """Start the fork server now, in the background (it imports :data:`PRELOAD` while this
    process goes on)."""
    global _started_at
    pool_context()
    multiprocessing.forkserver.ensure_running()
    if _started_at is None:
        _started_at = time.monotonic()


def mark_ready() -> None:
    """Record that a pool process has started: the server is up and loaded."""
    global _ready
    _ready = True


def server_ready() -> bool:
    """Whether a new pool process will start at once: a pool process has started before, or
    the server was started :data:`STARTUP_S` ago."""
    return _ready or (_started_at is not None and time.monotonic() - _started_at > STARTUP_S)
