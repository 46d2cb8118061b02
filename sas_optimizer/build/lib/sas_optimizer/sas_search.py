"""SAS gain search: the gains (Kq, Kn, Kδ) of least pilot-optimal rating under the actuator
rate limit (thesis ch. IV), inside physical bounds.

* :func:`evaluate_sas`: pilot-optimal rating and statistics of fixed gains;
* :func:`design_sas`: minimise PR subject to 3σ(δ̇e) <= limit and the physical gain bounds
  (:class:`GainBounds`, every bound with its reason in :data:`BOUND_REASONS`) by SLSQP in
  physically scaled variables, from a local start and further *confirmation* starts (the
  global stage); every result says which bounds are active (``bound_active``).

The thesis used a pattern search ("developed by Zuckerman"); what it asks for is the
constrained optimum, and the thesis reports it on the rate limit at every condition.  A
pattern search that rejects infeasible points cannot approach that surface efficiently, and a
search box in scaled units decided the earlier designs (issue 17): the bounds here are the
same, physical ones at every condition.

Every function returns a :class:`SASResult` with ``success`` and ``message``; numerical
failures never raise.  Malformed arguments raise :class:`~sas_optimizer.quantities.
SchemaError` (a ``ValueError``) naming the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Annotated

import numpy as np
from scipy.optimize import minimize

from .aircraft import FlightCondition
from .analysis import _json_value
from .models import GAIN_NAMES, GRAVITY, SASGains
from .optimal_pilot import PilotResult, evaluate_pilot, optimize_pilot
from .problem import PaperPilotProblem, with_lag
from .quantities import MAX_EVALS, N_STARTS, SAS_GAINS, Quantity, SchemaError, check_fields

__all__ = ['GainBounds', 'DESIGN_BOUNDS', 'BOUND_REASONS', 'SearchOptions', 'SASResult',
           'evaluate_sas', 'design_sas', 'search_variables', 'gains_from_search_variables',
           'LOCAL_START', 'CONFIRMATION_STARTS']


@dataclass(frozen=True)
class GainBounds:
    """Bounds of the SAS design, in engineering units, the same at every flight condition.

    Parameters
    ----------
    Kq : (float, float)
        Pitch-rate gain, s.
    Kn : (float, float)
        Normal-acceleration gain, rad/g.
    Kdelta : (float, float)
        Elevator-position gain (lower > −1: the servo pole is ωa (1 + Kδ)).

    The defaults and why each is where it is: :data:`BOUND_REASONS`.
    """

    Kq: tuple[float, float] = (-2.0, 1.0)
    Kn: tuple[float, float] = (-0.2, 0.2)
    Kdelta: tuple[float, float] = (-0.95, 3.0)

    def __post_init__(self):
        for name in GAIN_NAMES:
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise SchemaError(f'bounds.{name}', 'must be finite with lower < upper',
                                  value=(lo, hi))
        if self.Kdelta[0] <= -1.0:
            raise SchemaError('bounds.Kdelta', 'lower must be > -1 (Kdelta <= -1 makes the '
                                               'servo unstable on its own)', value=self.Kdelta)

    def contains(self, name: str, value: float) -> bool:
        lo, hi = getattr(self, name)
        return lo <= value <= hi

    def rule(self, name: str) -> str:
        lo, hi = getattr(self, name)
        unit = SAS_GAINS[name].unit
        return f'must be in [{lo:g}, {hi:g}]{" " + unit if unit else ""} (the design bounds)'


#: The design bounds (:class:`GainBounds` defaults).
DESIGN_BOUNDS = GainBounds()

#: Every bound a result can report in ``bound_active``, and why it is where it is.  Gain
#: bounds: the defaults of :class:`GainBounds` (issue 17 measured what each allows); pilot
#: bounds: :func:`~sas_optimizer.optimal_pilot.optimize_pilot`.
BOUND_REASONS = {
    'Kdelta_min': 'Kδ = −0.95: servo pole ωa(1 + Kδ) = 1 rad/s and stick-to-elevator DC gain '
                  '1/(1 + Kδ) = 20; at −1 the servo becomes an integrator and below it is '
                  'unstable on its own: beyond this an integrating servo, not an augmentation',
    'Kdelta_max': 'Kδ = +3: servo pole 80 rad/s, 4 times the actuator\'s own 20 rad/s and above '
                  'both bending modes (30, 50 rad/s), where the first-order actuator model '
                  'stops being credible',
    'Kq_min': 'Kq = −2 s: at the 3σ pitch rates of the tracking task (3-7 °/s) the damper '
              'alone would use 7-13° of elevator, a third to two thirds of a ±20° travel; with '
              'Kn = 0 the augmented aircraft goes unstable beyond −0.4 … −1.4 s',
    'Kq_max': 'Kq = +1 s: an anti-damper; with Kn = 0 the augmented aircraft goes unstable '
              'beyond +0.02 … +0.22 s',
    'Kn_min': 'Kn = −0.2 rad/g: 1 g commands 11.5° of elevator; the n_z loop oscillates beyond '
              '−0.008 … −0.047 rad/g at the optimal Kδ',
    'Kn_max': 'Kn = +0.2 rad/g: 1 g commands 11.5° of elevator (the 2-2.7 g 3σ n_z of the '
              'high-q̄ tracking task would saturate the surface); static divergence beyond '
              '+0.013 … +0.065 rad/g at the optimal Kδ',
    'TL_min': 'TL = 0: the pilot uses no lead (a lead time constant cannot be negative)',
    'TL_max': 'TL = 3 s: the default lead bound; more lead than any optimum found (≤ 1.7 s)',
    'Kp_min': 'the pilot-gain search range, 1e-3 … 1e3 times 1/|θ/δe(j2)|; an optimum there is '
              'a failed pilot optimisation (widen kp_bounds)',
    'Kp_max': 'as Kp_min',
    'TI_min': 'TI = 0.1 s: the neuro-muscular lag (thesis), the floor of the lag optimisation',
    'TI_max': 'TI = 5 s: the upper bound of the lag optimisation (above every interior optimum)',
}

#: Search-variable starts v = (Kδ, a, c) (see :func:`search_variables`): the local start
#: (without ``x0``) and the fixed confirmation starts of the global stage: a stronger damper
#: and n_z loop, and a nearly integrating servo (with Kn held at 0 the rating has a second
#: minimum there, on the Kδ bound, at FC 9-11).
LOCAL_START = (-0.5, 3.0, 0.5)
CONFIRMATION_STARTS = ((-0.7, 6.0, 0.9), (-0.9, 1.0, 0.3))
#: Box in v from which further confirmation starts are drawn (with ``rng``).
RANDOM_START_BOX = ((-0.9, 0.5), (0.0, 8.0), (0.0, 1.0))


def _scales(fc: FlightCondition) -> tuple[float, float]:
    """(Mδ, Mδ Zα U0 / (g |Mα|)): the DC pitch damping per unit Kq and the fraction of the
    static stability per unit Kn, each at unit servo gain (floored away from zero)."""
    def floor(x, tiny):
        return math.copysign(max(abs(x), tiny), x) if x != 0.0 else tiny
    md = floor(fc.M_delta, 1e-6)
    nz_per_alpha = floor(fc.U0 * fc.Z_alpha / GRAVITY, 1e-3)
    return md, md * nz_per_alpha / max(abs(fc.M_alpha), 1e-3)


def search_variables(fc: FlightCondition, gains: SASGains) -> np.ndarray:
    """v = (Kδ, a, c) of gains at a flight condition, the variables of :func:`design_sas`.

    a = Kq Mδ/(1 + Kδ) is the pitch damping the SAS adds at low frequency (1/s; the servo's
    DC gain is 1/(1 + Kδ)), c = Kn Mδ Zα U0 / (g (1 + Kδ) |Mα|) the fraction of the static
    stability Mα it cancels (c = 1: neutral).  In these units the optima of the 15 JACC
    conditions lie within a = 2.6-5.8 1/s, c = 0.4-1.04, so one start and one step size
    suit every condition, and a neighbour's optimum is a good start.
    """
    sq, sn = _scales(fc)
    g = 1.0 + gains.Kdelta
    return np.array([gains.Kdelta, gains.Kq * sq / g, gains.Kn * sn / g])


def gains_from_search_variables(fc: FlightCondition, v) -> SASGains:
    """Inverse of :func:`search_variables`."""
    sq, sn = _scales(fc)
    g = 1.0 + float(v[0])
    return SASGains(float(v[1]) * g / sq, float(v[2]) * g / sn, float(v[0]))


@dataclass(frozen=True)
class SearchOptions:
    """Options of :func:`design_sas`.

    Parameters
    ----------
    bounds : GainBounds
        Design bounds (default :data:`DESIGN_BOUNDS`).
    ftol : float
        SLSQP tolerance on PR.
    eps : float
        Forward-difference step in the search variables v (a backward step where the forward
        one has no stable pilot).
    maxiter : int
        SLSQP iterations per pass.
    max_evals : int
        Pilot optimisations per start.
    confirm_tol : float
        A design is *confirmed* when no confirmation start ends lower than the local start by
        more than this (PR).
    rate_margin : float
        The rate constraint is 3σ(δ̇e) <= limit (1 − rate_margin), so that designs meet the
        limit itself despite the noise of the pilot optimisation (about 1e-6).
    passes : int
        SLSQP runs per start, each from the previous one's end point, while they still lower
        PR by more than 10 ftol.
    """

    bounds: GainBounds = DESIGN_BOUNDS
    ftol: Annotated[float, Quantity('Ftol', 'SLSQP tolerance on PR', gt=0.0)] = 1e-5
    eps: Annotated[float, Quantity('Eps', 'finite-difference step in v', gt=0.0)] = 1e-4
    maxiter: Annotated[int, Quantity('MaxIter', 'SLSQP iterations per pass', integer=True,
                                     ge=1)] = 50
    max_evals: Annotated[int, MAX_EVALS] = 400
    confirm_tol: Annotated[float, Quantity('ConfirmTol', 'confirmation tolerance on PR',
                                           ge=0.0)] = 0.005
    rate_margin: Annotated[float, Quantity('RateMargin', 'relative margin on the rate limit',
                                           ge=0.0, lt=0.1)] = 1e-5
    passes: Annotated[int, Quantity('Passes', 'SLSQP passes per start', integer=True,
                                    ge=1)] = 3

    def __post_init__(self):
        check_fields(self, 'options')


@dataclass
class SASResult:
    """SAS gains with the pilot-optimal rating and statistics.

    Attributes
    ----------
    success : bool
    message : str
    fc : int or str
    order : int
    Kq, Kn, Kdelta : float
        Gains, s, rad/g, dimensionless.
    Kp, TL : float
        Pilot-optimal gain (rad/rad) and lead (s).
    TI : float
        Pilot lag, s (fixed 0.1 s unless optimised with ``ti_bounds``).
    rating : float
        Pilot-optimal PR.
    rate_3sigma : float
        3σ(δ̇e), rad/s.
    rate_limit : float
        The bound on 3σ(δ̇e), rad/s.
    constraint_active : bool
        ``rate_3sigma`` within 2 % of the limit.
    bound_active : tuple of str
        Active bounds of the result: gains searched on a design bound (``'Kq_min'``,
        ``'Kq_max'``, ``'Kn_min'``, ``'Kn_max'``, ``'Kdelta_min'``, ``'Kdelta_max'``) and the
        pilot's (``'Kp_min'``, ``'Kp_max'``, ``'TL_min'``, ``'TL_max'``, ``'TI_min'``,
        ``'TI_max'``); each is explained in :data:`BOUND_REASONS`.  Empty: the optimum is
        decided by the problem (rating and rate limit), not by a bound.
    confirmed : bool or None
        Design: no confirmation start ended more than ``confirm_tol`` below the local start
        (None with a single start or for an evaluation).
    nz_variance, q_variance, error_ratio, error_variance : float
        g², (rad/s)², dimensionless, rad².
    rating_sas_off, rate_3sigma_sas_off : float
        The same with all gains zero (NaN if not evaluated or infeasible).
    nfev : int
        Pilot optimisations.
    starts : list of dict
        Per start: the start's gains ``x0``, ``rating``, ``rate_3sigma``, ``status``,
        ``nfev``.
    pilot : PilotResult or None
    """

    success: bool
    message: str
    fc: int | str = ''
    order: int = 9
    Kq: float = math.nan
    Kn: float = math.nan
    Kdelta: float = math.nan
    Kp: float = math.nan
    TL: float = math.nan
    TI: float = math.nan
    rating: float = math.nan
    rate_3sigma: float = math.nan
    rate_limit: float = math.nan
    constraint_active: bool = False
    bound_active: tuple[str, ...] = ()
    confirmed: bool | None = None
    nz_variance: float = math.nan
    q_variance: float = math.nan
    error_ratio: float = math.nan
    error_variance: float = math.nan
    rating_sas_off: float = math.nan
    rate_3sigma_sas_off: float = math.nan
    nfev: int = 0
    starts: list = field(default_factory=list)
    pilot: PilotResult | None = field(default=None, repr=False)

    @property
    def gains(self) -> SASGains:
        """The gains as :class:`SASGains` (zeros if the design failed)."""
        if not all(math.isfinite(v) for v in (self.Kq, self.Kn, self.Kdelta)):
            return SASGains()
        return SASGains(self.Kq, self.Kn, self.Kdelta)

    def to_dict(self) -> dict:
        """JSON-friendly dict; keys ``fc``, ``order``, ``Kq``, ``Kn``, ``Kdelta``, ``Kp``,
        ``TL``, ``TI``, ``rating``, ``rate_3sigma``, ``success``, ``message``,
        ``bound_active`` (a list), ``confirmed``, variances..."""
        keys = ('success', 'message', 'fc', 'order', 'Kq', 'Kn', 'Kdelta', 'Kp', 'TL', 'TI',
                'rating', 'rate_3sigma', 'rate_limit', 'constraint_active', 'confirmed',
                'nz_variance', 'q_variance', 'error_ratio', 'error_variance', 'rating_sas_off',
                'rate_3sigma_sas_off', 'nfev')
        out = {k: _json_value(getattr(self, k)) if k not in ('fc', 'order', 'confirmed') else
               getattr(self, k) for k in keys}
        out['bound_active'] = list(self.bound_active)
        out['starts'] = [{k: (_json_value(v) if not isinstance(v, dict) else v)
                          for k, v in s.items()} for s in self.starts]
        return out


def _sas_result(problem: PaperPilotProblem, gains: SASGains, pilot: PilotResult,
                message: str, gain_bounds: tuple[str, ...] = (), **extra) -> SASResult:
    base = dict(fc=problem.fc.id, order=problem.order, rate_limit=problem.rate_limit)
    if not pilot.success:
        return SASResult(False, f'{message}: {pilot.message}', **gains.to_dict(), pilot=pilot,
                         **base, **extra)
    st = pilot.statistics
    return SASResult(True, message, **gains.to_dict(), Kp=pilot.Kp, TL=pilot.TL, TI=pilot.TI,
                     rating=pilot.rating, rate_3sigma=st.rate_3sigma,
                     constraint_active=bool(st.rate_3sigma >= 0.98 * problem.rate_limit),
                     bound_active=tuple(gain_bounds) + tuple(pilot.at_bound),
                     nz_variance=st.nz_variance, q_variance=st.q_variance,
                     error_ratio=st.error_ratio, error_variance=st.error_variance,
                     pilot=pilot, **base, **extra)


def evaluate_sas(problem: PaperPilotProblem, gains: SASGains, *,
                 x0: tuple[float, float] | None = None, **pilot_kwargs) -> SASResult:
    """Pilot-optimal rating and statistics for fixed SAS gains (no gain search).

    Parameters
    ----------
    problem : PaperPilotProblem
    gains : SASGains
    x0 : (float, float), optional
        Start (Kp, TL) for the pilot optimisation.
    **pilot_kwargs
        Passed to :func:`optimize_pilot` (``kp_bounds``, ``tl_bounds``, ``options``).

    Returns
    -------
    SASResult
        ``success`` is that of the pilot optimisation (the rate limit is reported, not
        enforced: see ``rate_3sigma`` and ``constraint_active``); ``bound_active`` lists
        the pilot's active bounds.
    """
    if problem.order == 5:
        raise SchemaError('problem.order', 'the original (order 5) loop has no SAS', value=5)
    pilot = optimize_pilot(problem, gains, x0=x0, **pilot_kwargs)
    return _sas_result(problem, gains, pilot, 'fixed gains', nfev=1)


class _Budget(Exception):
    """The evaluation budget of a start is spent."""


class _Search:
    """Pilot-optimal (PR, 3σ(δ̇e)) as a function of the free search variables, with the
    gain-bound constraints; cached, each pilot optimisation warm-started from the last
    successful one."""

    def __init__(self, problem: PaperPilotProblem, fixed: dict, options: SearchOptions,
                 pilot_kwargs: dict):
        self.problem = problem
        self.fixed = fixed
        self.options = options
        self.bounds = options.bounds
        self.scales = _scales(problem.fc)
        self.free = [i for i, name in enumerate(('Kdelta', 'Kq', 'Kn')) if name not in fixed]
        # warm-started evaluations skip the stability scan (it costs 30-100 of them): near
        # the JACC optima no pilot search ever needs it; SAS off and the final design get it
        self.pilot_kwargs = dict(pilot_kwargs, statistics=False, scan=False)
        self.limit = problem.rate_limit * (1.0 - options.rate_margin)
        self.cache: dict[tuple, PilotResult | None] = {}
        self.last: PilotResult | None = None
        self.nfev = 0
        self.budget = math.inf
        self.log: list = []       # (PR, rate, gains, pilot) evaluated in the current start

    # --- variables ---------------------------------------------------------------------
    def gains(self, v) -> SASGains:
        """Gains at the full search vector v (held gains override theirs)."""
        kd = self.fixed.get('Kdelta', float(v[0]))
        g = 1.0 + kd
        kq = self.fixed.get('Kq', float(v[1]) * g / self.scales[0])
        kn = self.fixed.get('Kn', float(v[2]) * g / self.scales[1])
        return SASGains(kq, kn, kd)

    def full(self, u, v0) -> np.ndarray:
        v = np.array(v0, dtype=float)
        v[self.free] = u
        return v

    def project(self, v) -> np.ndarray:
        """v moved inside the design bounds (Kδ clipped, then Kq and Kn)."""
        v = np.array(v, dtype=float)
        lo, hi = self.bounds.Kdelta
        v[0] = min(max(v[0], lo), hi)
        if 'Kdelta' in self.fixed:
            v[0] = self.fixed['Kdelta']
        g = self.gains(v)
        kq = min(max(g.Kq, self.bounds.Kq[0]), self.bounds.Kq[1])
        kn = min(max(g.Kn, self.bounds.Kn[0]), self.bounds.Kn[1])
        return search_variables(self.problem.fc, SASGains(kq, kn, v[0]))

    def gain_constraints(self, v) -> tuple[np.ndarray, np.ndarray]:
        """Kq, Kn bounds of the free gains as c(v) >= 0, and dc/dv (all of v)."""
        kd = float(v[0])
        g = 1.0 + kd
        vals, jac = [], []
        for i, name in ((1, 'Kq'), (2, 'Kn')):
            if name in self.fixed:
                continue
            s = self.scales[i - 1]
            k = float(v[i]) * g / s
            dk = np.zeros(3)
            dk[i] = g / s
            if 'Kdelta' not in self.fixed:
                dk[0] = float(v[i]) / s
            lo, hi = getattr(self.bounds, name)
            vals += [k - lo, hi - k]
            jac += [dk, -dk]
        return np.array(vals), np.array(jac).reshape(len(vals), 3)

    # --- evaluations -------------------------------------------------------------------
    def evaluate(self, gains: SASGains) -> tuple[float, float, PilotResult | None]:
        key = (round(gains.Kq, 13), round(gains.Kn, 13), round(gains.Kdelta, 13))
        if key not in self.cache:
            if self.nfev >= self.budget:
                raise _Budget
            self.nfev += 1
            warm = self.last
            x0 = (warm.Kp, warm.TL) if warm is not None else None
            res = optimize_pilot(self.problem, gains, x0=x0, **self.pilot_kwargs)
            self.cache[key] = res if res.success and math.isfinite(res.rating) else None
        res = self.cache[key]
        if res is None:
            return math.inf, math.inf, None
        self.last = res
        self.log.append((res.rating, res.rate_3sigma, gains, res))
        return res.rating, res.rate_3sigma, res

    def point(self, v) -> tuple[float, float]:
        pr, rate, _ = self.evaluate(self.gains(v))
        return pr, rate

    def anchor(self) -> np.ndarray | None:
        """A search vector with a stable pilot and no n_z or q feedback: SAS off or a
        slowed servo (Kδ = −0.3 … −0.85)."""
        for kd in (0.0, -0.3, -0.5, -0.7, -0.85):
            v = self.project([kd, 0.0, 0.0])
            if math.isfinite(self.point(v)[0]):
                return v
        return None

    def pull_in(self, v, anchor) -> np.ndarray | None:
        """v, or the farthest point towards it from the anchor with a stable pilot."""
        if math.isfinite(self.point(v)[0]):
            return v
        if anchor is None:
            return None
        lo, hi = 0.0, 1.0
        for _ in range(6):
            mid = 0.5 * (lo + hi)
            if math.isfinite(self.point(anchor + mid * (v - anchor))[0]):
                lo = mid
            else:
                hi = mid
        return anchor + lo * (v - anchor)

    def local(self, v0) -> tuple[np.ndarray | None, str]:
        """SLSQP from v0 on PR subject to the rate limit and the gain bounds, restarted from
        its end point while a pass still lowers PR by more than 10 ftol (a fresh quasi-Newton
        model: SLSQP sometimes stops on a small step far from the optimum).  Returns the best
        feasible point evaluated (None if none) and SLSQP's status."""
        opts = self.options
        fd: dict[tuple, tuple] = {}
        penalty = 1e3
        limit = self.problem.rate_limit
        constrained = math.isfinite(limit)

        def values(u):
            pr, rate = self.point(self.full(u, v0))
            # the rate constraint relative to the limit: its tolerance is that of PR
            return (pr if math.isfinite(pr) else penalty,
                    (self.limit - rate) / limit if constrained and math.isfinite(rate)
                    else -penalty if constrained else 0.0)

        def gradients(u):
            key = tuple(u)
            if key not in fd:
                f0, c0 = values(u)
                gf, gc = np.zeros(len(u)), np.zeros(len(u))
                for j in range(len(u)):
                    for h in (opts.eps, -opts.eps):   # backward where forward is unstable
                        if self.free[j] == 0 and not (self.bounds.Kdelta[0] <= u[j] + h
                                                      <= self.bounds.Kdelta[1]):
                            continue
                        up = np.array(u, dtype=float)
                        up[j] += h
                        f1, c1 = values(up)
                        if f1 < penalty:
                            break
                    gf[j], gc[j] = (f1 - f0) / h, (c1 - c0) / h
                fd[key] = (gf, gc)
            return fd[key]

        def cons(u):
            c, _ = self.gain_constraints(self.full(u, v0))
            return np.concatenate([[values(u)[1]], c]) if constrained else c

        def cons_jac(u):
            _, jc = self.gain_constraints(self.full(u, v0))
            jc = jc[:, self.free]
            return np.vstack([gradients(u)[1], jc]) if constrained else jc

        bounds = [self.bounds.Kdelta if i == 0 else (None, None) for i in self.free]
        constraints = [{'type': 'ineq', 'fun': cons, 'jac': cons_jac}] \
            if constrained or len(self.free) > int('Kdelta' not in self.fixed) else []
        self.log = []
        u = np.asarray(v0, dtype=float)[self.free]
        status, previous = 'converged', math.inf
        try:
            for _ in range(opts.passes):
                res = minimize(lambda x: values(x)[0], u, jac=lambda x: gradients(x)[0],
                               method='SLSQP', bounds=bounds, constraints=constraints,
                               options=dict(ftol=opts.ftol, maxiter=opts.maxiter))
                status = 'converged' if res.success else f'SLSQP: {res.message}'
                u = res.x
                best = self._best_feasible()
                if best is None or previous - best[0] <= 10.0 * opts.ftol:
                    break
                previous = best[0]
        except _Budget:
            status = 'evaluation budget exhausted'
        best = self._best_feasible()
        if best is None:
            return None, status
        return search_variables(self.problem.fc, best[2]), status

    def _best_feasible(self):
        """The lowest-PR evaluation of the current start within the rate limit and the
        bounds."""
        ok = [e for e in self.log if e[1] <= self.problem.rate_limit and all(
            self.bounds.contains(n, getattr(e[2], n)) for n in GAIN_NAMES if n not in self.fixed)]
        return min(ok, key=lambda e: e[0]) if ok else None

    def active_bounds(self, gains: SASGains) -> tuple[str, ...]:
        out = []
        for name in ('Kq', 'Kn', 'Kdelta'):
            if name in self.fixed:
                continue
            lo, hi = getattr(self.bounds, name)
            tol = 1e-4 * (hi - lo)
            value = getattr(gains, name)
            if value <= lo + tol:
                out.append(f'{name}_min')
            elif value >= hi - tol:
                out.append(f'{name}_max')
        return tuple(out)


def design_sas(problem: PaperPilotProblem, *, x0: SASGains | None = None, n_starts: int = 3,
               rng: np.random.Generator | None = None, fixed: dict | None = None,
               options: SearchOptions = SearchOptions(), **pilot_kwargs) -> SASResult:
    """Optimal SAS gains (Kq, Kn, Kδ): least pilot-optimal rating with 3σ(δ̇e) <= limit.

    Thesis ch. IV: "SAS gains are changed systematically and Pitch Paper Pilot computes a
    predicted pilot rating for each set of gains ... until a set of gains is found that
    give a minimum predicted rating, without allowing [3σ(δ̇e)] to exceed 0.5 radians
    per second".

    Method: SLSQP on PR subject to 3σ(δ̇e) <= limit (an explicit inequality constraint)
    and the design bounds (:class:`GainBounds`), in the search variables v = (Kδ, a, c)
    of :func:`search_variables`, with forward-difference gradients; each pilot
    optimisation is warm-started from the previous one.  Starts: the local start (``x0``,
    else :data:`LOCAL_START`), then the confirmation starts of the global stage
    (:data:`CONFIRMATION_STARTS`, then points of ``RANDOM_START_BOX`` drawn with ``rng``),
    ``n_starts`` in all; a start without a stable pilot is pulled towards SAS off (or a
    slowed servo) until it has one.  The best feasible point of all starts wins; it is
    re-evaluated with a cold pilot search (start grid), and searched again from there if
    that pilot is better.  The JACC optima are single minima: 16 further starts at FC 1, 5,
    9, 13 and differential evolution at all 15 conditions end at the same optima
    (``bench/bench_paper_pilot.py --global-reference``).

    Parameters
    ----------
    problem : PaperPilotProblem
        Orders 9, 13 or 14.
    x0 : SASGains, optional
        Local start (e.g. a neighbouring condition's optimum).
    n_starts : int
        Starts in all, >= 1 (1: the local start only, no confirmation).
    rng : numpy.random.Generator, optional
        Source of the random confirmation starts beyond the fixed ones (default
        ``np.random.default_rng(0)``).
    fixed : dict, optional
        Gains held at given values in engineering units, e.g. ``{'Kn': 0.0}`` (keys ``Kq``,
        ``Kn``, ``Kdelta``; each within the design bounds); the others are searched.
    options : SearchOptions
    **pilot_kwargs
        Passed to :func:`optimize_pilot`.

    Returns
    -------
    SASResult
        ``success=False`` with a message if no start meets the constraint; ``bound_active``
        and ``confirmed`` as documented there.

    Raises
    ------
    ValueError
        On malformed arguments (order 5, n_starts < 1, unknown, non-finite or out-of-bounds
        fixed gains).
    """
    if problem.order == 5:
        raise SchemaError('problem.order', 'the original (order 5) loop has no SAS', value=5)
    N_STARTS.check(n_starts, 'n_starts')
    fixed = dict(fixed or {})
    for name, value in fixed.items():
        if name not in SAS_GAINS:
            raise SchemaError(f'fixed[{name!r}]', f'unknown gain; allowed: '
                                                  f'{", ".join(SAS_GAINS)}')
        SAS_GAINS[name].check(value, f'fixed[{name!r}]')
        if not options.bounds.contains(name, value):
            raise SchemaError(f'fixed[{name!r}]', options.bounds.rule(name), value=value)
    fixed = {k: float(v) for k, v in fixed.items()}
    rng = np.random.default_rng(0) if rng is None else rng
    search = _Search(problem, fixed, options, pilot_kwargs)

    first = np.array(LOCAL_START) if x0 is None else search_variables(problem.fc, x0)
    candidates = [first] + [np.array(v) for v in CONFIRMATION_STARTS]
    if x0 is not None:
        candidates.append(np.array(LOCAL_START))
    box = np.asarray(RANDOM_START_BOX, dtype=float)
    while len(candidates) < int(n_starts):
        candidates.append(rng.uniform(box[:, 0], box[:, 1]))
    candidates = [search.project(v) for v in candidates[:int(n_starts)]]

    off = optimize_pilot(problem, SASGains(), statistics=False, **pilot_kwargs)
    off = off if off.success else None
    anchor = search.anchor()
    starts, found = [], []
    for vs in candidates:
        before = search.nfev
        search.budget = before + int(options.max_evals)
        try:
            v = search.pull_in(vs, anchor)
            best, why = (None, 'no start with a stable pilot') if v is None else search.local(v)
        except _Budget:
            best, why = None, 'evaluation budget exhausted'
        entry = {'x0': search.gains(vs).to_dict(), 'rating': math.inf, 'rate_3sigma': math.nan,
                 'status': why, 'nfev': search.nfev - before}
        if best is not None:
            entry['rating'], entry['rate_3sigma'] = map(float, search.point(best))
            found.append((entry['rating'], best, why))
        starts.append(entry)
    search.budget = math.inf
    extra = dict(nfev=search.nfev, starts=starts,
                 rating_sas_off=off.rating if off is not None else math.nan,
                 rate_3sigma_sas_off=off.rate_3sigma if off is not None else math.nan)
    if not found:
        return SASResult(False, 'no start meets the rate limit with a stable pilot loop',
                         fc=problem.fc.id, order=problem.order, rate_limit=problem.rate_limit,
                         **extra)
    pr, v, why = min(found, key=lambda f: f[0])
    # a cold pilot search (start grid) at the design; a better pilot basin restarts the search
    cold = optimize_pilot(problem, search.gains(v), statistics=False, **pilot_kwargs)
    if cold.success and cold.rating < pr - 1e-6:
        search.cache.clear()
        search.last = cold
        again, why = search.local(v)
        if again is not None and search.point(again)[0] < pr:
            v = again
    gains = search.gains(v)
    found_pilot = search.evaluate(gains)[2] or cold   # cached; else the cold pilot at v
    pilot = evaluate_pilot(with_lag(problem, found_pilot.TI)
                           if found_pilot.TI != problem.pilot.TI else problem,
                           found_pilot.Kp, found_pilot.TL, gains)
    pilot = replace(pilot, message=found_pilot.message, nfev=found_pilot.nfev,
                    nit=found_pilot.nit, at_bound=found_pilot.at_bound)
    message = f'SLSQP {why}'
    confirmed = None
    if len(starts) > 1:
        finite = [s['rating'] for s in starts if math.isfinite(s['rating'])]
        confirmed = bool(starts[0]['rating'] <= min(finite) + options.confirm_tol)
        message += (f'; confirmed by {len(starts) - 1} further start(s) (all end within '
                    f'{max(finite) - min(finite):.4f}, {len(finite)} of {len(starts)} feasible)'
                    if confirmed else
                    f'; NOT confirmed: a further start ended '
                    f'{starts[0]["rating"] - min(finite):.4f} below the local start (the best is '
                    'returned)')
    return _sas_result(problem, gains, pilot, message, search.active_bounds(gains),
                       confirmed=confirmed, **extra)
