"""``agas drop`` as a user runs it: separate processes, JSON, reproducibility, bad input."""
from __future__ import annotations

import json

import pytest
import yaml

pytestmark = pytest.mark.ros
KEYS = {'miss_m', 'impact_enu_m', 'control_inputs', 'flight_time_s', 'sim_speedup'}


def parse_json(proc) -> dict:
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_drop_is_reproducible_and_equals_the_core(agas, tmp_path):
    first = parse_json(agas('drop', '--json', '--plot', str(tmp_path / 'drop.png')))
    assert KEYS <= set(first) and first['engine'] == 'graph'
    assert set(first['node_exit_codes'].values()) == {0}
    assert (tmp_path / 'drop.png').stat().st_size > 10_000
    second = parse_json(agas('drop', '--json'))
    core = parse_json(agas('drop', '--json', '--engine', 'core'))
    for other in (second, core):      # bit for bit (the JSON rounds to the millimetre)
        assert first['impact_enu_m'] == other['impact_enu_m']
        assert first['control_inputs'] == other['control_inputs']
        assert first['flight_time_s'] == other['flight_time_s']
    assert first['miss_m'] < 200.0


def write(tmp_path, doc) -> str:
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.mark.parametrize('doc, message', [
    ({'name': 'no schema'}, "schema: missing; must be 'agas.scenario/1'"),
    ({'schema': 'agas.scenario/1', 'canopy': 'T-11'},
     "canopy = 'T-11': must be one of 'C-9', 'G-12'"),
    ({'schema': 'agas.scenario/1', 'release': {'altitude_m': -10.0}},
     'release.altitude_m = -10.0: the release must be above the target'),
    ({'schema': 'agas.scenario/1', 'release': {'altitude_m': 4000.0},
      'wind': {'forecast': 'yuma_light_forecast', 'actual': 'yuma_light_actual'}},
     "wind.forecast: profile 'yuma_light_forecast' ends at 3000 m"),
    ({'schema': 'agas.scenario/1', 'wind': {'forecast': 'missing.yaml'}},
     'wind.forecast: wind profile'),
])
def test_bad_scenarios_exit_2_with_one_line(agas, tmp_path, doc, message):
    proc = agas('drop', '--scenario', write(tmp_path, doc), '--json')
    assert proc.returncode == 2
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert 'Traceback' not in proc.stderr and proc.stdout == ''


def test_a_node_refusing_its_parameters_stops_the_whole_graph(agas, tmp_path):
    doc = {'schema': 'agas.scenario/1', 'sensors': {'gps': {'model': 'sa', 'rate_hz': 2.5},
                                                   'compass': {'rate_hz': 2.5}}}
    proc = agas('drop', '--scenario', write(tmp_path, doc), '--timeout', '60')
    assert proc.returncode == 2, proc.stderr
    # a lifecycle node: the configure transition fails with the node's one-line reason
    assert 'gps_node: configure failed' in proc.stderr and 'rate_hz' in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert 'Traceback' not in proc.stderr


def test_missing_scenario_file(agas, tmp_path):
    proc = agas('drop', '--scenario', str(tmp_path / 'nope.yaml'))
    assert proc.returncode == 2 and 'cannot read' in proc.stderr
    assert json.dumps({}) not in proc.stdout
