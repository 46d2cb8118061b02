"""Flying a study: chunks of the batch engine in this process, a process pool or a Dask cluster.

The results do not depend on the backend, the number of workers nor on the chunking: every
drop is fixed by its own seed (:mod:`agas_guidance.montecarlo.drops`). Chunks are handed to
the caller as they finish (in any order); :func:`run_montecarlo` merges them in memory or
streams them into a :class:`~agas_guidance.montecarlo.store.StudyStore`.
"""
from __future__ import annotations

import multiprocessing
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import closing, nullcontext
from dataclasses import dataclass

import numpy as np

from .. import montecarlo_pool
from ..batch_engine import run_drops
from .config import MonteCarloConfig
from .drops import FAULT_KINDS, VALUE_COLUMNS, sample_drops

#: Drops flown together in one call of the batch engine, at most (bigger chunks amortise the
#: per-step overhead; memory: see bench/bench_montecarlo.py).
MAX_CHUNK = 600


@dataclass
class MonteCarloResult:
    """Per-drop outcomes of a Monte Carlo run, arrays over drops in index order."""

    config: MonteCarloConfig
    seeds: np.ndarray                      #: (n,) scenario seeds
    values: dict                           #: column -> (n,) factor values
    forecast_error_mps: np.ndarray         #: (n,) RMS forecast - actual up to the release
    impact_enu_m: np.ndarray               #: (n, 3)
    miss_m: np.ndarray                     #: (n,)
    control_inputs: np.ndarray             #: (n,)
    flight_time_s: np.ndarray              #: (n,)
    wall_s: float = 0.0
    workers: int = 1
    fault_kind: np.ndarray | None = None   #: (n,) codes of drops.FAULT_KINDS (0: none)

    @property
    def n(self) -> int:
        return self.miss_m.shape[0]


def run_chunk(config: MonteCarloConfig, indices: Sequence[int],
              progress: Callable[[int], None] | None = None) -> dict:
    """Fly drops ``indices`` of the config in one call of the batch engine: a mapping of
    per-drop arrays (``indices``, ``seeds``, ``values``, ``forecast_error_mps``,
    ``impact_enu_m``, ``miss_m``, ``control_inputs``, ``flight_time_s``). The task every
    backend runs."""
    drops = sample_drops(config, indices)
    r = run_drops([d.scenario for d in drops], progress=progress)
    return {'indices': np.asarray(indices, dtype=np.int64),
            'seeds': np.array([d.scenario.seed for d in drops], dtype=np.uint64),
            'values': {c: np.array([d.values[c] for d in drops]) for c in VALUE_COLUMNS},
            'forecast_error_mps': np.array([d.forecast_error_mps for d in drops]),
            'impact_enu_m': r.impact_enu_m, 'miss_m': r.miss_m,
            'control_inputs': r.control_inputs, 'flight_time_s': r.flight_time_s,
            'fault_kind': np.array([FAULT_KINDS.index(d.fault) for d in drops], dtype=np.int64)}


_progress_queue = None


def _init_worker(queue) -> None:
    global _progress_queue
    _progress_queue = queue
    # Ctrl-C reaches the whole process group: the main process stops the pool itself (and
    # keeps what was written), the pool processes must not die with a traceback each.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _worker_chunk(config: MonteCarloConfig, indices: Sequence[int], chunk: int) -> dict:
    queue = _progress_queue
    report = None if queue is None else (lambda landed: queue.put((chunk, landed)))
    return run_chunk(config, indices, report)


#: Share of the drops the main process flies itself when every process gets one chunk, in
#: units of a pool process's share: 1 when the pool's fork server is ready (its processes
#: start at once), else :data:`MAIN_SHARE` (they start about a second late, while the
#: server imports the engine: half the time of the paper study's 600 drops in one process;
#: 600 drops on two processes: 400 here, 200 in the pool).
MAIN_SHARE = 2.0
#: Longest wait for the pool's processes to start after this process flew its chunk, s (the
#: fork server imports the engine in ~1 s).
POOL_START_TIMEOUT_S = 120.0


def chunks_of(runs: int, workers: int, chunk_size: int | None = None,
              main_share: float | None = MAIN_SHARE) -> list[range]:
    """Index ranges flown together, ``chunk_size`` drops each. Default: with one worker,
    chunks of at most :data:`MAX_CHUNK`; with more, one chunk per process if that keeps
    them within :data:`MAX_CHUNK` (the first, flown by the main process, ``main_share``
    times the others), else, or with ``main_share`` None, equal chunks of
    at most :data:`MAX_CHUNK`, a multiple of ``workers`` of them."""
    if chunk_size is None:
        count = -(-runs // MAX_CHUNK)
        if workers > 1 and count <= workers and main_share is not None:
            first = min(runs, MAX_CHUNK, round(runs * main_share / (workers - 1 + main_share)))
            rest = np.array_split(np.arange(first, runs), workers - 1)
            return [range(0, first)] + [range(int(r[0]), int(r[-1]) + 1) for r in rest
                                        if r.size]
        count = -(-count // workers) * workers if workers > 1 else count
        chunk_size = -(-runs // count)
    if chunk_size < 1:
        raise ValueError(f'chunk_size = {chunk_size}; allowed: >= 1')
    return [range(a, min(a + chunk_size, runs)) for a in range(0, runs, chunk_size)]


def _parts_of(indices: np.ndarray, workers: int, chunk_size: int | None,
              main_share: float | None) -> list[np.ndarray]:
    """:func:`chunks_of` over the drops still to fly (``indices``, sorted), each chunk split
    where the indices jump, so that every chunk is a contiguous range of drops."""
    parts = []
    for r in chunks_of(indices.size, workers, chunk_size, main_share):
        block = indices[r.start:r.stop]
        parts += np.split(block, np.flatnonzero(np.diff(block) != 1) + 1)
    return parts


class _Progress:
    """Drops landed per chunk -> the caller's progress callback (the total, when it grows)."""

    def __init__(self, callback: Callable[[int], None] | None, already: int):
        self.callback, self.already, self.landed, self.last = callback, already, {}, -1

    def __call__(self, chunk: int, count: int) -> None:
        self.landed[chunk] = max(self.landed.get(chunk, 0), count)
        total = self.already + sum(self.landed.values())
        if self.callback is not None and total > self.last:
            self.last = total
            self.callback(total)


def run_montecarlo(config: MonteCarloConfig, workers: int = 1, chunk_size: int | None = None,
                   progress: Callable[[int], None] | None = None, scheduler: str | None = None,
                   store=None) -> MonteCarloResult:
    """Fly the config's drops in chunks of the batch engine (module docstring).

    Parameters
    ----------
    workers : int
        Without ``scheduler``: processes flying chunks at once, this one and ``workers - 1``
        processes of a local pool (:mod:`agas_guidance.montecarlo_pool`). This process
        flies the first chunk, then any chunk no pool process has started yet. Ignored with
        a scheduler.
    chunk_size : int, optional
        Drops per chunk (default: :func:`chunks_of`). The results do not depend on it, nor
        on ``workers`` or ``scheduler``.
    progress : callable, optional
        Called with the number of drops landed so far (those already in ``store``
        included), whenever it grows.
    scheduler : str or DaskBackend, optional
        A Dask backend (:func:`agas_guidance.montecarlo.dask_backend.parse_scheduler`):
        ``'local'`` or ``'local:N'`` (a ``LocalCluster`` of N worker processes) or the
        address of a running scheduler, ``'tcp://HOST:PORT'``; or an open
        :class:`~agas_guidance.montecarlo.dask_backend.DaskBackend` to fly on.
    store : StudyStore, optional
        Stream every chunk into this store as it finishes, fly only the drops not in it yet,
        and return the result read back from its file.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 256:
        raise ValueError(f'workers = {workers!r}; allowed: an integer in [1, 256]')
    t0 = time.perf_counter()
    todo = np.arange(config.runs, dtype=np.int64)
    if store is not None:
        todo = np.setdiff1d(todo, store.written_indices(), assume_unique=True)
    outputs: list[dict] = []
    report = _Progress(progress, config.runs - todo.size)
    if todo.size:
        if scheduler is None:
            backend = PoolBackend(workers)
        elif isinstance(scheduler, str):
            from .dask_backend import DaskBackend
            backend = DaskBackend(scheduler)
        else:                                   # an open backend (a sweep's, for every cell)
            backend = nullcontext(scheduler)
        with backend as backend:
            workers = backend.workers
            parts = _parts_of(todo, backend.workers, chunk_size, backend.main_share)
            with closing(backend.fly(config, parts, report)) as flights:
                for c, out in flights:
                    report(c, len(parts[c]))
                    if store is None:
                        outputs.append(out)
                    else:
                        store.write(out)
    if store is not None:
        result = store.finish()
        result.wall_s, result.workers = time.perf_counter() - t0, workers
        return result
    return _merge(config, outputs, time.perf_counter() - t0, workers)


def _merge(config: MonteCarloConfig, outputs: list[dict], wall_s: float,
           workers: int) -> MonteCarloResult:
    merged = {k: np.concatenate([o[k] for o in outputs]) for k in outputs[0] if k != 'values'}
    order = np.argsort(merged['indices'], kind='stable')
    values = {c: np.concatenate([o['values'][c] for o in outputs])[order] for c in VALUE_COLUMNS}
    return MonteCarloResult(config, merged['seeds'][order], values,
                            merged['forecast_error_mps'][order], merged['impact_enu_m'][order],
                            merged['miss_m'][order], merged['control_inputs'][order],
                            merged['flight_time_s'][order], wall_s, workers,
                            merged['fault_kind'][order])


class PoolBackend:
    """This process and ``workers - 1`` processes of a local pool, forked by a server process
    with the engine loaded (:mod:`agas_guidance.montecarlo_pool`)."""

    def __init__(self, workers: int):
        self.workers = workers
        self.main_share = 1.0 if montecarlo_pool.server_ready() else MAIN_SHARE

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def fly(self, config: MonteCarloConfig, parts: list[np.ndarray],
            report: _Progress) -> Iterator[tuple[int, dict]]:
        """(chunk number, output) of every chunk, as they finish."""
        if self.workers == 1 or len(parts) == 1:
            for c, part in enumerate(parts):
                yield c, run_chunk(config, part, lambda n, c=c: report(c, n))
            return
        yield from _fly_shared(config, parts, self.workers, report)


def _fly_shared(config, parts, workers, report) -> Iterator[tuple[int, dict]]:
    """Chunk 0 here, the others in a pool of ``workers - 1`` processes; chunks the pool has
    not started when this process is free are cancelled there and flown here. The chunks are
    handed to the pool from a thread: starting a pool process waits for the fork server, which
    this process does not, it flies chunk 0 meanwhile."""
    ctx = montecarlo_pool.pool_context()
    queue = ctx.SimpleQueue()

    def drain() -> None:
        while not queue.empty():
            report(*queue.get())

    def fly_here(c: int) -> dict:
        def here(n: int) -> None:
            drain()
            report(c, n)
        return run_chunk(config, parts[c], here)

    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers - 1, mp_context=ctx,
                               initializer=_init_worker, initargs=(queue,))
    futures: dict = {}
    failed: list = []

    def hand_out() -> None:
        try:
            for c in range(1, len(parts)):
                futures[c] = pool.submit(_worker_chunk, config, parts[c], c)
            montecarlo_pool.mark_ready()
        except BaseException as exc:            # re-raised in this process's thread below
            failed.append(exc)

    submitter = threading.Thread(target=hand_out, name='agas-pool-submit', daemon=True)
    try:
        submitter.start()
        yield 0, fly_here(0)
        submitter.join(POOL_START_TIMEOUT_S)
        if submitter.is_alive():
            raise RuntimeError(f'the local pool did not start within {POOL_START_TIMEOUT_S:g} '
                               's (its fork server: agas_guidance.montecarlo_pool)')
        if failed:
            raise failed[0]
        for c, f in futures.items():
            if f.cancel():                                  # not started: fly it here
                yield c, fly_here(c)
        pending = {f: c for c, f in futures.items() if not f.cancelled()}
        while pending:
            finished, _ = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            drain()
            for f in finished:
                yield pending.pop(f), f.result()
    except BaseException:
        # Interrupted (SIGINT) or failed: stop the pool processes now rather than wait for
        # the chunks they are flying; whatever was handed out before is kept by the caller.
        submitter.join(POOL_START_TIMEOUT_S)
        for proc in set(multiprocessing.active_children()) - before:
            proc.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
