"""Flying a study: chunks of the batch engine in this process and a process pool.

The results do not depend on the number of workers nor on the chunking: every drop is fixed by
its own seed (:mod:`agas_guidance.montecarlo.drops`).
"""
from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

import numpy as np

from ..batch_engine import run_drops
from .config import MonteCarloConfig
from .drops import VALUE_COLUMNS, sample_drops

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

    @property
    def n(self) -> int:
        return self.miss_m.shape[0]


def _run_chunk(config: MonteCarloConfig, indices: Sequence[int],
               progress: Callable[[int], None] | None = None) -> dict:
    drops = sample_drops(config, indices)
    r = run_drops([d.scenario for d in drops], progress=progress)
    return {'indices': np.asarray(indices), 'seeds': np.array([d.scenario.seed for d in drops],
                                                              dtype=np.uint64),
            'values': {c: np.array([d.values[c] for d in drops]) for c in VALUE_COLUMNS},
            'forecast_error_mps': np.array([d.forecast_error_mps for d in drops]),
            'impact_enu_m': r.impact_enu_m, 'miss_m': r.miss_m,
            'control_inputs': r.control_inputs, 'flight_time_s': r.flight_time_s}


_progress_queue = None


def _init_worker(queue) -> None:
    global _progress_queue
    _progress_queue = queue


def _worker_chunk(config: MonteCarloConfig, indices: Sequence[int], chunk: int) -> dict:
    queue = _progress_queue
    report = None if queue is None else (lambda landed: queue.put((chunk, landed)))
    return _run_chunk(config, indices, report)


#: Share of the drops the main process flies itself when every process gets one chunk, in
#: units of a pool process's share: the pool processes start about a second late (a fresh
#: interpreter importing numpy, scipy and the engine), a quarter of the time of the paper
#: study's 600 drops in one process (600 drops on two: 400 here, 200 in the pool).
MAIN_SHARE = 2.0


def chunks_of(runs: int, workers: int, chunk_size: int | None = None) -> list[range]:
    """Index ranges flown together, ``chunk_size`` drops each. Default: with one worker,
    chunks of at most :data:`MAX_CHUNK`; with more, one chunk per process if that keeps
    them within :data:`MAX_CHUNK` (the first, flown by the main process, :data:`MAIN_SHARE`
    times the others), else equal chunks of at most :data:`MAX_CHUNK`."""
    if chunk_size is None:
        count = -(-runs // MAX_CHUNK)
        if workers > 1 and count <= workers:
            first = min(runs, MAX_CHUNK, round(runs * MAIN_SHARE / (workers - 1 + MAIN_SHARE)))
            rest = np.array_split(np.arange(first, runs), workers - 1)
            return [range(0, first)] + [range(int(r[0]), int(r[-1]) + 1) for r in rest
                                        if r.size]
        count = -(-count // workers) * workers if workers > 1 else count
        chunk_size = -(-runs // count)
    if chunk_size < 1:
        raise ValueError(f'chunk_size = {chunk_size}; allowed: >= 1')
    return [range(a, min(a + chunk_size, runs)) for a in range(0, runs, chunk_size)]


def run_montecarlo(config: MonteCarloConfig, workers: int = 1, chunk_size: int | None = None,
                   progress: Callable[[int], None] | None = None) -> MonteCarloResult:
    """Fly the config's drops in chunks of the batch engine (module docstring).

    Parameters
    ----------
    workers : int
        Processes flying chunks at once: this one and ``workers - 1`` processes of a pool
        started with the 'spawn' method. This process flies the first chunk, then any chunk
        no pool process has started yet. The results do not depend on ``workers`` nor on
        ``chunk_size`` (:func:`chunks_of`).
    progress : callable, optional
        Called with the number of drops landed so far, whenever it grows.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 256:
        raise ValueError(f'workers = {workers!r}; allowed: an integer in [1, 256]')
    t0 = time.perf_counter()
    parts = chunks_of(config.runs, workers, chunk_size)
    if workers == 1 or len(parts) == 1:
        outputs, done = [], 0
        for part in parts:
            report = None if progress is None else (lambda landed, d=done: progress(d + landed))
            outputs.append(_run_chunk(config, part, report))
            done += len(part)
    else:
        outputs = _run_shared(config, parts, workers, progress)
    merged = {k: np.concatenate([o[k] for o in outputs]) for k in outputs[0] if k != 'values'}
    order = np.argsort(merged['indices'], kind='stable')
    values = {c: np.concatenate([o['values'][c] for o in outputs])[order] for c in VALUE_COLUMNS}
    return MonteCarloResult(config, merged['seeds'][order], values,
                            merged['forecast_error_mps'][order], merged['impact_enu_m'][order],
                            merged['miss_m'][order], merged['control_inputs'][order],
                            merged['flight_time_s'][order], time.perf_counter() - t0, workers)


def _run_shared(config, parts, workers, progress) -> list[dict]:
    """Chunk 0 here, the others in a pool of ``workers - 1`` processes; chunks the pool has
    not started when this process is free are cancelled there and flown here."""
    ctx = multiprocessing.get_context('spawn')
    queue = ctx.SimpleQueue() if progress is not None else None
    landed = [0] * len(parts)
    outputs: dict[int, dict] = {}

    def report(chunk: int, count: int | None = None) -> None:
        if progress is None:
            return
        if count is not None:
            landed[chunk] = count
        while not queue.empty():
            c, n = queue.get()
            landed[c] = max(landed[c], n)
        progress(sum(landed))

    def fly_here(c: int) -> None:
        outputs[c] = _run_chunk(config, parts[c], lambda n: report(c, n))
        report(c, len(parts[c]))

    pool = ProcessPoolExecutor(max_workers=workers - 1, mp_context=ctx,
                               initializer=_init_worker, initargs=(queue,))
    try:
        futures = {c: pool.submit(_worker_chunk, config, list(parts[c]), c)
                   for c in range(1, len(parts))}
        fly_here(0)
        for c, f in futures.items():
            if f.cancel():                                  # not started: fly it here
                fly_here(c)
        pending = {f: c for c, f in futures.items() if not f.cancelled()}
        while pending:
            finished, _ = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            for f in finished:
                c = pending.pop(f)
                outputs[c] = f.result()
                report(c, len(parts[c]))
            report(0)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return [outputs[c] for c in range(len(parts))]
