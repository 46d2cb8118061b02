"""Responses of the augmented aircraft without the pilot: n_z step responses against the
Design Challenge envelopes, and the vertical-gust response (thesis ch. III, V, App. C).

The *augmented aircraft* is the closed loop of :func:`~sas_optimizer.models.closed_loop`
with the pilot out of the loop (Kp = 0): airframe, servo, SAS with its sensor filters,
bending modes (orders 13, 14) and the pre-filter (order 14).  The pilot, command and
remnant states then carry no signal and are dropped, as is θ (an integrator nothing
reads).  Two inputs drive what remains:

* the **stick** δp, entering exactly where the thesis's δp = δp' + δr does (the servo
  input, or the pre-filter input at order 14): "The input ... was a commanded step
  elevator deflection" (thesis ch. V, analog simulation);
* the **vertical gust** wg, through the aerodynamic angle of attack (thesis eqs. 9-10:
  α̇ = Zα α + q + Zδ δe + (Zα/U0) wg, q̇ = Mα α + Mq q + Mδ δe + (Mα/U0) wg): in the
  w-form of the models wg adds to w wherever w enters through an aerodynamic force, i.e.
  exactly along the w column of A (q̇, ẇ, and the sensor filter through n_z and q̇), and
  n_z = −(Zw (w + wg) + Zδ' δe)/g.

Design Challenge requirements used here (thesis ch. III):

* n_z step response normalised in amplitude by its steady state and in time by τ, a
  discrete function of q̄ (:func:`normalising_time`), inside the envelopes of thesis
  Fig. 6, whose corner points are lost in the OCR: :data:`ENVELOPE_UPPER` and
  :data:`ENVELOPE_LOWER` are reconstructions (justified there and in
  ``docs/sas_service.md``);
* with no pilot input, the response to the vertical gust below 0.1 g rms
  (:data:`GUST_NZ_LIMIT`), gust zero-mean Gaussian with first-order PSD (thesis eq. 19,
  garbled; reading of the reference §3.5)
  G(ω) = (2σ²ωc/π)/(ω² + ωc²) on ω >= 0, σ = 5 ft/s, ωc = U0/1000 rad/s,
  i.e. wg = √(2σ²/ωc) · ωc/(s + ωc) · white noise of unit intensity, Var(wg) = σ².
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov

from .models import SASGains
from .problem import PaperPilotProblem
from .quantities import DYNAMIC_PRESSURE, Quantity

__all__ = [
    'TAU_LOW_QBAR', 'TAU_HIGH_QBAR', 'QBAR_TAU_BREAK', 'ENVELOPE_UPPER', 'ENVELOPE_LOWER',
    'GUST_SIGMA', 'GUST_SCALE_LENGTH', 'GUST_NZ_LIMIT', 'normalising_time',
    'AugmentedAircraft', 'augmented_aircraft', 'StepResponse', 'nz_step_response',
    'envelope', 'GustResult', 'gust_response', 'short_period',
]

#: τ for 150 <= q̄ < 500 psf, s [seed, ch. III: "τ = 3.0 sec, 150 ≤ q̄ < 500 psf"].
TAU_LOW_QBAR = 3.0
#: τ for 500 <= q̄ <= 1500 psf, s [seed, ch. III: "1.0 sec, 500 ≤ q̄ ≤ 1500 psf"].
TAU_HIGH_QBAR = 1.0
#: q̄ at which τ switches, psf [seed].
QBAR_TAU_BREAK = 500.0

#: Upper boundary of the normalised n_z step response, (t/τ, n_z/n_z,ss) corner points
#: [reconstructed].  Thesis Fig. 6 is lost except the labels "2.0" and "3.0 sec"; the text
#: says the envelopes "appear to be contrived limits on more conventional parameters such
#: as rise time, settling time, peak overshoot and undershoot".  Reconstruction: peak
#: overshoot <= 30 % up to t = 1.5 τ, settling into +10 % by t = 2 τ (the "2.0" label read
#: as the normalised-time corner), held to the end of the plotted 3 τ.
ENVELOPE_UPPER = ((0.0, 1.3), (1.5, 1.3), (2.0, 1.1), (3.0, 1.1))
#: Lower boundary, same form [reconstructed].  n_z may dip to −0.05 in the first 0.2 τ: the
#: thesis says all five simulated conditions had "a large negative normal acceleration spike
#: at t = 0+" outside the envelope, that the 5 rad/s pre-filter "effectively removed" the
#: narrow spike of FC 5 but not the wide one of FC 13; with the thesis's own Table VI gains
#: in this model those three statements hold for a tolerance between −0.09 and −0.03
#: (spikes −0.09 ... −0.16 unfiltered; FC 5 −0.03, FC 13 −0.09 filtered), of which −0.05 is
#: taken.  It must reach 0.6 by 0.6 τ and 0.9 by 1.0 τ (rise time: the 2 rad/s pre-filter was
#: "too restrictive, lowering rise times below acceptable limits" "for the most part"; with
#: the Table VI gains it misses this at FC 1, 3, 5, 9 and meets it at FC 13, while 5 rad/s
#: meets it except for a 0.004 graze at FC 3), and stay above 0.9 (undershoot after the peak
#: <= 10 %) to 3 τ.
ENVELOPE_LOWER = ((0.0, -0.05), (0.2, -0.05), (0.6, 0.6), (1.0, 0.9), (3.0, 0.9))

#: rms of the vertical gust, ft/s [seed, eq. 19: "σ = 5.0 fps"].
GUST_SIGMA = 5.0
#: L in ωc = U0/L, ft [seed, eq. 19: "ωc = U0/1000 rad/sec"].
GUST_SCALE_LENGTH = 1000.0
#: Design Challenge limit on the gust response, g rms [seed, ch. III].
GUST_NZ_LIMIT = 0.1

_GUST_RMS = Quantity('GustRms', 'rms of the vertical gust', 'ft/s', gt=0.0)
_GUST_LENGTH = Quantity('GustScaleLength', 'gust scale length L in omega_c = U0/L', 'ft',
                        gt=0.0)
_LENGTH_IN_TAU = Quantity('ResponseLength', 'length of the step response', 'tau', gt=0.0)

#: States that carry no signal with the pilot out of the loop (Kp = 0, no remnant).
_PILOT_STATES = ('theta', 'y1', 'y2', 'theta_c', 'delta_r')


def normalising_time(qbar: float) -> float:
    """Design Challenge time normaliser τ(q̄), s (thesis ch. III; discrete in q̄).

    Parameters
    ----------
    qbar : float
        Dynamic pressure, psf.

    Returns
    -------
    float
        :data:`TAU_LOW_QBAR` (3 s) below :data:`QBAR_TAU_BREAK` (500 psf), else
        :data:`TAU_HIGH_QBAR` (1 s).
    """
    q = DYNAMIC_PRESSURE.check(qbar, 'qbar')
    return TAU_LOW_QBAR if q < QBAR_TAU_BREAK else TAU_HIGH_QBAR


@dataclass(frozen=True, eq=False)
class AugmentedAircraft:
    """The aircraft with its SAS and no pilot: ẋ = A x + b_stick δp + b_gust wg.

    Attributes
    ----------
    A : ndarray, shape (n, n)
    b_stick : ndarray, shape (n,)
        Input vector of the stick δp, rad.
    b_gust : ndarray, shape (n,)
        Input vector of the vertical gust wg, ft/s.
    state_names : tuple of str
    outputs : dict of str to (ndarray, float)
        Output row c and gust feed-through d (y = c x + d wg): ``nz`` (g), ``q`` (rad/s),
        ``alpha`` (rad, inertial), ``delta_e`` (rad), ``delta_e_rate`` (rad/s).
    order : int
    gains : SASGains
    """

    A: np.ndarray
    b_stick: np.ndarray
    b_gust: np.ndarray
    state_names: tuple[str, ...]
    outputs: dict
    order: int
    gains: SASGains


def augmented_aircraft(problem: PaperPilotProblem, gains: SASGains) -> AugmentedAircraft:
    """The augmented aircraft of ``problem`` (orders 9, 13, 14) with SAS ``gains``.

    Built from the problem's closed loop at Kp = 0 (see the module docstring), so it is
    the same airframe, servo, SAS, bending and pre-filter the ratings use.

    Parameters
    ----------
    problem : PaperPilotProblem
    gains : SASGains

    Returns
    -------
    AugmentedAircraft
    """
    if problem.order == 5:
        raise ValueError('problem.order: the original (order 5) loop has no servo or SAS')
    m = problem.model(0.0, 0.0, gains)
    keep = [i for i, name in enumerate(m.state_names) if name not in _PILOT_STATES]
    ix = {name: i for i, name in enumerate(m.state_names)}
    A = m.A[np.ix_(keep, keep)]
    # the stick δp = δp' + δr enters where the remnant state does (eqs. 58, 66)
    b_stick = m.A[keep, ix['delta_r']]
    b_gust = m.A[keep, ix['w']]
    outputs = {}
    for name in ('nz', 'q', 'alpha', 'delta_e', 'delta_e_rate'):
        c = m.output(name)
        outputs[name] = (c[keep], float(c[ix['w']]) if name == 'nz' else 0.0)
    return AugmentedAircraft(A=A, b_stick=b_stick, b_gust=b_gust,
                             state_names=tuple(m.state_names[i] for i in keep),
                             outputs=outputs, order=problem.order, gains=gains)


def short_period(problem: PaperPilotProblem, gains: SASGains) -> tuple[float, float]:
    """Frequency (rad/s) and damping ratio of the augmented short period.

    The oscillatory eigenvalue pair of the augmented aircraft with the largest
    participation of q and w below 20 rad/s (bending modes and the sensor filter excluded);
    (NaN, NaN) if the short period has split into two real roots.
    """
    ac = augmented_aircraft(problem, gains)
    lam, vec = np.linalg.eig(ac.A)
    rigid = [ac.state_names.index('q'), ac.state_names.index('w')]
    best, weight = None, -1.0
    for k, s in enumerate(lam):
        if s.imag <= 1e-9 or abs(s) > 20.0:
            continue
        v = vec[:, k] / np.linalg.norm(vec[:, k])
        w = float(np.sum(np.abs(v[rigid]) ** 2))
        if w > weight:
            best, weight = s, w
    if best is None:
        return math.nan, math.nan
    return float(abs(best)), float(-best.real / abs(best))


@dataclass
class StepResponse:
    """n_z response of the augmented aircraft to a unit stick step.

    Attributes
    ----------
    t : ndarray
        Time, s.
    tau : float
        Design Challenge normaliser τ(q̄), s.
    nz : ndarray
        n_z(t)/n_z(∞) (dimensionless).
    nz_rate : ndarray
        ṅz(t)/n_z(∞), 1/s.
    nz_steady : float
        n_z(∞), g per rad of stick.
    inside : bool
        Whether the normalised response stays inside :func:`envelope` on t/τ <= 3.
    violation : float
        Largest distance outside the envelope, in normalised n_z (0 if inside).
    min_nz : float
        Most negative normalised n_z in the first τ (the "negative spike at t = 0+").
    stable : bool
        Whether the augmented aircraft is stable; if not, the responses are NaN,
        ``inside`` is False and ``violation`` inf.
    """

    t: np.ndarray
    tau: float
    nz: np.ndarray
    nz_rate: np.ndarray
    nz_steady: float
    inside: bool
    violation: float
    min_nz: float
    stable: bool = True

    def to_dict(self) -> dict:
        """Scalars only (no time histories; non-finite values as None)."""
        def num(v):
            return v if math.isfinite(v) else None
        return {'tau': self.tau, 'nz_steady': num(self.nz_steady), 'inside': self.inside,
                'violation': num(self.violation), 'min_nz': num(self.min_nz),
                'stable': self.stable}


def envelope(T: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Reconstructed Design Challenge n_z envelopes at normalised time T = t/τ.

    Returns
    -------
    lower, upper : ndarray
        Boundaries of n_z/n_z,ss (piecewise linear through :data:`ENVELOPE_LOWER` and
        :data:`ENVELOPE_UPPER`, held constant beyond the last corner).
    """
    T = np.asarray(T, dtype=float)
    lo = np.interp(T, *zip(*ENVELOPE_LOWER, strict=True))
    hi = np.interp(T, *zip(*ENVELOPE_UPPER, strict=True))
    return lo, hi


def nz_step_response(problem: PaperPilotProblem, gains: SASGains, *, t_end_tau: float = 3.0,
                     n: int = 601) -> StepResponse:
    """n_z response of the augmented aircraft to a unit step of the stick δp.

    With the pre-filter (order 14) the step passes through the ωp lag (thesis App. D,
    Fig. 12).  Exact zero-order-hold solution x_{k+1} = Φ x_k + Γ, Φ = e^{A Δt},
    Γ = A⁻¹(Φ − I) b.

    Parameters
    ----------
    problem : PaperPilotProblem
        Order 9, 13 or 14 (14 = with the pre-filter).
    gains : SASGains
    t_end_tau : float
        Length of the response in units of τ(q̄).
    n : int
        Number of time points.

    Returns
    -------
    StepResponse
    """
    _LENGTH_IN_TAU.check(t_end_tau, 't_end_tau')
    ac = augmented_aircraft(problem, gains)
    tau = normalising_time(problem.fc.qbar)
    t = np.linspace(0.0, t_end_tau * tau, int(n))
    dt = t[1] - t[0]
    A, b = ac.A, ac.b_stick
    if not np.max(np.linalg.eigvals(A).real) < 0.0:
        nan = np.full(len(t), math.nan)
        return StepResponse(t=t, tau=tau, nz=nan, nz_rate=nan, nz_steady=math.nan,
                            inside=False, violation=math.inf, min_nz=math.nan, stable=False)
    Phi = expm(A * dt)
    Gamma = np.linalg.solve(A, (Phi - np.eye(len(b))) @ b)
    c = ac.outputs['nz'][0]
    x = np.zeros(len(b))
    nz = np.empty(len(t))
    rate = np.empty(len(t))
    for k in range(len(t)):
        nz[k] = c @ x
        rate[k] = c @ (A @ x + b)
        x = Phi @ x + Gamma
    steady = float(-c @ np.linalg.solve(A, b))
    nz_n, rate_n = nz / steady, rate / steady
    lo, hi = envelope(t / tau)
    over = np.maximum(nz_n - hi, 0.0)
    under = np.maximum(lo - nz_n, 0.0)
    violation = float(max(over.max(), under.max()))
    first = t <= tau
    return StepResponse(t=t, tau=tau, nz=nz_n, nz_rate=rate_n, nz_steady=steady,
                        inside=violation <= 1e-9, violation=violation,
                        min_nz=float(nz_n[first].min()))


@dataclass
class GustResult:
    """Vertical-gust response of the augmented aircraft (no pilot input).

    Attributes
    ----------
    fc : int or str
    nz_rms : float
        rms c.g. normal acceleration, g.
    q_rms : float
        rms pitch rate, rad/s.
    rate_rms : float
        rms elevator rate, rad/s.
    limit : float
        The Design Challenge limit, g rms.
    meets : bool
        ``nz_rms < limit`` (False if unstable).
    stable : bool
        Whether the augmented aircraft is stable (the rms values are inf if not).
    gust_rms : float
        σ of wg, ft/s.
    omega_c : float
        Gust break frequency U0/L, rad/s.
    """

    fc: int | str
    nz_rms: float
    q_rms: float
    rate_rms: float
    limit: float
    meets: bool
    stable: bool
    gust_rms: float
    omega_c: float

    def to_dict(self) -> dict:
        """JSON-friendly dict (inf rms of an unstable aircraft as None)."""
        def num(v):
            return v if math.isfinite(v) else None
        return {'fc': self.fc, 'nz_rms': num(self.nz_rms), 'q_rms': num(self.q_rms),
                'rate_rms': num(self.rate_rms), 'limit': self.limit, 'meets': self.meets,
                'stable': self.stable, 'gust_rms': self.gust_rms, 'omega_c': self.omega_c}


def gust_response(problem: PaperPilotProblem, gains: SASGains, *,
                  sigma: float = GUST_SIGMA,
                  scale_length: float = GUST_SCALE_LENGTH) -> GustResult:
    """Steady-state rms response to the first-order vertical gust (thesis eq. 19).

    The gust state ẇg = −ωc wg + ωc √(2σ²/ωc) η, η of unit intensity, is appended to the
    augmented aircraft; the covariance solves A X + X Aᵀ + B Bᵀ = 0 (sensor noise off:
    the response to the gust alone).

    Parameters
    ----------
    problem : PaperPilotProblem
    gains : SASGains
    sigma : float
        Gust rms, ft/s (5 in the Design Challenge; the thesis's analog runs used
        5/√π = 2.82 ft/s, see ``docs/sas_service.md``).
    scale_length : float
        L in ωc = U0/L, ft.

    Returns
    -------
    GustResult
    """
    sigma = _GUST_RMS.check(sigma, 'sigma')
    L = _GUST_LENGTH.check(scale_length, 'scale_length')
    ac = augmented_aircraft(problem, gains)
    wc = problem.fc.U0 / L
    n = ac.A.shape[0]
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = ac.A
    A[:n, n] = ac.b_gust
    A[n, n] = -wc
    if not np.max(np.linalg.eigvals(A).real) < 0.0:
        return GustResult(fc=problem.fc.id, nz_rms=math.inf, q_rms=math.inf,
                          rate_rms=math.inf, limit=GUST_NZ_LIMIT, meets=False, stable=False,
                          gust_rms=sigma, omega_c=wc)
    B = np.zeros(n + 1)
    B[n] = wc * math.sqrt(2.0 * sigma ** 2 / wc)
    X = solve_continuous_lyapunov(A, -np.outer(B, B))

    def rms(name):
        c, d = ac.outputs[name]
        row = np.append(c, d)
        return math.sqrt(max(float(row @ X @ row), 0.0))

    nz = rms('nz')
    return GustResult(fc=problem.fc.id, nz_rms=nz, q_rms=rms('q'),
                      rate_rms=rms('delta_e_rate'), limit=GUST_NZ_LIMIT,
                      meets=nz < GUST_NZ_LIMIT, stable=True, gust_rms=sigma, omega_c=wc)
