"""Sweeps: every cell flies the same drops (common random numbers) with the swept factors set;
the grid and the factor names are validated with the config."""
from __future__ import annotations

import numpy as np
import pytest

from agas_guidance import montecarlo as mc
from agas_guidance.montecarlo.plots import plot_sweep
from mc_helpers import short


def swept(runs: int, *axes: dict) -> mc.MonteCarloConfig:
    doc = short(runs).to_doc()
    doc['sweep'] = {'factors': list(axes)}
    return mc.config_from_dict(doc)


AGE = {'factor': 'wind.forecast_age_h', 'low': 0.0, 'high': 6.0, 'count': 3}
NAV = {'factor': 'scenario.guidance.navigation', 'values': ['raw', 'kalman']}


def test_cells_are_the_config_with_the_factors_set_on_common_random_numbers():
    cells = mc.sweep_cells(swept(6, AGE, NAV))
    assert [v for v, _ in cells] == [{'wind.forecast_age_h': a, 'scenario.guidance.navigation':
                                      n} for a in (0.0, 3.0, 6.0) for n in ('raw', 'kalman')]
    drops = [mc.sample_drops(cfg, range(6)) for _, cfg in cells]
    for (values, cfg), flown in zip(cells, drops, strict=True):
        assert cfg.base.navigation == values['scenario.guidance.navigation']
        assert all(d.values['forecast_age_h'] == values['wind.forecast_age_h'] for d in flown)
        assert not cfg.sweep
        for d, first in zip(flown, drops[0], strict=True):          # the same drops
            assert d.scenario.seed == first.scenario.seed
            assert {k: v for k, v in d.values.items() if k != 'forecast_age_h'} == \
                {k: v for k, v in first.values.items() if k != 'forecast_age_h'}
            assert np.array_equal(d.scenario.actual.east_mps, first.scenario.actual.east_mps)


def test_a_sweep_reports_each_cell_as_its_own_run(tmp_path):
    cfg = swept(8, AGE)
    table = mc.run_sweep(cfg, out=tmp_path)
    assert table['factors'] == ['wind.forecast_age_h'] and table['grid'] == [[0.0, 3.0, 6.0]]
    for row, (_, cell) in zip(table['cells'], mc.sweep_cells(cfg), strict=True):
        r = mc.run_montecarlo(cell)
        assert row['cep_m'] == np.median(r.miss_m) and row['runs'] == 8
        assert row['mean_inputs'] == r.control_inputs.mean()
    # the forecast age is the paper's dominant factor: a fresh forecast misses least
    assert table['cells'][0]['mean_miss_m'] < table['cells'][-1]['mean_miss_m']
    assert (tmp_path / 'cell_002' / mc.DROPS_FILE).is_file()
    assert mc.write_sweep_csv(table, tmp_path / 'sweep.csv').read_text().count('\n') == 4
    assert plot_sweep(table, tmp_path / 'line.png').stat().st_size > 20_000
    two = {**table, 'factors': ['a', 'b'], 'grid': [[0.0, 1.0, 2.0], [True]]}
    assert plot_sweep(two, tmp_path / 'map.png').stat().st_size > 20_000


@pytest.mark.parametrize('axes, message', [
    ([{'factor': 'gust', 'values': [1.0]}], "sweep.factors[0].factor = 'gust': unknown factor; "
                                            'allowed: sa, release_offset_m'),
    ([{'factor': 'scenario.turn_rate_deg_s', 'values': [1.0]}], 'unknown factor'),
    ([{'factor': 'scenario.guidance', 'values': [1.0]}], 'unknown factor'),
    ([{'factor': 'sa', 'values': [1.0], 'low': 0.0}], 'give either values or all of low, '
                                                     'high and count'),
    ([{'factor': 'sa', 'low': 0.0, 'high': 1.0}], 'give either values or all of low'),
    ([AGE, AGE], 'wind.forecast_age_h twice'),
    ([AGE, NAV, {'factor': 'sa', 'values': [0.0]}], 'sweep.factors'),
])
def test_bad_sweeps_are_refused_naming_the_field(axes, message):
    with pytest.raises(mc.MonteCarloError, match=message.replace('[', r'\[').replace('(', r'\(')):
        swept(4, *axes)


def test_a_grid_value_outside_its_range_names_the_cell():
    cfg = swept(4, {'factor': 'turn_rate_deg_s', 'values': [1.0, 99.0]})
    with pytest.raises(mc.MonteCarloError, match=r'sweep cell turn_rate_deg_s = 99.0: '
                                                 r'factors.turn_rate_deg_s = 99.0: must be'):
        mc.sweep_cells(cfg)
