"""SA-off GPS error model: the Draper P-code noise structure adapted to a C/A receiver (paper
Table 1): per axis an exponentially correlated "accuracy" error plus "jitter" (a faster
exponentially correlated error and uniform quantisation noise)."""
from __future__ import annotations

import math

import numpy as np
import scipy.special

from ..gauss_markov import gauss_markov, gauss_markov_coefficients
from ..schema_tools import ParamsModel, quantity
from ..streams import as_generators
from .base import DEFAULT_DT_S, FT_M, BufferedGpsModel, PerAxis, check_dt, per_axis_field
from .sa import DOPPLER_SIGMA_MPS
from .statistics import correlation_time_1e

# Table 1 is illegible in the OCR except its row labels and the quantisation row.
# OCR fragments (C/A column, Draper column): accuracy sigma "0. 0 4500", accuracy tau
# "010 o 0L", jitter sigma "8 IEETIRE", jitter tau "0(}5 CTL00s", uniform noise
# "q/[2*sqrt(3)]" in both. The paper kept the Draper time constants and adjusted only
# the two sigmas. Values below: RECONSTRUCTIONS, documented one by one.

#: Accuracy (exponentially correlated) time constant, s. RECONSTRUCTION: OCR "010"
#: read as 10 s.
NO_SA_ACCURACY_TAU_S = 10.0

#: Jitter (faster exponentially correlated) time constant, s. RECONSTRUCTION: OCR
#: "0(}5" read as 0.5 s.
NO_SA_JITTER_TAU_S = 0.5

#: Jitter standard deviation, m per axis: 8 ft. RECONSTRUCTION: OCR "8" (C/A column).
NO_SA_JITTER_SIGMA_M = 8.0 * FT_M

#: Quantisation interval q, m: 1 ft (uniform noise sigma q/(2 sqrt 3) = 0.088 m).
#: RECONSTRUCTION: q is not printed; 1 ft matches the table's units and the output
#: resolution of receivers of the time (NMEA lat/lon to 1e-4 arcmin ~ 0.6 ft).
#: Negligible in the error budget.
NO_SA_QUANTISATION_M = 1.0 * FT_M

#: Accuracy standard deviation, m per axis: 38 ft = 11.58 m. RECONSTRUCTION, solved
#: (with the four values above and :data:`DEFAULT_DT_S`) so that the expected
#: three-axis sigma over a 50-s run (:func:`three_axis_sigma`,
#: :func:`expected_three_axis_sigma`) is 17.2 m = 56.3 ft, the paper's 50-s value.
#: Equal on all axes: Table 1 has one value per parameter.
NO_SA_ACCURACY_SIGMA_M = 38.0 * FT_M

#: White velocity error, m/s per axis (Doppler velocity, independent of the position
#: error). RECONSTRUCTION: see :data:`DOPPLER_SIGMA_MPS`.
NO_SA_VELOCITY_SIGMA_MPS = DOPPLER_SIGMA_MPS

#: Length of the paper's no-SA run whose three-axis sigma was 56.3 ft (17.2 m), s.
NO_SA_RUN_S = 50.0

#: Paper's three-axis sigma of that run, m (56.3 ft).
NO_SA_THREE_AXIS_SIGMA_PAPER_M = 17.2


def _ar1_window_factor(tau_s, dt, n):
    """E[sample variance (ddof=1) over n samples] / sigma^2 of a stationary AR(1)."""
    if tau_s <= 0.0:
        return 1.0
    r = math.exp(-dt / tau_s)
    k = np.arange(1, n)
    sum_r = n + 2.0 * float(np.sum((n - k) * r ** k))     # sum_ij r^|i-j|
    return (n - sum_r / n) / (n - 1)


class NoSaParams(ParamsModel):
    """Parameters of the SA-off Draper-style model (paper Table 1, reconstructed).

    Parameters
    ----------
    accuracy_sigma_m : float or sequence of 3 floats
        "Accuracy" Gauss-Markov standard deviation per ENU axis, m (>= 0); default
        :data:`NO_SA_ACCURACY_SIGMA_M`.
    accuracy_tau_s : float
        Its correlation time constant, s (> 0); default :data:`NO_SA_ACCURACY_TAU_S`.
    jitter_sigma_m : float or sequence of 3 floats
        "Jitter" Gauss-Markov standard deviation per axis, m (>= 0); default
        :data:`NO_SA_JITTER_SIGMA_M`.
    jitter_tau_s : float
        Its correlation time constant, s (> 0); default :data:`NO_SA_JITTER_TAU_S`.
    quantisation_m : float or sequence of 3 floats
        Quantisation interval q per axis, m (>= 0); uniform noise U(-q/2, q/2) of
        standard deviation q / (2 sqrt 3); default :data:`NO_SA_QUANTISATION_M`.
    velocity_sigma_mps : float or sequence of 3 floats
        White velocity error per axis, m/s (>= 0); default
        :data:`NO_SA_VELOCITY_SIGMA_MPS`.
    """

    accuracy_sigma_m: PerAxis = per_axis_field((NO_SA_ACCURACY_SIGMA_M,) * 3, '"accuracy" '
                                            'Gauss-Markov sigma per ENU axis', 'm')
    accuracy_tau_s: float = quantity(NO_SA_ACCURACY_TAU_S, '"accuracy" correlation time '
                                     'constant', 's', gt=0.0)
    jitter_sigma_m: PerAxis = per_axis_field((NO_SA_JITTER_SIGMA_M,) * 3, '"jitter" Gauss-Markov '
                                          'sigma per axis', 'm')
    jitter_tau_s: float = quantity(NO_SA_JITTER_TAU_S, '"jitter" correlation time constant',
                                   's', gt=0.0)
    quantisation_m: PerAxis = per_axis_field((NO_SA_QUANTISATION_M,) * 3, 'quantisation '
                                          'interval q per axis', 'm')
    velocity_sigma_mps: PerAxis = per_axis_field((NO_SA_VELOCITY_SIGMA_MPS,) * 3, 'white '
                                              'velocity error per axis', 'm/s')


def expected_three_axis_sigma(params: NoSaParams | None = None, dt=DEFAULT_DT_S,
                              run_s=NO_SA_RUN_S):
    """Expected three-axis sigma of the no-SA model over a run, exact, in RMS sense.

    Returns ``sqrt(E[S^2])`` with ``S`` from :func:`three_axis_sigma` (ddof=1) over
    ``N = round(run_s / dt)`` consecutive samples of a stationary model:
    ``E[s_i^2] = sum_c sigma_c^2 f_c`` with ``f_c = (N - (1/N) sum_jk rho_c^|j-k|)/(N-1)``
    for each Gauss-Markov component (``rho_c = exp(-dt/tau_c)``) and ``f = 1`` for the
    white quantisation noise.

    Parameters
    ----------
    params : NoSaParams, optional
        Model parameters; default :class:`NoSaParams`.
    dt : float
        Sample interval, s.
    run_s : float
        Run length, s; default :data:`NO_SA_RUN_S`.

    Returns
    -------
    float
        Expected three-axis sigma, m.
    """
    p = NoSaParams() if params is None else params
    n = int(round(run_s / dt))
    if n < 2:
        raise ValueError(f'run_s / dt must give at least 2 samples, got {n}')
    fa = _ar1_window_factor(p.accuracy_tau_s, dt, n)
    fj = _ar1_window_factor(p.jitter_tau_s, dt, n)
    var = (fa * np.square(p.accuracy_sigma_m) + fj * np.square(p.jitter_sigma_m)
           + np.square(p.quantisation_m) / 12.0)
    return float(math.sqrt(float(np.sum(var))))


class NoSaGpsModel(BufferedGpsModel):
    """SA-off GPS error model: Draper accuracy + jitter structure (paper Table 1).

    Per drop and ENU axis, with ``phi_c = exp(-dt / tau_c)`` (exact discretisation of a
    first-order Gauss-Markov process):

        a[k] = phi_a a[k-1] + sigma_a sqrt(1 - phi_a^2) w_a[k]      (accuracy)
        j[k] = phi_j j[k-1] + sigma_j sqrt(1 - phi_j^2) w_j[k]      (jitter, correlated)
        u[k] = q (Phi(w_q[k]) - 1/2) ~ U(-q/2, q/2)                 (jitter, quantisation)
        e[k] = a[k] + j[k] + u[k]

    ``Phi`` is the standard normal CDF (probability integral transform, so that all
    draws are normals). Both Gauss-Markov states start stationary. Velocity error: white
    Gaussian of ``params.velocity_sigma_mps`` (Doppler velocity noise, independent of
    the position error; the Gauss-Markov error has no derivative to take).

    Random numbers per drop: from the drop's generator, 6 normals at construction
    (accuracy E, N, U; jitter E, N, U initial states), then 9 per epoch: ``w_a`` (3),
    ``w_j`` (3), ``w_q`` (3); from a child generator spawned from it at construction
    (``Generator.spawn``), 3 per epoch (velocity).

    Parameters
    ----------
    rngs : numpy.random.Generator or sequence of them
        One generator per drop (``streams(seeds, 'gps')``).
    dt : float
        Output interval, s (> 0).
    params : NoSaParams
        Model parameters.
    """

    kind = 'no_sa'

    def __init__(self, rngs, dt=DEFAULT_DT_S, params: NoSaParams | None = None):
        gens = as_generators(rngs)
        dt = check_dt(dt)
        super().__init__(gens, dt)
        p = NoSaParams() if params is None else params
        self.params = p
        sig = np.array([p.accuracy_sigma_m, p.jitter_sigma_m])                # (2, 3)
        coefficients = [gauss_markov_coefficients(dt, tau, sigma) for tau, sigma in
                        ((p.accuracy_tau_s, sig[0]), (p.jitter_tau_s, sig[1]))]
        self._phi = np.array([phi for phi, _ in coefficients])
        self._drive = np.array([drive for _, drive in coefficients])         # (2, 3)
        self._q = np.asarray(p.quantisation_m)
        self._vs = np.asarray(p.velocity_sigma_mps)
        self._vgens = self._velocity_generators()
        init = self._normals(1, 6)[:, 0, :].reshape(self.n, 2, 3)
        self._x = init * sig[None]                                            # (n, 2, 3)
        rho = self.position_autocorrelation(np.arange(0, int(20 * p.accuracy_tau_s / dt) + 2))
        #: 1/e correlation time of the position error per ENU axis, s, shape (3,)
        #: (analytic).
        self.correlation_time_s = np.asarray(correlation_time_1e(rho, dt), dtype=float)

    @property
    def position_sigma_m(self):
        """Nominal stationary position-error sigma per ENU axis, m, shape (3,).

        ``sqrt(sigma_a^2 + sigma_j^2 + q^2 / 12)``.
        """
        p = self.params
        return np.sqrt(np.square(p.accuracy_sigma_m) + np.square(p.jitter_sigma_m)
                       + np.square(p.quantisation_m) / 12.0)

    @property
    def velocity_sigma_mps(self):
        """Nominal velocity-error sigma per ENU axis, m/s, shape (3,)."""
        return np.asarray(self.params.velocity_sigma_mps, dtype=float)

    def position_autocorrelation(self, lags):
        """Analytic autocorrelation of the position error at integer lags (samples).

        Parameters
        ----------
        lags : array_like of int
            Lags, samples of ``dt``.

        Returns
        -------
        numpy.ndarray
            ``rho`` per lag and axis, shape ``(len(lags), 3)``.
        """
        p = self.params
        k = np.abs(np.asarray(lags, dtype=float))[:, None]
        va, vj = np.square(p.accuracy_sigma_m), np.square(p.jitter_sigma_m)
        vq = np.square(p.quantisation_m) / 12.0
        r = va * self._phi[0] ** k + vj * self._phi[1] ** k + vq * (k == 0)
        return r / (va + vj + vq)

    def _generate(self):
        n = self.n
        steps = min(4096, max(1, self.block_elements // (n * 12)))
        w = self._normals(steps, 9)                                          # (n, S, 9)
        pos = np.zeros((n, 3, steps))
        for c in range(2):
            wc = np.ascontiguousarray(w[:, :, 3 * c:3 * c + 3].transpose(0, 2, 1))  # (n, 3, S)
            xc = gauss_markov(wc, float(self._phi[c]), self._drive[c][:, None],
                              self._x[:, c, :])
            self._x[:, c, :] = xc[:, :, -1]
            pos = pos + xc
        u = self._q[None, :, None] * (scipy.special.ndtr(w[:, :, 6:9].transpose(0, 2, 1)) - 0.5)
        pos = (pos + u).transpose(2, 0, 1)                                   # (S, n, 3)
        vel = (self._vs * self._normals(steps, 3, self._vgens)).transpose(1, 0, 2)
        return np.ascontiguousarray(pos), np.ascontiguousarray(vel)
