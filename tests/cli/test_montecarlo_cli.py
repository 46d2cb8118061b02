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
                          '--json'))
    two = parse_json(agas('montecarlo', '--config', config, '--runs', '12', '--seed', '4',
                          '--workers', '2', '--json'))
    assert KEYS <= set(one) and one['runs'] == 12 and one['seed'] == 4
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


@pytest.mark.parametrize('args, message', [
    (['--runs', '0'], 'runs = 0: must be an integer in [1, 1000000]'),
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
    gap = np.subtract(graph['impact_enu_m'][:2], core.impact_enu_m[i, :2])
    assert np.linalg.norm(gap) < 1.0
    assert graph['control_inputs'] == core.control_inputs[i]
