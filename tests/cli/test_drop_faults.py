"""Faults through the node graph, each drop its own processes (``agas drop``): nodes SIGKILLed
and respawned (``--kill NODE@T --respawn``), a dead dynamics node, lost messages, and the
scenario's actuator and compass faults (docs/faults.md)."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.ros
#: Stated bound on the miss of a drop whose node was killed and respawned, from the same
#: seed's fault-free drop, m. A restarted node rebuilds its state from the graph (the plant's
#: latched actuator state, the sensors' error models stepped from the release, the plan from
#: its parameters) and the plant waits for it, so the drop measured here is the fault-free
#: one: 0.000 m (default scenario, seed 1; guidance killed at 30 % of the descent).
RESPAWN_MISS_BOUND_M = 5.0
BUDGET = 25


def run_json(agas, *args) -> dict:
    proc = agas('drop', '--json', *args, timeout=300.0)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.fixture(scope='module')
def fault_free():
    """The default drop in the batch engine (bit for bit the graph's: docs/architecture.md)."""
    import subprocess
    import shutil
    out = subprocess.run([shutil.which('agas'), 'drop', '--json', '--engine', 'core'],
                         capture_output=True, text=True, timeout=120, check=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize('node', ['guidance_node', 'pma_node', 'gps_node'])
def test_a_killed_node_is_respawned_and_the_drop_lands_as_without_the_fault(
        agas, fault_free, node):
    t = round(0.3 * fault_free['flight_time_s'], 1)          # 30 % of the descent
    r = run_json(agas, '--respawn', '--kill', f'{node}@{t}')
    assert [k['node'] for k in r['killed']] == [node] and r['killed'][0]['t_s'] >= t
    assert r['respawns'] == {node: 1}
    assert r['control_inputs'] <= BUDGET
    gap = np.linalg.norm(np.subtract(r['impact_enu_m'], fault_free['impact_enu_m']))
    assert gap <= RESPAWN_MISS_BOUND_M, (node, gap)
    assert abs(r['miss_m'] - fault_free['miss_m']) <= RESPAWN_MISS_BOUND_M
    assert r['control_inputs'] == fault_free['control_inputs']
    assert set(r['node_exit_codes'].values()) == {0}


def test_a_killed_node_without_respawn_ends_the_drop_with_one_line(agas):
    proc = agas('drop', '--kill', 'guidance_node@20', timeout=300.0)
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and 'guidance_node was killed (signal 9)' in lines[0], proc.stderr


def test_a_dead_dynamics_node_ends_the_drop_and_leaves_a_readable_bag(agas, tmp_path):
    bag = tmp_path / 'bag'
    # Paced at 20x real time, so that the bound below checks where the bag ends, not how fast
    # the launcher reacts (1 s of sim time is 50 ms of wall time here, 7 ms unpaced).
    proc = agas('drop', '--respawn', '--kill', 'dynamics_node@40', '--bag', str(bag),
                '--rate', '20', timeout=300.0)
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and 'dynamics_node was killed' in lines[0]
    assert 'cannot be respawned' in lines[0] and 'Traceback' not in proc.stderr
    info = agas('bag', 'info', str(bag), '--json')     # closed: metadata written
    assert info.returncode == 0, info.stderr
    doc = json.loads(info.stdout)
    assert doc['messages'] > 100
    assert 39.0 <= doc['duration_s'] <= 41.0


def test_bad_kill_requests_are_usage_errors(agas):
    for args in (('--kill', 'nobody@3'), ('--kill', 'gps_node@soon'),
                 ('--kill', 'bag_recorder@3'), ('--engine', 'core', '--respawn')):
        proc = agas('drop', *args)
        assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, args


def _scenario(tmp_path, faults) -> str:
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump({'schema': 'agas.scenario/1', 'name': 'faulty', 'seed': 1,
                                    'wind': {'forecast': 'yuma_shear_forecast',
                                             'actual': 'yuma_shear_actual'},
                                    'faults': faults}))
    return str(path)


def test_lost_messages_are_absorbed_by_the_lock_step(agas, tmp_path, fault_free):
    """Every publication on these topics is lost with probability 0.2-0.3, re-sends included:
    the re-sends of the lock-step bring every epoch through, and the drop lands where the
    fault-free drop lands."""
    loss = [{'topic': '/gps/fix', 'p': 0.3}, {'topic': '/pma/command', 'p': 0.2},
            {'topic': '/pma/state', 'p': 0.2}, {'topic': '/sim/truth', 'p': 0.2}]
    clean = run_json(agas, '--scenario', _scenario(tmp_path, {}), '--engine', 'core')
    lossy = run_json(agas, '--scenario', _scenario(tmp_path, {'message_loss': loss}))
    gap = np.linalg.norm(np.subtract(lossy['impact_enu_m'], clean['impact_enu_m']))
    assert gap < 1.0 and lossy['control_inputs'] == clean['control_inputs']


def test_actuator_and_compass_faults_fly_the_same_in_the_graph_and_the_core(agas, tmp_path):
    faults = {'stuck_riser': {'riser': 0, 'start_s': 87.5},
              'gas_leak': {'rate_inputs_per_s': 0.05},
              'compass_bias_jump': {'start_s': 50.0, 'size_deg': 15.0}}
    path = _scenario(tmp_path, faults)
    graph = run_json(agas, '--scenario', path)
    core = run_json(agas, '--scenario', path, '--engine', 'core')
    gap = np.linalg.norm(np.subtract(graph['impact_enu_m'], core['impact_enu_m']))
    assert gap < 1.0 and graph['control_inputs'] == core['control_inputs']


def test_a_killed_recorder_does_not_end_the_drop_and_its_bag_is_recovered(agas, tmp_path,
                                                                          fault_free):
    bag = tmp_path / 'bag'
    # The recorder makes its data durable every flush_period_s (0.1 s) of wall time, so a
    # SIGKILL loses at most that: paced at 40x real time, 4 s of sim time a period (unpaced
    # the graph runs at ~140x, 14 s a period, and the bound below would measure its speed)
    r = run_json(agas, '--bag', str(bag), '--kill', 'bag_recorder@40', '--rate', '40')
    assert [k['node'] for k in r['killed']] == ['bag_recorder']
    assert r['miss_m'] == pytest.approx(fault_free['miss_m'], abs=1.0)
    rec = agas('bag', 'recover', str(bag), '--json')
    assert rec.returncode == 0, rec.stderr
    assert not json.loads(rec.stdout)['intact']
    info = json.loads(agas('bag', 'info', str(bag), '--json').stdout)
    assert info['messages'] > 100 and 30.0 <= info['duration_s'] <= 41.0
