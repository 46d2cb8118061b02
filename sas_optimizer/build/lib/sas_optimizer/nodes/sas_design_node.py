"""sas_design_node: the offline Paper Pilot SAS design service.

Thin shell over :mod:`sas_optimizer.service` (request validation and the engine call, shared
with the ``agas sas`` CLI). Services (``agas_interfaces/srv/DesignSas``):

``/sas/design``
    Optimal SAS gains (Kq, Kn, Kδ) for one flight condition, with the pilot-optimal Kp, TL,
    rating and statistics; with ``evaluate: true`` the given gains are evaluated instead.
``/sas/evaluate``
    The same request type, always evaluating the given gains (pilot re-optimised).

A malformed request is answered at once with ``success: false`` and a message naming the
field and the allowed range; the node keeps serving.

**Non-blocking.** The service callbacks are coroutines (``async def``, supported by rclpy's
executors since ros2/rclpy#166) in a :class:`~rclpy.callback_groups.ReentrantCallbackGroup`
(the default mutually exclusive group would hold the group for the whole ``await``, see
ros2/rclpy#834). A request is validated in the executor thread, then submitted to a pool of
``workers`` processes (designs are CPU-bound Python: threads would share one core through
the GIL) and the callback awaits an rclpy :class:`~rclpy.task.Future` that the pool's
completion thread resolves and signals through a guard condition, which wakes the
single-threaded executor. While a design runs, the executor keeps taking and answering other
requests (cached ones and bad ones at once, new designs in parallel on the other worker).

**Cache.** Responses are kept by validated request (:class:`~sas_optimizer.service.DesignRequest`:
the same design asked again, or asked while it is still running, is computed once), least
recently used dropped beyond ``cache_size``; the response says ``cached``.

**Time.** ``use_sim_time`` defaults to false: the service is offline, needs no ``/clock``, and
``compute_time_s`` and the logs are wall time.
"""
from __future__ import annotations

import functools
import math
import multiprocessing
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from agas_interfaces.srv import DesignSas
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.task import Future

from agas_common.node_main import spin_node
from agas_common.params import ConfigError, Param, declare_parameters

from .. import service
from .worker import init_worker

PARAMS = (
    Param('aircraft', 'string', 'aircraft file whose flight-condition ids the requests use: '
          'a packaged name (jacc) or a path'),
    Param('workers', 'integer', 'worker processes running designs in parallel', 1, 16),
    Param('cache_size', 'integer', 'responses kept, least recently used dropped first '
          '(0: no cache)', 0, 100000),
)

#: Response field of each result key of :func:`sas_optimizer.service.run_request`.
RESPONSE_FIELDS = {
    'success': 'success', 'message': 'message', 'Kq': 'kq', 'Kn': 'kn', 'Kdelta': 'kdelta',
    'Kp': 'kp', 'TL': 'tl', 'TI': 'ti', 'rating': 'rating', 'rating_sas_off': 'rating_sas_off',
    'rate_3sigma': 'rate_3sigma_rad_s', 'rate_limit': 'rate_limit_rad_s',
    'constraint_active': 'constraint_active', 'bound_active': 'bound_active',
    'nz_variance': 'nz_variance_g2',
    'q_variance': 'q_variance', 'error_variance': 'error_variance_rad2',
    'error_ratio': 'error_ratio', 'compute_time_s': 'compute_time_s',
}


def request_fields(msg: DesignSas.Request) -> dict:
    """The request message as the flat mapping :func:`service.parse_request` takes."""
    out = {}
    for name in msg.get_fields_and_field_types():
        value = getattr(msg, name)
        out[name] = value.tolist() if hasattr(value, 'tolist') else value
    return out


def fill_response(response: DesignSas.Response, result: dict,
                  cached: bool) -> DesignSas.Response:
    """Copy a :func:`service.run_request` result into ``response`` (JSON null -> NaN)."""
    for key, name in RESPONSE_FIELDS.items():
        value = result.get(key)
        if isinstance(getattr(response, name), bool):
            setattr(response, name, bool(value))
        elif isinstance(getattr(response, name), list):
            setattr(response, name, [str(v) for v in value or ()])
        elif isinstance(getattr(response, name), str):
            setattr(response, name, str(value or ''))
        else:
            setattr(response, name, math.nan if value is None else float(value))
    response.fc = result['fc'] if isinstance(result.get('fc'), int) else 0
    response.order = int(result.get('order') or 0)
    response.cached = cached
    return response


class SasDesignNode(Node):
    """SAS design service node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('sas_design_node', **kwargs)
        p = declare_parameters(self, 'sas_optimizer', PARAMS)
        self._aircraft = p['aircraft']
        try:
            service.get_aircraft(self._aircraft)
        except service.RequestError as exc:
            raise ConfigError(f"parameter 'aircraft' = {self._aircraft!r}: {exc.rule}") \
                from None
        self._cache_size = p['cache_size']
        self._cache: OrderedDict = OrderedDict()
        self._inflight: dict = {}
        self._closing = False
        self._workers = p['workers']
        self._pool = self._new_pool()
        self._wake = self.create_guard_condition(lambda: None)
        group = ReentrantCallbackGroup()
        self.create_service(DesignSas, '/sas/design', self._on_design, callback_group=group)
        self.create_service(DesignSas, '/sas/evaluate', self._on_evaluate,
                            callback_group=group)
        self.get_logger().info(f"serving /sas/design and /sas/evaluate for "
                               f"{service.get_aircraft(self._aircraft).name} with "
                               f"{p['workers']} worker process(es)")

    def _new_pool(self) -> ProcessPoolExecutor:
        """Worker processes, started now (spawned: a fork of a process with DDS threads is
        unsafe); each loads the aircraft once."""
        pool = ProcessPoolExecutor(max_workers=self._workers,
                                   mp_context=multiprocessing.get_context('spawn'),
                                   initializer=init_worker, initargs=(self._aircraft,))
        pool.submit(service.warm_up, self._aircraft)
        return pool

    def _submit(self, req):
        """Submit a run; a pool broken by a dead worker (whose requests were answered with
        the error) is replaced first."""
        try:
            return self._pool.submit(service.run_request, req)
        except BrokenProcessPool:
            self.get_logger().error('a worker process died: restarting the worker pool')
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = self._new_pool()
            return self._pool.submit(service.run_request, req)

    async def _on_design(self, request, response):
        return await self._serve(request, response, evaluate=None)

    async def _on_evaluate(self, request, response):
        return await self._serve(request, response, evaluate=True)

    async def _serve(self, request, response, evaluate):
        response.fc, response.order = int(request.fc), int(request.order)
        try:
            req = service.parse_request(request_fields(request), evaluate=evaluate,
                                        aircraft=self._aircraft)
        except service.RequestError as exc:
            self.get_logger().warning(f'request refused: {exc}')
            response.success, response.message = False, str(exc)
            return response
        if req in self._cache:
            self._cache.move_to_end(req)
            return fill_response(response, self._cache[req], cached=True)
        try:
            future = self._inflight.get(req)
            if future is None:
                future = Future()
                self._inflight[req] = future
                self._submit(req).add_done_callback(functools.partial(self._finished, future))
            result = await future
        except Exception as exc:   # a worker died or the pool shut down: answer, keep serving
            self._inflight.pop(req, None)
            self.get_logger().error(f'{req.mode} of FC {req.fc} failed: {exc!r}')
            response.success, response.message = False, f'internal error: {exc!r}'
            return response
        if self._inflight.pop(req, None) is not None:
            self._remember(req, result)
            self.get_logger().info(
                f"{req.mode} FC {req.fc} order {req.order}: "
                f"{'PR %.3f' % result['rating'] if result['success'] else result['message']} "
                f"({result['compute_time_s']:.2f} s)")
        return fill_response(response, result, cached=False)

    def _finished(self, future: Future, job) -> None:
        """Pool completion thread: resolve the rclpy future and wake the executor."""
        try:
            future.set_result(job.result())
        except Exception as exc:   # worker failure or cancellation: raised again in _serve
            future.set_exception(exc)
        if not self._closing:
            self._wake.trigger()

    def _remember(self, req, result: dict) -> None:
        if self._cache_size <= 0:
            return
        self._cache[req] = result
        while len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)

    def destroy_node(self):
        self._closing = True
        self._pool.shutdown(wait=True, cancel_futures=True)
        return super().destroy_node()


def main(args=None) -> int:
    return spin_node(SasDesignNode, args)
