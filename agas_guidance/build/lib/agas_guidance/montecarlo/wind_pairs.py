"""Synthetic forecast / actual wind pairs: factor (1) of the Monte Carlo study."""
from __future__ import annotations

import numpy as np

from agas_sim.core.gauss_markov import gauss_markov_coefficients, stationary_gauss_markov
from agas_sim.core.wind import WindProfile


def _altitude_process(noise: np.ndarray, step_m: float, length_m: float) -> np.ndarray:
    """Unit-variance first-order Gauss-Markov process along altitude (levels ``step_m``
    apart, correlation length ``length_m``) from white normals ``noise`` (levels, 2),
    started stationary."""
    phi, _ = gauss_markov_coefficients(step_m, length_m)
    return stationary_gauss_markov(noise, phi, axis=0)


def wind_pair(values: dict, noise: np.ndarray, top_m: float, step_m: float,
              name: str = '') -> tuple[WindProfile, WindProfile]:
    """Synthetic (forecast, actual) wind profiles of one drop. RECONSTRUCTION (the paper's
    wind files are not available; ``docs/montecarlo.md`` gives the reasons for each part).

    Altitudes 0, step, ..., top (m above the ground). Both profiles share a mean wind of speed
    ``surface_speed + shear * z`` (clipped at 0) blowing towards the bearing
    ``direction + veer * z`` (deg clockwise from north; z in km). The actual wind adds
    layered structure the forecast does not resolve: a first-order Gauss-Markov process along
    altitude per component, sigma ``layer_sigma_mps``, correlation length ``layer_length_m``.
    The forecast adds its error instead: a Gauss-Markov process of correlation length
    ``error_length_m`` and sigma per component ``error_sigma_mps + error_growth_mps_per_h *
    forecast_age_h``, growing with the age of the forecast (the paper's dominant factor).

    Parameters
    ----------
    values : dict
        The drop's wind sub-factor values
        (:data:`agas_guidance.montecarlo.config.WIND_FIELDS`).
    noise : ndarray (2, levels, 2)
        Standard normals: layers, then forecast error (stream ``'wind'``).
    """
    z = np.arange(round(top_m / step_m) + 1) * step_m
    zk = z / 1000.0
    speed = np.maximum(values['surface_speed_mps'] + values['shear_mps_per_km'] * zk, 0.0)
    bearing = np.radians(values['direction_deg'] + values['veer_deg_per_km'] * zk)
    mean = np.column_stack([speed * np.sin(bearing), speed * np.cos(bearing)])
    actual = mean + values['layer_sigma_mps'] * _altitude_process(noise[0], step_m,
                                                                    values['layer_length_m'])
    sigma = values['error_sigma_mps'] + values['error_growth_mps_per_h'] * values[
        'forecast_age_h']
    forecast = mean + sigma * _altitude_process(noise[1], step_m, values['error_length_m'])
    return (WindProfile(z, forecast[:, 0], forecast[:, 1], name=f'{name}_forecast'),
            WindProfile(z, actual[:, 0], actual[:, 1], name=f'{name}_actual'))
