"""Online wind estimation from GPS ground velocity, vectorised over drops (pure core).

A round canopy has no air-data sensor. What it has is the GPS ground velocity V_G and the
knowledge of its own drive: eq. 5 of the AGAS paper, V_G = V_A + V_W, gives the wind as

    V_W = V_G,h - V_A,h,   V_A,h = k_c V R(psi) d

where the air-relative horizontal velocity V_A,h is what the vented risers make the canopy
fly at steady state under the plant's equations (:mod:`agas_sim.core.dynamics`): the control
force k_c |d| D (eq. 17, reconstructed) balances the drag's horizontal share D |V_A,h| / V
and the weight its vertical share (eqs 9-15), so |V_A,h| = k_c |d| V with the airspeed
V = V_0 (1 - k_c^2 |d|^2)^(-1/4), V_0 the uncontrolled steady descent rate
(:func:`agas_sim.core.dynamics.steady_descent_rate`, eq. 10); one fully vented riser then flies
the glide ratio g_c = k_c / sqrt(1 - k_c^2). ``d`` is the body-frame riser drive of the
reported valves (:func:`agas_sim.core.dynamics.riser_drive`, fully contracted or fully
vented) and psi the compass heading. With all risers pressurised the canopy drifts:
V_A,h = 0.

Off steady state the apparent mass makes the canopy lag the wind: eqs 7-8 give
(m + alpha11) dV_G,h/dt = F_c - (D / V) V_A,h, so the air-relative velocity carries a lag term
-tau_h dV_G,h/dt with tau_h = (m + alpha11) / (rho C_D S V / 2) (about 1.2 s for the C-9):

    V_W = V_G,h - V_A,h,steady + tau_h a_h

with the acceleration a_h the backward difference of the GPS velocities. (Without it a canopy
descending through a strong shear reads a wind error of dw/dz w_d tau_h, ~0.2 m/s in the
Monte Carlo's layered winds, which the correction below carries to the ground.)

**Filter.** Per drop a two-state Kalman filter whose state is the forecast's error at the
canopy, e = w - w_forecast(z) (east, north), m/s: the forecast carries the wind's shear and
veer, so what is left varies slowly and a random walk fits it (F = I, Q = q^2 dt I with
q = ``process_sigma``, m/s per sqrt(s)); the measurement is z = V_G,h - V_A,h -
w_forecast(z) with R = (reported GPS velocity sigma^2 + ``model_sigma``^2) I, and the wind
estimate is w_forecast(z) + e. (A filter on the wind itself lags behind the shear the
forecast already knows.) After a valve change the drive is in transit (actuator time
constants 0.8-1.5 s, apparent-mass lag ~1 s), so the update is skipped for ``settle_s``; the
filter only predicts. Initial state: e = 0 with ``forecast_sigma`` per component. The filters
are the textbook equations vectorised over drops
(:class:`agas_guidance.navigation.BatchKalman`), checked step by step against filterpy's
``KalmanFilter`` (tests/guidance/test_wind_estimation.py).

**Forecast error by layer.** Each epoch adds the estimate e at the estimated altitude to its
layer's (``layer_m`` thick) mean. The wind still below the canopy is predicted as

    w_pred(z) = w_forecast(z) + rho(z) e_ref,   rho(z) = exp(-|z_ref - z| / L)

with e_ref the mean error of the current layer (the lowest one observed) at its mean altitude
z_ref, and variance per component sigma_f^2 (1 - rho^2) + rho^2 P. This is the conditional
mean of a first-order Gauss-Markov error along altitude with correlation length
L = ``correlation_length_m`` (the form :mod:`agas_guidance.montecarlo.wind_pairs` draws); by
its Markov property the layers above the current one add nothing for the wind below. The
correlation model and its length are assumptions: a real forecast error has several scales
(in the Monte Carlo config 200 m unresolved layers on top of a 600 m forecast error).

Convention: the wind is the air's velocity in ENU (REP-103 "blowing toward"), as in every
wind table of the project.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agas_sim.core import atmosphere
from agas_sim.core.altitude_tables import AltitudeTable
from agas_sim.core.dynamics import PlantParams, drive_to_enu, riser_drive, steady_descent_rate

from .navigation import BatchKalman

#: Process noise of the wind random walk, m/s per sqrt(s) [chosen: a canopy descending at
#: ~6 m/s through 2 m/s layers of 200 m sees sqrt(2 sigma^2 w_d / L) ~ 0.5].
PROCESS_SIGMA = 0.5
#: Drive-model error added to the GPS velocity noise, m/s [chosen].
MODEL_SIGMA_MPS = 0.5
#: Prior spread of the forecast wind per component, m/s [chosen: the Monte Carlo forecast
#: errors of a few hours' age].
FORECAST_SIGMA_MPS = 2.5
#: Updates skipped after a valve change, s (actuators 0.8-1.5 s, apparent mass ~1 s).
SETTLE_S = 4.0


@dataclass(frozen=True)
class WindEstimatorParams:
    """Constants of the wind estimator (module docstring)."""

    correlation_length_m: float = 300.0
    layer_m: float = 100.0
    process_sigma: float = PROCESS_SIGMA
    model_sigma_mps: float = MODEL_SIGMA_MPS
    forecast_sigma_mps: float = FORECAST_SIGMA_MPS
    settle_s: float = SETTLE_S

    def __post_init__(self):
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0) or (
                    name in ('correlation_length_m', 'layer_m') and value <= 0.0):
                raise ValueError(f'{name} = {value!r}: must be a finite number > 0'
                                 if name in ('correlation_length_m', 'layer_m') else
                                 f'{name} = {value!r}: must be a finite number >= 0')


def air_velocity_en(plant: PlantParams, vented: np.ndarray, yaw: np.ndarray,
                    altitude_m: np.ndarray) -> np.ndarray:
    """Steady air-relative horizontal velocity (n, 2), m/s, the reported valves give: k_c V d
    rotated into ENU by the heading (module docstring; eqs 9-17)."""
    drive = riser_drive(vented, (~vented).astype(float), plant.dual_input_factor)   # (n, 2)
    enu = drive_to_enu(drive.T, np.cos(yaw), np.sin(yaw)).T
    share = plant.control_force_ratio ** 2 * (drive * drive).sum(axis=1)         # k_c^2 |d|^2
    airspeed = steady_descent_rate(plant, np.maximum(altitude_m, 0.0)) * (1.0 - share) ** -0.25
    return enu * (plant.control_force_ratio * airspeed)[:, None]


def lag_time_s(plant: PlantParams, altitude_m: np.ndarray) -> np.ndarray:
    """Horizontal time constant tau_h = (m + alpha11) / (rho C_D S V / 2) (n,), s, at the
    uncontrolled steady descent (eqs 7-8, 10; module docstring)."""
    z = np.maximum(altitude_m, 0.0)
    rho = atmosphere.density(z + plant.ground_altitude_m)
    speed = steady_descent_rate(plant, z)
    return (plant.mass_kg + rho * plant.lateral_added_volume_m3) / (
        rho * plant.half_drag_area_m2 * speed)


class WindEstimator:
    """Wind at the canopy and the forecast error by altitude layer, n drops.

    Parameters
    ----------
    params : WindEstimatorParams
    forecast : AltitudeTable
        The forecast wind (east, north) of each drop (e.g. a
        :class:`~agas_sim.core.wind.WindTable`).
    plant : PlantParams
        The drops' plant parameters (mass, drag area, control force ratio, dual-input
        factor) as planned.
    dt : float
        Update interval, s.
    top_m : float
        Highest altitude of the layer table, m.
    """

    def __init__(self, params: WindEstimatorParams, forecast: AltitudeTable, plant: PlantParams,
                 dt: float, top_m: float):
        self.params = params
        self.forecast = forecast
        self.plant = plant
        self.dt = dt
        n = plant.n
        self.n = n
        self.kf = BatchKalman(np.zeros((n, 2)), np.zeros((n, 2, 2)))
        self.started = np.zeros(n, bool)
        self._f = np.eye(2)
        self._q = (params.process_sigma ** 2 * dt) * np.eye(2)
        self._h = np.eye(2)
        layers = int(np.ceil(top_m / params.layer_m)) + 1
        self.layer_sum = np.zeros((n, layers, 2))
        self.layer_alt_sum = np.zeros((n, layers))
        self.layer_count = np.zeros((n, layers), int)
        self.ref_error = np.zeros((n, 2))           #: e_ref, m/s
        self.ref_altitude_m = np.full(n, np.nan)    #: z_ref, m
        self.altitude_m = np.full(n, np.nan)        #: altitude of the last update, m
        self._since_change = np.full(n, np.inf)
        self._last_vented = np.zeros((n, 4), bool)
        self._last_velocity = np.full((n, 2), np.nan)   # GPS velocity of the last valid fix

    @property
    def wind_en(self) -> np.ndarray:
        """Current wind estimate (n, 2), m/s: forecast + estimated error at the altitude of the
        last update (NaN before the first fix)."""
        alt = np.nan_to_num(self.altitude_m)
        return np.where(self.started[:, None], self.forecast.at(alt) + self.kf.x, np.nan)

    @property
    def covariance(self) -> np.ndarray:
        """Covariance of :attr:`wind_en`, (n, 2, 2), m^2/s^2."""
        return self.kf.P

    def update(self, velocity_enu: np.ndarray, ok: np.ndarray, altitude_m: np.ndarray,
               yaw: np.ndarray, vented: np.ndarray, velocity_sigma_mps: np.ndarray) -> None:
        """One epoch: predict, then (valid fix, valves settled) update with the GPS velocity.

        ``vented`` (n, 4): the valves the actuators last reported; ``velocity_sigma_mps``
        (n, 3) as the GPS reports it.
        """
        changed = (vented != self._last_vented).any(axis=1)
        self._since_change = np.where(changed, 0.0, self._since_change + self.dt)
        self._last_vented = vented.copy()
        alt = np.where(np.isfinite(altitude_m), altitude_m, 0.0)
        started = np.flatnonzero(self.started)
        self.kf.predict(self._f, self._q, started)
        first = ok & ~self.started
        if first.any():
            rows = np.flatnonzero(first)
            self.kf.x[rows] = 0.0
            self.kf.P[rows] = self.params.forecast_sigma_mps ** 2 * np.eye(2)
            self.started[rows] = True
        use = ok & (self._since_change >= self.params.settle_s) & np.isfinite(
            self._last_velocity[:, 0])
        if use.any():
            rows = np.flatnonzero(use)
            plant = _take(self.plant, rows)
            air = air_velocity_en(plant, vented[rows], yaw[rows], alt[rows])
            tau = lag_time_s(plant, alt[rows])[:, None]
            accel = (velocity_enu[rows, :2] - self._last_velocity[rows]) / self.dt
            z = (velocity_enu[rows, :2] - air + tau * accel
                 - self.forecast.at_rows(rows, alt[rows]))
            var = ((1.0 + 2.0 * (tau / self.dt) ** 2) * velocity_sigma_mps[rows, :2] ** 2
                   + self.params.model_sigma_mps ** 2)
            r = var[:, :, None] * np.eye(2)
            self.kf.update(z, self._h, r, rows)
        self._last_velocity = np.where(ok[:, None], velocity_enu[:, :2], np.nan)
        self._record_layers(ok & self.started, alt)

    def _record_layers(self, ok: np.ndarray, alt: np.ndarray) -> None:
        rows = np.flatnonzero(ok)
        if rows.size == 0:
            return
        self.altitude_m[rows] = alt[rows]
        error = self.kf.x[rows]
        layer = np.clip((alt[rows] // self.params.layer_m).astype(int), 0,
                        self.layer_count.shape[1] - 1)
        self.layer_sum[rows, layer] += error
        self.layer_alt_sum[rows, layer] += alt[rows]
        self.layer_count[rows, layer] += 1
        count = self.layer_count[rows, layer]
        self.ref_error[rows] = self.layer_sum[rows, layer] / count[:, None]
        self.ref_altitude_m[rows] = self.layer_alt_sum[rows, layer] / count

    def layer_errors(self) -> np.ndarray:
        """Mean forecast error per layer (n, layers, 2), m/s; NaN where none observed."""
        with np.errstate(invalid='ignore', divide='ignore'):
            return np.where(self.layer_count[..., None] > 0,
                            self.layer_sum / self.layer_count[..., None], np.nan)

    def correlation(self, altitude_m: np.ndarray, rows=slice(None)) -> np.ndarray:
        """rho(z) = exp(-|z_ref - z| / L) for altitudes (m,) of the drops ``rows``; 0 before
        the first estimate."""
        ref = self.ref_altitude_m[rows]
        rho = np.exp(-np.abs(np.nan_to_num(ref) - altitude_m) / self.params.correlation_length_m)
        return np.where(np.isfinite(ref), rho, 0.0)

    def predicted(self, altitude_m: np.ndarray) -> np.ndarray:
        """Predicted wind (n, 2), m/s, at altitudes (n,): forecast + rho e_ref."""
        rho = self.correlation(altitude_m)
        return self.forecast.at(altitude_m) + rho[:, None] * self.ref_error

    def predicted_grid(self, altitude_m: np.ndarray, rows=None) -> np.ndarray:
        """Predicted wind (m, G, 2), m/s, at altitudes (m, G) of the drops ``rows`` (default
        all): :meth:`predicted` for every level of every drop in one call (each drop's
        forecast table looked up at its G levels)."""
        m, g = altitude_m.shape
        rows = np.arange(self.n) if rows is None else np.asarray(rows)
        cols = np.repeat(rows, g)
        z = altitude_m.reshape(-1)
        rho = self.correlation(z, cols)
        wind = self.forecast.at_rows(cols, z) + rho[:, None] * self.ref_error[cols]
        return wind.reshape(m, g, 2)

    def predicted_variance(self, altitude_m: np.ndarray) -> np.ndarray:
        """Per-component variance (n,) of :meth:`predicted`, m^2/s^2."""
        rho = self.correlation(altitude_m)
        p = 0.5 * (self.kf.P[:, 0, 0] + self.kf.P[:, 1, 1])
        return self.params.forecast_sigma_mps ** 2 * (1.0 - rho ** 2) + rho ** 2 * p


def _take(plant: PlantParams, rows) -> PlantParams:
    """The plant parameters of the drops ``rows``."""
    return PlantParams(*(getattr(plant, f)[rows] for f in PlantParams.__dataclass_fields__))
