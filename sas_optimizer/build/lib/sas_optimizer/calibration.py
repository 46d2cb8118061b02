"""Calibration of the rating constants on the F-8 powered-approach cases (thesis Table II).

The weights W1, W2 of PR = W1 σe²/σc² + W2 TL + 1 (thesis eq. 1), the command-filter
break frequency b and the F-8 1/Tθ2 are lost from the thesis.  They are chosen so that
the *original* pilot model (gain, lead, 0.42 s delay; no lag, no remnant) reproduces
Table II column b, the ratings of the original Pitch Paper Pilot program, for the 11
F-8 cases.

Method, for a fixed b:

* for given r = W2/W1 and 1/Tθ2 each case's pilot minimises m = σe²/σc² + r TL over
  (Kp, TL); the prediction is PR = 1 + W1 m, so W1 follows by linear least squares on
  column b (the "+1.0" of eq. 1 is kept);
* (ln 1/Tθ2, ln r) minimise the RMS error against column b (Nelder-Mead).

For b well below the loop bandwidth σe²/σc² is proportional to b on these cases, so
only W1·b is identifiable: the RMS keeps falling slowly as b → 0 (:data:`B_PROFILE`,
printed by :func:`report`).  b itself is a documented choice within the range that meets
the Table II target (RMS <= 0.3 for b <= 0.35 rad/s): 0.2 rad/s, which keeps a margin to
the target and stays out of the b → 0 regime in which the JACC conditions with a small
1/Tθ2 (high altitude) get ratings that grow without bound (see ``docs/paper_pilot.md``).

The command amplitude does not enter any rating; it scales 3σ(δ̇e).  It is set by
:func:`calibrate_command_rms` so that the thesis Table VI gains sit on the 0.5 rad/s
rate limit at the five Table XII conditions.

How much the constants are worth (:func:`uncertainty`, issue 17): the RMS profiled over
W2/W1 and b (:func:`profile`; 1/Tθ2 and W1 refitted at every point), the family of fits
within ΔRMS 0.05 of the best, the leave-one-out error of the fit (:func:`leave_one_out`)
and the JACC Table VI optima re-designed with each member's constants (:func:`member_ratings`).

``agas sas calibrate [--quick | --uncertainty] [--json] [--figures DIR]`` prints
:func:`report` (or :func:`uncertainty_report`) and writes :func:`figures`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from .aircraft import Aircraft, AircraftSystems, load_f8, load_jacc
from .models import CommandModel, SASGains
from .optimal_pilot import PilotResult, optimize_pilot
from .pilot import ORIGINAL_PILOT, PilotModel
from .problem import PaperPilotProblem
from .rating import (COMMAND_BREAK_FREQUENCY, COMMAND_RMS, F8_INV_T_THETA2, W1, W2,
                     RatingWeights)
from .schedule import TABLE_VI_FLIGHT_CONDITIONS, design_all

__all__ = ['B_PROFILE', 'CaseFit', 'CalibrationResult', 'RMS_ANCHORS', 'predict_table_ii',
           'fit_for_b', 'calibrate', 'calibrate_command_rms', 'report', 'figures',
           'R_PROFILE', 'B_FAMILY', 'profile_point', 'profile', 'leave_one_out',
           'member_ratings', 'Uncertainty', 'uncertainty', 'uncertainty_report',
           'uncertainty_figures']

#: Command break frequencies (rad/s) of the calibration profile.
B_PROFILE = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.7, 1.0)


@dataclass
class CaseFit:
    """One Table II case: data and prediction."""

    case: str
    omega_sp: float
    zeta_sp: float
    actual: float
    paper_pilot: float
    predicted: float
    Kp: float
    TL: float
    success: bool


@dataclass
class CalibrationResult:
    """Constants and their fit to Table II.

    Attributes
    ----------
    W1, W2 : float
        Rating weights (W2 in 1/s).
    command_break_frequency : float
        b, rad/s.
    inv_T_theta2 : float
        F-8 1/Tθ2, 1/s.
    tau : float
        Delay of the original pilot model, s.
    cases : list of CaseFit
    rms_b, mae_b : float
        RMS and mean absolute error of the prediction against column b.
    worst_b : (str, float)
        Case and signed error (predicted − column b) of the largest miss.
    rms_a, mae_a, worst_a
        The same against column a (actual ratings).
    rms_thesis_b_vs_a : float
        RMS of column b against column a (the original program's own accuracy).
    profile : list of dict
        Per b of the profile: b, W1, W2, inv_T_theta2, rms.
    success : bool
        All cases had a converged pilot optimisation.
    """

    W1: float
    W2: float
    command_break_frequency: float
    inv_T_theta2: float
    tau: float
    cases: list[CaseFit]
    rms_b: float
    mae_b: float
    worst_b: tuple[str, float]
    rms_a: float
    mae_a: float
    worst_a: tuple[str, float]
    rms_thesis_b_vs_a: float
    profile: list[dict] = field(default_factory=list)
    success: bool = True

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        d = {k: getattr(self, k) for k in ('W1', 'W2', 'command_break_frequency',
                                            'inv_T_theta2', 'tau', 'rms_b', 'mae_b', 'rms_a',
                                            'mae_a', 'rms_thesis_b_vs_a', 'success')}
        d['worst_b'] = {'case': self.worst_b[0], 'error': self.worst_b[1]}
        d['worst_a'] = {'case': self.worst_a[0], 'error': self.worst_a[1]}
        d['cases'] = [vars(c) for c in self.cases]
        d['profile'] = self.profile
        return d


def _problems(aircraft: Aircraft, inv_T_theta2: float, b: float,
              pilot: PilotModel, weights: RatingWeights) -> list[PaperPilotProblem]:
    out = []
    for fc in aircraft.flight_conditions:
        w, z = fc.omega_sp, fc.zeta_sp
        za = -inv_T_theta2
        mq = -2.0 * z * w + inv_T_theta2
        fc2 = fc.with_derivatives(Z_alpha=za, M_q=mq, M_alpha=za * mq - w * w, Z_delta=0.0)
        out.append(PaperPilotProblem(fc2, AircraftSystems(), order=5, pilot=pilot,
                                     command=CommandModel(b, COMMAND_RMS), weights=weights))
    return out


def _errors(pred: np.ndarray, target: np.ndarray, names: list[str]):
    err = pred - target
    k = int(np.argmax(np.abs(err)))
    return (float(np.sqrt(np.mean(err ** 2))), float(np.mean(np.abs(err))),
            (names[k], float(err[k])))


def _result(aircraft: Aircraft, pilots: list[PilotResult], pred: np.ndarray, W1_: float,
            W2_: float, b: float, inv_t: float, tau: float, profile=None) -> CalibrationResult:
    fcs = aircraft.flight_conditions
    names = [str(fc.id) for fc in fcs]
    a = np.array([fc.reference['rating_actual'] for fc in fcs])
    col_b = np.array([fc.reference['rating_paper_pilot'] for fc in fcs])
    cases = [CaseFit(str(fc.id), fc.omega_sp, fc.zeta_sp, float(ai), float(bi), float(p),
                     r.Kp, r.TL, r.success)
             for fc, ai, bi, p, r in zip(fcs, a, col_b, pred, pilots, strict=True)]
    rms_b, mae_b, worst_b = _errors(pred, col_b, names)
    rms_a, mae_a, worst_a = _errors(pred, a, names)
    return CalibrationResult(W1_, W2_, b, inv_t, tau, cases, rms_b, mae_b, worst_b, rms_a,
                             mae_a, worst_a, _errors(col_b, a, names)[0], profile or [],
                             all(r.success for r in pilots))


def predict_table_ii(W1_: float = W1, W2_: float = W2, b: float = COMMAND_BREAK_FREQUENCY,
                     inv_T_theta2: float = F8_INV_T_THETA2, *,
                     pilot: PilotModel = ORIGINAL_PILOT,
                     aircraft: Aircraft | None = None) -> CalibrationResult:
    """Original-pilot ratings of the Table II cases for given constants (no fitting).

    Parameters
    ----------
    W1_, W2_ : float
        Rating weights (default: the calibrated ones).
    b : float
        Command break frequency, rad/s.
    inv_T_theta2 : float
        F-8 1/Tθ2, 1/s, for every case.
    pilot : PilotModel
        Original structure (default delay 0.42 s).
    aircraft : Aircraft, optional
        Default: the packaged F-8 file.

    Returns
    -------
    CalibrationResult
    """
    ac = load_f8() if aircraft is None else aircraft
    weights = RatingWeights(W1_, W2_)
    pilots = [optimize_pilot(p) for p in _problems(ac, inv_T_theta2, b, pilot, weights)]
    pred = np.array([r.rating for r in pilots])
    return _result(ac, pilots, pred, W1_, W2_, b, inv_T_theta2, pilot.tau)


#: Start grid of the (1/Tθ2 in 1/s, W2/W1 in 1/s) search: the fit has separate basins
#: (e.g. lead-free pilots at large W2/W1), so Nelder-Mead starts from the best of these.
START_GRID = tuple((t, r) for t in (0.5, 1.0, 2.0, 3.0) for r in (0.05, 0.15, 0.4))


def _terms(ac: Aircraft, b: float, r: float, inv_t: float, pilot: PilotModel):
    """m = min over the pilot of σe²/σc² + r TL per case (PR = 1 + W1 m), and the pilots."""
    probs = _problems(ac, inv_t, b, pilot, RatingWeights(1.0, r, 0.0))
    pilots = [optimize_pilot(pr) for pr in probs]
    return np.array([pl.rating for pl in pilots]), pilots


def _w1_rms(m: np.ndarray, target: np.ndarray, idx) -> tuple[float, float]:
    """Least-squares W1 on the cases ``idx`` and the RMS there (1e3 if a case failed)."""
    mm, tt = m[idx], target[idx]
    if not np.all(np.isfinite(mm)):
        return math.nan, 1e3
    w1 = float(mm @ (tt - 1.0) / (mm @ mm))
    return w1, float(np.sqrt(np.mean((1.0 + w1 * mm - tt) ** 2)))


def fit_for_b(b: float, *, pilot: PilotModel = ORIGINAL_PILOT,
              aircraft: Aircraft | None = None,
              starts: tuple[tuple[float, float], ...] = START_GRID,
              include: tuple[int, ...] | None = None) -> CalibrationResult:
    """Best W1, W2, 1/Tθ2 on Table II column b for a fixed command break frequency b.

    Parameters
    ----------
    b : float
        rad/s.
    pilot : PilotModel
        Original structure.
    aircraft : Aircraft, optional
        Default: the packaged F-8 file.
    starts : tuple of (float, float)
        Candidate starts (1/Tθ2 in 1/s, W2/W1 in 1/s); Nelder-Mead runs from the best.
    include : tuple of int, optional
        Indices of the cases fitted (default all; the leave-one-out fits leave one out).
        The result predicts every case.

    Returns
    -------
    CalibrationResult
    """
    ac = load_f8() if aircraft is None else aircraft
    target = np.array([fc.reference['rating_paper_pilot'] for fc in ac.flight_conditions])
    idx = np.arange(len(target)) if include is None else np.asarray(include)

    def rms(p):
        return _w1_rms(_terms(ac, b, math.exp(p[1]), math.exp(p[0]), pilot)[0], target, idx)[1]

    x0 = min((np.log(np.asarray(st, dtype=float)) for st in starts), key=rms)
    simplex = np.array([x0, x0 + [0.4, 0.0], x0 + [0.0, 0.4]])
    opt = minimize(rms, x0, method='Nelder-Mead',
                   options=dict(initial_simplex=simplex, xatol=2e-3, fatol=1e-5, maxiter=200))
    inv_t, r = math.exp(opt.x[0]), math.exp(opt.x[1])
    m, pilots = _terms(ac, b, r, inv_t, pilot)
    w1 = _w1_rms(m, target, idx)[0]
    return _result(ac, pilots, 1.0 + w1 * m, w1, w1 * r, b, inv_t, pilot.tau)


def calibrate(b: float = COMMAND_BREAK_FREQUENCY, b_values=B_PROFILE, *,
              pilot: PilotModel = ORIGINAL_PILOT,
              aircraft: Aircraft | None = None) -> CalibrationResult:
    """Fit W1, W2, 1/Tθ2 at the chosen b, with the RMS profile over ``b_values``.

    Returns
    -------
    CalibrationResult
        At ``b``, with the profile (b, W1, W2, 1/Tθ2, RMS per profile value) in ``profile``.
    """
    fits = [fit_for_b(bv, pilot=pilot, aircraft=aircraft) for bv in b_values]
    chosen = next((f for f in fits if f.command_break_frequency == b), None)
    if chosen is None:
        chosen = fit_for_b(b, pilot=pilot, aircraft=aircraft)
    chosen.profile = [dict(b=f.command_break_frequency, W1=f.W1, W2=f.W2,
                           inv_T_theta2=f.inv_T_theta2, rms=f.rms_b) for f in fits]
    return chosen


#: Flight conditions whose (ωsp, ζsp) thesis Table XII pins (the Table V anchors).
RMS_ANCHORS = (1, 3, 5, 9, 13)


def calibrate_command_rms(aircraft: Aircraft | None = None, anchors=RMS_ANCHORS, *,
                          b: float = COMMAND_BREAK_FREQUENCY, rate_limit: float = 0.5,
                          iterations: int = 3,
                          weights: RatingWeights | None = None) -> tuple[float, list[float]]:
    """rms of θc that puts the thesis Table VI gains on the rate limit at the anchors.

    The ratings do not depend on the command amplitude, 3σ(δ̇e) does (almost linearly;
    sensor noise adds a small constant part).  The thesis found every optimum on the
    limit, so the amplitude is set to make the geometric mean of 3σ(δ̇e) over the
    anchor conditions, with the Table VI gains and the pilot optimal for them, equal to
    ``rate_limit`` (a few fixed-point steps).

    ``weights``: the rating weights whose pilot-optimal pilot sets the rates (default the
    calibrated ones; a member of the calibration family brings its own).

    Returns
    -------
    rms : float
        rad.
    rates : list of float
        3σ(δ̇e) at the anchors with that rms, rad/s.
    """
    ac = load_jacc() if aircraft is None else aircraft
    extra = {} if weights is None else {'weights': weights}
    rms = COMMAND_RMS
    for _ in range(int(iterations)):
        rates = []
        for fc_id in anchors:
            fc = ac[fc_id]
            ref = fc.reference
            gains = SASGains(ref['table_vi_Kq'], ref['table_vi_Kn'], ref['table_vi_Kdelta'])
            prob = PaperPilotProblem(fc, ac.systems, command=CommandModel(b, rms), **extra)
            rates.append(optimize_pilot(prob, gains, statistics=False).rate_3sigma)
        rms *= rate_limit / float(np.exp(np.mean(np.log(rates))))
    return rms, rates


def figures(result: CalibrationResult, directory: str) -> list[str]:
    """Write the calibration figures (PNG) to ``directory``; returns their paths."""
    import os

    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    os.makedirs(directory, exist_ok=True)
    paths = []
    fig, ax = plt.subplots(figsize=(5.5, 5))
    a = [c.actual for c in result.cases]
    b = [c.paper_pilot for c in result.cases]
    p = [c.predicted for c in result.cases]
    ax.plot([1, 8], [1, 8], 'k:', lw=1)
    ax.scatter(b, p, marker='o', label=f'vs column b (RMS {result.rms_b:.2f})')
    ax.scatter(a, p, marker='x', label=f'vs column a (RMS {result.rms_a:.2f})')
    for c in result.cases:
        ax.annotate(c.case, (c.paper_pilot, c.predicted), fontsize=7, xytext=(3, 2),
                    textcoords='offset points')
    ax.set_xlabel('thesis Table II rating')
    ax.set_ylabel('reconstructed original Paper Pilot rating')
    ax.set_title(f'F-8 calibration: W1={result.W1:.2f}, W2={result.W2:.2f}/s,\n'
                 f'b={result.command_break_frequency:g} rad/s, '
                 f'1/Tθ2={result.inv_T_theta2:.2f}/s, τ={result.tau:g} s', fontsize=9)
    ax.legend(fontsize=8)
    ax.set_xlim(1.5, 7.5)
    ax.set_ylim(1.5, 7.5)
    fig.tight_layout()
    paths.append(os.path.join(directory, 'paper_pilot_calibration.png'))
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    if result.profile:
        fig, ax = plt.subplots(figsize=(5.5, 3.6))
        bs = [q['b'] for q in result.profile]
        ax.plot(bs, [q['rms'] for q in result.profile], 'o-')
        ax.axhline(0.3, color='r', ls=':', lw=1, label='target RMS 0.3')
        ax.axvline(result.command_break_frequency, color='k', ls='--', lw=1, label='chosen b')
        ax.set_xscale('log')
        ax.set_xlabel('command break frequency b (rad/s)')
        ax.set_ylabel('RMS vs column b')
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(os.path.join(directory, 'paper_pilot_calibration_profile.png'))
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    return paths


def report(result: CalibrationResult, command_rms: tuple[float, list[float]] | None = None
           ) -> str:
    """Plain-text table of the fit; with ``command_rms`` (the result of
    :func:`calibrate_command_rms`) also the command amplitude line."""
    lines = [f'W1 = {result.W1:.4f}   W2 = {result.W2:.4f} 1/s   b = '
             f'{result.command_break_frequency:g} rad/s   1/Ttheta2 = '
             f'{result.inv_T_theta2:.4f} 1/s   tau = {result.tau:g} s',
             'case  omega  zeta   actual(a)  PPP(b)  predicted  pred-b   Kp       TL']
    for c in result.cases:
        lines.append(f'{c.case:4s} {c.omega_sp:6.2f} {c.zeta_sp:5.2f} {c.actual:9.2f} '
                     f'{c.paper_pilot:7.2f} {c.predicted:10.2f} {c.predicted - c.paper_pilot:6.2f}'
                     f' {c.Kp:8.4f} {c.TL:6.3f}')
    lines.append(f'vs column b: RMS {result.rms_b:.3f}, MAE {result.mae_b:.3f}, worst '
                 f'{result.worst_b[0]} {result.worst_b[1]:+.2f}')
    lines.append(f'vs column a: RMS {result.rms_a:.3f}, MAE {result.mae_a:.3f}, worst '
                 f'{result.worst_a[0]} {result.worst_a[1]:+.2f}   (thesis column b vs a: RMS '
                 f'{result.rms_thesis_b_vs_a:.3f})')
    for q in result.profile:
        lines.append(f'profile b={q["b"]:<5g} W1={q["W1"]:8.3f} W2={q["W2"]:6.3f} '
                     f'1/Tt2={q["inv_T_theta2"]:6.3f} RMS={q["rms"]:.3f}')
    if command_rms is not None:
        rms, rates = command_rms
        lines.append(f'command rms (thesis Table VI gains on the rate limit at FC {RMS_ANCHORS}): '
                     f'{rms:.5f} rad; 3-sigma rates {", ".join(f"{r:.3f}" for r in rates)} '
                     'rad/s')
    return '\n'.join(lines)


# --- how much the constants are worth (issue 17) ---------------------------------------

#: W2/W1 values of the uncertainty profile, 1/s (from about 0.5 up every case uses TL = 0 and
#: the fit no longer changes: the lead-free plateau).
R_PROFILE = tuple(float(x) for x in np.geomspace(0.01, 1.0, 11))
#: Command break frequencies of the uncertainty profile, rad/s.
B_FAMILY = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5)
#: The family of fits: RMS against column b within this of the best.
FAMILY_DELTA = 0.05
#: b of the lead-free member of the family (the largest W2 of the profile: every Table II
#: case flown without lead, an RMS of 0.19, the kind of fit issue 17 found independently).
LEAD_FREE_B = 0.05
#: Start grid of 1/Tθ2 (1/s) for each profile point (then bounded Brent).
INV_T_GRID = tuple(float(x) for x in np.geomspace(0.2, 10.0, 9))


def profile_point(b: float, r: float, *, pilot: PilotModel = ORIGINAL_PILOT,
                  aircraft: Aircraft | None = None) -> dict:
    """The best fit with b and r = W2/W1 held: 1/Tθ2 by a grid and a bounded Brent search in
    ln 1/Tθ2, W1 by least squares.

    Returns
    -------
    dict
        ``b``, ``r``, ``W1``, ``W2``, ``inv_T_theta2``, ``rms`` (against column b),
        ``mean_TL`` (s, the pilots' mean lead).
    """
    ac = load_f8() if aircraft is None else aircraft
    target = np.array([fc.reference['rating_paper_pilot'] for fc in ac.flight_conditions])
    idx = np.arange(len(target))
    seen: dict[float, tuple] = {}

    def rms(u: float) -> float:
        if u not in seen:
            m, pilots = _terms(ac, b, r, math.exp(u), pilot)
            seen[u] = (*_w1_rms(m, target, idx), pilots)
        return seen[u][1]

    us = np.log(INV_T_GRID)
    k = int(np.argmin([rms(float(u)) for u in us]))
    minimize_scalar(rms, bounds=(float(us[max(k - 1, 0)]), float(us[min(k + 1, len(us) - 1)])),
                    method='bounded', options={'xatol': 2e-3})
    u = min(seen, key=lambda x: seen[x][1])
    w1, err, pilots = seen[u]
    return dict(b=b, r=r, W1=w1, W2=w1 * r, inv_T_theta2=math.exp(u), rms=err,
                mean_TL=float(np.mean([p.TL for p in pilots])))


def _profile_job(job) -> dict:
    return profile_point(*job)


def profile(b_values=B_FAMILY, r_values=R_PROFILE, workers: int = 1) -> list[dict]:
    """:func:`profile_point` over b × r (in ``workers`` processes)."""
    from .schedule import parallel_map
    return parallel_map(_profile_job, [(b, r) for b in b_values for r in r_values], workers)


def _loo_job(job) -> float:
    b, k, start = job
    ac = load_f8()
    others = tuple(i for i in range(len(ac.flight_conditions)) if i != k)
    fit = fit_for_b(b, starts=(start,), include=others)
    return fit.cases[k].predicted - fit.cases[k].paper_pilot


def leave_one_out(b: float, workers: int = 1) -> dict:
    """Leave-one-out error of the Table II fit at b: W1, W2/W1 and 1/Tθ2 refitted on ten
    cases (from the full fit), the eleventh predicted.

    Returns
    -------
    dict
        ``b``, ``rms_in`` (the full fit), ``rms_loo``, ``errors`` (case: predicted − column
        b), ``worst`` (case, error).
    """
    from .schedule import parallel_map
    full = fit_for_b(b)
    start = (full.inv_T_theta2, full.W2 / full.W1)
    n = len(full.cases)
    errs = parallel_map(_loo_job, [(b, k, start) for k in range(n)], workers)
    names = [c.case for c in full.cases]
    k = int(np.argmax(np.abs(errs)))
    return dict(b=b, W1=full.W1, W2=full.W2, rms_in=full.rms_b,
                rms_loo=float(np.sqrt(np.mean(np.square(errs)))),
                errors=dict(zip(names, map(float, errs), strict=True)),
                worst=(names[k], float(errs[k])))


def member_ratings(member: dict, *, workers: int = 1, fcs=TABLE_VI_FLIGHT_CONDITIONS) -> dict:
    """The JACC optima re-designed with the constants of a calibration-family member: its
    W1, W2 and b, and its own command rms (:func:`calibrate_command_rms` with its weights).

    Returns
    -------
    dict
        The member's keys plus ``command_rms``, ``ratings``, ``Kq`` (per condition),
        ``on_rate_limit``, ``on_a_bound``.
    """
    weights = RatingWeights(member['W1'], member['W2'])
    rms, _ = calibrate_command_rms(b=member['b'], weights=weights)
    designs = design_all(fcs=fcs, workers=workers, confirm=False,
                         problem_kwargs=dict(weights=weights,
                                             command=CommandModel(member['b'], rms)))
    return dict(member, command_rms=rms, ratings=[r.rating for r in designs],
                Kq=[r.Kq for r in designs],
                on_rate_limit=sum(r.constraint_active for r in designs),
                on_a_bound=[r.fc for r in designs if r.bound_active])


@dataclass
class Uncertainty:
    """The Table II fit's uncertainty and what it does to the JACC ratings.

    Attributes
    ----------
    profile : list of dict
        :func:`profile_point` over ``B_FAMILY`` × ``R_PROFILE``.
    best : dict
        The profile point of least RMS.
    family : list of dict
        Profile points within ``FAMILY_DELTA`` of ``best``.
    shipped_family : list of dict
        Profile points at the shipped b within ``FAMILY_DELTA`` of the best at that b.
    members : list of dict
        :func:`member_ratings` of the best fit at each b, of the W2 ends of the shipped-b
        family, of a lead-free fit and of the shipped constants (``label``, ``rms`` against
        column b, ``ratings``, comparisons with Table VI).
    loo : list of dict
        :func:`leave_one_out` at the shipped b and at 0.05 rad/s.
    """

    profile: list
    best: dict
    family: list
    shipped_family: list
    members: list
    loo: list

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ('profile', 'best', 'family', 'shipped_family',
                                              'members', 'loo')}


def _compare(member: dict, thesis: np.ndarray, inv_q: np.ndarray, shipped=None) -> dict:
    pr = np.array(member['ratings'])
    d = pr - thesis
    kq = -np.array(member['Kq'])
    out = dict(rms_vi=float(np.sqrt(np.mean(d ** 2))), offset_free_rms_vi=float(np.std(d)),
               pearson_vi=float(np.corrcoef(pr, thesis)[0, 1]),
               kq_slope=float(np.polyfit(np.log(inv_q), np.log(kq), 1)[0]))
    if shipped is not None:
        out['mean_shift'] = float(np.mean(pr - np.array(shipped)))
    return out


def uncertainty(workers: int = 2, shipped_b: float = COMMAND_BREAK_FREQUENCY) -> Uncertainty:
    """Profile, family, leave-one-out and JACC ratings of the Table II calibration (about
    two minutes on two cores)."""
    rows = profile(workers=workers)
    best = min(rows, key=lambda q: q['rms'])
    family = [q for q in rows if q['rms'] <= best['rms'] + FAMILY_DELTA]
    at_b = [q for q in rows if q['b'] == shipped_b]
    best_b = min(q['rms'] for q in at_b)
    shipped_family = [q for q in at_b if q['rms'] <= best_b + FAMILY_DELTA]
    picks = [dict(min((q for q in rows if q['b'] == b), key=lambda q: q['rms']),
                  label=f'best W2 at b = {b:g}') for b in B_FAMILY]
    ends = sorted(shipped_family, key=lambda q: q['r'])
    picks += [dict(ends[0], label=f'b = {shipped_b:g}, smallest W2 of its family'),
              dict(ends[-1], label=f'b = {shipped_b:g}, largest W2 of its family'),
              dict(max((q for q in rows if q['b'] == LEAD_FREE_B), key=lambda q: q['r']),
                   label=f'b = {LEAD_FREE_B:g}, lead-free (TL = 0 in every case)')]
    shipped = predict_table_ii()
    picks.append(dict(b=shipped_b, r=W2 / W1, W1=W1, W2=W2, inv_T_theta2=F8_INV_T_THETA2,
                      rms=shipped.rms_b, label='shipped'))
    members = [member_ratings(m, workers=workers) for m in picks]
    ac = load_jacc()
    thesis = np.array([ac[fc].reference['table_vi_rating'] for fc in TABLE_VI_FLIGHT_CONDITIONS])
    inv_q = np.array([1.0 / ac[fc].qbar for fc in TABLE_VI_FLIGHT_CONDITIONS])
    for m in members:
        m.update(_compare(m, thesis, inv_q, members[-1]['ratings']))
    loo = [leave_one_out(b, workers) for b in (shipped_b, 0.05)]
    return Uncertainty(rows, best, family, shipped_family, members, loo)


def _spread(members: list) -> tuple[np.ndarray, np.ndarray]:
    p = np.array([m['ratings'] for m in members])
    return p.min(axis=0), p.max(axis=0)


def uncertainty_report(u: Uncertainty) -> str:
    """Markdown tables of :func:`uncertainty` (the docs' calibration-uncertainty section)."""
    fcs = TABLE_VI_FLIGHT_CONDITIONS
    lines = ['RMS against column b, 1/Tθ2 and W1 refitted at each point (W2 in 1/s; '
             '"TL ≡ 0": every case flown without lead):', '',
             '| b (rad/s) | best RMS | W1 | W2 | 1/Tθ2 | mean TL (s) | W2 range within ΔRMS '
             f'{FAMILY_DELTA:g} of this b\'s best | lead-free plateau RMS |', '|' + '---|' * 8]
    for b in B_FAMILY:
        at = [q for q in u.profile if q['b'] == b]
        q = min(at, key=lambda x: x['rms'])
        fam = [x['W2'] for x in at if x['rms'] <= q['rms'] + FAMILY_DELTA]
        flat = max(at, key=lambda x: x['r'])
        lines.append(f"| {b:g} | {q['rms']:.3f} | {q['W1']:.2f} | {q['W2']:.2f} | "
                     f"{q['inv_T_theta2']:.2f} | {q['mean_TL']:.2f} | "
                     f"{min(fam):.2f}-{max(fam):.2f}{'+' if max(fam) == flat['W2'] else ''} | "
                     f"{flat['rms']:.3f} |")
    lines += ['', f"Best of the profile: b {u.best['b']:g}, RMS {u.best['rms']:.3f}; family "
              f"within ΔRMS {FAMILY_DELTA:g} (RMS <= {u.best['rms'] + FAMILY_DELTA:.3f}): b "
              f"{min(q['b'] for q in u.family):g}-{max(q['b'] for q in u.family):g}, W2 "
              f"{min(q['W2'] for q in u.family):.2f}-{max(q['W2'] for q in u.family):.2f} 1/s.",
              '', '| leave-one-out | b | in-sample RMS | leave-one-out RMS | worst |',
              '|---|---|---|---|---|']
    for q in u.loo:
        lines.append(f"| W1 {q['W1']:.2f}, W2 {q['W2']:.2f} | {q['b']:g} | {q['rms_in']:.3f} | "
                     f"{q['rms_loo']:.3f} | {q['worst'][0]} {q['worst'][1]:+.2f} |")
    lines += ['', '| member | b | W1 | W2 | RMS vs II | command rms (rad) | '
              + ' | '.join(f'FC {fc}' for fc in fcs) + ' | mean Δ vs shipped | RMS vs VI | '
              'offset-free | Pearson | Kq slope |', '|' + '---|' * (11 + len(fcs))]
    for m in u.members:
        lines.append(f"| {m['label']} | {m['b']:g} | {m['W1']:.2f} | {m['W2']:.2f} | "
                     f"{m['rms']:.3f} | {m['command_rms']:.4f} | "
                     + ' | '.join(f'{x:.2f}' for x in m['ratings'])
                     + f" | {m['mean_shift']:+.2f} | {m['rms_vi']:.2f} | "
                     f"{m['offset_free_rms_vi']:.2f} | {m['pearson_vi']:.2f} | "
                     f"{m['kq_slope']:.2f} |")
    limit = u.best['rms'] + FAMILY_DELTA
    fam = [m for m in u.members if m['rms'] <= limit]
    lo, hi = _spread(fam)
    at_b = [m for m in u.members if m['b'] == COMMAND_BREAK_FREQUENCY]
    lo2, hi2 = _spread(at_b)
    lines += ['', f'Across the members within ΔRMS {FAMILY_DELTA:g} of the best fit '
              f'({len(fam)}): each rating moves by {np.min(hi - lo):.2f}-{np.max(hi - lo):.2f} '
              f'(FC 1 {lo[0]:.2f}-{hi[0]:.2f}, FC 9 {lo[fcs.index(9)]:.2f}-{hi[fcs.index(9)]:.2f},'
              f' FC 13 {lo[fcs.index(13)]:.2f}-{hi[fcs.index(13)]:.2f}); at the shipped b '
              f'({len(at_b)} members) by at most {np.max(hi2 - lo2):.2f}.']
    return '\n'.join(lines)


def uncertainty_figures(u: Uncertainty, directory: str) -> list[str]:
    """The W2 profile per b and the JACC ratings of the family members (PNG)."""
    import os

    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    os.makedirs(directory, exist_ok=True)
    paths = []
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 5.4))
    for b in B_FAMILY:
        at = sorted((q for q in u.profile if q['b'] == b), key=lambda q: q['r'])
        ax.plot([q['W2'] for q in at], [q['rms'] for q in at], 'o-', ms=3, label=f'b = {b:g}')
    ax.axhline(u.best['rms'] + FAMILY_DELTA, color='k', ls=':', lw=1,
               label=f'best + {FAMILY_DELTA:g}')
    ax.plot([W2], [predict_table_ii().rms_b], 'k*', ms=10, label='shipped')
    ax.set_xscale('log')
    ax.set_xlabel('W2 (1/s); 1/Tθ2 and W1 refitted')
    ax.set_ylabel('RMS vs Table II column b')
    ax.set_title('Table II fit: profile over W2 and b', fontsize=10)
    ax.legend(fontsize=7)
    fcs = TABLE_VI_FLIGHT_CONDITIONS
    x = np.arange(len(fcs))
    for m in u.members:
        style = dict(color='k', lw=2) if m['label'] == 'shipped' else dict(lw=1, alpha=0.8)
        bx.plot(x, m['ratings'], '-', label=f"{m['label']} (RMS {m['rms']:.2f})", **style)
    ac = load_jacc()
    bx.plot(x, [ac[fc].reference['table_vi_rating'] for fc in fcs], 'kx', ms=8,
            label='thesis Table VI')
    bx.set_xticks(x, [str(fc) for fc in fcs])
    bx.set_xlabel('flight condition')
    bx.set_ylabel('optimal PR')
    bx.set_title('JACC optima with each member\'s constants', fontsize=10)
    bx.legend(fontsize=6, ncol=2, loc='upper center', bbox_to_anchor=(0.5, -0.14))
    fig.tight_layout()
    paths.append(os.path.join(directory, 'paper_pilot_calibration_family.png'))
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths
