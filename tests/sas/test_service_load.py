"""sas_design_node under load: 50 requests at once, from one client and from several.

Every request is answered: served, or refused beyond the queue bound (``busy: ...``), or
cancelled at the time limit (``time limit: ...``); none is lost below the node, and the node
keeps serving afterwards. Bounded waits, isolated domain (tests/conftest.py)."""
from __future__ import annotations

import os

import pytest

pytestmark = pytest.mark.ros

N_REQUESTS = 50


def _node_and_clients(ros_context, executor, spin_until, n_clients, **params):
    pytest.importorskip('rclpy')
    from agas_interfaces.srv import DesignSas
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from agas_common.qos import SERVICE_ALL_REQUESTS
    from sas_optimizer.nodes.sas_design_node import SasDesignNode
    node = SasDesignNode(context=ros_context, parameter_overrides=[
        Parameter(k, value=v) for k, v in params.items()])
    executor.add_node(node)
    clients = []
    for k in range(n_clients):
        probe = Node(f'client_{k}', context=ros_context)
        executor.add_node(probe)
        # KEEP_ALL on the client's side too: with rclpy's default (KEEP_LAST 10) its response
        # reader can overwrite an answer when 50 arrive faster than it takes them (seen once
        # in a full run: 49 of 50 answered); docs/sas_service.md
        clients.append({name: probe.create_client(DesignSas, f'/sas/{name}',
                                                  qos_profile=SERVICE_ALL_REQUESTS)
                        for name in ('design', 'evaluate')})
    assert spin_until(lambda: all(c.service_is_ready() for cs in clients for c in cs.values()),
                      10.0)

    def call(i, name='design', **fields):
        """Request ``i`` goes to client ``i mod n_clients``."""
        return clients[i % n_clients][name].call_async(DesignSas.Request(**fields))
    return node, call


@pytest.mark.parametrize('n_clients', [1, 5])
def test_fifty_requests_at_once_are_all_received_and_served(ros_context, executor,
                                                            spin_until, n_clients):
    _, call = _node_and_clients(ros_context, executor, spin_until, n_clients, workers=2)
    gains = [(-0.1 - 0.002 * i, 0.0, -0.5) for i in range(N_REQUESTS)]   # none cached
    futures = [call(i, 'evaluate', fc=1 + i % 13, kq=kq, kn=kn, kdelta=kd)
               for i, (kq, kn, kd) in enumerate(gains)]
    assert spin_until(lambda: all(f.done() for f in futures), 180.0), \
        f'{sum(not f.done() for f in futures)} of {N_REQUESTS} requests never answered'
    for i, f in enumerate(futures):
        r = f.result()
        assert r.success, r.message
        assert (r.fc, r.kq) == (1 + i % 13, gains[i][0]) and not r.cached


@pytest.mark.parametrize('n_clients', [1, 5])
def test_beyond_the_queue_bound_requests_are_refused_with_a_message(ros_context, executor,
                                                                   spin_until, n_clients):
    node, call = _node_and_clients(ros_context, executor, spin_until, n_clients, workers=2,
                                   queue_size=2)
    futures = [call(i, fc=1 + i % 13, order=13, seed=i) for i in range(N_REQUESTS)]
    assert spin_until(lambda: all(f.done() for f in futures), 300.0), \
        f'{sum(not f.done() for f in futures)} of {N_REQUESTS} requests never answered'
    results = [f.result() for f in futures]
    served = [r for r in results if r.success]
    refused = [r for r in results if not r.success]
    busy = ('busy: 4 computations running or queued for 2 worker(s) (queue_size = 2); '
            'request refused, try again later')
    assert all(r.message == busy for r in refused), {r.message for r in refused}
    # the first workers + queue_size are always accepted; an order-13 design takes > 1 s, far
    # longer than the burst takes to arrive, so most of the rest find the queue full
    assert len(served) >= 4 and len(refused) >= N_REQUESTS // 2
    assert not node._inflight
    after = call(0, 'evaluate', fc=5, kq=-0.04, kdelta=-0.45)            # still serving
    assert spin_until(after.done, 60.0) and after.result().success


def test_a_request_past_its_time_limit_is_cancelled_and_the_worker_serves_on(
        ros_context, executor, spin_until):
    from rclpy.parameter import Parameter
    node, call = _node_and_clients(ros_context, executor, spin_until, 1, workers=1,
                                   time_limit_s=0.0)
    warm = call(0, 'evaluate', fc=2, kq=-0.2, kdelta=-0.6)   # the worker is up and loaded
    assert spin_until(warm.done, 60.0) and warm.result().success
    workers = set(node._pool._processes)
    # the limit is a run-time parameter
    assert node.set_parameters([Parameter('time_limit_s', value=0.3)])[0].successful
    # 20 starts: seconds each, also on a fast machine (one order-13 start is ~0.1 s); the
    # second is queued behind the first
    slow = [call(0, fc=fc, order=13, n_starts=20) for fc in (9, 13)]
    assert spin_until(lambda: all(f.done() for f in slow), 30.0)
    for f, fc in zip(slow, (9, 13), strict=True):
        r = f.result()
        assert not r.success and r.fc == fc and r.compute_time_s < 0.3 + 0.5
        assert r.message == (f'time limit: the design of FC {fc} did not finish within '
                             f'time_limit_s = 0.3 s of its arrival (queue wait included); '
                             f'cancelled')
    ok = call(0, 'evaluate', fc=1, kq=-0.24, kn=-0.0014, kdelta=-0.63)
    assert spin_until(ok.done, 30.0) and ok.result().success
    assert set(node._pool._processes) == workers and os.getpid() not in workers
    # a cancelled result was not cached
    assert node.set_parameters([Parameter('time_limit_s', value=0.0)])[0].successful
    again = call(0, fc=9, order=13, n_starts=20)
    assert spin_until(again.done, 120.0)
    assert again.result().success and not again.result().cached
    bad = node.set_parameters([Parameter('queue_size', value=-1)])[0]
    assert not bad.successful and 'queue_size out of range' in bad.reason
