"""Online wind estimation: the batched filter equals filterpy's, it finds the wind a drifting
and a steered canopy fly in, and the forecast-error correction fades as stated."""
from __future__ import annotations

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from agas_guidance.wind_estimation import (WindEstimator, WindEstimatorParams,
                                           air_velocity_en, lag_time_s)
from agas_sim.core import pma
from agas_sim.core.canopy import get_canopy
from agas_sim.core.dynamics import PlantParams
from agas_sim.core.plant import PlantConfig, make_plant
from agas_sim.core.wind import WindProfile, WindTable

C9 = get_canopy('C-9')


def _estimator(n, forecast_east=0.0, **kw):
    forecast = WindTable([WindProfile(np.array([0.0, 3000.0]), np.full(2, forecast_east),
                                      np.zeros(2))] * n)
    plant = PlantParams.stack([PlantParams.from_canopy(C9, C9.payload_kg, 0.0)] * n)
    return WindEstimator(WindEstimatorParams(**kw), forecast, plant, 1.0, 3000.0), plant


def test_wind_filter_equals_filterpy_step_by_step():
    """Forecast calm, risers pressurised: z = V_G + tau_h (V_G - V_G,prev) / dt."""
    rng = np.random.default_rng(3)
    est, plant = _estimator(3, settle_s=0.0)
    p = est.params
    vented = np.zeros((3, 4), bool)
    sigma = np.array([[0.3, 0.4, 0.5], [1.0, 1.0, 1.0], [0.1, 0.2, 0.3]])
    refs, previous = [], None
    for k in range(40):
        vel = rng.normal(scale=3.0, size=(3, 3))
        alt = np.full(3, 2000.0 - 6 * k)
        est.update(vel, np.ones(3, bool), alt, np.zeros(3), vented, sigma)
        if k == 0:                                  # initialised: e = 0, no update yet
            for i in range(3):
                kf = KalmanFilter(dim_x=2, dim_z=2)
                kf.x, kf.P = est.kf.x[i].copy(), est.kf.P[i].copy()
                kf.F, kf.H = np.eye(2), np.eye(2)
                kf.Q = p.process_sigma ** 2 * np.eye(2)
                refs.append(kf)
            previous = vel
            continue
        tau = lag_time_s(plant, alt)
        assert 0.8 < tau[0] < 2.0                    # the C-9's ~1.2 s
        for i, kf in enumerate(refs):
            kf.predict()
            kf.R = np.diag((1 + 2 * tau[i] ** 2) * sigma[i, :2] ** 2 + p.model_sigma_mps ** 2)
            kf.update(vel[i, :2] + tau[i] * (vel[i, :2] - previous[i, :2]))
            np.testing.assert_allclose(est.kf.x[i], kf.x, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(est.kf.P[i], kf.P, rtol=1e-12, atol=1e-12)
        previous = vel


def test_air_velocity_is_the_plants_steady_glide_along_the_riser():
    """One riser vented and held: the plant settles to the air velocity the estimator uses."""
    _, plant = _estimator(2)
    vented = np.array([[True, False, False, False], [False, True, False, False]])
    yaw = np.array([0.0, np.pi / 2])                 # A forward = east; B left of north = west
    air = air_velocity_en(plant, vented, yaw, np.array([1000.0, 1000.0]))
    assert air[0, 1] == pytest.approx(0.0, abs=1e-12) and air[1, 1] == pytest.approx(0.0)
    assert air[0, 0] == pytest.approx(-air[1, 0]) and air[0, 0] > 0.0
    calm = WindProfile(np.array([0.0, 3000.0]), np.zeros(2), np.zeros(2))
    sim = make_plant([PlantConfig(C9, C9.payload_kg, calm, (0.0, 0.0, 1300.0), 0.0, 0.0)],
                     pma.PmaParams(), 10_000_000)
    sim.command(np.array([[True, False, False, False]]))
    while sim.state.pos[0, 2] > 1000.0:
        sim.step()
    np.testing.assert_allclose(sim.state.vel[0, :2], air[0], atol=0.01)
    glide = air[0, 0] / -sim.state.vel[0, 2]
    assert glide == pytest.approx(C9.control_glide_ratio, rel=2e-3)


def test_steered_canopy_estimate_removes_its_own_drive():
    """GPS velocity = wind + drive: the estimate converges to the wind, not to the sum."""
    rng = np.random.default_rng(5)
    est, plant = _estimator(1, settle_s=2.0)
    wind = np.array([3.0, -2.0])
    vented = np.array([[True, False, False, False]])
    for k in range(60):
        yaw = np.array([0.03 * k])
        alt = np.array([2000.0 - 6.0 * k])
        air = air_velocity_en(plant, vented, yaw, alt)
        vel = np.concatenate([wind + air[0], [-6.0]])[None] + 0.2 * rng.standard_normal((1, 3))
        est.update(vel, np.array([True]), alt, yaw, vented, np.full((1, 3), 0.2))
    np.testing.assert_allclose(est.wind_en[0], wind, atol=0.3)
    assert np.sqrt(est.covariance[0, 0, 0]) < 0.5


def test_forecast_error_correction_fades_with_the_stated_correlation_length():
    est, _ = _estimator(1, forecast_east=1.0, correlation_length_m=250.0, settle_s=0.0)
    for k in range(31):                   # true wind 4 m/s east: forecast error 3 m/s
        est.update(np.array([[4.0, 0.0, -6.0]]), np.array([True]), np.array([1000.0 - k]),
                   np.zeros(1), np.zeros((1, 4), bool), np.full((1, 3), 0.05))
    z_ref = est.ref_altitude_m[0]
    assert z_ref == pytest.approx(984.5)      # the layer 900-1000 m: 999 ... 970 m
    e = est.ref_error[0, 0]
    assert e == pytest.approx(3.0, abs=0.1)
    for dz in (0.0, 250.0, 500.0):
        w = est.predicted(np.array([z_ref - dz]))[0, 0]
        assert w == pytest.approx(1.0 + e * np.exp(-dz / 250.0), rel=1e-12)
    var = est.predicted_variance(np.array([z_ref - 2000.0]))[0]
    assert var == pytest.approx(est.params.forecast_sigma_mps ** 2, rel=1e-3)
    layers = est.layer_errors()[0]
    assert np.isfinite(layers[9]).all() and np.isnan(layers[5]).all()


def test_no_fix_and_settling_skip_the_update():
    est, _ = _estimator(1, settle_s=3.0)
    ok = np.array([True])
    sig = np.full((1, 3), 0.1)
    for z in (1506.0, 1500.0):
        est.update(np.array([[5.0, 0, -6]]), ok, np.array([z]), np.zeros(1),
                   np.zeros((1, 4), bool), sig)
    x0 = est.kf.x.copy()
    est.update(np.array([[9.0, 0, -6]]), np.array([False]), np.array([1494.0]), np.zeros(1),
               np.zeros((1, 4), bool), sig)
    est.update(np.array([[9.0, 0, -6]]), ok, np.array([1488.0]), np.zeros(1),
               np.array([[True, False, False, False]]), sig)   # valves just changed
    np.testing.assert_array_equal(est.kf.x, x0)


@pytest.mark.parametrize('field', ['correlation_length_m', 'layer_m'])
def test_bad_parameters_name_the_field(field):
    with pytest.raises(ValueError, match=field):
        WindEstimatorParams(**{field: 0.0})
