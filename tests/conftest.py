"""Shared test fixtures: ROS isolation (own domain per worker, own Context per test).

Every xdist worker gets its own ROS_DOMAIN_ID (set here, before any rclpy import, so nodes
started in subprocesses inherit it) and DDS discovery stays on localhost. The base domain comes
from AGAS_TEST_DOMAIN_BASE, else from the pytest controller's pid, so that two test runs on one
machine do not hear each other.
"""
from __future__ import annotations

import gc
import os
import threading
import time

import pytest


def _domain_id() -> int:
    worker = os.environ.get('PYTEST_XDIST_WORKER', 'gw0')
    index = int(worker[2:] or 0)
    controller = os.getppid() if 'PYTEST_XDIST_WORKER' in os.environ else os.getpid()
    base = int(os.environ.get('AGAS_TEST_DOMAIN_BASE', 2 + 2 * (controller % 49)))
    return base + index


os.environ['ROS_DOMAIN_ID'] = str(_domain_id())
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.fixture
def ros_context():
    """A fresh rclpy Context for one test, shut down afterwards."""
    rclpy = pytest.importorskip('rclpy')
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(os.environ['ROS_DOMAIN_ID']),
               signal_handler_options=SignalHandlerOptions.NO)
    yield ctx
    # Nodes a test left (a constructor that raised keeps its node in a reference cycle through
    # the traceback) are destroyed here, before their participant's context shuts down, not
    # by a garbage collection inside a later test: Fast DDS 2.14 can deadlock destroying a
    # writer while another participant of the process drops the stale one
    # (eProsima/Fast-DDS#6502; seen once, in a GpsNode constructor).
    gc.collect()
    ctx.try_shutdown()


@pytest.fixture
def executor(ros_context):
    """A SingleThreadedExecutor on the test's Context; its nodes are destroyed afterwards."""
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=ros_context)
    yield ex
    nodes = list(ex.get_nodes())
    ex.shutdown(timeout_sec=1.0)
    for node in nodes:
        node.destroy_node()


@pytest.fixture
def spin_until(executor):
    """``spin_until(predicate, timeout_s)``: spin the test's executor until ``predicate()`` is
    true or ``timeout_s`` of wall time pass; returns the predicate's final value."""
    def spin(predicate, timeout_s: float, step_s: float = 0.01) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return True
            executor.spin_once(timeout_sec=step_s)
        return bool(predicate())
    return spin


@pytest.fixture(autouse=True)
def no_leaked_threads():
    """Fail a test that leaves a live thread behind (a hung spin thread hangs the run)."""
    before = set(threading.enumerate())
    yield
    # distributed keeps one offload thread pool for the life of the process, started with its
    # first client: not a leak.
    leaked = [t for t in threading.enumerate() if t not in before and t.is_alive()
              and not t.name.startswith('Dask-Offload')]
    for t in leaked:
        t.join(timeout=2.0)
    assert not [t.name for t in leaked if t.is_alive()], 'test leaked threads'
