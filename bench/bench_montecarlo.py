"""Monte Carlo engine speed and memory: the paper study in the batch engine vs the node graph.

    ros_ws/scripts/with_env.sh python bench/bench_montecarlo.py [--runs 600] [--repeat 3]
        [--graph-drops 3] [--rss-runs 10000] [--skip-graph] [--skip-rss]
    ros_ws/scripts/with_env.sh python bench/bench_montecarlo.py --profile [--runs 600]
    ros_ws/scripts/with_env.sh python bench/bench_montecarlo.py --backend [--backend-runs 100000]
    ros_ws/scripts/with_env.sh python bench/bench_montecarlo.py --steps [--runs 600]

Prints, for the default config (``montecarlo_paper.yaml``, seed 2001):

* wall time and drops/s of ``run_montecarlo`` for ``--runs`` drops with 1 worker (this
  process) and 2 workers (this process and one pool process, start-up included), best and
  median of ``--repeat`` (with 2 workers the first study apart: its pool waits for the fork
  server's imports, :mod:`agas_guidance.montecarlo_pool`; ``agas montecarlo`` starts the
  server before its own imports); the results of the two must be identical (checked);
* the same drops one at a time through the node graph (``agas drop``'s launcher: five node
  processes per drop, lock-stepped), ``--graph-drops`` of them, and the per-drop ratio;
* the peak resident memory of ``--rss-runs`` drops with 2 workers, summed over this process
  and its pool processes, sampled from /proc every 20 ms (in a child process).

``--profile``: ``--runs`` drops in this process (1 worker) under cProfile: wall time with and
without the profiler, the functions with the most own time and the engine's main stages
(cumulative).

``--backend``: ``--backend-runs`` drops streamed into a Parquet store (``--out``'s
:class:`~agas_guidance.montecarlo.StudyStore`) through the local pool (2 workers) and through
a 2-worker Dask ``LocalCluster``, each in a fresh child process: wall time, drops/s, the peak
RSS of the client process alone (the one that runs ``agas montecarlo``: with the pool it also
flies chunks, with Dask it hosts the scheduler) and of its process tree, sampled every 50 ms;
the two files must hold the same rows (checked). Targets (issue 13): client peak <= 1 GiB for
100,000 drops through the LocalCluster, its throughput within 20 % of the pool's.

``--steps``: the step-size convergence of the study: the ``--runs`` drops flown with
integration steps 0.025-0.5 s (a sweep of ``scenario.sim.step_s``, common random numbers):
CEP, mean miss and inputs per step, and per drop the change of the miss and of the impact
against the finest step (median, 95 %, largest), the wall time per step.

Targets: 600 drops <= 5 s on 2 cores (issue 6), <= 2 s with the default settings (issue 13:
2 workers on this machine); batch >= 100x faster per drop than the graph; peak RSS for 10,000
drops <= 2 GiB. The machine is shared: the load average is printed with
every figure; repeat when it is above ~0.5.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

from agas_guidance import montecarlo as mc


def load() -> str:
    return ' '.join(Path('/proc/loadavg').read_text().split()[:3])


def config(runs: int) -> mc.MonteCarloConfig:
    return mc.config_from_dict(mc.load_config(mc.default_config_path()).to_doc(), runs=runs)


def bench_engine(runs: int, repeat: int) -> None:
    cfg = config(runs)
    print(f'== run_montecarlo, {runs} drops of {mc.default_config_path().name} '
          f'(best / median of {repeat})')
    first = {}
    for workers in (1, 2):
        walls = []
        for _ in range(repeat):
            r = mc.run_montecarlo(cfg, workers=workers)
            walls.append(r.wall_s)
            first.setdefault('miss', r.miss_m)
            assert np.array_equal(first['miss'], r.miss_m), 'results depend on the workers'
        if workers > 1:     # the first pool of a process waits for its fork server
            print(f'{workers} worker(s), first study of the process (fork server starting): '
                  f'{walls[0]:6.2f} s')
            walls = walls[1:] or walls
        best = min(walls)
        print(f'{workers} worker(s): {best:6.2f} s best, {statistics.median(walls):6.2f} s '
              f'median, {runs / best:7.1f} drops/s   (load {load()})')
    print('identical results with 1 and 2 workers: yes')


def bench_graph(drops: int, runs: int) -> None:
    from agas_tools.drop_launcher import fly_graph
    cfg = config(runs)
    sample = mc.sample_drops(cfg, range(drops))
    print(f'== the same drops one at a time through the node graph ({drops} drops)')
    walls, flights, gaps = [], [], []
    core = mc.run_montecarlo(mc.config_from_dict(cfg.to_doc(), runs=drops))
    for d in sample:
        t0 = time.perf_counter()
        record = fly_graph(d.scenario, traces=False)
        walls.append(time.perf_counter() - t0)
        flights.append(record.wall_s)
        gaps.append(float(np.linalg.norm(record.impact_enu_m[:2]
                                          - core.impact_enu_m[d.index, :2])))
    per_drop = statistics.mean(walls)
    print(f'graph: {per_drop:.2f} s per drop from launch to exit (flight alone '
          f'{statistics.mean(flights):.2f} s); largest gap to the batch engine '
          f'{max(gaps):.2e} m   (load {load()})')
    for workers in (1, 2):
        r = mc.run_montecarlo(cfg, workers=workers)
        print(f'batch, {workers} worker(s): {r.wall_s / runs * 1e3:.2f} ms per drop -> '
              f'{per_drop / (r.wall_s / runs):.0f}x faster per drop than the graph')


def _tree_rss_kib(pid: int) -> int:
    """Resident set of a process and all its descendants, KiB."""
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        try:
            status = Path(f'/proc/{p}/status').read_text()
            total += int(next(ln.split()[1] for ln in status.splitlines()
                              if ln.startswith('VmRSS:')))
            for task in Path(f'/proc/{p}/task').iterdir():
                todo += [int(c) for c in (task / 'children').read_text().split()]
        except (OSError, StopIteration):
            continue
    return total


def rss_child(runs: int, workers: int) -> None:
    """Run in a child process: fly the drops while sampling the process tree's RSS."""
    peak = [0]
    done = threading.Event()

    def sample():
        while not done.is_set():
            peak[0] = max(peak[0], _tree_rss_kib(os.getpid()))
            time.sleep(0.02)

    thread = threading.Thread(target=sample, daemon=True)
    thread.start()
    r = mc.run_montecarlo(config(runs), workers=workers)
    done.set()
    thread.join()
    print(json.dumps({'runs': runs, 'workers': workers, 'wall_s': r.wall_s,
                      'peak_rss_mib': peak[0] / 1024, 'chunks': len(mc.chunks_of(runs, workers)),
                      'cep_m': float(np.median(r.miss_m))}))


def _rss_kib(pid: int) -> int:
    status = Path(f'/proc/{pid}/status').read_text()
    return int(next(ln.split()[1] for ln in status.splitlines() if ln.startswith('VmRSS:')))


def backend_child(runs: int, backend: str, out: str) -> None:
    """Run in a child process: stream the drops into ``out`` through ``backend`` ('pool' or
    'dask') while sampling this process's and the tree's RSS."""
    peak = {'client': 0, 'tree': 0}
    done = threading.Event()

    def sample():
        while not done.is_set():
            peak['client'] = max(peak['client'], _rss_kib(os.getpid()))
            peak['tree'] = max(peak['tree'], _tree_rss_kib(os.getpid()))
            time.sleep(0.05)

    thread = threading.Thread(target=sample, daemon=True)
    thread.start()
    cfg = config(runs)
    t0 = time.perf_counter()
    r = mc.run_montecarlo(cfg, workers=2, scheduler='local:2' if backend == 'dask' else None,
                          store=mc.StudyStore(out, cfg))
    wall = time.perf_counter() - t0
    done.set()
    thread.join()
    print(json.dumps({'backend': backend, 'runs': runs, 'wall_s': wall,
                      'peak_client_mib': peak['client'] / 1024,
                      'peak_tree_mib': peak['tree'] / 1024, 'cep_m': float(np.median(r.miss_m))}))


def bench_backend(runs: int) -> None:
    import tempfile

    import pyarrow.parquet as pq
    print(f'== {runs} drops streamed to Parquet: local pool (2 workers) vs Dask LocalCluster '
          '(2 workers)')
    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        for backend in ('pool', 'dask'):
            out = str(Path(tmp) / backend)
            lines = subprocess.run([sys.executable, __file__, '--backend-child', backend,
                                    '--backend-runs', str(runs), '--backend-out', out],
                                   check=True, capture_output=True, text=True).stdout
            res[backend] = r = json.loads(lines.strip().splitlines()[-1])
            print(f"{backend:5s}: {r['wall_s']:7.1f} s, {runs / r['wall_s']:6.1f} drops/s; peak "
                  f"RSS client {r['peak_client_mib']:.0f} MiB, process tree "
                  f"{r['peak_tree_mib']:.0f} MiB; CEP {r['cep_m']:.1f} m   (load {load()})")
        same = pq.read_table(Path(tmp) / 'pool' / mc.DROPS_FILE).equals(
            pq.read_table(Path(tmp) / 'dask' / mc.DROPS_FILE))
    ratio = res['pool']['wall_s'] / res['dask']['wall_s']
    print(f"Dask throughput / pool throughput: {ratio:.2f} (target >= 0.8); client peak "
          f"{res['dask']['peak_client_mib'] / 1024:.2f} GiB (target <= 1 GiB); identical "
          f"rows: {'yes' if same else 'NO'}")


STEPS = (0.025, 0.05, 0.1, 0.2, 0.5)


def bench_steps(runs: int) -> None:
    import tempfile
    doc = config(runs).to_doc()
    doc['sweep'] = {'factors': [{'factor': 'scenario.sim.step_s', 'values': list(STEPS)}]}
    print(f'== step-size convergence, {runs} drops (common random numbers; reference '
          f'{STEPS[0]} s)')
    with tempfile.TemporaryDirectory() as tmp:
        table = mc.run_sweep(mc.config_from_dict(doc), workers=2, out=tmp)
        results = [mc.read_result(Path(tmp) / f'cell_{k:03d}' / mc.DROPS_FILE)
                   for k in range(len(STEPS))]
    ref = results[0]
    print('| step | CEP | mean miss | inputs mean / max | per-drop |miss change| median / 95 % '
          '/ max | impact shift median / max | inputs changed |')
    print('|---|---|---|---|---|---|---|')
    for step, cell, r in zip(STEPS, table['cells'], results, strict=True):
        dmiss = np.abs(r.miss_m - ref.miss_m)
        shift = np.linalg.norm(r.impact_enu_m[:, :2] - ref.impact_enu_m[:, :2], axis=1)
        changed = float((r.control_inputs != ref.control_inputs).mean())
        print(f"| {step:g} s | {cell['cep_m']:.1f} m | {cell['mean_miss_m']:.1f} m | "
              f"{cell['mean_inputs']:.1f} / {cell['max_inputs']} | {np.median(dmiss):.2f} / "
              f"{np.percentile(dmiss, 95):.2f} / {dmiss.max():.2f} m | "
              f"{np.median(shift):.2f} / {shift.max():.2f} m | {changed:.0%} |")
    print(f"(wall for the whole sweep: {table['wall_s']:.0f} s; load {load()})")


def bench_profile(runs: int) -> None:
    import cProfile
    import io
    import pstats
    cfg = config(runs)
    t0 = time.perf_counter()
    mc.run_montecarlo(cfg)
    plain = time.perf_counter() - t0
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.runcall(mc.run_montecarlo, cfg)
    profiled = time.perf_counter() - t0
    print(f'== profile: {runs} drops, 1 worker: {plain:.2f} s ({profiled:.2f} s under '
          f'cProfile)   (load {load()})')
    for key, count in (('tottime', 25), ('cumulative', 30)):
        text = io.StringIO()
        pstats.Stats(prof, stream=text).strip_dirs().sort_stats(key).print_stats(count)
        body = text.getvalue()
        print(f'-- by {key}\n' + body[body.index('ncalls'):])


def bench_rss(runs: int) -> None:
    print(f'== peak resident memory, {runs} drops, 2 workers (process tree, sampled)')
    out = subprocess.run([sys.executable, __file__, '--rss-child', str(runs)], check=True,
                         capture_output=True, text=True).stdout
    res = json.loads(out.strip().splitlines()[-1])
    print(f"peak RSS {res['peak_rss_mib']:.0f} MiB ({res['peak_rss_mib'] / 1024:.2f} GiB) in "
          f"{res['chunks']} chunks; {res['wall_s']:.1f} s, "
          f"{runs / res['wall_s']:.0f} drops/s; CEP {res['cep_m']:.1f} m   (load {load()})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--runs', type=int, default=600)
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--graph-drops', type=int, default=3)
    ap.add_argument('--rss-runs', type=int, default=10_000)
    ap.add_argument('--skip-graph', action='store_true')
    ap.add_argument('--skip-rss', action='store_true')
    ap.add_argument('--profile', action='store_true', help='profile --runs drops (1 worker)')
    ap.add_argument('--backend', action='store_true',
                    help='pool vs Dask LocalCluster, --backend-runs drops streamed to Parquet')
    ap.add_argument('--backend-runs', type=int, default=100_000)
    ap.add_argument('--steps', action='store_true', help='step-size convergence of --runs drops')
    ap.add_argument('--rss-child', type=int, help=argparse.SUPPRESS)
    ap.add_argument('--backend-child', help=argparse.SUPPRESS)
    ap.add_argument('--backend-out', help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rss_child:
        rss_child(args.rss_child, 2)
        return
    if args.backend_child:
        backend_child(args.backend_runs, args.backend_child, args.backend_out)
        return
    if args.profile or args.backend or args.steps:
        print(f'{os.cpu_count()} CPUs, load {load()}')
        if args.profile:
            bench_profile(args.runs)
        if args.steps:
            bench_steps(args.runs)
        if args.backend:
            bench_backend(args.backend_runs)
        return
    print(f'{os.cpu_count()} CPUs, load {load()}')
    bench_engine(args.runs, args.repeat)
    if not args.skip_graph:
        bench_graph(args.graph_drops, args.runs)
    if not args.skip_rss:
        bench_rss(args.rss_runs)


if __name__ == '__main__':
    main()
