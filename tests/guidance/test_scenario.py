"""Scenario files: defaults, seeded draws, and clear errors naming the field."""
from __future__ import annotations

import math
from importlib import resources

import pytest
import yaml

from agas_guidance.scenario import ScenarioError, load_scenario, scenario_from_dict

SCENARIOS = resources.files('agas_guidance') / 'data' / 'scenarios'


def test_every_shipped_scenario_loads():
    names = sorted(p.name for p in SCENARIOS.iterdir() if p.name.endswith('.yaml'))
    assert 'default.yaml' in names and len(names) >= 3
    for name in names:
        with resources.as_file(SCENARIOS / name) as path:
            s = load_scenario(path)
        assert s.release_altitude_m > 0 and s.forecast.top_m >= s.release_altitude_m


def test_seed_fixes_the_draws_and_explicit_values_win():
    doc = {'schema': 'agas.scenario/1'}
    a, b, c = (scenario_from_dict(doc, seed=s) for s in (7, 7, 8))
    assert (a.turn_rate_deg_s, a.compass_bias_deg, a.initial_yaw_rad) == \
        (b.turn_rate_deg_s, b.compass_bias_deg, b.initial_yaw_rad)
    assert a.turn_rate_deg_s != c.turn_rate_deg_s
    assert abs(a.compass_bias_deg) <= 2.0 and -math.pi <= a.initial_yaw_rad <= math.pi
    fixed = scenario_from_dict({**doc, 'turn_rate_deg_s': 2.5,
                                'sensors': {'compass': {'bias_deg': -1.0}}}, seed=7)
    assert fixed.turn_rate_deg_s == 2.5 and fixed.compass_bias_deg == -1.0


def test_turn_rates_are_drawn_from_n_1_8_1():
    rates = [scenario_from_dict({'schema': 'agas.scenario/1'}, seed=s).turn_rate_deg_s
             for s in range(400)]
    mean = sum(rates) / len(rates)
    sd = math.sqrt(sum((r - mean) ** 2 for r in rates) / (len(rates) - 1))
    assert mean == pytest.approx(1.8, abs=0.15) and sd == pytest.approx(1.0, abs=0.12)


@pytest.mark.parametrize('doc, match', [
    ({'schema': 'agas.scenario/1', 'canopy': 'T-11'},
     r"canopy = 'T-11': must be one of 'C-9', 'G-12'"),
    ({'schema': 'agas.scenario/1', 'release': {'altitude_m': -20.0}},
     r'release.altitude_m = -20.0: the release must be above the target \(on the ground, 0 m\); '
     r'must be a number in \[100, 15000\] m'),
    ({'schema': 'agas.scenario/1', 'release': {'altitude_m': 4000.0},
      'wind': {'forecast': 'yuma_light_forecast', 'actual': 'calm'}},
     r"wind.forecast: profile 'yuma_light_forecast' ends at 3000 m, below the release at 4000"),
    ({'schema': 'agas.scenario/1', 'release': {'altitude_m': 150.0,
                                               'offset_enu_m': [0.0, 0.0, -60.0]}},
     r'release.offset_enu_m: release at 90 m is below the 100 m minimum'),
    ({'schema': 'agas.scenario/1', 'payload_kg': -5},
     r'payload_kg = -5: must be a number in \[0.1, 20000\] kg'),
    ({'schema': 'agas.scenario/1', 'seed': True}, r'seed = True: must be an integer in \[0, '),
    ({'schema': 'agas.scenario/1', 'sensors': {'gps': {'model': 'dgps'}}},
     r"sensors.gps.model = 'dgps': must be one of 'sa', 'no_sa', 'perfect'"),
    ({'schema': 'agas.scenario/1', 'guidance': {'navigation': 'ekf'}},
     r"guidance.navigation = 'ekf': must be one of 'raw', 'kalman'"),
    ({'schema': 'agas.scenario/1', 'guidance': {'law': 'mpc'}},
     r"guidance.law = 'mpc': must be one of 'bang_bang', 'pip'"),
    ({'schema': 'agas.scenario/1', 'guidance': {'input_price_m': -1.0}},
     r'guidance.input_price_m = -1.0: must be a number in \[0, 10000\] m'),
    ({'schema': 'agas.scenario/1', 'turbulence_w20_mps': 50.0},
     r'turbulence_w20_mps = 50.0: must be a number in \[0, 40\] m/s'),
    ({'schema': 'agas.scenario/1', 'guidance': {'cone_top_m': -5.0}},
     r'guidance.cone_top_m = -5.0: must be a number in \[1, 10000\] m'),
    ({'schema': 'agas.scenario/1', 'relase': {}},
     r"unknown field 'relase'; allowed: canopy, payload_kg, .*release"),
    ({'schema': 'agas.scenario/1', 'sensors': {'gps': {'rate': 2.0}}},
     r"unknown field 'sensors.gps.rate'; allowed: model, rate_hz, outage"),
    ({'schema': 'agas.scenario/1', 'target_enu_m': [1.0]},
     r'target_enu_m = \[1.0\]: must be a list of 2 numbers in \[-100000, 100000\] m'),
    ({'schema': 'agas.scenario/1', 'sensors': {'gps': {'outage': {'start_s': 5}}}},
     r'sensors.gps.outage.duration_s: missing; must be a number in \[0, 100000\] s'),
    ({'schema': 'agas.scenario/1', 'sensors': 'gps'},
     r"sensors = 'gps': must be a mapping of gps, compass"),
    ({'name': 'x'}, r"schema: missing; must be 'agas.scenario/1'"),
    ([1, 2], r'expected a mapping of canopy, .*schema; got \[1, 2\]'),
])
def test_bad_scenarios_name_the_field(doc, match):
    with pytest.raises(ScenarioError, match=match) as err:
        scenario_from_dict(doc)
    assert '\n' not in str(err.value)


def test_scenario_file_errors_name_the_file(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text(yaml.safe_dump({'schema': 'agas.scenario/1', 'seed': -1}))
    with pytest.raises(ScenarioError, match=rf'scenario {path}: seed = -1: must be an integer'):
        load_scenario(path)
    path.write_text('schema: [unclosed')
    with pytest.raises(ScenarioError, match='not valid YAML'):
        load_scenario(path)
    with pytest.raises(ScenarioError, match='cannot read'):
        load_scenario(tmp_path / 'missing.yaml')


def test_wind_files_are_found_next_to_the_scenario(tmp_path):
    (tmp_path / 'w.csv').write_text('altitude_m,east_mps,north_mps\n0,1,2\n3000,3,4\n')
    path = tmp_path / 's.yaml'
    path.write_text(yaml.safe_dump({'schema': 'agas.scenario/1',
                                    'wind': {'forecast': 'w.csv', 'actual': 'w.csv'}}))
    assert load_scenario(path).actual.east_mps.tolist() == [1.0, 3.0]
