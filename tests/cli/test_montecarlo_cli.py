"""``agas montecarlo`` as a user runs it, and its drops re-flown through the node graph."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import yaml

from agas_guidance import montecarlo as mc

pytestmark = pytest.mark.ros
KEYS = {'cep_m', 'mean_miss_m', 'p95_miss_m', 'mean_inputs', 'max_inputs', 'frac_over_budget',
        'runs', 'seed', 'wall_s'}
SHORT = {'dist': 'uniform', 'low': 300.0, 'high': 500.0}     # releases low: short flights


def short_config(tmp_path, **factors) -> str:
    doc = mc.load_config(mc.default_config_path()).to_doc()
    doc['factors']['release_altitude_m'] = SHORT
    doc['factors'].update(factors)
    path = tmp_path / 'short.yaml'
    path.write_text(yaml.safe_dump(doc), encoding='utf-8')
    return str(path)


def parse_json(proc) -> dict:
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_json_summary_is_the_same_whatever_the_workers(agas, tmp_path):
    config = short_config(tmp_path)
    one = parse_json(agas('montecarlo', '--config', config, '--runs', '12', '--seed', '4',
                          '--workers', '1', '--json'))
    two = parse_json(agas('montecarlo', '--config', config, '--runs', '12', '--seed', '4',
                          '--workers', '2', '--json'))
    assert KEYS <= set(one) and one['runs'] == 12 and one['seed'] == 4
    assert one['workers'] == 1 and two['workers'] == 2
    assert isinstance(one['max_inputs'], int) and 0.0 <= one['frac_over_budget'] <= 1.0
    for key in ('wall_s', 'workers', 'drops_per_s'):
        one.pop(key), two.pop(key)
    assert one == two


def test_out_dir_has_json_csv_plot_config_and_exported_drops(agas, tmp_path):
    out = tmp_path / 'run'
    proc = agas('montecarlo', '--config', short_config(tmp_path), '--runs', '10', '--out',
                str(out), '--export', '2', '7')
    assert proc.returncode == 0, proc.stderr
    assert 'CEP (median miss)' in proc.stdout and 'sensitivity' in proc.stdout
    summary = json.loads((out / 'summary.json').read_text())
    assert KEYS <= set(summary) and summary['outputs']['csv'] == str(out / 'drops.csv')
    with (out / 'drops.csv').open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 10 and set(mc.CSV_COLUMNS) == set(rows[0])
    assert np.median([float(r['miss_m']) for r in rows]) == pytest.approx(summary['cep_m'])
    assert (out / 'montecarlo.png').stat().st_size > 50_000
    again = mc.load_config(out / 'config.yaml')
    assert again.runs == 10 and again.factors['release_altitude_m'].b == 500.0
    for i in (2, 7):
        assert (out / 'drops' / f'drop_{i:05d}' / 'scenario.yaml').is_file()


def test_a_local_dask_cluster_gives_the_pool_summary(agas, tmp_path):
    config = short_config(tmp_path)
    common = ('montecarlo', '--config', config, '--runs', '8', '--seed', '4', '--json')
    pool, dask = parse_json(agas(*common)), parse_json(agas(*common, '--scheduler', 'local:2'))
    assert dask['workers'] == 2
    for key in ('wall_s', 'workers', 'drops_per_s'):
        pool.pop(key), dask.pop(key)
    assert pool == dask


def test_an_unreachable_scheduler_exits_2_with_one_line(agas, monkeypatch):
    monkeypatch.setenv('DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT', '1s')
    proc = agas('montecarlo', '--scheduler', 'tcp://127.0.0.1:9', '--runs', '2', timeout=60.0)
    assert proc.returncode == 2 and proc.stdout == ''
    assert proc.stderr.strip() == ("agas montecarlo: error: scheduler = 'tcp://127.0.0.1:9': no "
                                   'Dask scheduler answers within 1s (Timed out trying to '
                                   'connect to tcp://127.0.0.1:9 after 1 s)')


@pytest.mark.parametrize('args, message', [
    (['--runs', '0'], 'runs = 0: must be an integer in [1, 1000000]'),
    (['--scheduler', 'local:0'], "scheduler = 'local:0': must be local, local:N (N workers, "
                                 '1-256) or tcp://HOST:PORT'),
    (['--chunk-size', '0'], '--chunk-size = 0; allowed: an integer >= 1'),
    (['--runs', '-3'], 'runs = -3: must be an integer'),
    (['--workers', '0'], '--workers = 0; allowed: an integer >= 1'),
    (['--export', '3'], '--export needs --out DIR'),
    (['--compare', 'bang_bang,mpc'], "--compare: law 'mpc' unknown; allowed: bang_bang, pip"),
    (['--law', 'mpc'], "scenario.guidance.law = 'mpc': must be one of 'bang_bang', 'pip'"),
])
def test_bad_arguments_exit_2_with_one_line(agas, args, message):
    proc = agas('montecarlo', *args)
    assert proc.returncode == 2
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert 'Traceback' not in proc.stderr and proc.stdout == ''


def test_compare_flies_every_law_on_the_same_drops(agas, tmp_path):
    config = short_config(tmp_path)
    plot = tmp_path / 'compare.png'
    laws = parse_json(agas('montecarlo', '--config', config, '--runs', '6', '--compare',
                           'bang_bang,pip', '--json', '--plot', str(plot)))
    assert [s['law'] for s in laws] == ['bang_bang', 'pip']
    for s in laws:
        assert KEYS <= set(s) and s['runs'] == 6 and s['outputs']['plot'] == str(plot)
    one = parse_json(agas('montecarlo', '--config', config, '--runs', '6', '--law', 'pip',
                          '--json'))
    assert one['cep_m'] == laws[1]['cep_m'] and one['max_inputs'] == laws[1]['max_inputs']
    assert plot.stat().st_size > 10_000
    table = agas('montecarlo', '--config', config, '--runs', '6', '--compare', 'bang_bang,pip')
    assert table.returncode == 0 and 'bang_bang' in table.stdout and 'CEP' in table.stdout


@pytest.mark.parametrize('factors, message', [
    ({'gust_factor': 1.0}, "unknown field 'factors.gust_factor'; allowed: wind, sa"),
    ({'turn_rate_deg_s': {'dist': 'normal', 'mean': 1.8, 'sigma': -0.5}},
     'factors.turn_rate_deg_s.sigma = -0.5: must be a number >= 0'),
    ({'release_offset_m': {'dist': 'uniform', 'low': 50.0, 'high': -50.0}},
     'factors.release_offset_m: high = -50 < low = 50'),
])
def test_bad_configs_exit_2_naming_the_field(agas, tmp_path, factors, message):
    proc = agas('montecarlo', '--config', short_config(tmp_path, **factors), '--json')
    assert proc.returncode == 2
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert 'Traceback' not in proc.stderr and proc.stdout == ''


@pytest.mark.parametrize('seed', [1, 2, 3, 4, 5])
def test_a_batch_drop_equals_the_same_drop_through_the_node_graph(agas, tmp_path, seed):
    """One drop of a 3-drop batch of the paper study (root seed ``seed``; released at
    600-1000 m to keep the graph flights short: bench/bench_montecarlo.py compares full-height
    drops), re-flown by ``agas drop`` from the scenario file :func:`write_drop` gives it."""
    doc = mc.load_config(mc.default_config_path()).to_doc()
    doc['factors']['release_altitude_m'] = {'dist': 'uniform', 'low': 600.0, 'high': 1000.0}
    config = mc.config_from_dict(doc, runs=3, seed=seed)
    i = seed % 3
    drop = mc.sample_drops(config, [i])[0]
    path = mc.write_drop(drop, config, tmp_path)
    core = mc.run_montecarlo(config)
    graph = parse_json(agas('drop', '--scenario', str(path), '--json', timeout=300.0))
    assert graph['engine'] == 'graph' and graph['seed'] == drop.scenario.seed
    # bit for bit: the JSON rounds to the millimetre, with the function used here
    assert graph['impact_enu_m'][:2] == [round(float(v), 3) for v in core.impact_enu_m[i, :2]]
    assert graph['control_inputs'] == core.control_inputs[i]


def read_rows(path):
    import pyarrow.parquet as pq
    return pq.read_table(path)


def test_an_interrupted_study_resumes_to_the_uninterrupted_file(agas, tmp_path):
    """SIGINT in the middle of a study, then --resume: drops.parquet equals the uninterrupted
    run's row for row (and its metadata), and the drops already written were not re-flown."""
    import shutil
    import signal
    import subprocess
    import time
    config = short_config(tmp_path)
    # One drop a chunk on one worker: ~70 ms a chunk, so the SIGINT after the 3rd lands in the
    # middle (30 drops in chunks of 2 on two workers were done, now and then, before it).
    common = ('montecarlo', '--config', config, '--runs', '40', '--seed', '3',
              '--chunk-size', '1', '--workers', '1', '--json')
    whole = tmp_path / 'whole'
    parse_json(agas(*common, '--out', str(whole)))
    part = tmp_path / 'part'
    proc = subprocess.Popen([shutil.which('agas'), *common, '--out', str(part)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120.0
    while len(list((part / 'parts').glob('*.parquet'))) < 3 and time.monotonic() < deadline \
            and proc.poll() is None:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60.0)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1].startswith('agas montecarlo: interrupted; ')
    assert not (part / 'drops.parquet').exists()
    written = sum(read_rows(p).num_rows for p in (part / 'parts').glob('*.parquet'))
    assert 0 < written < 40
    resumed = parse_json(agas(*common, '--out', str(part), '--resume'))
    assert resumed['resumed_drops'] == written
    a, b = read_rows(whole / 'drops.parquet'), read_rows(part / 'drops.parquet')
    assert a.equals(b) and a.schema.metadata == b.schema.metadata and a.num_rows == 40
    assert a['index'].to_pylist() == list(range(40))
    assert resumed['cep_m'] == pytest.approx(np.median(a['miss_m'].to_numpy()))
    assert (part / 'drops.csv').read_text() == (whole / 'drops.csv').read_text()
    assert not (part / 'parts').exists()


@pytest.mark.parametrize('change, message', [
    (('--seed', '4'), 'a study of seed 3, not 4; nothing was changed'),
    (('--runs', '6'), 'a study of runs 5, not 6; nothing was changed'),
    (('--navigation', 'kalman'), 'a study of another config (differs at '
                                 'scenario.guidance.navigation); nothing was changed'),
])
def test_resuming_another_study_exits_2_and_changes_nothing(agas, tmp_path, change, message):
    config = short_config(tmp_path)
    out = tmp_path / 'run'
    common = ('montecarlo', '--config', config, '--runs', '5', '--seed', '3', '--json',
              '--out', str(out))
    parse_json(agas(*common))
    before = {p: p.read_bytes() for p in out.rglob('*') if p.is_file()}
    for args in ((*common, '--resume', *change), common):
        proc = agas(*args)
        assert proc.returncode == 2 and proc.stdout == ''
        assert len(proc.stderr.strip().splitlines()) == 1 and 'Traceback' not in proc.stderr
    assert message in agas(*common, '--resume', *change).stderr
    assert 'holds a study already' in proc.stderr
    assert {p: p.read_bytes() for p in out.rglob('*') if p.is_file()} == before


def test_a_sweep_prints_a_table_per_cell_and_writes_csv_json_plot(agas, tmp_path):
    out = tmp_path / 'sweep'
    proc = agas('montecarlo', '--config', short_config(tmp_path), '--runs', '6',
                '--sweep', 'wind.forecast_age_h=0,6', '--out', str(out), '--plot',
                str(tmp_path / 'sweep.png'))
    assert proc.returncode == 0, proc.stderr
    assert 'common random numbers' in proc.stdout and 'wind.forecast_age_h' in proc.stdout
    table = json.loads((out / 'sweep.json').read_text())
    assert [c['values'] for c in table['cells']] == [{'wind.forecast_age_h': 0.0},
                                                     {'wind.forecast_age_h': 6.0}]
    with (out / 'sweep.csv').open() as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r['cep_m']) for r in rows] == [c['cep_m'] for c in table['cells']]
    assert (tmp_path / 'sweep.png').stat().st_size > 20_000


@pytest.mark.parametrize('args, message', [
    (['--sweep', 'gust=1,2'], "sweep.factors[0].factor = 'gust': unknown factor; allowed: sa, "),
    (['--sweep'], '--sweep: the config has no sweep block; name the factors'),
    (['--sweep', 'sa'], "--sweep 'sa': must be FACTOR=V1,V2,... or FACTOR=LOW:HIGH:COUNT"),
    (['--sweep', 'sa=0,1', '--freeze'], '--sweep: not with --freeze'),
])
def test_bad_sweeps_exit_2_with_one_line(agas, args, message):
    proc = agas('montecarlo', *args)
    assert proc.returncode == 2 and proc.stdout == ''
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
