"""Predicted-impact guidance: the prediction is the plant's own trajectory, a vent moves the
impact the way its riser points, the price and the gas limit decide, and the law flies the
same drop alone and in a batch."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from agas_guidance.batch_engine import run_drops
from agas_guidance.pip import PipParams, predict_impacts
from agas_guidance.wind_estimation import WindEstimator, WindEstimatorParams
from agas_sim.core import pma
from agas_sim.core.canopy import get_canopy
from agas_sim.core.dynamics import PlantParams, PlantState
from agas_sim.core.plant import PlantConfig, make_plant
from agas_sim.core.wind import WindProfile, WindTable

C9 = get_canopy('C-9')
SHEAR = WindProfile(np.array([0.0, 1000.0, 3000.0]), np.array([2.0, 5.0, 6.0]),
                    np.array([-1.0, 1.0, 3.0]))


def _setup(turn_rate=0.0):
    plant = make_plant([PlantConfig(C9, C9.payload_kg, SHEAR, (0.0, 0.0, 1200.0), 0.3,
                                    turn_rate)], pma.PmaParams(), 50_000_000)
    params = PlantParams.stack([PlantParams.from_canopy(C9, C9.payload_kg, 0.0)])
    est = WindEstimator(WindEstimatorParams(), WindTable([SHEAR]), params, 1.0, 3000.0)
    return plant, params, est


def _predict(plant, params, est, risers, holds, turn_rate=0.0, contraction=None):
    s = plant.state
    state = PlantState(pos=s.pos.copy(), vel=s.vel.copy(), yaw=s.yaw.copy())
    return predict_impacts(params, state, np.array([turn_rate]), risers, holds, est, 1.0,
                           contraction)[0]


def test_neutral_prediction_is_the_plants_uncontrolled_impact():
    plant, params, est = _setup()
    predicted = _predict(plant, params, est, np.zeros((1, 4), bool), np.zeros(1))[0]
    plant.run_to_ground()
    drift = np.hypot(*plant.impact_pos[0, :2])                      # ~630 m
    # the apparent-mass lag through the shear (~4 m here) is in the prediction
    assert np.hypot(*(predicted - plant.impact_pos[0, :2])) < 0.002 * drift


@pytest.mark.parametrize('turn_deg_s', [0.0, 6.0])
@pytest.mark.parametrize('hold_s', [3.0, 12.0])
def test_a_held_vent_moves_the_impact_as_the_plant_does(turn_deg_s, hold_s):
    turn = np.radians(turn_deg_s)
    plant, params, est = _setup(turn)
    risers = np.array([[False] * 4, [True, False, False, False]])
    pred = _predict(plant, params, est, risers, np.array([0.0, hold_s]), turn)
    plant.command(np.array([[True, False, False, False]]))
    for _ in range(int(round(hold_s / 0.05))):         # vented for the hold (50 ms steps)
        plant.step()
    plant.command(np.zeros((1, 4), bool))
    plant.run_to_ground()
    shift_true = plant.impact_pos[0, :2] - plant_uncontrolled_impact(turn)
    shift_pred = pred[1] - pred[0]
    assert np.hypot(*shift_pred) > 2.0 * hold_s
    # valve lags and apparent mass in the prediction: within a few % of a 8-40 m shift
    assert np.hypot(*(shift_pred - shift_true)) < 0.03 * np.hypot(*shift_true) + 0.3


@pytest.mark.parametrize('more_s', [0.0, 5.0])
def test_a_vent_under_way_is_predicted_from_the_valves_contraction(more_s):
    """Re-deciding inside a hold: 'cancel now' (neutral, more_s = 0) and 'continue for
    more_s' start from the valve already venting, as the plant's actuators do."""
    plant, params, est = _setup()
    vent = np.array([[True, False, False, False]])
    plant.command(vent)
    for _ in range(int(round(2.0 / 0.05))):            # vented for 2 s already
        plant.step()
    contraction = np.exp(-2.0 / pma.VENT_TIME_CONSTANT_S) ** np.array([[1.0, 0, 0, 0]])
    risers = np.array([vent[0] & (more_s > 0)])
    cold = _predict(plant, params, est, risers, np.array([more_s]))[0]
    pred = _predict(plant, params, est, risers, np.array([more_s]), contraction=contraction)[0]
    for _ in range(int(round(more_s / 0.05))):
        plant.step()
    plant.command(np.zeros((1, 4), bool))
    plant.run_to_ground()
    truth = plant.impact_pos[0, :2]
    # from every riser pressurised the prediction misses the vent under way by metres
    assert np.hypot(*(pred - truth)) < 0.5
    assert np.hypot(*(cold - truth)) > 4.0 * np.hypot(*(pred - truth))


def plant_uncontrolled_impact(turn):
    plant, _, _ = _setup(turn)
    plant.run_to_ground()
    return plant.impact_pos[0, :2]


@pytest.fixture(scope='module')
def stale():
    import yaml

    from agas_guidance.montecarlo import config_from_dict, default_config_path, sample_drops
    doc = yaml.safe_load(open(default_config_path()))
    doc['runs'] = 6
    config = config_from_dict(doc, law='pip')
    return [d.scenario for d in sample_drops(config, range(6))]


def test_pip_batch_equals_single_drops_bit_for_bit(stale):
    batch = run_drops(stale[:3])
    for i, s in enumerate(stale[:3]):
        one = run_drops([s])
        assert np.array_equal(one.impact_enu_m[0], batch.impact_enu_m[i])
        assert one.control_inputs[0] == batch.control_inputs[i]


def test_the_price_decides_and_the_gas_is_a_hard_limit(stale):
    cheap = run_drops([replace(s, input_price_m=2.0) for s in stale])
    dear = run_drops([replace(s, input_price_m=10000.0) for s in stale])
    tight = run_drops([replace(s, input_price_m=0.0, gas_budget_inputs=5) for s in stale])
    assert dear.control_inputs.max() == 0
    assert cheap.control_inputs.min() > 0
    assert tight.control_inputs.max() <= 5


def test_pip_hits_closer_than_drifting(stale):
    pip = run_drops(stale)
    off = run_drops([replace(s, guidance_enabled=False) for s in stale])
    assert np.median(pip.miss_m) < 0.5 * np.median(off.miss_m)
    assert pip.control_inputs.max() <= 25


@pytest.mark.parametrize('kw, field', [({'input_price_m': -1.0}, 'input_price_m'),
                                       ({'hold_times_s': (2.5,)}, 'hold_times_s')])
def test_bad_law_constants_name_the_field(kw, field):
    with pytest.raises(ValueError, match=field):
        PipParams(**kw)


def _vent_runs(vent):
    """Lengths (epochs) of the runs of consecutive epochs each riser of a drop's vent record
    (epochs, 4) is commanded vented."""
    runs = []
    for riser in vent.T:
        edges = np.diff(np.concatenate([[0], riser.astype(int), [0]]))
        runs += list(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1))
    return np.array(runs)


def test_the_law_re_decides_inside_a_hold(stale):
    """Re-deciding at every epoch: a vent runs past its 8 s hold when the law chooses the same
    riser again (free: no new input), which a law holding each action to its end for 8
    epochs of 1 s could only do at a new input's price."""
    r = run_drops(stale, record=True)
    vent = r.log.arrays()['vent']                       # (n, epochs, 4)
    runs = np.concatenate([_vent_runs(v) for v in vent])
    hold = round(PipParams().hold_times_s[0])
    assert PipParams().hold_times_s == (8.0,)
    assert np.mean(runs > 2 * hold) > 0.2
    assert r.control_inputs.sum() < runs.sum() / hold
