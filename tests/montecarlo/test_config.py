"""Monte Carlo configs: the paper study's defaults and clear errors naming the field."""
from __future__ import annotations

import copy

import pytest
import yaml

from agas_guidance import montecarlo as mc

PAPER = yaml.safe_load(mc.default_config_path().read_text(encoding='utf-8'))


def doc(**changes):
    d = copy.deepcopy(PAPER)
    for dotted, value in changes.items():
        node = d
        *path, last = dotted.split('__')
        for part in path:
            node = node.setdefault(part, {})
        node[last] = value
    return d


def test_the_paper_study_randomises_the_six_factors():
    cfg = mc.load_config(mc.default_config_path())
    assert (cfg.name, cfg.runs, cfg.seed) == ('paper', 600, 2001)
    assert set(cfg.factors) | {'wind'} == set(mc.FACTORS)
    assert all(cfg.factors[f].random for f in cfg.factors)
    assert cfg.wind['forecast_age_h'].random
    turn = cfg.factors['turn_rate_deg_s']
    assert (turn.kind, turn.a, turn.b) == ('normal', 1.8, 1.0)          # the paper's N(1.8, 1)
    bias = cfg.factors['compass_bias_deg']
    assert (bias.kind, bias.a, bias.b) == ('uniform', -2.0, 2.0)
    age = cfg.wind['forecast_age_h']
    assert (age.a, age.b) == (0.0, 6.0)                                  # up to 6 h old
    base = cfg.base
    assert base.navigation == 'raw' and base.gas_budget_inputs == 25 and not base.enforce_budget
    assert mc.config_from_dict(cfg.to_doc()).to_doc() == cfg.to_doc()


def test_overrides_and_omitted_factors():
    cfg = mc.config_from_dict(PAPER, runs=7, seed=11, navigation='kalman')
    assert (cfg.runs, cfg.seed, cfg.base.navigation) == (7, 11, 'kalman')
    bare = mc.config_from_dict({'schema': mc.SCHEMA})
    assert bare.runs == 600 and not bare.wind['forecast_age_h'].random
    assert bare.factors['sa'].to_doc() == 0.0 and bare.factors['turn_rate_deg_s'].random
    assert bare.factors['release_altitude_m'].a == bare.base.release_altitude_m


@pytest.mark.parametrize('runs', [0, -5, 1.5, True, 'many', 2_000_000])
def test_runs_out_of_range_are_refused(runs):
    message = r'runs = .*: must be an integer in \[1, 1000000\]'
    with pytest.raises(mc.MonteCarloError, match=message):
        mc.config_from_dict(doc(runs=runs))
    with pytest.raises(mc.MonteCarloError, match=message):
        mc.config_from_dict(PAPER, runs=runs)


@pytest.mark.parametrize('changes, message', [
    ({'factors__wind_speed': 3.0}, "unknown field 'factors.wind_speed'; allowed: wind, sa"),
    ({'factors__wind__gusts': 1.0}, "unknown field 'factors.wind.gusts'; allowed: "
                                    'surface_speed_mps'),
    ({'factors__turn_rate_deg_s': {'dist': 'normal', 'mean': 1.8, 'sigma': -1.0}},
     r'factors.turn_rate_deg_s.sigma = -1.0: must be a number >= 0 \(the spread must not be '
     r'negative\)'),
    ({'factors__release_altitude_m': {'dist': 'uniform', 'low': 2600.0, 'high': 1800.0}},
     'factors.release_altitude_m: high = 1800 < low = 2600; the spread must not be '
     'negative'),
    ({'factors__wind__forecast_age_h': {'dist': 'uniform', 'low': 6.0, 'high': 0.0}},
     'factors.wind.forecast_age_h: high = 0 < low = 6'),
    ({'factors__sa': {'dist': 'bernoulli', 'p': 1.5}}, r'factors.sa.p = 1.5: must be a number in '
                                                      r'\[0, 1\]'),
    ({'factors__sa': {'dist': 'poisson', 'lam': 1}},
     "factors.sa.dist = 'poisson': must be one of 'constant', 'uniform', 'normal', 'bernoulli'"),
    ({'factors__sa': {'dist': 'normal', 'mean': 0.5}}, 'factors.sa.sigma: missing; must be a '
                                                       'number >= 0'),
    ({'factors__compass_bias_deg': {'dist': 'uniform', 'low': -3.0, 'high': 3.0}},
     r'factors.compass_bias_deg.low = -3.0: must be a number in \[-2, 2\] deg'),
    ({'factors__release_altitude_m': {'dist': 'uniform', 'low': 2000.0, 'high': 3500.0}},
     r'factors.release_altitude_m.high = 3500: must be a number in \[100, 3000\] m'),
    ({'factors__turn_rate_deg_s': 'fast'}, r"factors.turn_rate_deg_s = 'fast': must be a number "
                                          r'in \[-30, 30\] deg/s or a distribution'),
    ({'factors__wind__step_m': 70.0}, r'factors.wind.step_m = 70: must be in \[10, top_m/2\] m, '
                                      'dividing top_m'),
    ({'scenario__turn_rate_deg_s': 2.0}, 'scenario.turn_rate_deg_s is set per drop by '
                                         'factor turn_rate_deg_s'),
    ({'scenario__wind': {'forecast': 'calm'}}, 'scenario.wind is set per drop'),
    ({'scenario__canopy': 'T-11'}, "scenario.canopy = 'T-11': must be one of 'C-9', 'G-12'"),
    ({'schema': 'agas.montecarlo/0'}, "schema = 'agas.montecarlo/0': must be "
                                      "'agas.montecarlo/1'"),
    ({'factor': {}}, "unknown field 'factor'; allowed: schema, name, runs"),
])
def test_bad_configs_name_the_field(changes, message):
    with pytest.raises(mc.MonteCarloError, match=message) as err:
        mc.config_from_dict(doc(**changes))
    assert '\n' not in str(err.value)


def test_config_files_report_their_path(tmp_path):
    path = tmp_path / 'mc.yaml'
    path.write_text(yaml.safe_dump(doc(factors__sa={'dist': 'bernoulli', 'p': -0.1})))
    with pytest.raises(mc.MonteCarloError, match=rf'config {path}: factors.sa.p = -0.1'):
        mc.load_config(path)
    with pytest.raises(mc.MonteCarloError, match='cannot read'):
        mc.load_config(tmp_path / 'missing.yaml')


def test_the_harder_config_loads_and_is_harder():
    path = mc.default_config_path().with_name('montecarlo_harder.yaml')
    hard, paper = mc.load_config(path), mc.load_config(mc.default_config_path())
    assert hard.runs == paper.runs and hard.seed == paper.seed
    assert hard.factors['turn_rate_deg_s'].mean > paper.factors['turn_rate_deg_s'].mean
    assert hard.factors['sa'].mean > paper.factors['sa'].mean
