"""The Dask distributed backend: chunks of drops as tasks on a Dask cluster.

``local`` / ``local:N`` start a ``distributed.LocalCluster`` of N single-threaded worker
processes (N: this machine's cores by default) for the run; ``tcp://HOST:PORT`` (any address a
``distributed.Client`` takes) connects to a running scheduler (``dask scheduler``, ``dask
worker``: docs/montecarlo.md). Each chunk is one task, :func:`~.runner.run_chunk` on the
worker, which needs the project installed (it imports ``agas_guidance``). A worker that dies
while flying a chunk costs a re-run of that chunk on another worker (the scheduler reschedules
the tasks of a lost worker; a chunk's result is its seeds' drops whoever flies it), and every
chunk is handed on exactly once. Progress: the workers publish the drops landed per chunk as
``agas-progress`` events.

dask and distributed are imported when a backend is opened, not with the package.
"""
from __future__ import annotations

import logging
import os
import time
from collections.abc import Iterator

import numpy as np

from .config import MonteCarloConfig, MonteCarloError
from .runner import run_chunk

PROGRESS_TOPIC = 'agas-progress'
#: Seconds between two looks at the finished chunks and the progress events.
POLL_S = 0.1


def parse_scheduler(spec: str) -> tuple[str, int | None]:
    """``('local', N)`` for ``local`` (N = the cores) or ``local:N``, ``('address', None)``
    for a scheduler address ``SCHEME://HOST:PORT``; anything else: :class:`MonteCarloError`."""
    allowed = 'must be local, local:N (N workers, 1-256) or tcp://HOST:PORT'
    if spec == 'local':
        return 'local', len(os.sched_getaffinity(0))
    if spec.startswith('local:'):
        n = spec[len('local:'):]
        if not n.isdigit() or not 1 <= int(n) <= 256:
            raise MonteCarloError(f'scheduler = {spec!r}: {allowed}')
        return 'local', int(n)
    scheme, sep, rest = spec.partition('://')
    if not sep or not scheme or not rest:
        raise MonteCarloError(f'scheduler = {spec!r}: {allowed}')
    return spec, None


#: Seconds between two progress events of a chunk, at least (each is a message to the
#: scheduler and on to the client; the last count is always sent with the result).
EVENT_PERIOD_S = 0.5


def _task(config: MonteCarloConfig, indices, chunk: int) -> dict:
    """A chunk on a Dask worker, its progress published as events."""
    from distributed import get_worker
    worker = get_worker()
    last = [time.monotonic()]

    def report(n: int) -> None:
        now = time.monotonic()
        if now - last[0] >= EVENT_PERIOD_S:
            last[0] = now
            worker.log_event(PROGRESS_TOPIC, (chunk, int(n)))
    return run_chunk(config, indices, report)


def _restore_environ(saved: dict[str, str]) -> None:
    """Make ``os.environ`` equal to ``saved`` again."""
    for key in [k for k in os.environ if k not in saved]:
        del os.environ[key]
    os.environ.update(saved)


class DaskBackend:
    """A ``distributed.Client`` on a new ``LocalCluster`` or an existing scheduler, for the
    duration of a ``with`` block."""

    main_share = None

    def __init__(self, scheduler: str):
        self.scheduler = scheduler
        self.target, self.n_local = parse_scheduler(scheduler)
        self.client = self.cluster = None
        self.workers = self.n_local or 1
        self._environ: dict[str, str] = {}

    def __enter__(self):
        from distributed import Client, LocalCluster
        import dask.config
        if self.target == 'local':
            # distributed's nanny writes its workers' environment into this process's
            # os.environ (OMP/MKL/OPENBLAS_NUM_THREADS=1, PYTHONHASHSEED, ...) and leaves it
            # there: every process started later from here would inherit it (a /sas worker
            # with one BLAS thread designs Kq 1e-4 off). Put ours back when the workers are up
            # and again at the end (a nanny restarting a worker writes it once more).
            self._environ = dict(os.environ)
            # The scheduler serves HTTP (health, metrics; the dashboard only with bokeh) in
            # any case: on a free port, so that two clusters on one machine do not collide.
            self.cluster = LocalCluster(n_workers=self.n_local, threads_per_worker=1,
                                        processes=True, dashboard_address=':0',
                                        silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            _restore_environ(self._environ)
            return self
        timeout = dask.config.get('distributed.comm.timeouts.connect')
        try:
            self.client = Client(self.target, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise MonteCarloError(f'scheduler = {self.scheduler!r}: no Dask scheduler '
                                  f'answers within {timeout} ({first})') from None
        self.workers = max(1, sum(self.client.nthreads().values()))
        return self

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
            _restore_environ(self._environ)

    def fly(self, config: MonteCarloConfig, parts: list[np.ndarray],
            report) -> Iterator[tuple[int, dict]]:
        """(chunk number, output) of every chunk, as they finish; each chunk once."""
        from distributed import wait
        events: list[tuple[int, int]] = []
        # The handler runs on the client's event-loop thread: it only queues the counts.
        self.client.subscribe_topic(PROGRESS_TOPIC, lambda event: events.append(event[1]))
        pending = {self.client.submit(_task, config, part, c, pure=False): c
                   for c, part in enumerate(parts)}
        try:
            while pending:
                try:
                    # distributed.wait waits on the default client's event loop: make it this
                    # backend's (another client of the process, e.g. the caller's own, runs
                    # another loop, and a chunk recomputed after a lost worker then fails with
                    # "bound to a different event loop" in result())
                    with self.client.as_current():
                        done, _ = wait(list(pending), timeout=POLL_S,
                                       return_when='FIRST_COMPLETED')
                except TimeoutError:
                    done = ()
                while events:
                    report(*events.pop(0))
                for future in done:
                    c = pending.pop(future)
                    out = future.result()
                    future.release()
                    yield c, out
        finally:
            self.client.unsubscribe_topic(PROGRESS_TOPIC)
            for future in pending:
                future.cancel()
