"""Predicted-impact-point guidance (law ``pip``), vectorised over drops (pure core).

The bang-bang law (:mod:`agas_guidance.control`) tracks the pre-drop plan, planned on the
forecast; it fires whenever the canopy leaves the cone, whether or not the deviation matters
at the ground, and it does not know the wind it is flying in. This law steers the impact point
itself. At each navigation epoch (also while an action is being held: receding horizon):

1. **Wind.** The wind at the canopy is estimated from the GPS velocity and the canopy's own
   drive, and the wind below is predicted as forecast + a correction fading with altitude
   separation (:mod:`agas_guidance.wind_estimation`).
2. **Turn rate.** A two-state [yaw, yaw rate] Kalman filter over the compass heading (the
   matrices of :mod:`agas_guidance.navigation`).
3. **Candidates.** 1 + 8 x len(hold_times_s) actions: hold everything pressurised
   (neutral; for a drop holding a vent: cancel it now), or vent one riser (A, B, C, D) or two
   adjacent ones (AB, BC, CD, DA) for each hold time (default one, 8 s), then re-pressurise;
   and for a drop holding an action, continuing it for the rest of its hold. Venting again a
   riser already vented costs no input, so a vent is extended by choosing its riser set
   again, cancelled by choosing neutral, switched by choosing another set (whose newly
   vented risers cost inputs).
4. **Prediction** of each candidate's impact point, all n x K at once, with the plant's own
   equations: from the navigation estimate (filtered position, GPS velocity, heading) the
   candidates are integrated by :func:`agas_sim.core.dynamics.rk4_step` with a coarse step
   ``step_s`` (riser drive of :func:`~agas_sim.core.dynamics.riser_drive`'s form, compiled
   in :func:`_valve_drives`, of the valves vented for the hold time,
   their contraction following the actuators' first-order lags (vent 1.5 s, re-pressurise
   0.8 s: :mod:`agas_sim.core.pma`'s nominal time constants, from the contraction the law
   tracks from the valves' reports with the same lags),
   turning at the estimated rate, in the predicted wind) each for its hold plus
   ``SETTLE_STEPS`` steps;
   from there down the canopy drifts: impact = position + the apparent-mass lag (eqs 7-8,
   time constant tau_h of :func:`~agas_guidance.wind_estimation.lag_time_s`: the
   air-relative velocity left decays, tau_h (V_G,h - w(z)), and the canopy lags the wind's
   change on the way down, tau_h (w(z) - w(0))) + the drift integral
   D(z) = int_0^z w_pred(z') / w_d(z') dz' (steady descent rate w_d of eq. 10,
   :func:`~agas_sim.core.dynamics.steady_descent_rate`), a trapezoid over ``DRIFT_LEVELS``
   levels.
   The start position: with ``navigation: raw`` the law keeps its own constant-velocity
   Kalman filter over the fixes (:class:`~agas_guidance.navigation.Navigator` ``kalman``),
   so the raw fixes' jitter does not reach the prediction (with ``kalman`` it uses the
   scenario's filter); the SA error, correlated over ~100 s, stays.
5. **Filter.** Raw fixes jump by metres from epoch to epoch, and so does every prediction
   made from them. The prediction of the plan under way is therefore filtered: prior = the
   impact the action chosen last was predicted to give, measurement = the new prediction of
   the same plan (neutral, or the held action for the rest of its hold), gain
   ``IMPACT_GAIN``; the other candidates keep their predicted shifts from it. (The
   measurement must be the same plan as the prior: filtering a new neutral prediction
   towards the held action's expected impact makes cancelling look right every time.)
6. **Choice.** cost_k = expected miss_k + ``input_price_m`` x (new vents of k), the expected
   miss sqrt(|predicted impact_k - target|^2 + (``UNCERTAINTY_WEIGHT`` sigma_D)^2) with
   sigma_D the prior spread of the drift still to come (forecast error sigma_f, correlation
   length L, descent z / w_d: sigma_D^2 ~ sigma_f^2 2 L z / w_d^2): high up, where the wind
   below is unknown, a predicted gain is worth less than near the ground, and the gas is kept
   for the last few hundred metres (the Rician mean of a miss with an uncertain offset grows
   like this);
   the price is raised by the gas pace factor max(1, t_go / (``GAS_PACE_S`` gas left)) (t_go
   the time to go, height / steady descent rate): while there is at least one input per
   ``GAS_PACE_S`` of descent left the price is ``input_price_m``, below that it grows as the
   gas runs short of the time to go, so a drop that must keep venting (a fast turner) spreads
   its gas down to the ground instead of spending it high up;
   a candidate needing more new vents than the gas left (the budget minus the inputs this law
   has used, and what the actuators report) is excluded (hard limit). The cheapest is
   commanded (and re-decided at the next epoch); neutral (cost = expected miss) wins when no
   action gains more than its price, so the law commands nothing then.

Without a valid fix the vented risers stay vented (hold), as with bang-bang.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from agas_sim.core.altitude_tables import AltitudeTable
from agas_sim.core.dynamics import (PlantParams, PlantState, rk4_step,
                                    steady_descent_rate)
from agas_sim.core.pma import PRESSURISE_TIME_CONSTANT_S, VENT_TIME_CONSTANT_S

from .navigation import (INITIAL_YAW_RATE_SIGMA_RAD_S, YAW_ACCEL_SIGMA_RAD_S2, BatchKalman,
                         Navigator, _cv_matrices, _wrap)
from .wind_estimation import WindEstimator, WindEstimatorParams, _take, lag_time_s

#: Candidate riser sets: none, A, B, C, D, AB, BC, CD, DA.
RISER_SETS = np.array([[0, 0, 0, 0],
                       [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1],
                       [1, 1, 0, 0], [0, 1, 1, 0], [0, 0, 1, 1], [1, 0, 0, 1]], dtype=bool)
#: Coarse prediction steps after the longest hold (the re-pressurised riser, time constant
#: 0.8 s, settles; 1 step would leave 29 % of the drive out of the prediction).
SETTLE_STEPS = 3
#: Gain of the predicted-impact filter (step 5) [chosen: 0.3 takes the perfect-wind CEP from
#: 27 to 18 m; 0.6 gives 22 m].
IMPACT_GAIN = 0.3
#: Altitude levels of the drift integral.
DRIFT_LEVELS = 41
#: Weight of the drift uncertainty in the expected miss (step 6) [chosen on 300 drops each of
#: the paper study, fast turns and the harder config: 0.1 / 0.2 give CEP 54.8 / 57.8 m,
#: 109 / 98 m, 88 / 82 m; 0 (before the lags were in the prediction) 53 / 154 / 95 m; 0.5
#: 62 / 106 / 94 m: a few metres on the paper study for a lot on the others].
UNCERTAINTY_WEIGHT = 0.2
#: Gas pace, s per input (step 6): the price of an input is raised by the factor
#: t_go / (``GAS_PACE_S`` x gas left) when the gas left is less than one input per
#: ``GAS_PACE_S`` of the descent still to fly (t_go = height / steady descent rate) [chosen
#: on 300 drops each of the paper study, fast turns and the harder config: off / 15 / 10 /
#: 7 / 5 / 3 s give CEP 43.7 / 43.7 / 44.7 / 42.5 / 44.6 / 52.6 m, 108 / 91 / 81 / 71 / 63 /
#: 67 m, 70.0 / 70.1 / 69.8 / 66.0 / 65.7 / 74.4 m].
GAS_PACE_S = 5.0


@dataclass(frozen=True)
class PipParams:
    """Constants of the predicted-impact law (module docstring)."""

    input_price_m: float = 8.0
    #: [chosen, re-deciding at every epoch, gas pace 15 s, 300 drops each of the paper study,
    #: fast turns and the harder config: one hold of 6 / 8 / 10 / 12 s gives CEP 52.8 / 43.7 /
    #: 45.5 / 45.8 m, 95 / 91 / 97 / 108 m, 75.7 / 70.1 / 72.8 / 74.8 m; (2, 8) s 45.8 / 87.3 /
    #: 71.6 m at 16 % more CPU; 3 s alone 365 m, drops with one riser vented to the ground,
    #: 1.5 inputs on average: not understood, not pursued]
    hold_times_s: tuple[float, ...] = (8.0,)
    step_s: float = 1.0
    gas_budget_inputs: int = 25
    wind: WindEstimatorParams = WindEstimatorParams()

    def __post_init__(self):
        if not (np.isfinite(self.input_price_m) and self.input_price_m >= 0.0):
            raise ValueError(f'input_price_m = {self.input_price_m!r}: must be a number >= 0 m')
        if not (np.isfinite(self.step_s) and self.step_s > 0.0):
            raise ValueError(f'step_s = {self.step_s!r}: must be a number > 0 s')
        steps = np.asarray(self.hold_times_s) / self.step_s
        if len(steps) == 0 or np.any(steps < 1) or np.any(np.abs(steps - np.round(steps)) > 1e-9):
            raise ValueError(f'hold_times_s = {self.hold_times_s!r}: must be whole multiples '
                             f'(>= 1) of step_s = {self.step_s:g} s')

    @classmethod
    def from_parameters(cls, p: dict) -> 'PipParams':
        """The law's constants of guidance_node's parameters ``p``."""
        return cls(input_price_m=p['input_price_m'], gas_budget_inputs=p['gas_budget_inputs'],
                   wind=WindEstimatorParams(correlation_length_m=p['wind_correlation_length_m']))

    def candidates(self) -> tuple[np.ndarray, np.ndarray]:
        """Risers (K, 4) and hold times (K,) s of the candidates, neutral first."""
        sets = [RISER_SETS[0]] + [r for _ in self.hold_times_s for r in RISER_SETS[1:]]
        holds = [0.0] + [t for t in self.hold_times_s for _ in RISER_SETS[1:]]
        return np.array(sets), np.array(holds)


class _GridWind:
    """Predicted wind of the candidate columns from a per-drop uniform altitude grid: the
    ``at_columns`` interface :func:`~agas_sim.core.dynamics.rk4_step` asks a wind table for.
    Columns are candidate-major (column c is drop c mod n); a call with fewer altitudes than
    columns is for the first ones."""

    def __init__(self, grid_wind: np.ndarray, spacing_m: np.ndarray, k: int):
        n, g, _ = grid_wind.shape
        self.flat = grid_wind.reshape(n * g, 2)
        self.base = np.tile(np.arange(n) * g, k)
        self.spacing = np.tile(spacing_m, k)
        self.last = g - 1

    def kernel_grid(self) -> tuple:
        """The grid as :func:`agas_sim.core.dynamics.rk4_step` interpolates it inside its
        compiled stages (the arithmetic of :meth:`at_columns`): the rows, each column's first
        row and spacing, the last level."""
        return self.flat, self.base, self.spacing, self.last

    def at_columns(self, z: np.ndarray) -> np.ndarray:
        m = z.shape[0]
        u = np.clip(z / self.spacing[:m], 0.0, self.last)
        j = np.minimum(u.astype(int), self.last - 1)
        f = (u - j)[:, None]
        lo = self.flat[self.base[:m] + j]
        return (lo + f * (self.flat[self.base[:m] + j + 1] - lo)).T


def drift_grid(estimator: WindEstimator, plant: PlantParams, altitude_m: np.ndarray,
               levels: int = DRIFT_LEVELS):
    """Predicted wind (n, G, 2) on G levels from the ground to ``altitude_m`` (n,), their
    spacing (n,) m, and the drift integral D (n, G, 2), m (module docstring, step 4)."""
    spacing = np.maximum(altitude_m, 1.0) / (levels - 1)
    z = spacing[:, None] * np.arange(levels)                      # (n, G)
    wind = estimator.predicted_grid(z)                            # (n, G, 2)
    rate = steady_descent_rate(plant, z.T).T                      # (n, G)
    per_m = wind / rate[..., None]
    steps = 0.5 * (per_m[:, 1:] + per_m[:, :-1]) * spacing[:, None, None]
    drift = np.concatenate([np.zeros_like(per_m[:, :1]), np.cumsum(steps, axis=1)], axis=1)
    return wind, spacing, drift


def predict_impacts(plant: PlantParams, state: PlantState, turn_rate: np.ndarray,
                    risers: np.ndarray, holds: np.ndarray, estimator: WindEstimator,
                    step_s: float, contraction: np.ndarray | None = None) -> np.ndarray:
    """Predicted impact (n, K, 2) of each drop for each candidate (risers (K, 4) or (n, K, 4),
    holds (K,) or (n, K) s, whole multiples of ``step_s``) from the state ``state`` (n),
    turning at ``turn_rate`` (n,) rad/s, the valves' contraction at the start ``contraction``
    (n, 4) (default: every riser pressurised, 1) (module docstring)."""
    n = plant.n
    risers = np.broadcast_to(risers, (n,) + np.shape(risers)[-2:])
    holds = np.broadcast_to(holds, (n, np.shape(holds)[-1]))
    k = holds.shape[1]
    c0 = np.ones((n, 4)) if contraction is None else contraction
    wind, spacing, drift = drift_grid(estimator, plant, state.pos[:, 2])
    grid = _GridWind(wind, spacing, k)
    # candidate-major columns (column c is drop c mod n), longest first: a candidate is
    # integrated until its hold and the settling steps are over, so the columns still
    # integrating are a prefix (views)
    order = np.argsort(-holds.T.reshape(-1), kind='stable')
    cols = np.tile(np.arange(n), k)[order]
    grid.base, grid.spacing = grid.base[order], grid.spacing[order]
    hold = holds.T.reshape(-1)[order]
    vented = risers.transpose(1, 0, 2).reshape(-1, 4)[order]          # (m, 4)
    start = c0[cols]
    params = _take(plant, cols)
    params = PlantParams(*(turn_rate[cols] if f == 'turn_rate_rad_s' else getattr(params, f)
                           for f in PlantParams.__dataclass_fields__))
    c_hold = np.where(vented, start * np.exp(-hold / VENT_TIME_CONSTANT_S)[:, None], 1.0)
    pos, vel, yaw = state.pos[cols], state.vel[cols], state.yaw[cols]
    ends = np.rint(hold / step_s).astype(int) + SETTLE_STEPS          # steps of each column
    stages = np.array([0.0, 0.5, 1.0]) * step_s
    for i in range(int(ends[0])):
        m = int(np.count_nonzero(ends > i))
        sub = PlantParams(*(getattr(params, f)[:m] for f in PlantParams.__dataclass_fields__))
        t = (i * step_s + stages)[:, None]                            # (3, 1)
        # the valves' first-order lags (pma): a vented riser vents from its contraction at
        # the start and re-pressurises after the hold; the others re-pressurise from theirs
        # (the exponentials here, numpy's; the rest in _valve_drives)
        after = np.exp(-np.maximum(t - hold[:m], 0.0) / PRESSURISE_TIME_CONSTANT_S)
        d = np.empty((3, 2, m))
        _valve_drives(vented[:m], start[:m], c_hold[:m], hold[:m], t[:, 0],
                      np.exp(-t[:, 0] / VENT_TIME_CONSTANT_S),
                      np.exp(-t[:, 0] / PRESSURISE_TIME_CONSTANT_S), after,
                      sub.dual_input_factor, d)
        nxt = rk4_step(sub, PlantState(pos=pos[:m], vel=vel[:m], yaw=yaw[:m]), 0.0, step_s,
                       grid, d)
        up = pos[:m, 2] > 0.0
        pos[:m] = np.where(up[:, None], nxt.pos, pos[:m])
        vel[:m] = np.where(up[:, None], nxt.vel, vel[:m])
        yaw[:m] = nxt.yaw
    z = np.maximum(pos[:, 2], 0.0)
    u = np.clip(z / grid.spacing, 0.0, grid.last)
    j = np.minimum(u.astype(int), grid.last - 1)
    f = (u - j)[:, None]
    flat = drift.reshape(-1, 2)
    lo = flat[grid.base + j]
    below = lo + f * (flat[grid.base + j + 1] - lo)
    # apparent-mass lag (eqs 7-8, time constant tau_h): the air-relative velocity left decays,
    # carrying the canopy a further tau_h (V_G,h - w(z)), and on the way down the canopy lags
    # the wind's change by tau_h dw/dt, which adds up to tau_h (w(z) - w(0))
    tau, tau0 = lag_time_s(params, z), lag_time_s(params, np.zeros_like(z))
    w_z, w_0 = grid.at_columns(z).T, grid.flat[grid.base]
    coast = (tau[:, None] * (vel[:, :2] - w_z)
             + (0.5 * (tau + tau0))[:, None] * (w_z - w_0))
    impact = np.empty((n * k, 2))
    impact[order] = pos[:, :2] + below + coast
    return impact.reshape(k, n, 2).transpose(1, 0, 2)


@numba.njit(cache=True)
def _valve_drives(vented, start, c0_hold, hold, t, vent_decay, pressurise_decay, after,
                  dual_input_factor, out):
    """Riser drive (3, 2, m), body frame, of the candidate columns at the three RK4 sample
    times ``t`` (3,) s of a step (numba): each riser's contraction c under the valves' lags
    (a vented riser: ``start * vent_decay`` up to its ``hold``, then ``1 + (c0_hold - 1)
    after``; the others ``1 + (start - 1) * pressurise_decay``; the exponentials come from
    numpy), and :func:`~agas_sim.core.dynamics.riser_drive` of them: x = (1 - c_A) -
    (1 - c_C), y = (1 - c_B) - (1 - c_D), times the dual-input factor where two or more valves
    are vented (the same numbers as riser_drive's product with the riser directions: its
    other terms are exact zeros)."""
    free = np.empty(4)
    for i in range(vented.shape[0]):
        count = 0
        for r in range(4):
            count += vented[i, r]
        scale = dual_input_factor[i] if count >= 2 else 1.0
        for s in range(3):
            for r in range(4):
                if vented[i, r]:
                    if t[s] <= hold[i]:
                        c = start[i, r] * vent_decay[s]
                    else:
                        c = 1.0 + (c0_hold[i, r] - 1.0) * after[s, i]
                else:
                    c = 1.0 + (start[i, r] - 1.0) * pressurise_decay[s]
                free[r] = 1.0 - c
            out[s, 0, i] = (free[0] - free[2]) * scale
            out[s, 1, i] = (free[1] - free[3]) * scale


class PipGuidance:
    """Predicted-impact guidance of n drops; same interface as
    :class:`~agas_guidance.tracking.TrackingGuidance` (so ``guidance_node`` and the batch
    engine run either).

    Parameters
    ----------
    params : PipParams
    plan : AltitudeTable
        Planned (east, north) vs altitude (for the status only).
    release_altitude_m : ndarray (n,)
    navigator : Navigator
    enabled : ndarray (n,) bool
    target_en : ndarray (n, 2)
    forecast : AltitudeTable
        Forecast wind (east, north) of each drop.
    plant : PlantParams
        The drops' plant parameters (canopy, payload; turn rate unused).
    """

    law = 'pip'

    def __init__(self, params: PipParams, plan: AltitudeTable, release_altitude_m: np.ndarray,
                 navigator: Navigator, enabled: np.ndarray, target_en: np.ndarray,
                 forecast: AltitudeTable, plant: PlantParams):
        self.params = params
        self.plan = plan
        self.release_altitude_m = np.asarray(release_altitude_m, dtype=float)
        self.nav = navigator
        self.enabled = np.asarray(enabled, dtype=bool)
        self.target_en = np.asarray(target_en, dtype=float).reshape(-1, 2)
        self.plant = plant
        n = navigator.n
        dt = navigator.dt
        top = float(np.max(self.release_altitude_m)) + 1000.0
        self.wind = WindEstimator(params.wind, forecast, plant, dt, top)
        self._risers, self._holds = params.candidates()
        self._hold_epochs = np.rint(self._holds / dt).astype(int)
        self._yf, self._yq = _cv_matrices(dt, 1, YAW_ACCEL_SIGMA_RAD_S2)
        self._yaw_kf = BatchKalman(np.zeros((n, 2)), np.zeros((n, 2, 2)))
        self._yaw_started = np.zeros(n, bool)
        self.hold_left = np.zeros(n, int)           #: epochs the current action still holds
        self._contraction = np.ones((n, 4))         # valves' contraction from their reports
        self._relax = 1.0 - np.exp(-dt / np.array([VENT_TIME_CONSTANT_S,
                                                   PRESSURISE_TIME_CONSTANT_S]))
        self.command = np.zeros((n, 4), bool)       #: risers of the current action
        self.inputs_used = np.zeros(n, int)         #: new vents this law has commanded
        self.predicted_impact_en = np.full((n, 2), np.nan)   #: neutral prediction, m
        self._expected = np.full((n, 2), np.nan)    # impact the chosen action predicted
        self.active = np.zeros(n, bool)
        self.error_m = np.full(n, np.nan)           #: predicted miss of the neutral action, m
        self.cone_m = np.full(n, np.nan)
        self.planned_en = np.full((n, 2), np.nan)
        self.gps_valid = np.zeros(n, bool)
        self.decisions = 0                          #: candidate predictions made (drops)
        # the law's own position filter when the scenario navigates on raw fixes (step 4)
        self._filter = Navigator('kalman', n, dt) if navigator.mode == 'raw' else None

    @property
    def turn_rate_rad_s(self) -> np.ndarray:
        """Estimated turn rate (n,), rad/s."""
        return self._yaw_kf.x[:, 1]

    def _track_yaw(self, yaw_meas: np.ndarray, yaw_sigma: np.ndarray) -> None:
        started = np.flatnonzero(self._yaw_started)
        new = np.flatnonzero(~self._yaw_started)
        sh = np.maximum(yaw_sigma, 1e-4)
        self._yaw_kf.predict(self._yf, self._yq, started)
        if new.size:
            self._yaw_kf.x[new] = np.column_stack([yaw_meas[new], np.zeros(new.size)])
            self._yaw_kf.P[new] = 0.0
            self._yaw_kf.P[new, 0, 0] = sh[new] ** 2
            self._yaw_kf.P[new, 1, 1] = INITIAL_YAW_RATE_SIGMA_RAD_S ** 2
        if started.size:
            self._yaw_kf.update(yaw_meas[started, None], np.array([[1.0, 0.0]]),
                                (sh[started] ** 2)[:, None, None], started, innovation=_wrap)
        self._yaw_started[:] = True

    def epoch(self, fix_enu: np.ndarray, fix_ok: np.ndarray, velocity_enu: np.ndarray,
              yaw_meas: np.ndarray, sigmas: tuple, vented: np.ndarray,
              remaining: np.ndarray) -> np.ndarray:
        """One navigation update; returns the risers (n, 4) to have vented (see
        :meth:`agas_guidance.tracking.TrackingGuidance.epoch`)."""
        fix_sigma, vel_sigma, yaw_sigma = sigmas
        self.nav.update(fix_enu, fix_ok, velocity_enu, yaw_meas, *sigmas)
        est = self.nav.position
        if self._filter is not None:
            self._filter.update(fix_enu, fix_ok, velocity_enu, yaw_meas, *sigmas)
            est = np.where(np.isfinite(self._filter.position), self._filter.position, est)
        alt = np.where(np.isfinite(est[:, 2]), est[:, 2], self.release_altitude_m)
        self.planned_en = self.plan.at(alt)
        self._track_yaw(yaw_meas, yaw_sigma)
        ok = fix_ok & self.nav.valid
        self.gps_valid = ok
        self.wind.update(velocity_enu, ok, alt, self.nav.yaw, vented, vel_sigma)
        self.hold_left = np.maximum(self.hold_left - 1, 0)
        self._contraction += (np.where(vented, 0.0, 1.0) - self._contraction) * np.where(
            vented, self._relax[0], self._relax[1])
        decide = np.flatnonzero(ok & self.enabled)
        vent = np.where(ok[:, None], self.command, vented)
        vent = np.where((self.hold_left == 0)[:, None] & ok[:, None], False, vent)
        if decide.size:
            vent[decide] = self._decide(decide, est, velocity_enu, alt, vented, remaining)
        vent &= self.enabled[:, None]
        self.active = vent.any(axis=1)
        return vent

    def _decide(self, rows, est, velocity_enu, alt, vented, remaining) -> np.ndarray:
        """Choose and start the cheapest action of the drops ``rows`` (module docstring)."""
        state = PlantState(pos=np.column_stack([est[rows, :2], alt[rows]]),
                           vel=velocity_enu[rows], yaw=self.nav.yaw[rows])
        sub = _TakeEstimator(self.wind, rows)
        m, k = rows.size, self._holds.size
        holding = self.hold_left[rows] > 0
        risers = np.concatenate([np.broadcast_to(self._risers, (m, k, 4)),
                                 (self.command[rows] & holding[:, None])[:, None]], axis=1)
        holds = np.concatenate([np.broadcast_to(self._holds, (m, k)),
                                (self.hold_left[rows] * self.nav.dt)[:, None]], axis=1)
        impacts = predict_impacts(_take(self.plant, rows), state, self.turn_rate_rad_s[rows],
                                  risers, holds, sub, self.params.step_s,
                                  self._contraction[rows])
        self.decisions += rows.size
        impacts = self._smooth(rows, impacts, np.where(holding, k, 0))
        miss = np.hypot(*(impacts - self.target_en[rows, None, :]).transpose(2, 0, 1))
        new = (risers & ~vented[rows, None, :]).sum(axis=2)                   # (m, K + 1)
        gas = self.params.gas_budget_inputs - self.inputs_used[rows]
        gas = np.where(remaining[rows] >= 0, np.minimum(gas, remaining[rows]), gas)
        spread = UNCERTAINTY_WEIGHT * self._drift_sigma(rows, alt[rows])
        expected = np.sqrt(miss ** 2 + spread[:, None] ** 2)
        price = self.params.input_price_m * new
        price = price * self._pace(rows, alt[rows], gas)[:, None]
        cost = np.where(new <= gas[:, None], expected + price, np.inf)
        best = np.argmin(cost, axis=1)
        at = np.arange(m)
        self.predicted_impact_en[rows] = impacts[:, 0]
        self.error_m[rows] = miss[:, 0]
        self.hold_left[rows] = np.where(best == k, self.hold_left[rows],
                                        self._hold_epochs[np.minimum(best, k - 1)])
        self.command[rows] = risers[at, best]
        self.inputs_used[rows] += new[at, best]
        self._expected[rows] = impacts[at, best]
        return risers[at, best]

    def _pace(self, rows, altitude_m, gas) -> np.ndarray:
        """Factor (m,) >= 1 on the input price: t_go / (``GAS_PACE_S`` x gas left) where the
        gas left is less than one input per ``GAS_PACE_S`` of the time to go t_go (step 6)."""
        z = np.maximum(altitude_m, 0.0)
        t_go = z / steady_descent_rate(_take(self.plant, rows), z)
        return np.maximum(1.0, t_go / (GAS_PACE_S * np.maximum(gas, 1)))

    def _drift_sigma(self, rows, altitude_m) -> np.ndarray:
        """Prior spread (m,) m of the drift still to come, per component: a forecast error
        of sigma_f with correlation length L along altitude, integrated over the descent
        z / w_d, has variance ~ sigma_f^2 2 L z / w_d^2 (z >> L) (step 6)."""
        wind = self.wind.params
        z = np.maximum(altitude_m, 0.0)
        rate = steady_descent_rate(_take(self.plant, rows), z)
        return wind.forecast_sigma_mps * np.sqrt(2.0 * wind.correlation_length_m * z) / rate

    def _smooth(self, rows, impacts, ref) -> np.ndarray:
        """Filter the neutral prediction: prior = the impact the last chosen action was
        predicted to give, measurement = the new neutral prediction (raw fixes jump by
        metres from epoch to epoch, and so does every prediction from them); the
        candidates keep their predicted shifts from neutral."""
        prior = self._expected[rows]
        known = np.isfinite(prior[:, 0])[:, None]
        meas = impacts[np.arange(rows.size), ref]
        filtered = np.where(known, prior + IMPACT_GAIN * (meas - prior), meas)
        return impacts + (filtered - meas)[:, None, :]


class _TakeEstimator:
    """The wind prediction of the drops ``rows`` of an estimator (what
    :func:`drift_grid` asks of it)."""

    def __init__(self, estimator: WindEstimator, rows: np.ndarray):
        self._e = estimator
        self._rows = rows

    def predicted_grid(self, altitude_m: np.ndarray) -> np.ndarray:
        return self._e.predicted_grid(altitude_m, self._rows)
