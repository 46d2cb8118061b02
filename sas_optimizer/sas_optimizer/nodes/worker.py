"""Worker processes of ``sas_design_node``: imported by the spawned processes, so no rclpy."""
from __future__ import annotations

import signal
import time

from .. import service

#: Key of a :func:`run_with_deadline` result that was cancelled at its time limit (never cached).
TIMED_OUT = 'time_limit_exceeded'


class _TimeLimit(BaseException):
    """Raised in the worker by SIGALRM at the request's deadline. A BaseException, so that no
    ``except Exception`` in the engine or scipy can swallow the cancellation."""


def _alarm(signum, frame):
    raise _TimeLimit


def init_worker(aircraft: str) -> None:
    """Process initializer: leave SIGINT to the node (which shuts the pool down cleanly) and
    load the aircraft once, so that the first request is not slower than the others."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGALRM, _alarm)
    service.warm_up(aircraft)


def run_with_deadline(request: service.DesignRequest, deadline: float | None,
                      limit_s: float) -> dict:
    """:func:`service.run_request`, cancelled at ``deadline`` (``time.monotonic()``, the same
    clock in every process of the machine; None: no limit).

    The worker runs one request at a time in its main thread, so a real-time interval timer
    interrupts exactly this request (at the next Python bytecode, i.e. between two scipy
    calls); the worker then takes the next one. A request whose deadline passed while it
    waited in the queue is answered at once. A cancelled request is ``success = False``, the
    message says so, and ``TIMED_OUT`` is set."""
    t0 = time.perf_counter()
    if deadline is None:
        return service.run_request(request)
    remaining = deadline - time.monotonic()
    try:
        if remaining <= 0:
            raise _TimeLimit
        signal.setitimer(signal.ITIMER_REAL, remaining)
        try:
            return service.run_request(request)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    except _TimeLimit:
        out = service.failed_result(request, time_limit_message(request, limit_s), t0)
        out[TIMED_OUT] = True
        return out


def time_limit_message(request: service.DesignRequest, limit_s: float) -> str:
    """The answer to a request cancelled at its time limit."""
    return (f'time limit: the {request.mode} of FC {request.fc} did not finish within '
            f'time_limit_s = {limit_s:g} s of its arrival (queue wait included); cancelled')
