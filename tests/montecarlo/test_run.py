"""Running a Monte Carlo: chunking and workers, statistics, sensitivity, plots, the paper."""
from __future__ import annotations

import numpy as np
import pytest

from agas_guidance import montecarlo as mc
from agas_guidance.montecarlo.plots import plot_montecarlo
from mc_helpers import PAPER, short


@pytest.fixture(scope='module')
def small():
    return mc.run_montecarlo(short(40))


def test_results_do_not_depend_on_chunks_or_workers(small):
    cfg = small.config
    for r in (mc.run_montecarlo(cfg, chunk_size=7), mc.run_montecarlo(cfg, workers=2),
              mc.run_montecarlo(cfg, workers=3, chunk_size=9)):
        for name in ('seeds', 'impact_enu_m', 'miss_m', 'control_inputs', 'flight_time_s',
                     'forecast_error_mps'):
            assert np.array_equal(getattr(r, name), getattr(small, name)), name
        assert all(np.array_equal(r.values[c], small.values[c]) for c in mc.VALUE_COLUMNS)


def test_chunks_share_the_work():
    assert [len(c) for c in mc.chunks_of(600, 2)] == [400, 200]      # main process: 2 shares
    assert [len(c) for c in mc.chunks_of(600, 1)] == [600]
    big = mc.chunks_of(10_000, 2)
    assert max(map(len, big)) <= mc.MAX_CHUNK and sum(map(len, big)) == 10_000
    assert [c.start for c in big[1:]] == [c.stop for c in big[:-1]]
    with pytest.raises(ValueError, match='workers'):
        mc.run_montecarlo(short(2), workers=0)


def test_summary_statistics(small):
    s = mc.summarize(small)
    assert {'cep_m', 'mean_miss_m', 'p95_miss_m', 'mean_inputs', 'max_inputs',
            'frac_over_budget', 'runs', 'seed', 'wall_s'} <= set(s)
    assert s['runs'] == 40 and s['seed'] == 5
    assert s['cep_m'] == pytest.approx(np.median(small.miss_m))
    assert s['p95_miss_m'] >= s['p90_miss_m'] >= s['cep_m']
    assert s['max_inputs'] == small.control_inputs.max()
    assert s['frac_over_budget'] == pytest.approx((small.control_inputs > 25).mean())
    assert s['by_sa']['on']['runs'] + s['by_sa']['off']['runs'] == 40
    assert sum(b['runs'] for b in s['by_forecast_age']) == 40
    assert [b['age_h'] for b in s['by_forecast_age']] == [[h, h + 1.0] for h in range(6)]
    rows = {row['factor'] for row in s['sensitivity']}
    assert rows == set(mc.FACTORS)
    assert all(-1.0 <= row['spearman_rho'] <= 1.0 and 0.0 <= row['effect_size'] <= 1.0
               for row in s['sensitivity'])


def test_sensitivity_finds_a_planted_effect():
    r = mc.run_montecarlo(short(40))
    x = r.values['turn_rate_deg_s']
    r.miss_m = 5.0 + 100.0 * np.abs(x)                      # planted: the miss is the turn rate
    rows = {row['variable']: row for row in mc.sensitivity(r)}
    turn = rows['|turn rate| deg/s']
    assert turn['spearman_rho'] > 0.8 and turn['effect_size'] > 0.7
    assert max(row['effect_size'] for name, row in rows.items() if name != turn['variable']) \
        < 0.3


def test_one_at_a_time_freezes_each_random_factor():
    rows = mc.one_at_a_time(short(12))
    assert [row['frozen'] for row in rows] == ['none', *mc.FACTORS]
    full = mc.run_montecarlo(short(12))
    assert rows[0]['cep_m'] == pytest.approx(np.median(full.miss_m))


def test_the_four_panel_figure(small, tmp_path):
    tracks = mc.sample_tracks(small.config, small)
    assert 2 <= len(tracks) <= 4
    for tr in tracks:
        assert tr['track'][0, 2] == pytest.approx(small.values['release_altitude_m'][
            tr['index']], abs=1e-6) and tr['track'][-1, 2] == 0.0
        assert tr['miss_m'] == pytest.approx(small.miss_m[tr['index']])
    path = plot_montecarlo(small, tracks, tmp_path / 'mc.png')
    assert path.stat().st_size > 50_000


def test_kalman_navigation_flies_the_same_drops_differently(small):
    kalman = mc.run_montecarlo(mc.config_from_dict(small.config.to_doc(), navigation='kalman'))
    assert np.array_equal(kalman.seeds, small.seeds)
    assert np.array_equal(kalman.values['sa'], small.values['sa'])
    assert not np.array_equal(kalman.miss_m, small.miss_m)


def test_the_paper_figures_at_a_quarter_of_the_runs():
    """150 of the 600 drops of the default config: the paper's CEP 64 m, mean miss 94 m,
    inputs 15 on average, 33 at most, within the issue's tolerances widened for the smaller
    sample (the full 600: docs/montecarlo.md)."""
    r = mc.run_montecarlo(mc.config_from_dict(PAPER.to_doc(), runs=150), workers=2)
    s = mc.summarize(r)
    assert 0.75 * 64.0 <= s['cep_m'] <= 1.25 * 64.0
    assert 0.7 * 94.2 <= s['mean_miss_m'] <= 1.3 * 94.2
    assert 0.7 * 15 <= s['mean_inputs'] <= 1.3 * 15
    assert 0.6 * 33 <= s['max_inputs'] <= 1.3 * 33
    assert s['frac_over_budget'] < 0.1
