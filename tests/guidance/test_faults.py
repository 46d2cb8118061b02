"""Faults as scenario data (docs/faults.md): stuck riser, gas leak, compass bias jump, message
loss, in the pure core; the Monte Carlo draws them per drop and reports the CEP per kind."""
from __future__ import annotations

import re
from importlib import resources

import numpy as np
import pytest
import yaml

from agas_guidance import tracking
from agas_guidance.batch_engine import run_drops
from agas_guidance.control import around_stuck, stuck_risers
from agas_guidance.montecarlo import config_from_dict, run_montecarlo
from agas_guidance.montecarlo.config import default_config_path
from agas_guidance.montecarlo.drops import sample_drops
from agas_guidance.montecarlo.statistics import summarize
from agas_guidance.scenario import ScenarioError, scenario_from_dict
from agas_sim.core import pma

SCENARIOS = resources.files('agas_guidance') / 'data' / 'scenarios'
DEFAULT = yaml.safe_load((SCENARIOS / 'default.yaml').read_text(encoding='utf-8'))
SEEDS = range(1, 25)
#: Bounds stated for the faulty drops of the default scenario (seeds 1-24), m. Measured
#: (batch engine, 2026-12): fault-free CEP 29 m, unguided CEP 189 m; riser A stuck pressurised
#: from the release 65 m (the canopy must turn until another riser points at the plan).
STUCK_CEP_BOUND_M = 100.0
UNGUIDED_CEP_M = 189.0


def drops(faults: dict, seeds=SEEDS, **extra):
    return run_drops([scenario_from_dict({**DEFAULT, **extra, 'faults': faults},
                                         base_dir=SCENARIOS, seed=s) for s in seeds],
                     record=True)


@pytest.fixture(scope='module')
def fault_free():
    return drops({})


def test_a_scenario_refuses_a_bad_fault_naming_the_field():
    for faults, field in (({'stuck_riser': {'riser': 4}}, 'faults.stuck_riser.riser'),
                          ({'gas_leak': {'rate_inputs_per_s': -1.0}},
                           'faults.gas_leak.rate_inputs_per_s'),
                          ({'message_loss': [{'topic': '/nope', 'p': 0.1}]},
                           'faults.message_loss[0].topic'),
                          ({'message_loss': [{'topic': '/gps/fix', 'p': 1.0}]},
                           'faults.message_loss[0].p')):
        with pytest.raises(ScenarioError, match=re.escape(field)):
            scenario_from_dict({**DEFAULT, 'faults': faults}, base_dir=SCENARIOS)


def test_no_faults_is_the_drop_without_a_faults_block(fault_free):
    same = drops({'stuck_riser': None, 'gas_leak': None, 'message_loss': []})
    assert np.array_equal(same.impact_enu_m, fault_free.impact_enu_m)


def test_a_stuck_valve_neither_vents_nor_repressurises_nor_obeys_the_watchdog():
    faults = pma.PmaFaults(np.array([[np.inf, 2.0, np.inf, np.inf]]), np.zeros(1), np.zeros(1))
    params = pma.PmaParams()
    s = pma.initial_state(1, 0.0, faults)
    s, _, _ = pma.apply_command(s, params, 1.0, np.array([[True, True, False, False]]), 3.0)
    assert s.vented.tolist() == [[True, True, False, False]]          # B vented before 2 s
    s, _, _ = pma.apply_command(s, params, 2.0, np.array([[False, False, True, True]]), 3.0)
    assert s.vented.tolist() == [[False, True, True, True]]           # B stuck vented
    vented, contraction = pma.at_time(s, params, 10.0)                # watchdog at 5 s fired
    assert vented.tolist() == [[False, True, False, False]]
    assert contraction[0, 1] < 0.01 and contraction[0, 0] > 0.99


def test_a_leak_shrinks_the_gas_budget_at_its_rate():
    faults = pma.PmaFaults(np.full((1, 4), np.inf), np.array([0.5]), np.array([10.0]))
    params = pma.PmaParams(gas_budget_inputs=10)
    s = pma.initial_state(1, 0.0, faults)
    s, _, _ = pma.apply_command(s, params, 10.0, np.array([[True, False, False, False]]))
    assert pma.inputs_remaining(s, params).tolist() == [9]
    s, _, _ = pma.apply_command(s, params, 17.0, np.array([[False, False, False, False]]))
    assert pma.inputs_remaining(s, params).tolist() == [5]            # 10 - 3.5 leaked - 1
    s, status, refused = pma.apply_command(s, params, 40.0, np.array([[True] * 4]))
    assert refused.all() and status[0] == pma.STATUS_REFUSED_NO_GAS   # all gas leaked


def test_guidance_finds_a_stuck_riser_from_the_actuator_answer_and_cancels_it():
    commanded = np.array([[False, True, False, False], [True, False, False, False],
                          [True, False, False, False]])
    vented = np.array([[True, True, False, False], [False, False, False, False],
                       [False, False, False, False]])
    stuck = stuck_risers(commanded, vented, np.array([5, 5, 0]))
    # A stuck vented; A stuck pressurised (gas left); a vent refused for gas is no fault
    assert stuck.tolist() == [[True, False, False, False], [True, False, False, False],
                              [False] * 4]
    want = np.array([[False, True, False, False]])
    assert around_stuck(want, vented[:1], stuck[:1]).tolist() == [[True, True, True, False]]


def test_with_a_stuck_riser_the_drops_still_land_within_the_stated_bound(fault_free):
    for start in (0.0, 100.0):
        r = drops({'stuck_riser': {'riser': 0, 'start_s': start}})
        cep = float(np.median(r.miss_m))
        assert cep < STUCK_CEP_BOUND_M < UNGUIDED_CEP_M, (start, cep)
        assert (r.control_inputs <= 25).all()
        if start == 0.0:    # stuck pressurised: found when first commanded, then left alone
            assert (r.log.arrays()['vent'][:, :, 0].sum(axis=1) <= 1).all()


def test_guidance_steers_against_a_riser_stuck_vented(fault_free):
    """Seed 2 vents A first at 87 s: stuck from 87.5 s, A stays vented to the ground. The
    first command to pressurise it (141 s) shows it stuck; from then on guidance leaves it
    vented and vents C against it whenever it does not want A's drive."""
    f = {'stuck_riser': {'riser': 0, 'start_s': 87.5}}
    r = drops(f, seeds=[2])
    log = r.log.arrays()
    flying = log['flying'][0]
    vent = log['vent'][0]
    released = np.flatnonzero((log['t_s'] > 87.5) & ~vent[:, 0])
    assert released.size and log['t_s'][released[0]] == pytest.approx(141.0)
    after = vent[released[0] + 1:][flying[released[0] + 1:]]
    assert after[:, 0].all()                                   # known stuck: left vented
    assert after[:, 2].any()                                   # C cancels it at times
    original = tracking.stuck_risers
    try:
        tracking.stuck_risers = lambda c, v, rem: np.zeros_like(v)
        blind = drops(f, seeds=[2])
    finally:
        tracking.stuck_risers = original
    assert r.miss_m[0] < blind.miss_m[0]                       # 7.5 m vs 33.2 m


def test_a_compass_bias_jump_shifts_the_heading_from_its_time_on(fault_free):
    r = drops({'compass_bias_jump': {'start_s': 60.0, 'size_deg': 20.0}}, seeds=[1])
    base = drops({}, seeds=[1])
    before = r.log.arrays()['t_s'] < 60.0
    assert np.array_equal(r.log.arrays()['vent'][0][before],
                          base.log.arrays()['vent'][0][before])
    assert not np.array_equal(r.impact_enu_m, base.impact_enu_m)


def test_message_loss_leaves_the_batch_drop_as_it_is(fault_free):
    """The lock-step re-sends absorb lost messages in the graph (tests/ros/test_faults_graph),
    so the batch engine, which has no messages, flies the fault-free drop."""
    r = drops({'message_loss': [{'topic': '/gps/fix', 'p': 0.5}]})
    assert np.array_equal(r.impact_enu_m, fault_free.impact_enu_m)


def _faulty_study(runs: int) -> dict:
    doc = yaml.safe_load(default_config_path().read_text(encoding='utf-8'))
    doc['runs'] = runs
    doc['faults'] = {
        'stuck_riser': {'p': 0.2, 'start_s': {'dist': 'uniform', 'low': 0, 'high': 200}},
        'gas_leak': {'p': 0.2, 'rate_inputs_per_s': {'dist': 'uniform', 'low': 0.02,
                                                     'high': 0.2}},
        'compass_bias_jump': {'p': 0.2, 'size_deg': {'dist': 'normal', 'mean': 0,
                                                     'sigma': 20}},
        'gps_outage': {'p': 0.2, 'duration_s': 60.0}}
    return doc


def test_a_monte_carlo_draws_faults_per_drop_and_reports_the_cep_per_kind():
    doc = _faulty_study(60)
    config = config_from_dict(doc)
    plain = config_from_dict({k: v for k, v in doc.items() if k != 'faults'})
    faulty, clean = sample_drops(config, range(60)), sample_drops(plain, range(60))
    kinds = {d.fault for d in faulty}
    assert kinds == {'none', 'stuck_riser', 'gas_leak', 'compass_bias_jump', 'gps_outage'}
    for a, b in zip(faulty, clean, strict=True):       # the factor draws do not change
        assert a.values == b.values
        assert (a.scenario.gps_outage is not None) == (a.fault == 'gps_outage')
    summary = summarize(run_montecarlo(config))
    by = summary['by_fault']
    assert set(by) == kinds and sum(v['runs'] for v in by.values()) == 60
    assert all(v['cep_m'] > 0 for v in by.values())
    assert 'by_fault' not in summarize(run_montecarlo(config_from_dict(
        {**doc, 'runs': 5, 'faults': {}})))


def test_monte_carlo_fault_probabilities_sum_to_at_most_one():
    from agas_guidance.montecarlo import MonteCarloError
    doc = _faulty_study(10)
    doc['faults']['gas_leak']['p'] = 0.5
    with pytest.raises(MonteCarloError, match='sum to 1.1'):
        config_from_dict(doc)
    doc = _faulty_study(10)
    doc['scenario'] = {'faults': {'gas_leak': {'rate_inputs_per_s': 1.0}}}
    with pytest.raises(MonteCarloError, match='scenario.faults is set per drop'):
        config_from_dict(doc)
