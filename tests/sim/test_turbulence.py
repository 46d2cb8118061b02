"""Dryden turbulence: the MIL-F-8785C low-altitude formulas, the variance and correlation of
the generated gusts against them, and the plant with it on and off."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from agas_sim.core import pma
from agas_sim.core.canopy import get_canopy
from agas_sim.core.plant import PlantConfig, make_plant
from agas_sim.core.turbulence import FT, Turbulence, dryden_low_altitude
from agas_sim.core.wind import WindProfile

C9 = get_canopy('C-9')


def test_low_altitude_formulas():
    sigma, scale = dryden_low_altitude(np.array([100.0, 1000.0, 3000.0]) * FT, 10.0)
    base = 0.177 + 0.000823 * 100.0
    assert sigma[0] == pytest.approx(1.0 / base ** 0.4)          # sigma_w = 0.1 W20 = 1 m/s
    assert scale[0] == pytest.approx(100.0 / base ** 1.2 * FT)
    assert sigma[1] == pytest.approx(1.0) and scale[1] == pytest.approx(1000.0 * FT)
    assert sigma[2] == pytest.approx(1.0) and scale[2] == pytest.approx(1750.0 * FT)


@pytest.mark.parametrize('height_m', [60.0, 1500.0])
def test_gust_variance_and_correlation_follow_the_dryden_formula(height_m):
    """Frozen turbulence crossed at V: variance sigma^2, autocorrelation exp(-V tau / L)
    (the longitudinal Dryden spectrum's)."""
    n, dt, v = 400, 0.05, 7.0
    turb = Turbulence(np.full(n, 7.7), range(n))
    h = np.full(n, height_m)
    gusts = np.stack([turb.update(h, np.full(n, -v), dt) for _ in range(4000)], axis=1)
    sigma, scale = dryden_low_altitude(height_m, 7.7)
    assert gusts.var() == pytest.approx(sigma ** 2, rel=0.05)
    for lag_s in (1.0, 5.0):
        k = round(lag_s / dt)
        rho = (gusts[:, k:] * gusts[:, :-k]).mean() / gusts.var()
        assert rho == pytest.approx(np.exp(-v * lag_s / scale), abs=0.03)
    east, north = gusts[..., 0].ravel(), gusts[..., 1].ravel()
    assert abs(np.corrcoef(east, north)[0, 1]) < 0.02            # independent components


def _config(w20, seed=3, **kw):
    wind = WindProfile(np.array([0.0, 3000.0]), np.array([2.0, 4.0]), np.array([0.0, 1.0]))
    return PlantConfig(C9, C9.payload_kg, wind, (0.0, 0.0, 800.0), 0.0, 0.03, 0.0, w20, seed,
                       **kw)


def test_turbulence_moves_the_impact_and_off_is_the_plain_plant():
    off = make_plant([_config(0.0)], pma.PmaParams(), 50_000_000)
    assert off.turbulence is None
    impacts = []
    for cfg in (_config(0.0), _config(15.4), _config(15.4, seed=4)):
        plant = make_plant([cfg], pma.PmaParams(), 50_000_000)
        plant.run_to_ground()
        impacts.append(plant.impact_pos[0, :2])
    # sigma 1.5 m/s, L / V ~ 75 s over a 115 s flight: ~200 m (1 sigma) of drift
    assert 1.0 < np.hypot(*(impacts[1] - impacts[0])) < 600.0
    assert not np.array_equal(impacts[1], impacts[2])


def test_a_turbulent_drop_is_the_same_alone_and_in_a_batch():
    configs = [_config(7.7, seed=s) for s in range(3)] + [replace(_config(0.0), seed=9)]
    batch = make_plant(configs, pma.PmaParams(), 50_000_000)
    batch.run_to_ground()
    for i, c in enumerate(configs):
        one = make_plant([c], pma.PmaParams(), 50_000_000)
        one.run_to_ground()
        assert np.array_equal(one.impact_pos[0], batch.impact_pos[i])
