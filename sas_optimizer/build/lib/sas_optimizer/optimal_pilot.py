"""The pilot-optimal rating: the pilot's (Kp, TL), and optionally TI, that minimise PR.

* :func:`evaluate_pilot`: rating and statistics of a given pilot (no optimisation);
* :func:`optimize_pilot` minimises the rating PR(Kp, TL) (thesis eq. 1) over stable
  closed loops: a bracketing grid in (log|Kp|, TL) followed by a bound-constrained
  quasi-Newton polish with analytic gradients (:class:`~sas_optimizer.objective.
  RatingObjective`).  Where the grid meets no feasible loop (the stable band can be narrow
  at large lead), the exact scan of :mod:`~sas_optimizer.stability_scan` finds the stable
  region before "cannot stabilise" is concluded.  The thesis program used conjugate-gradient
  and Newton-Raphson searches (Hollis 3:17-23).  With ``ti_bounds`` the lag TI is optimised
  too (thesis ch. VI, recommendation 2).

Numerical failures are results with ``success=False`` and a message; malformed arguments
raise :class:`~sas_optimizer.quantities.SchemaError` (a ``ValueError``) naming the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Annotated

import numpy as np
from scipy.optimize import minimize_scalar

from .aircraft import FlightCondition
from .analysis import CovarianceResult, _json_value, covariance
from .models import SASGains
from .objective import RatingObjective
from .problem import PaperPilotProblem, with_lag
from .quantities import (KP_BOUNDS, TI_BOUNDS_RANGE, TL_BOUNDS, Quantity, SchemaError,
                         check_fields)
from .rating import pilot_rating
from .stability_scan import scan as stability_scan

__all__ = ['DEFAULT_TL_BOUNDS', 'PilotOptions', 'PilotResult', 'evaluate_pilot',
           'optimize_pilot', 'reference_gain']

#: Default bounds on the pilot lead TL, s.
DEFAULT_TL_BOUNDS = (0.0, 3.0)


@dataclass(frozen=True)
class PilotOptions:
    """Options of :func:`optimize_pilot`.

    Parameters
    ----------
    grid_decades : float
        Half-width of the bracketing grid in log10 |Kp| around a reference gain
        1/|θ/δe(j·omega_ref)| (clipped to the bounds).
    grid_kp : int
        Number of |Kp| grid points (log-spaced).
    grid_tl : tuple of float
        TL grid values, s (clipped to the bounds).
    omega_ref : float
        Reference crossover frequency for the gain scale, rad/s.
    n_polish : int
        Number of grid local minima polished by the quasi-Newton search.
    ti_grid : int
        Number of log-spaced TI values bracketing the lag search (with ``ti_bounds``).
    ti_xtol : float
        Tolerance of the lag search in ln TI.
    xtol : float
        Step tolerance in (ln|Kp|, TL/s).
    ftol : float
        Relative tolerance on PR.
    maxiter : int
        Quasi-Newton iterations per polish.
    """

    grid_decades: Annotated[float, Quantity('GridDecades', 'grid half-width', 'decades',
                                            gt=0.0)] = 1.5
    grid_kp: Annotated[int, Quantity('GridKp', 'number of |Kp| grid points', integer=True,
                                     ge=2)] = 7
    grid_tl: tuple[float, ...] = (0.0, 0.3, 0.8)
    omega_ref: Annotated[float, Quantity('OmegaRef', 'reference crossover frequency', 'rad/s',
                                         gt=0.0)] = 2.0
    n_polish: Annotated[int, Quantity('NPolish', 'grid minima polished', integer=True,
                                      ge=1)] = 2
    ti_grid: Annotated[int, Quantity('TiGrid', 'number of TI grid points', integer=True,
                                     ge=2)] = 5
    ti_xtol: Annotated[float, Quantity('TiXtol', 'lag-search tolerance in ln TI', gt=0.0)] = 0.01
    xtol: Annotated[float, Quantity('Xtol', 'step tolerance', gt=0.0)] = 1e-6
    ftol: Annotated[float, Quantity('Ftol', 'relative tolerance on PR', gt=0.0)] = 1e-10
    maxiter: Annotated[int, Quantity('MaxIter', 'iterations per polish', integer=True,
                                     ge=1)] = 60

    def __post_init__(self):
        check_fields(self, 'options')
        if len(self.grid_tl) < 1:
            raise SchemaError('options.grid_tl', 'must not be empty', value=self.grid_tl)


@dataclass
class PilotResult:
    """Pilot parameters, rating and statistics (optimised or evaluated).

    Attributes
    ----------
    success : bool
    message : str
    Kp : float
        Pilot gain, rad/rad.
    TL : float
        Pilot lead, s.
    rating : float
        PR (thesis eq. 1); NaN on failure.
    rate_3sigma : float
        3σ(δ̇e), rad/s (NaN without a servo).
    statistics : CovarianceResult or None
        Statistics at (Kp, TL) (None if not requested).
    gains : SASGains
    nfev, nit : int
        Rating evaluations and quasi-Newton iterations.
    at_bound : tuple of str
        Names of the active bounds (``'Kp_min'``, ``'Kp_max'``, ``'TL_min'``, ``'TL_max'``,
        and ``'TI_min'``, ``'TI_max'`` when the lag is optimised).
    TI : float
        Pilot lag, s (the problem's, or the optimum with ``ti_bounds``).
    """

    success: bool
    message: str
    Kp: float = math.nan
    TL: float = math.nan
    rating: float = math.nan
    rate_3sigma: float = math.nan
    statistics: CovarianceResult | None = None
    gains: SASGains = field(default_factory=SASGains)
    nfev: int = 0
    nit: int = 0
    at_bound: tuple[str, ...] = ()
    TI: float = math.nan

    def to_dict(self) -> dict:
        """JSON-friendly dict (``Kp``, ``TL``, ``TI``, ``rating``, ``rate_3sigma``, ...)."""
        stats = self.statistics.to_dict() if self.statistics is not None else None
        return {'success': self.success, 'message': self.message, 'Kp': _json_value(self.Kp),
                'TL': _json_value(self.TL), 'TI': _json_value(self.TI),
                'rating': _json_value(self.rating),
                'rate_3sigma': _json_value(self.rate_3sigma), **self.gains.to_dict(),
                'nfev': self.nfev, 'nit': self.nit, 'at_bound': list(self.at_bound),
                'statistics': stats}


def evaluate_pilot(problem: PaperPilotProblem, Kp: float, TL: float,
                   gains: SASGains | None = None) -> PilotResult:
    """Rating and statistics for a given pilot (Kp, TL) and SAS (no optimisation).

    Parameters
    ----------
    problem : PaperPilotProblem
    Kp : float
        rad/rad.
    TL : float
        s, >= 0.
    gains : SASGains, optional
        Default: SAS off.

    Returns
    -------
    PilotResult
        ``success=False`` (rating NaN) if the loop is unstable or the remnant ratio
        cannot be met.
    """
    gains = SASGains() if gains is None else gains
    stats = covariance(problem.model(Kp, TL, gains))
    if not stats.success:
        return PilotResult(False, stats.message, Kp, TL, statistics=stats, gains=gains, nfev=1,
                           TI=problem.pilot.TI)
    cv = stats.command_variance
    pr = pilot_rating(stats.error_ratio, TL, problem.weights, q_ratio=stats.q_variance / cv,
                      nz_ratio=stats.nz_variance / cv)
    return PilotResult(True, 'evaluated', Kp, TL, pr, stats.rate_3sigma, stats, gains, nfev=1,
                       TI=problem.pilot.TI)


def reference_gain(fc: FlightCondition, omega: float) -> float:
    """1/|θ/δe(jω)| of the bare airframe (a scale for the pilot gain)."""
    s = 1j * omega
    num = fc.M_delta * s + (fc.M_alpha * fc.Z_delta - fc.M_delta * fc.Z_alpha)
    den = s * (s * s - (fc.Z_alpha + fc.M_q) * s + (fc.Z_alpha * fc.M_q - fc.M_alpha))
    mag = abs(num / den)
    return 1.0 / mag if math.isfinite(mag) and mag > 0 else 1.0 / abs(fc.M_delta)


class _Bounded:
    """Search variables x = (ln|Kp|, TL) with box bounds; Kp = sign · exp(x0)."""

    def __init__(self, obj: RatingObjective, kp_bounds, tl_bounds):
        self.obj = obj
        self.sign = 1.0 if kp_bounds[0] > 0 else -1.0
        mags = sorted(abs(b) for b in kp_bounds)
        self.lo = (math.log(mags[0]), float(tl_bounds[0]))
        self.hi = (math.log(mags[1]), float(tl_bounds[1]))

    def kp(self, x) -> float:
        return self.sign * math.exp(x[0])

    def clip(self, x) -> tuple[float, float]:
        return (min(max(x[0], self.lo[0]), self.hi[0]), min(max(x[1], self.lo[1]), self.hi[1]))

    def __call__(self, x, grad=False):
        kp = self.kp(x)
        f, g = self.obj(kp, x[1], grad)
        if g is not None:
            g = (g[0] * kp, g[1])
        return f, g


def _polish(fun: _Bounded, x0, options: PilotOptions):
    """Bound-constrained BFGS in two variables, analytic gradients, backtracking that
    rejects infeasible points (PR = inf).  Plain floats: the problem is 2-D and this
    loop dominates the SAS search.  Returns (x, f, nit, converged).

    Why not ``scipy.optimize.minimize(method='L-BFGS-B', bounds=...)``: measured with
    ``bench/bench_paper_pilot.py --compare-scipy`` (the same grid starts, objective and
    gradient; 45 cold optimisations, 15 Table VI conditions x 3 gain sets, order 9):
    L-BFGS-B's first step (length 1/|g|, no Hessian yet) often lands on an unstable loop,
    where PR is undefined (+inf, NaN or a large penalty alike); its line search then
    stalls and it stops at the start ("relative reduction of f"): 27 of 45 optima worse,
    by up to 0.91 in PR, none better, at 4.6 times the CPU time; in the 15 SAS designs
    8 times the CPU time (108 s against 13 s).  Here the finite-difference initial
    Hessian gives a Newton-sized first step and the backtracking leaves infeasible points.
    """
    x = fun.clip(x0)
    f, g = fun(x, True)
    if not math.isfinite(f):
        return x, f, 0, False
    # initial Hessian by forward differences of the gradient, made positive definite
    cols = []
    for i in range(2):
        h = 1e-4 if x[i] + 1e-4 <= fun.hi[i] else -1e-4
        xp = (x[0] + h, x[1]) if i == 0 else (x[0], x[1] + h)
        gp = fun(xp, True)[1]
        cols.append(((gp[0] - g[0]) / h, (gp[1] - g[1]) / h) if gp is not None else (0.0, 0.0))
    h00, h11 = cols[0][0], cols[1][1]
    h01 = 0.5 * (cols[0][1] + cols[1][0])
    floor = 1e-3 * max(1.0, abs(h00), abs(h11))
    if h00 <= floor or h11 <= floor or h00 * h11 - h01 * h01 <= floor * floor:
        h00, h11, h01 = max(abs(h00), floor), max(abs(h11), floor), 0.0
    for it in range(1, options.maxiter + 1):
        free = [not ((x[i] <= fun.lo[i] and g[i] > 0) or (x[i] >= fun.hi[i] and g[i] < 0))
                for i in range(2)]
        if free[0] and free[1]:
            det = h00 * h11 - h01 * h01
            d = (-(h11 * g[0] - h01 * g[1]) / det, -(h00 * g[1] - h01 * g[0]) / det)
        elif free[0]:
            d = (-g[0] / h00, 0.0)
        elif free[1]:
            d = (0.0, -g[1] / h11)
        else:
            return x, f, it, True
        slope = g[0] * d[0] + g[1] * d[1]
        if not slope < 0.0:
            d = (-g[0] if free[0] else 0.0, -g[1] if free[1] else 0.0)
        scale = min(1.0, 1.0 / max(abs(d[0]), 1e-300), 0.5 / max(abs(d[1]), 1e-300))
        d = (d[0] * scale, d[1] * scale)
        t = 1.0
        while True:
            xn = fun.clip((x[0] + t * d[0], x[1] + t * d[1]))
            fn, gn = fun(xn, True)
            if math.isfinite(fn) and fn <= f + 1e-4 * (g[0] * (xn[0] - x[0])
                                                      + g[1] * (xn[1] - x[1])):
                break
            t *= 0.5
            if t * max(abs(d[0]), abs(d[1])) < options.xtol:
                return x, f, it, True   # no descent left along d: a (constrained) minimum
        s0, s1 = xn[0] - x[0], xn[1] - x[1]
        y0, y1 = gn[0] - g[0], gn[1] - g[1]
        done = max(abs(s0), abs(s1)) <= options.xtol or abs(fn - f) <= options.ftol * (1 + abs(f))
        sy = s0 * y0 + s1 * y1
        if sy > 1e-14:   # BFGS update of the Hessian approximation
            hs0, hs1 = h00 * s0 + h01 * s1, h01 * s0 + h11 * s1
            shs = s0 * hs0 + s1 * hs1
            h00 += y0 * y0 / sy - hs0 * hs0 / shs
            h01 += y0 * y1 / sy - hs0 * hs1 / shs
            h11 += y1 * y1 / sy - hs1 * hs1 / shs
        x, f, g = xn, fn, gn
        if done:
            return x, f, it, True
    return x, f, options.maxiter, False


def optimize_pilot(problem: PaperPilotProblem, gains: SASGains | None = None, *,
                   kp_bounds: tuple[float, float] | None = None,
                   tl_bounds: tuple[float, float] = DEFAULT_TL_BOUNDS,
                   x0: tuple[float, float] | None = None,
                   options: PilotOptions = PilotOptions(),
                   statistics: bool = True,
                   ti_bounds: tuple[float, float] | None = None,
                   scan: bool = True) -> PilotResult:
    """Pilot-optimal rating: minimise PR(Kp, TL) over stable closed loops (thesis ch. II).

    Method: (1) unless a start ``x0`` is given, evaluate PR on a grid of
    ``options.grid_kp`` log-spaced |Kp| (±``grid_decades`` around 1/|θ/δe(j·2)|) by
    ``options.grid_tl``; unstable loops and unreachable remnant ratios count as
    PR = inf; (2) polish the ``n_polish`` best grid local minima with a bound-constrained
    BFGS (analytic gradient from Lyapunov sensitivities, finite-difference initial
    Hessian, backtracking that rejects infeasible points) in (ln|Kp|, TL); (3) keep the
    lowest.  A failed warm start falls back to the grid; a grid without a feasible point
    falls back to the exact stability scan (:func:`~sas_optimizer.stability_scan.scan`: TL
    lines over the whole bounds, stable Kp intervals from the crossing gains), whose
    feasible points are polished instead.

    Parameters
    ----------
    problem : PaperPilotProblem
    gains : SASGains, optional
        Default: SAS off.
    kp_bounds : (float, float), optional
        Signed bounds on Kp (same sign, lower < upper).  Default: sign of Mδ, magnitude
        1e-3 ... 1e3 times the reference gain.
    tl_bounds : (float, float)
        Bounds on TL, s, 0 <= lower < upper.
    x0 : (float, float), optional
        Start (Kp, TL), e.g. the optimum of a neighbouring SAS; skips the grid.
    options : PilotOptions
    statistics : bool
        Compute the full :class:`CovarianceResult` at the optimum (False: only the
        rating and 3σ(δ̇e), as the SAS search needs).
    ti_bounds : (float, float), optional
        Optimise the pilot lag TI (s, 0 < lower < upper) together with Kp and TL, the
        thesis's second recommendation for future work (ch. VI); default: TI fixed at
        ``problem.pilot.TI`` (0.1 s).  Method: PR minimised over (Kp, TL) for each TI of
        a log-spaced grid of ``options.ti_grid`` values, then a bounded Brent search in
        ln TI around the best grid value (to ``options.ti_xtol``); the best TI evaluated
        wins.
    scan : bool
        Fall back to the exact stability scan when the grid finds no feasible loop (False:
        report failure after the grid, as the SAS search does for its warm-started
        evaluations, where a scan would cost 30-100 of them).

    Returns
    -------
    PilotResult
        ``success=False`` with a message if no feasible loop exists in the bounds: either
        no stable loop ("the pilot cannot stabilise this aircraft") or stable loops in which
        the remnant ratio cannot be met, each message saying what was scanned.

    Raises
    ------
    ValueError
        If the bounds are malformed (reversed, non-finite, Kp bounds of mixed sign).
    """
    if ti_bounds is not None:
        return _optimize_lag(problem, gains, ti_bounds, kp_bounds=kp_bounds,
                             tl_bounds=tl_bounds, x0=x0, options=options,
                             statistics=statistics, scan=scan)
    gains = SASGains() if gains is None else gains
    fc = problem.fc
    kref = reference_gain(fc, options.omega_ref)
    if kp_bounds is None:
        sign = 1.0 if fc.M_delta > 0 else -1.0
        kp_bounds = tuple(sorted((sign * kref * 1e-3, sign * kref * 1e3)))
    kp_bounds = KP_BOUNDS.check(kp_bounds, 'kp_bounds')
    tl_bounds = TL_BOUNDS.check(tl_bounds, 'tl_bounds')
    obj = RatingObjective(problem, gains)
    fun = _Bounded(obj, kp_bounds, tl_bounds)

    starts = []
    if x0 is not None:
        kp0, tl0 = float(x0[0]), float(x0[1])
        if math.isfinite(kp0) and math.isfinite(tl0) and kp0 * fun.sign > 0:
            starts.append(fun.clip((math.log(abs(kp0)), tl0)))
    best = None
    nit = 0
    for attempt in ('warm', 'grid'):
        if attempt == 'grid':
            if best is not None:
                break
            starts = _grid_starts(fun, kref, options)
            if not starts and not scan:
                return PilotResult(False, 'no feasible closed loop on the start grid (no '
                                          'stability scan)', gains=gains, nfev=obj.nfev,
                                   TI=problem.pilot.TI)
            if not starts:   # the grid stepped over every stable loop, or there is none
                found = stability_scan(obj, kp_bounds, tl_bounds)
                starts = [fun.clip((math.log(abs(kp)), tl))
                          for _, kp, tl in found.starts[:int(options.n_polish)]]
                if not starts:
                    return PilotResult(False, found.message(kp_bounds, tl_bounds,
                                                            problem.pilot.remnant_ratio),
                                       gains=gains, nfev=obj.nfev, TI=problem.pilot.TI)
        for xs in starts:
            x, f, it, ok = _polish(fun, xs, options)
            nit += it
            if math.isfinite(f) and (best is None or f < best[1]):
                best = (x, f, ok)
    x, f, ok = best
    kp, tl = fun.kp(x), float(x[1])
    sign_lo, sign_hi = ('Kp_min', 'Kp_max') if fun.sign > 0 else ('Kp_max', 'Kp_min')
    at = tuple(name for name, hit in ((sign_lo, x[0] <= fun.lo[0]), (sign_hi, x[0] >= fun.hi[0]),
                                      ('TL_min', x[1] <= fun.lo[1]),
                                      ('TL_max', x[1] >= fun.hi[1])) if hit)
    if statistics:
        res = evaluate_pilot(problem, kp, tl, gains)
    else:
        f, _, rate = obj(kp, tl, rate=True)
        res = PilotResult(math.isfinite(f), 'evaluated', kp, tl, f, rate, gains=gains,
                          TI=problem.pilot.TI)
    if not res.success:
        return replace(res, nfev=obj.nfev + 1, nit=nit, at_bound=at)
    if not ok:
        msg = 'iteration limit reached (best point returned)'
    elif any(b.startswith('Kp') for b in at):
        msg = 'optimum on a Kp bound: widen kp_bounds'
    else:
        msg = 'converged'
    return replace(res, success=ok, message=msg, nfev=obj.nfev + 1, nit=nit, at_bound=at)


def _optimize_lag(problem: PaperPilotProblem, gains: SASGains | None, ti_bounds, *,
                  x0, options: PilotOptions, statistics: bool, scan: bool,
                  **bounds) -> PilotResult:
    """:func:`optimize_pilot` over (Kp, TL, TI): grid in ln TI, then bounded Brent."""
    if problem.pilot.structure != 'new':
        raise SchemaError('ti_bounds', 'the original pilot model (order 5) has no lag')
    lo, hi = TI_BOUNDS_RANGE.check(ti_bounds, 'ti_bounds')
    results: dict[float, PilotResult] = {}
    warm = [x0]

    def rating(u: float) -> float:
        ti = min(max(math.exp(u), lo), hi)
        ti = lo if math.isclose(ti, lo) else hi if math.isclose(ti, hi) else ti
        if ti not in results:
            r = optimize_pilot(with_lag(problem, ti), gains, x0=warm[0], options=options,
                               statistics=False, scan=scan, **bounds)
            results[ti] = r
            if r.success and (warm[0] is None or r.rating <= min(
                    v.rating for v in results.values() if v.success)):
                warm[0] = (r.Kp, r.TL)
        r = results[ti]
        return r.rating if r.success else math.inf

    grid = np.linspace(math.log(lo), math.log(hi), int(options.ti_grid))
    values = [rating(float(u)) for u in grid]
    k = int(np.argmin(values))
    if math.isfinite(values[k]):
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        # infeasible lags as a large finite value: Brent's parabolic steps need numbers
        minimize_scalar(lambda u: min(rating(u), 1e12), bounds=(float(a), float(b)),
                        method='bounded', options={'xatol': options.ti_xtol})
    ok = {ti: r for ti, r in results.items() if r.success}
    nfev = sum(r.nfev for r in results.values())
    if not ok:
        first = results[min(results)]
        return replace(first, nfev=nfev)
    ti = min(ok, key=lambda t: ok[t].rating)
    best = ok[ti]
    at = tuple(best.at_bound) + tuple(name for name, hit in (('TI_min', ti <= lo),
                                                            ('TI_max', ti >= hi)) if hit)
    if statistics:
        res = evaluate_pilot(with_lag(problem, ti), best.Kp, best.TL, best.gains)
        if not res.success:
            return replace(res, nfev=nfev + 1, at_bound=at)
        best = replace(res, success=best.success, message=best.message)
    return replace(best, nfev=nfev, at_bound=at)


def _grid_starts(fun: _Bounded, kref: float, options: PilotOptions) -> list[tuple]:
    """Bracketing grid in (ln|Kp|, TL): the best ``n_polish`` feasible local minima."""
    c = math.log(kref)
    half = options.grid_decades * math.log(10.0)
    us = np.linspace(max(c - half, fun.lo[0]), min(c + half, fun.hi[0]), int(options.grid_kp))
    if us[0] >= us[-1]:
        us = np.linspace(fun.lo[0], fun.hi[0], int(options.grid_kp))
    tls = np.unique(np.clip(np.asarray(options.grid_tl, dtype=float), fun.lo[1], fun.hi[1]))
    F = np.array([[fun((float(u), float(t)))[0] for t in tls] for u in us])
    if not np.isfinite(F).any():
        return []
    minima = []
    ni, nj = F.shape
    for i in range(ni):
        for j in range(nj):
            if not math.isfinite(F[i, j]):
                continue
            neigh = [F[a, b] for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
                     if 0 <= a < ni and 0 <= b < nj]
            if all(F[i, j] <= v for v in neigh):
                minima.append((F[i, j], i, j))
    minima.sort()
    return [(float(us[i]), float(tls[j])) for _, i, j in minima[:int(options.n_polish)]]

