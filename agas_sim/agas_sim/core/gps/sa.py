"""SA-on GPS error model: the paper's 4th-order ARMAX transfer function ("Sensor Models"),
stabilised by reflecting its unstable pole, scaled per axis to the measured SA sigmas and
sampled every :data:`SA_ARMAX_DT_S` s, linearly interpolated to the output interval."""
from __future__ import annotations

import math
from typing import Annotated

import numpy as np
import scipy.linalg
from pydantic import BeforeValidator, Field, model_validator

from ..schema_tools import ParamsModel, quantity
from ..kernels import linear_filter
from ..streams import as_generators
from .base import (DEFAULT_DT_S, FT_M, PAPER_AXIS_OF_ENU, BufferedGpsModel, PerAxis, check_dt,
                   per_axis_field)
from .statistics import correlation_time_1e

#: Numerator of the paper's ARMAX transfer function, coefficients of z^4 ... z^0,
#: VERBATIM as printed (OCR ``42 15303 4 026082 + 0.25662"{-.0.0191``; leading power
#: and the sign of 1.5303 inferred, ``agas.md`` §2.1).
ARMAX_NUMERATOR_PRINTED = (1.0, -1.5303, 0.2608, 0.2566, -0.0191)

#: Denominator, VERBATIM as printed. NOTE: UNSTABLE as printed -- roots 1.1637,
#: 0.9153 +/- 0.1265j (|.| = 0.924), -0.3442; A(1) = -0.0051 < 0 puts one real root
#: outside the unit circle (the polynomial is within ~0.01 of (z-1)^3 (z+0.344), a
#: near triple integrator). Driven by white noise the verbatim filter diverges
#: geometrically (x1.16 per sample). :func:`armax_stable_denominator` derives the
#: stable model actually used.
ARMAX_DENOMINATOR_PRINTED = (1.0, -2.6500, 1.9532, 0.0337, -0.3420)

#: Measured SA error standard deviations, ft, paper axes (x, y, z): "56, 94 and 69 ft
#: (17, 29 and 21 m)" (Yuma Proving Ground Satellite Reference Station, > 2 h, mean
#: ~0 ft per axis). Paper value.
SA_SIGMA_PAPER_FT = (56.0, 94.0, 69.0)

#: The same, ENU order (via :data:`PAPER_AXIS_OF_ENU`), m: (28.65, 17.07, 21.03).
SA_SIGMA_ENU_M = tuple(SA_SIGMA_PAPER_FT[k] * FT_M for k in PAPER_AXIS_OF_ENU)

#: Sample interval of the ARMAX model, s. RECONSTRUCTION (not given in the paper). The
#: printed model's spectrum (kept by the stabilisation) has a 1/e autocorrelation lag
#: of ~7 samples and a damped oscillation of ~46 samples. With 15 s these become
#: ~104 s and ~11 min, the minutes-long correlation SA is known for, and the SA error
#: rate of change (what corrupts Doppler velocity) is 0.4-0.7 m/s per axis. With 1 s
#: SA would decorrelate in 7 s and the error would move by 2.5-10 m/s, which SA never
#: did. 15 s is also a standard reference-station logging interval: 2 h give ~480
#: samples, ample for the 13-parameter fit.
SA_ARMAX_DT_S = 15.0

#: White Doppler (receiver) velocity noise added to the SA-rate velocity error, m/s per
#: axis. RECONSTRUCTION: the paper has no velocity model; ~0.1 m/s is the order of a
#: C/A receiver's Doppler velocity noise (the AGAS flight-test DGPS, paper Table 2, is
#: specified at +/-0.1 m/s).
DOPPLER_SIGMA_MPS = 0.1


def reflect_unstable_roots(poly):
    """Reflect the roots of a polynomial that lie outside the unit circle to ``1/conj(p)``.

    For a denominator ``A(z)`` this turns an unstable filter into a stable one with the
    *same power-spectrum shape*: ``|e^{jw} - p| = |p| |e^{jw} - 1/conj(p)|`` for every
    frequency ``w``, so ``|H(e^{jw})|^2`` changes only by the constant factor
    ``prod |p|^2`` over the reflected roots (removed later by scaling to the measured
    sigma). This is the standard spectral-factorisation step (minimum-phase
    equivalent).

    Parameters
    ----------
    poly : array_like
        Real coefficients, highest power first, leading coefficient non-zero.

    Returns
    -------
    numpy.ndarray
        Real monic coefficients of the reflected polynomial (same degree), scaled to the
        leading coefficient of ``poly``.

    Raises
    ------
    ValueError
        If a root lies on the unit circle (|p| = 1 within 1e-9): it cannot be reflected.
    """
    c = np.asarray(poly, dtype=float)
    if c.ndim != 1 or c.size < 1 or c[0] == 0.0:
        raise ValueError('poly must be a 1-D coefficient array with a non-zero leading term')
    roots = np.roots(c)
    mag = np.abs(roots)
    if np.any(np.abs(mag - 1.0) < 1e-9):
        raise ValueError('poly has a root on the unit circle; it cannot be reflected')
    refl = np.where(mag > 1.0, 1.0 / np.conj(roots), roots)
    out = np.poly(refl)
    if np.max(np.abs(out.imag)) > 1e-9:
        raise ValueError('reflected polynomial is not real (unpaired complex roots)')
    return c[0] * out.real


def armax_stable_denominator(denominator=ARMAX_DENOMINATOR_PRINTED):
    """Stable denominator derived from the paper's printed ARMAX denominator.

    Method: :func:`reflect_unstable_roots` -- the root 1.1637 becomes 1/1.1637 =
    0.8594; the stable roots are kept. Result (for the printed coefficients)
    ``z^4 - 2.34571 z^3 + 1.50092 z^2 + 0.10174 z - 0.25257``.

    Parameters
    ----------
    denominator : array_like
        Coefficients of z^4 ... z^0; default :data:`ARMAX_DENOMINATOR_PRINTED`.

    Returns
    -------
    numpy.ndarray
        Stable monic denominator coefficients.
    """
    return reflect_unstable_roots(denominator)


def _df2t_state_matrices(b, a):
    """State-space form of the direct form II transposed state of ``scipy.signal.lfilter``
    (:func:`agas_sim.core.kernels.linear_filter`).

    With state ``s`` (lfilter's ``zi``), input ``w`` and output ``y``:
    ``y[k] = s0[k-1] + b0 w[k]`` and ``s[k] = F s[k-1] + G w[k]``.
    """
    n = len(a) - 1
    f = np.zeros((n, n))
    f[:-1, 1:] = np.eye(n - 1)
    f[:, 0] -= a[1:]
    g = b[1:] - a[1:] * b[0]
    return f, g


def _armax_stationary(b, a):
    """Stationary DF2T state covariance square root and unit-input output variance."""
    f, g = _df2t_state_matrices(b, a)
    p = scipy.linalg.solve_discrete_lyapunov(f, np.outer(g, g))
    p = 0.5 * (p + p.T)
    try:
        root = np.linalg.cholesky(p)
    except np.linalg.LinAlgError:       # numerically semi-definite: symmetric square root
        w, v = np.linalg.eigh(p)
        root = v * np.sqrt(np.clip(w, 0.0, None))
    var_y = float(p[0, 0] + b[0] ** 2)
    return root, var_y


def armax_autocorrelation(max_lag, numerator=ARMAX_NUMERATOR_PRINTED, denominator=None):
    """Autocorrelation of the stable ARMAX model's output at lags ``0 ... max_lag`` samples.

    Computed exactly from the impulse response ``h``:
    ``rho(k) = sum h[i] h[i+k] / sum h[i]^2`` (truncated where ``|h|`` < 1e-16).

    Parameters
    ----------
    max_lag : int
        Largest lag, samples (>= 0).
    numerator, denominator : array_like, optional
        Filter; default the printed numerator and :func:`armax_stable_denominator`.

    Returns
    -------
    numpy.ndarray
        ``rho`` of shape ``(max_lag + 1,)``, ``rho[0] = 1``.
    """
    b = np.asarray(numerator, dtype=float)
    a = armax_stable_denominator() if denominator is None else np.asarray(denominator, float)
    if np.max(np.abs(np.roots(a))) >= 1.0:
        raise ValueError('denominator must be stable (all roots inside the unit circle)')
    radius = np.max(np.abs(np.roots(a)))
    length = int(max_lag + 1 + math.ceil(math.log(1e-16) / math.log(max(radius, 1e-3))) + 16)
    imp = np.zeros(length)
    imp[0] = 1.0
    h, _ = linear_filter(b, a, imp)
    full = np.correlate(h, h, mode='full')[length - 1:]
    return full[:max_lag + 1] / full[0]


def _coefficients(value):
    return tuple(np.asarray(value).tolist()) if isinstance(value, np.ndarray) else (
        tuple(value) if isinstance(value, list) else value)


#: Transfer-function coefficients, highest power first.
Coefficients = Annotated[tuple[float, ...], BeforeValidator(_coefficients),
                         Field(min_length=2)]


class SaParams(ParamsModel):
    """Parameters of the SA-on ARMAX model (defaults: paper values and reconstructions).

    Parameters
    ----------
    sigma_m : float or sequence of 3 floats
        Stationary position-error standard deviation per ENU axis, m; default
        :data:`SA_SIGMA_ENU_M` (paper's 94, 56, 69 ft in E, N, U).
    armax_dt_s : float
        Sample interval of the ARMAX model, s (> 0); default :data:`SA_ARMAX_DT_S`.
        Must be an integer multiple (>= 1) of the output interval ``dt``.
    doppler_sigma_mps : float or sequence of 3 floats
        White velocity noise added to the SA rate, m/s per axis (>= 0); default
        :data:`DOPPLER_SIGMA_MPS`.
    numerator, denominator : sequence of float
        ARMAX transfer function, z^4 ... z^0; default the printed coefficients. The
        denominator is stabilised with :func:`reflect_unstable_roots`.
    """

    sigma_m: PerAxis = per_axis_field(SA_SIGMA_ENU_M, 'stationary position-error sigma per ENU '
                                   'axis', 'm')
    armax_dt_s: float = quantity(SA_ARMAX_DT_S, 'sample interval of the ARMAX model', 's',
                                 gt=0.0)
    doppler_sigma_mps: PerAxis = per_axis_field((DOPPLER_SIGMA_MPS,) * 3, 'white velocity noise '
                                             'added to the SA rate, per axis', 'm/s')
    numerator: Coefficients = quantity(ARMAX_NUMERATOR_PRINTED, 'ARMAX numerator, highest '
                                       'power first')
    denominator: Coefficients = quantity(ARMAX_DENOMINATOR_PRINTED, 'ARMAX denominator, '
                                         'highest power first (stabilised)')

    @model_validator(mode='after')
    def _filter(self):
        for name in ('numerator', 'denominator'):
            if getattr(self, name)[0] == 0.0:
                raise ValueError(f'{name}: the leading coefficient must not be zero')
        if len(self.numerator) > len(self.denominator):
            raise ValueError('the numerator degree must not exceed the denominator degree')
        return self


class SaGpsModel(BufferedGpsModel):
    """SA-on GPS error model: stabilised paper ARMAX filter, scaled per axis ("Sensor Models").

    Per drop and ENU axis ``i`` the ARMAX output at ARMAX epochs ``k T``
    (``T`` = ``params.armax_dt_s``) is ``y_i[k] = g_i (B(q) / A_s(q)) w_i[k]`` with
    ``w`` unit white Gaussian, ``B`` the printed numerator, ``A_s`` the stabilised
    denominator (:func:`armax_stable_denominator`) and
    ``g_i = sigma_i / sqrt(var of B/A_s driven by unit noise)``; the filter state
    starts in its stationary distribution, so there is no transient. Output epochs
    ``t = j dt`` (``T = m dt``, integer ``m >= 1``) interpolate linearly between ARMAX
    epochs. Velocity error: the time derivative of that interpolated position error
    (SA dither corrupts pseudorange rate as it corrupts range, so a Doppler velocity
    inherits the SA rate) plus white Doppler noise of ``params.doppler_sigma_mps``.

    Random numbers per drop: from the drop's generator, 4 x 3 normals at construction
    (initial state, axis-major), 3 (first ARMAX epoch), then 3 per ARMAX interval
    (next epoch), so the position stream does not depend on ``dt``; from a child
    generator spawned from it at construction (``Generator.spawn``), 3 normals per
    output epoch (velocity noise).

    Parameters
    ----------
    rngs : numpy.random.Generator or sequence of them
        One generator per drop (``streams(seeds, 'gps')``).
    dt : float
        Output interval, s; ``params.armax_dt_s / dt`` must be an integer >= 1.
    params : SaParams
        Model parameters.
    """

    kind = 'sa'

    def __init__(self, rngs, dt=DEFAULT_DT_S, params: SaParams | None = None):
        gens = as_generators(rngs)
        dt = check_dt(dt)
        p = SaParams() if params is None else params
        ratio = p.armax_dt_s / dt
        m = int(round(ratio))
        if m < 1 or abs(ratio - m) > 1e-9 * max(ratio, 1.0):
            raise ValueError(f'dt must divide SaParams.armax_dt_s={p.armax_dt_s} s an integer '
                             f'number of times (dt = armax_dt_s / m, m = 1, 2, ...), got dt={dt}')
        super().__init__(gens, dt)
        self.params = p
        self._m = m
        self._vgens = self._velocity_generators()
        self._b = np.asarray(p.numerator, dtype=float)
        self._a = reflect_unstable_roots(p.denominator)
        b_full = np.zeros(len(self._a))
        b_full[len(self._a) - len(self._b):] = self._b
        self._b = b_full
        self._order = len(self._a) - 1
        root, var_unit = _armax_stationary(self._b, self._a)
        self._state_root = root
        self.unit_variance = var_unit
        self._gain = np.asarray(p.sigma_m) / math.sqrt(var_unit)
        rho = armax_autocorrelation(400, self._b, self._a)
        self._rho1 = float(rho[1])
        #: 1/e correlation time of the position error per ENU axis, s, shape (3,)
        #: (analytic, at ARMAX epochs; the same on every axis).
        self.correlation_time_s = np.full(3, correlation_time_1e(rho, p.armax_dt_s))
        self._doppler = np.asarray(p.doppler_sigma_mps)
        self._frac = np.arange(m, dtype=float) / m
        # initial state (stationary) and first ARMAX epoch
        init = self._normals(1, 3 * self._order + 3)[:, 0, :]          # (n, 3*order + 3)
        z = init[:, :3 * self._order].reshape(self.n, 3, self._order)
        zi = np.zeros((self.n, 3, self._order))
        for r in range(self._order):            # zi = root @ z, explicit sum (no BLAS,
            acc = np.zeros((self.n, 3))         # whose summation order may depend on n)
            for c in range(self._order):
                acc = acc + root[r, c] * z[:, :, c]
            zi[:, :, r] = acc
        w0 = init[:, 3 * self._order:].reshape(self.n, 3, 1)
        y0, self._zi = linear_filter(self._b, self._a, w0, zi)
        self._y_prev = y0[:, :, 0] * self._gain                          # (n, 3), m

    @property
    def position_sigma_m(self):
        """Nominal stationary position-error sigma per ENU axis, m, shape (3,)."""
        return np.asarray(self.params.sigma_m, dtype=float)

    @property
    def velocity_sigma_mps(self):
        """Nominal velocity-error sigma per ENU axis, m/s, shape (3,).

        ``sqrt((sigma_i sqrt(2 (1 - rho_1)) / T)^2 + doppler_i^2)``: the SA rate over one
        ARMAX interval plus the Doppler noise.
        """
        rate = self.position_sigma_m * math.sqrt(2.0 * (1.0 - self._rho1)) / self.params.armax_dt_s
        return np.sqrt(rate ** 2 + self._doppler ** 2)

    def _generate(self):
        m, n = self._m, self.n
        frames = min(4096, max(1, self.block_elements // (n * 3 * (m + 1))))
        w = self._normals(frames, 3)                                       # (n, K, 3)
        wa = np.ascontiguousarray(w.transpose(0, 2, 1))                     # (n, 3, K)
        y, self._zi = linear_filter(self._b, self._a, wa, self._zi)
        y = y * self._gain[None, :, None]
        knots = np.concatenate([self._y_prev[:, :, None], y], axis=-1)      # (n, 3, K+1)
        self._y_prev = knots[:, :, -1].copy()
        d = knots[:, :, 1:] - knots[:, :, :-1]                              # (n, 3, K)
        pos = knots[:, :, :-1, None] + self._frac * d[..., None]            # (n, 3, K, m)
        pos = pos.transpose(2, 3, 0, 1).reshape(frames * m, n, 3)
        rate = (d / self.params.armax_dt_s).transpose(2, 0, 1)              # (K, n, 3)
        wv = self._normals(frames * m, 3, self._vgens)                     # (n, K*m, 3)
        wv = wv.reshape(n, frames, m, 3).transpose(1, 2, 0, 3)            # (K, m, n, 3)
        vel = rate[:, None, :, :] + self._doppler * wv
        return pos, vel.reshape(frames * m, n, 3)
