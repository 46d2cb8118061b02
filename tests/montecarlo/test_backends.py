"""Backends: the local pool and Dask clusters fly the same drops, bit for bit; a killed worker
costs a retry, never a drop; a malformed scheduler is a one-line error (an unreachable one:
tests/cli/test_montecarlo_cli.py)."""
from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from agas_guidance import montecarlo as mc
from mc_helpers import short

FIELDS = ('seeds', 'impact_enu_m', 'miss_m', 'control_inputs', 'flight_time_s',
          'forecast_error_mps')


def assert_same_drops(r: mc.MonteCarloResult, ref: mc.MonteCarloResult) -> None:
    assert r.n == ref.n
    for name in FIELDS:
        assert np.array_equal(getattr(r, name), getattr(ref, name)), name
    assert all(np.array_equal(r.values[c], ref.values[c]) for c in mc.VALUE_COLUMNS)


@pytest.fixture(autouse=True)
def _environment_kept():
    """A LocalCluster made here (not through DaskBackend) writes its workers' settings into
    os.environ (OPENBLAS_NUM_THREADS=1, ...): put it back for the tests that follow."""
    saved = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(saved)


@pytest.fixture(scope='module')
def reference():
    """40 short drops in this process, one chunk."""
    return mc.run_montecarlo(short(40))


@pytest.mark.parametrize('kwargs', [
    {'workers': 2, 'chunk_size': 37},                  # the local pool
    {'workers': 1, 'chunk_size': 1},
    {'scheduler': 'local:1', 'chunk_size': 37},        # LocalCluster, 1 worker
    {'scheduler': 'local:2', 'chunk_size': 37},        # LocalCluster, 2 workers
    {'scheduler': 'local:2'},
], ids=lambda kw: ','.join(f'{k}={v}' for k, v in kw.items()))
def test_every_backend_flies_the_same_drops(reference, kwargs):
    landed = []
    r = mc.run_montecarlo(reference.config, progress=landed.append, **kwargs)
    assert_same_drops(r, reference)
    assert landed == sorted(landed) and landed[-1] == 40


def test_chunks_of_one_drop_on_a_local_cluster(reference):
    cfg = mc.config_from_dict(reference.config.to_doc(), runs=10)
    r = mc.run_montecarlo(cfg, scheduler='local:2', chunk_size=1)
    assert r.workers == 2
    ref = mc.run_montecarlo(cfg)
    assert_same_drops(r, ref)
    assert np.array_equal(r.miss_m, reference.miss_m[:10])


def test_a_local_cluster_leaves_this_process_environment_as_it_was(reference):
    """distributed writes its workers' settings (OPENBLAS_NUM_THREADS=1, PYTHONHASHSEED, ...)
    into the client's os.environ; every process started later would inherit them (seen: a
    /sas worker started after a study designed with one BLAS thread, Kq 1e-4 off)."""
    before = dict(os.environ)
    cfg = mc.config_from_dict(reference.config.to_doc(), runs=4)
    mc.run_montecarlo(cfg, scheduler='local:1')
    assert dict(os.environ) == before


def test_a_killed_worker_costs_a_retry_not_a_drop(reference):
    """SIGKILL one of the two worker processes of a cluster while it flies a chunk: the
    scheduler re-runs its chunk elsewhere (the nanny restarts the worker); every drop comes
    back once, as the reference flew it."""
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=':0') as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        victim = next(iter(pids.values()))
        killed = []

        def kill_once(landed: int) -> None:
            if not killed and landed >= 6:
                os.kill(victim, signal.SIGKILL)
                killed.append(landed)

        r = mc.run_montecarlo(reference.config, scheduler=cluster.scheduler_address,
                              chunk_size=3, progress=kill_once)
        assert killed, 'the worker was not killed'
        assert victim not in client.run(os.getpid).values()     # restarted by its nanny
    assert_same_drops(r, reference)


@pytest.mark.parametrize('spec', ['local:0', 'local:x', 'dask', '127.0.0.1:8786'])
def test_a_malformed_scheduler_is_refused(spec):
    with pytest.raises(mc.MonteCarloError, match='must be local, local:N'):
        mc.parse_scheduler(spec)

