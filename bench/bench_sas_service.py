"""Performance of the SAS design service and CLI: python bench/bench_sas_service.py

Run inside the workspace environment (``ros_ws/scripts/with_env.sh``). Starts
``sas_design_node`` as its own process (``agas run``, 2 workers, the shipped config) and
times service round trips from a client in this process: uncached designs and evaluations
(each a new request), the same requests again (answered from the cache), and refused
requests (validation only). Then the wall time of ``agas sas design --all --json`` (15
conditions, 2 worker processes), best of ``--repeats``. Times are wall-clock: the median
and the range in brackets. ROS_DOMAIN_ID defaults to 97 here.

Burst mode (``--burst N [--clients K] [--queue-size Q] [--time-limit S]``): ``N`` distinct
design requests sent at once from ``K`` client nodes (round robin), to a node started with
the given ``queue_size`` / ``time_limit_s``; reports how many were served, refused (queue
full), cancelled (time limit) and never answered within ``--burst-wait`` seconds, and the
answer latencies. ``--client-qos default`` uses rclpy's default service QoS on the clients
instead of ``agas_common.qos.SERVICE_ALL_REQUESTS``.
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import time


def _spin_until(executor, future, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while not future.done():
        if time.monotonic() > deadline:
            raise TimeoutError('no response')
        executor.spin_once(timeout_sec=0.01)


def _round_trip(executor, client, request) -> tuple[float, object]:
    t0 = time.perf_counter()
    future = client.call_async(request)
    _spin_until(executor, future, 120.0)
    return time.perf_counter() - t0, future.result()


def _row(label: str, times: list[float], unit: str = 'ms') -> None:
    k = 1e3 if unit == 'ms' else 1.0
    print(f'{label:58s} {statistics.median(times) * k:9.2f} {unit:2s} '
          f'[{min(times) * k:.2f} - {max(times) * k:.2f}, n = {len(times)}]')


def bench_service(agas: str) -> None:
    import rclpy
    from agas_interfaces.srv import DesignSas
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    node = subprocess.Popen([agas, 'run', 'sas_optimizer', 'sas_design_node'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    client_node = Node('bench_client')
    executor = SingleThreadedExecutor()
    executor.add_node(client_node)
    try:
        design = client_node.create_client(DesignSas, '/sas/design')
        evaluate = client_node.create_client(DesignSas, '/sas/evaluate')
        t0 = time.perf_counter()
        if not (design.wait_for_service(timeout_sec=30.0)
                and evaluate.wait_for_service(timeout_sec=30.0)):
            raise RuntimeError('sas_design_node did not come up')
        print(f'{"node start to services discovered":58s} '
              f'{(time.perf_counter() - t0) * 1e3:9.2f} ms')
        _round_trip(executor, evaluate, DesignSas.Request(fc=16))   # workers warm
        fcs = (1, 2, 3, 5, 9, 13)
        reqs = [DesignSas.Request(fc=fc) for fc in fcs]
        first = [_round_trip(executor, design, r) for r in reqs]
        assert all(res.success and not res.cached for _, res in first)
        _row('design, uncached (FC 1, 2, 3, 5, 9, 13)', [t for t, _ in first], 's')
        _row('  of which computing in the worker', [res.compute_time_s for _, res in first],
             's')
        cached = [_round_trip(executor, design, r)[0] for r in reqs for _ in range(5)]
        _row('design, cached (same requests again)', cached)
        ev = [DesignSas.Request(fc=fc, kq=-0.1, kdelta=-0.5) for fc in fcs]
        _row('evaluate, uncached', [_round_trip(executor, evaluate, r)[0] for r in ev])
        _row('evaluate, cached', [_round_trip(executor, evaluate, r)[0] for r in ev * 3])
        bad = DesignSas.Request(fc=1, order=11)
        _row('refused request (order 11)', [_round_trip(executor, design, bad)[0]
                                            for _ in range(20)])
        t0 = time.perf_counter()
        futures = [design.call_async(DesignSas.Request(fc=fc, order=13)) for fc in (5, 9)]
        for f in futures:
            _spin_until(executor, f, 120.0)
        print(f'{"two designs at once (FC 5, 9, order 13), both answered":58s} '
              f'{time.perf_counter() - t0:9.2f} s')
    finally:
        executor.shutdown(timeout_sec=1.0)
        client_node.destroy_node()
        rclpy.try_shutdown()
        node.send_signal(signal.SIGINT)
        node.wait(timeout=30.0)


def bench_burst(agas: str, n: int, clients: int, queue_size: int | None,
                time_limit: float | None, client_qos: str, wait_s: float) -> dict:
    """Send ``n`` distinct designs at once from ``clients`` client nodes; count the answers."""
    import rclpy
    from agas_interfaces.srv import DesignSas
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import qos_profile_services_default

    from agas_common.qos import SERVICE_ALL_REQUESTS
    cmd = [agas, 'run', 'sas_optimizer', 'sas_design_node', '--ros-args']
    if queue_size is not None:
        cmd += ['-p', f'queue_size:={queue_size}']
    if time_limit is not None:
        cmd += ['-p', f'time_limit_s:={time_limit}']
    node = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    qos = SERVICE_ALL_REQUESTS if client_qos == 'keep-all' else qos_profile_services_default
    rclpy.init()
    executor = SingleThreadedExecutor()
    nodes = [Node(f'burst_client_{k}') for k in range(clients)]
    try:
        services = []
        for client_node in nodes:
            executor.add_node(client_node)
            services.append(client_node.create_client(DesignSas, '/sas/design',
                                                      qos_profile=qos))
        if not all(c.wait_for_service(timeout_sec=30.0) for c in services):
            raise RuntimeError('sas_design_node did not come up')
        ids = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 15, 16)
        t0 = time.perf_counter()
        sent = []
        for i in range(n):   # distinct requests (fc, seed): none answered from the cache
            req = DesignSas.Request(fc=ids[i % len(ids)], seed=i // len(ids))
            sent.append(services[i % clients].call_async(req))
        answered_at = {}
        deadline = time.monotonic() + wait_s
        while len(answered_at) < n and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            for i, f in enumerate(sent):
                if i not in answered_at and f.done():
                    answered_at[i] = time.perf_counter() - t0
        results = [f.result() for f in sent if f.done()]
        counts = {
            'sent': n, 'clients': clients, 'answered': len(results),
            'served': sum(r.success for r in results),
            'refused_queue_full': sum((not r.success) and r.message.startswith('busy')
                                      for r in results),
            'cancelled_time_limit': sum((not r.success) and r.message.startswith('time limit')
                                        for r in results),
            'unanswered': n - len(results),
        }
        counts['failed_other'] = (counts['answered'] - counts['served']
                                  - counts['refused_queue_full'] - counts['cancelled_time_limit'])
        print(f'burst: {n} designs from {clients} client(s), client QoS {client_qos}, '
              f'queue_size {queue_size if queue_size is not None else "default"}, '
              f'time_limit_s {time_limit if time_limit is not None else "default"}')
        for key, value in counts.items():
            print(f'  {key:56s} {value:9d}')
        if answered_at:
            _row('  answer latency', list(answered_at.values()), 's')
            print(f'  {"all answered after":56s} {max(answered_at.values()):9.2f} s')
        return counts
    finally:
        executor.shutdown(timeout_sec=1.0)
        for client_node in nodes:
            client_node.destroy_node()
        rclpy.try_shutdown()
        node.send_signal(signal.SIGINT)
        node.wait(timeout=30.0)


def bench_cli(agas: str, repeats: int) -> None:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        proc = subprocess.run([agas, 'sas', 'design', '--all', '--json'], capture_output=True,
                              text=True, check=True)
        times.append(time.perf_counter() - t0)
        assert proc.stdout.count('"fc"') == 15
    print(f'{"agas sas design --all --json (15 conditions, 2 workers)":58s} '
          f'{min(times):9.2f} s  best of {repeats} [median {statistics.median(times):.2f}]')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=2, help='runs of the CLI --all')
    parser.add_argument('--burst', type=int, metavar='N',
                        help='only the burst: N distinct designs sent at once')
    parser.add_argument('--clients', type=int, default=1, help='client nodes of the burst')
    parser.add_argument('--queue-size', type=int, help="the node's queue_size parameter")
    parser.add_argument('--time-limit', type=float, help="the node's time_limit_s parameter")
    parser.add_argument('--client-qos', choices=('keep-all', 'default'), default='keep-all',
                        help='service QoS of the burst clients')
    parser.add_argument('--burst-wait', type=float, default=300.0,
                        help='longest wait for the burst answers, s')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_DOMAIN_ID', '97')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    agas = shutil.which('agas')
    if agas is None:
        raise SystemExit('agas is not on PATH: run inside ros_ws/scripts/with_env.sh')
    print(f'load average {os.getloadavg()[0]:.2f} (2 cores shared with other work)')
    if args.burst:
        bench_burst(agas, args.burst, args.clients, args.queue_size, args.time_limit,
                    args.client_qos, args.burst_wait)
        return 0
    bench_service(agas)
    bench_cli(agas, args.repeats)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
