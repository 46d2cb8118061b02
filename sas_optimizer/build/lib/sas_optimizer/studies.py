"""The thesis's recommendations for future work (ch. VI) as studies, the Table IX question,
and the Design Challenge gust and step-response checks of the designs.

Thesis ch. VI, "Recommendations for Future Study":

1. "Incorporate a pitch rate or normal acceleration term into the pilot rating expression"
   (:func:`rating_term_study`; option ``RatingWeights(W_q=..., W_nz=...)``);
2. "Optimize pilot ratings with respect to pilot lag as well as lead and gain, to study
   effects on high frequency, low damping cases" (:func:`lag_study`; option
   ``ti_bounds=`` of :func:`~sas_optimizer.optimal_pilot.optimize_pilot`, :func:`design_sas`);
3. "Find optimal SAS gains ... with a pre-filter included in the system"
   (:func:`prefilter_study`: :func:`design_sas` at order 14).

:func:`table_ix_variants` evaluates the 9th-order gains under several readings of where the
5 rad/s pre-filter sits and what the remnant ratio of eqs. 4-8 refers to
(:class:`PrefilterVariantProblem`), against thesis Table IX.  :func:`gust_study` and
:func:`step_study` check the designs against the Design Challenge requirements
(:mod:`sas_optimizer.responses`).

``agas sas studies [--figures DIR] [--workers N]`` prints :func:`study_report`: the
Markdown tables of ``docs/sas_service.md`` and its figures ``sas_*.png``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

import numpy as np

from .aircraft import Aircraft, load_jacc
from .analysis import json_ready
from .models import GRAVITY, ClosedLoopModel, SASGains
from .optimal_pilot import evaluate_pilot
from .pilot import LAG_TIME_CONSTANT, TI_BOUNDS
from .problem import PaperPilotProblem, jacc_problem, with_lag
from .rating import RatingWeights
from .report import Report
from .responses import gust_response, normalising_time, nz_step_response, short_period
from .sas_search import evaluate_sas
from .schedule import TABLE_VI_FLIGHT_CONDITIONS, design_conditions

__all__ = [
    'STUDY_FCS', 'SIMULATED_FCS', 'W_Q_SWEEP', 'W_NZ_STUDY', 'ANALOG_GUST_SIGMA',
    'PREFILTER_VARIANTS', 'PrefilterVariantProblem',
    'rating_term_study', 'lag_study', 'lag_curve', 'prefilter_study', 'table_ix_variants',
    'gust_study', 'step_study', 'study_report',
]

#: The high-frequency, low-damping conditions FC 5 and 9 that the thesis singles out
#: (Table XII: "Fair", "Poor" improvement) and the low-frequency FC 1 and 13 ("Very Good").
STUDY_FCS = (1, 5, 9, 13)
#: Flight conditions of the thesis's analog simulation (App. C).
SIMULATED_FCS = (1, 3, 5, 9, 13)
#: Pitch-rate weights W_q of the rating, s².  No data calibrate W_q (thesis Table III, the
#: high-frequency F-8 cases, is lost): a sweep.  W_q = W1/ωq² counts pitch-rate variance
#: like pitch-error variance seen through a rate ωq = 5.5, 3.9, 2.7, 1.9 rad/s.
W_Q_SWEEP = (0.25, 0.5, 1.0, 2.0)
#: n_z weight W_nz of the rating, rad²/g², for the n_z variant: about the W_q = 1 s² term
#: at FC 5 (W_q (g/U0)² = 6.4e-4), so that it weighs the high-speed conditions more.
W_NZ_STUDY = 1.0e-3
#: rms gust of the thesis's analog runs, ft/s (App. C: 2.821 = 5/√π; reference §3.5).
ANALOG_GUST_SIGMA = 5.0 / math.sqrt(math.pi)

#: Readings of the 14th-order model (thesis App. D and Table IX) evaluated by
#: :func:`table_ix_variants`; the first is the engine's (order 14).
PREFILTER_VARIANTS = {
    'appendix-d': 'pre-filter on the stick δp = δp\' + δr before the servo, remnant ratio '
                  'on the stick (App. D, "on the δp signal from the pilot model to the '
                  'actuator"; the engine)',
    'ratio-after': 'as appendix-d, remnant ratio of eqs. 4-8 on the pre-filter output',
    'remnant-after': 'pre-filter on the pilot output δp\' only, remnant added after it',
    'command': 'pre-filter on the command the pilot sees (θc -> ωp/(s + ωp) -> pilot), '
               'stick straight to the servo; error θc − θ',
    'command-error': 'as command, error taken against the filtered command',
}


@dataclass(frozen=True)
class PrefilterVariantProblem(PaperPilotProblem):
    """A 14th-order problem with the pre-filter read as ``variant`` (:data:`PREFILTER_VARIANTS`).

    Parameters
    ----------
    variant : str
        Key of :data:`PREFILTER_VARIANTS`.
    """

    variant: str = 'appendix-d'

    def __post_init__(self):
        super().__post_init__()
        if self.order != 14:
            raise ValueError(f'order: a pre-filter variant needs order 14, got {self.order}')
        if self.variant not in PREFILTER_VARIANTS:
            raise ValueError(f'variant: must be one of {list(PREFILTER_VARIANTS)}, got '
                             f'{self.variant!r}')

    def model(self, Kp: float, TL: float, gains: SASGains | None = None) -> ClosedLoopModel:
        """The App. D loop, rearranged as the variant says."""
        m = super().model(Kp, TL, gains)
        return _rearrange(m, self.variant, self.omega_p, self.systems.actuator.omega)


def _rearrange(m: ClosedLoopModel, variant: str, wp: float, wa: float) -> ClosedLoopModel:
    if variant == 'appendix-d':
        return m
    A = m.A.copy()
    ix = {name: i for i, name in enumerate(m.state_names)}
    pf, de, dr, tc = ix['delta_pf'], ix['delta_e'], ix['delta_r'], ix['theta_c']
    out = dict(m.outputs)
    if variant == 'ratio-after':
        out['stick'] = np.eye(len(A))[pf]
    elif variant == 'remnant-after':
        A[pf, dr] -= wp
        A[de, dr] += wa
    else:   # the pilot tracks the filtered command; the stick drives the servo directly
        def filtered(row):
            r = row.copy()
            r[pf] += r[tc]
            r[tc] = 0.0
            return r
        for name in ('y1', 'y2'):
            A[ix[name]] = filtered(A[ix[name]])
        stick = filtered(m.output('stick'))
        A[de, pf] = 0.0
        A[de] += wa * stick
        A[pf] = 0.0
        A[pf, pf], A[pf, tc] = -wp, wp
        out['stick'] = stick
        out['pilot_output'] = filtered(m.output('pilot_output'))
        if variant == 'command-error':
            out['error'] = np.eye(len(A))[pf] - np.eye(len(A))[ix['theta']]
    out['delta_e_rate'] = A[de].copy()
    return replace(m, A=A, outputs=out)


def _problems(ac: Aircraft, fcs, **kwargs) -> list[PaperPilotProblem]:
    return [jacc_problem(fc, aircraft=ac, **kwargs) for fc in fcs]


# --------------------------------------------------------------------------------------
# 1. Pitch-rate or n_z term in the rating
# --------------------------------------------------------------------------------------

def rating_term_study(ac: Aircraft, fcs=STUDY_FCS, w_q=W_Q_SWEEP, w_nz=W_NZ_STUDY,
                      workers: int = 1) -> list[dict]:
    """SAS designs with a pitch-rate (or n_z) term in the rating (thesis future work 1).

    For each flight condition and weight: SAS-off and optimal ratings, the SAS
    improvement, the gains, 3σ(δ̇e), and the augmented short period (pilot out).

    Returns
    -------
    list of dict
        Keys ``fc``, ``W_q`` (s²), ``W_nz`` (rad²/g²), ``rating_sas_off``, ``rating``,
        ``improvement``, ``Kq``, ``Kn``, ``Kdelta``, ``rate_3sigma``, ``TL``,
        ``omega_sp``, ``zeta_sp``.
    """
    weights = [RatingWeights()] + [RatingWeights(W_q=w) for w in w_q]
    if w_nz:
        weights.append(RatingWeights(W_nz=w_nz))
    cases = [(fc, w) for fc in fcs for w in weights]
    problems = [jacc_problem(fc, aircraft=ac, weights=w) for fc, w in cases]
    results = design_conditions(problems, workers)
    rows = []
    for (fc, w), p, r in zip(cases, problems, results, strict=True):
        wn, zn = short_period(replace(p, weights=RatingWeights()), r.gains)
        rows.append({'fc': fc, 'W_q': w.W_q, 'W_nz': w.W_nz, 'rating_sas_off': r.rating_sas_off,
                     'rating': r.rating, 'improvement': r.rating_sas_off - r.rating,
                     'Kq': r.Kq, 'Kn': r.Kn, 'Kdelta': r.Kdelta, 'rate_3sigma': r.rate_3sigma,
                     'TL': r.TL, 'omega_sp': wn, 'zeta_sp': zn, 'success': r.success,
                     'bound_active': list(r.bound_active)})
    return rows


# --------------------------------------------------------------------------------------
# 2. Pilot lag optimised with gain and lead
# --------------------------------------------------------------------------------------

def lag_study(ac: Aircraft, designs: dict, fcs_design=STUDY_FCS,
              ti_bounds=TI_BOUNDS, workers: int = 1) -> dict:
    """The pilot lag TI optimised with Kp and TL (thesis future work 2).

    Parameters
    ----------
    ac : Aircraft
    designs : dict
        9th-order designs with TI fixed (fc -> SASResult).
    fcs_design : iterable
        Conditions re-designed with TI free (the SAS search with the lag-optimal pilot at
        every point; ≈ 10 s each).
    ti_bounds : (float, float)
        s.

    Returns
    -------
    dict
        ``evaluations``: per condition, SAS off and the fixed-TI optimal gains, each with
        TI fixed (0.1 s) and free (rating, TI); ``designs``: the TI-free designs.
    """
    evaluations = []
    for fc, r in designs.items():
        p = jacc_problem(fc, aircraft=ac)
        row = {'fc': fc}
        for name, gains in (('off', SASGains()), ('sas', r.gains)):
            fixed = evaluate_sas(p, gains)
            free = evaluate_sas(p, gains, ti_bounds=ti_bounds)
            row.update({f'{name}_rating_fixed': fixed.rating, f'{name}_rating_free': free.rating,
                        f'{name}_TI': free.TI, f'{name}_TL_free': free.TL})
        evaluations.append(row)
    free = design_conditions(_problems(ac, fcs_design), workers, ti_bounds=ti_bounds)
    return {'evaluations': evaluations,
            'designs': [{'fc': fc, 'Kq': d.Kq, 'Kn': d.Kn, 'Kdelta': d.Kdelta, 'TI': d.TI,
                         'TL': d.TL, 'rating': d.rating, 'rating_sas_off': d.rating_sas_off,
                         'rate_3sigma': d.rate_3sigma, 'rating_fixed_TI': designs[fc].rating,
                         'rating_sas_off_fixed_TI': designs[fc].rating_sas_off,
                         'success': d.success}
                        for fc, d in zip(fcs_design, free, strict=True)]}


def lag_curve(problem: PaperPilotProblem, gains: SASGains, ti: np.ndarray) -> np.ndarray:
    """Pilot-optimal PR (Kp, TL optimised) at each fixed lag in ``ti`` (s)."""
    return np.array([evaluate_sas(with_lag(problem, t), gains).rating for t in ti])


# --------------------------------------------------------------------------------------
# 3. SAS optimisation with the pre-filter in the loop; the Table IX readings
# --------------------------------------------------------------------------------------

def prefilter_study(ac: Aircraft, designs: dict, workers: int = 1) -> list[dict]:
    """SAS gains optimised with the 5 rad/s pre-filter in the loop (thesis future work 3).

    Per condition: the 9th-order gains evaluated at order 14 (the engine's Table IX), the
    order-14 optimum, and the n_z step responses (with the pre-filter) of both, which
    answer the thesis's question whether "the optimization and resulting feedback gains
    would bring a negative spike back into the response".
    """
    fcs = list(designs)
    p14 = _problems(ac, fcs, order=14)
    opt = design_conditions(p14, workers)
    rows = []
    for fc, p, o in zip(fcs, p14, opt, strict=True):
        r9 = designs[fc]
        e14 = evaluate_sas(p, r9.gains, x0=(r9.Kp, r9.TL))
        s9, s14 = nz_step_response(p, r9.gains), nz_step_response(p, o.gains)
        ref = ac[fc].reference
        rows.append({'fc': fc, 'rating_9': r9.rating, 'rating_9_in_14': e14.rating,
                     'rate_9_in_14': e14.rate_3sigma, 'TL_9_in_14': e14.TL,
                     'Kq': o.Kq, 'Kn': o.Kn, 'Kdelta': o.Kdelta, 'rating': o.rating,
                     'rate_3sigma': o.rate_3sigma, 'TL': o.TL, 'success': o.success,
                     'bound_active': list(o.bound_active),
                     'spike_9_gains': s9.min_nz, 'spike_14_gains': s14.min_nz,
                     'inside_9_gains': s9.inside, 'inside_14_gains': s14.inside,
                     'thesis_ix_rating': ref.get('table_ix_rating', math.nan),
                     'thesis_vi_rating': ref.get('table_vi_rating', math.nan),
                     'thesis_ix_rate': ref.get('table_ix_rate_3sigma', math.nan)})
    return rows


def table_ix_variants(ac: Aircraft, designs: dict, omega_p: float = 5.0) -> list[dict]:
    """The 9th-order gains under each :data:`PREFILTER_VARIANTS` reading (pilot
    re-optimised), and under the App. D reading with the pilot held at its 9th-order
    (Kp, TL) (``pilot-held``), against thesis Table IX.

    Returns
    -------
    list of dict
        Per condition: ``fc``, ``rating_9``, thesis ``thesis_delta`` (IX − VI) and
        ``thesis_rate``, and for each variant ``<variant>_delta`` (PR − PR 9th),
        ``<variant>_rate`` (3σ(δ̇e)), ``<variant>_TL``.
    """
    rows = []
    for fc, r in designs.items():
        ref = ac[fc].reference
        row = {'fc': fc, 'rating_9': r.rating,
               'thesis_delta': ref.get('table_ix_rating', math.nan) - ref['table_vi_rating'],
               'thesis_rate': ref.get('table_ix_rate_3sigma', math.nan)}
        base = jacc_problem(fc, aircraft=ac, order=14, omega_p=omega_p)
        for variant in PREFILTER_VARIANTS:
            p = PrefilterVariantProblem(base.fc, base.systems, order=14, omega_p=omega_p,
                                        variant=variant)
            e = evaluate_sas(p, r.gains, x0=(r.Kp, r.TL))
            row.update({f'{variant}_delta': e.rating - r.rating,
                        f'{variant}_rate': e.rate_3sigma, f'{variant}_TL': e.TL})
        held = evaluate_pilot(base, r.Kp, r.TL, r.gains)
        row.update({'pilot-held_delta': held.rating - r.rating,
                    'pilot-held_rate': held.rate_3sigma, 'pilot-held_TL': r.TL})
        rows.append(row)
    return rows


# --------------------------------------------------------------------------------------
# Design Challenge checks
# --------------------------------------------------------------------------------------

def gust_study(ac: Aircraft, designs: dict) -> list[dict]:
    """Vertical-gust n_z rms (13th order, no pilot) against 0.1 g, per condition.

    Also: SAS off, the thesis Table VI gains, the analog runs' 2.82 ft/s gust (rms scales
    with σ), and the high-frequency bound |Zα|/g · σ (n_z follows the gust angle directly
    above the SAS bandwidth: the first-order PSD's 1/ω² tail).
    """
    rows = []
    for fc, r in designs.items():
        p = jacc_problem(fc, aircraft=ac, order=13)
        ref = ac[fc].reference
        g = gust_response(p, r.gains)
        off = gust_response(p, SASGains())
        thesis = gust_response(p, SASGains(ref['table_vi_Kq'], ref['table_vi_Kn'],
                                           ref['table_vi_Kdelta']))
        rows.append({'fc': fc, 'qbar': ac[fc].qbar, 'nz_rms': g.nz_rms, 'meets': g.meets,
                     'nz_rms_sas_off': off.nz_rms, 'nz_rms_thesis_gains': thesis.nz_rms,
                     'nz_rms_analog_gust': g.nz_rms * ANALOG_GUST_SIGMA / g.gust_rms,
                     'feedthrough': abs(ac[fc].Z_alpha) / GRAVITY * g.gust_rms,
                     'omega_c': g.omega_c})
    return rows


def step_study(ac: Aircraft, designs: dict) -> list[dict]:
    """n_z step responses (13th order, with and without the pre-filter) of the designs and
    of the thesis gains against the reconstructed envelopes."""
    rows = []
    for fc, r in designs.items():
        ref = ac[fc].reference
        thesis = SASGains(ref['table_vi_Kq'], ref['table_vi_Kn'], ref['table_vi_Kdelta'])
        row = {'fc': fc, 'tau': normalising_time(ac[fc].qbar)}
        for order, tag in ((13, ''), (14, '_pf')):
            p = jacc_problem(fc, aircraft=ac, order=order)
            for who, gains in (('', r.gains), ('thesis_', thesis)):
                s = nz_step_response(p, gains)
                row[f'{who}inside{tag}'] = s.inside
                row[f'{who}spike{tag}'] = s.min_nz
                row[f'{who}peak{tag}'] = float(np.max(s.nz))
                row[f'{who}violation{tag}'] = s.violation
        rows.append(row)
    return rows


# --------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------

def _f(v, spec='.3f'):
    return '—' if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def _table(header: list[str], rows: list[list]) -> str:
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    lines += ['| ' + ' | '.join(str(c) for c in row) + ' |' for row in rows]
    return '\n'.join(lines)


def _figures(ac, designs, rating_rows, lag, pf_rows, ix_rows, gust_rows, directory) -> list:
    from . import plots
    fcs = list(designs)
    paths = [plots.gain_schedule(list(designs.values()), ac,
                                 os.path.join(directory, 'sas_gain_schedule.png')),
             plots.pr_contour(jacc_problem(1, aircraft=ac), designs[1],
                              os.path.join(directory, 'sas_pr_contour_fc1.png'))]
    cases = [(f'FC {fc}', jacc_problem(fc, aircraft=ac, order=13),
              jacc_problem(fc, aircraft=ac, order=14), designs[fc], plots.thesis_gains(ac, fc))
             for fc in SIMULATED_FCS]
    paths.append(plots.nz_steps(cases, os.path.join(directory, 'sas_nz_step.png'),
                                title='n_z step response of the augmented aircraft (13th '
                                      'order): this design and thesis Table VI gains'))
    pf = {row['fc']: row for row in pf_rows}
    cases = [(f'FC {fc}, SAS optimised with the pre-filter',
              jacc_problem(fc, aircraft=ac, order=13), jacc_problem(fc, aircraft=ac, order=14),
              SASGains(pf[fc]['Kq'], pf[fc]['Kn'], pf[fc]['Kdelta']), None)
             for fc in SIMULATED_FCS]
    paths.append(plots.nz_steps(cases, os.path.join(directory, 'sas_nz_step_order14.png'),
                                title='n_z step response, gains optimised at order 14'))
    p13 = [jacc_problem(fc, aircraft=ac, order=13) for fc in fcs]
    paths.append(plots.gust_bars([gust_response(p, designs[fc].gains)
                                  for p, fc in zip(p13, fcs, strict=True)],
                                 [gust_response(p, SASGains()) for p in p13],
                                 os.path.join(directory, 'sas_gust.png')))
    labels = [f'FC {fc}' for fc in STUDY_FCS]
    series = {}
    for row in rating_rows:
        key = (f'W_q = {row["W_q"]:g} s²' if row['W_q'] else
               f'W_nz = {row["W_nz"]:g}' if row['W_nz'] else 'eq. 1 (W_q = 0)')
        series.setdefault(key, []).append(row['improvement'])
    paths.append(plots.bars(labels, series, os.path.join(directory, 'sas_rating_term.png'),
                            ylabel='PR SAS off − PR optimal SAS',
                            title='Future work 1: SAS improvement, pitch-rate or n_z term '
                                  'in the rating'))
    paths.append(_lag_figure(ac, designs, os.path.join(directory, 'sas_lag.png')))
    paths.append(plots.bars([str(r['fc']) for r in pf_rows], {
        'thesis VI (9th)': [r['thesis_vi_rating'] for r in pf_rows],
        'thesis IX (9th gains + pre-filter)': [r['thesis_ix_rating'] for r in pf_rows],
        'here 9th': [r['rating_9'] for r in pf_rows],
        'here 9th gains + pre-filter': [r['rating_9_in_14'] for r in pf_rows],
        'here optimised with pre-filter': [r['rating'] for r in pf_rows]},
        os.path.join(directory, 'sas_prefilter_design.png'), ylabel='PR',
        title='Future work 3: SAS optimised with the 5 rad/s pre-filter in the loop'))
    variants = list(PREFILTER_VARIANTS) + ['pilot-held']
    paths.append(plots.bars([str(r['fc']) for r in ix_rows], {
        'thesis IX − VI': [r['thesis_delta'] for r in ix_rows],
        **{v: [r[f'{v}_delta'] for r in ix_rows] for v in variants}},
        os.path.join(directory, 'sas_table_ix_variants.png'), ylabel='ΔPR (pre-filter − 9th)',
        title='Table IX: rating change from the 5 rad/s pre-filter under each reading',
        hline=0.0))
    return paths


def _lag_figure(ac, designs, path) -> str:
    from .plots import _pyplot, _save
    plt = _pyplot()
    ti = np.exp(np.linspace(math.log(TI_BOUNDS[0]), math.log(TI_BOUNDS[1]), 25))
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=False)
    for ax, (name, gains_of) in zip(axes, (('SAS off', lambda fc: SASGains()),
                                           ('optimal SAS (TI = 0.1 s design)',
                                            lambda fc: designs[fc].gains)), strict=True):
        for fc in STUDY_FCS:
            ax.plot(ti, lag_curve(jacc_problem(fc, aircraft=ac), gains_of(fc), ti),
                    label=f'FC {fc}')
        ax.axvline(LAG_TIME_CONSTANT, color='0.6', ls='--', lw=0.8)
        ax.set_xscale('log')
        ax.set_xlabel('pilot lag TI (s)')
        ax.set_ylabel('pilot-optimal PR')
        ax.set_title(name, fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle('Future work 2: rating against the pilot lag (Kp, TL optimal at each TI; '
                 'thesis TI = 0.1 s dashed)', fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def study_report(workers: int = 2, figures_dir: str | None = None) -> Report:
    """The Markdown tables of ``docs/sas_service.md`` (gust and step checks, future work 1-3,
    the Table IX readings); with ``figures_dir`` also its figures ``sas_*.png``."""
    ac = load_jacc()
    out: list[str] = []
    fcs = TABLE_VI_FLIGHT_CONDITIONS
    designs = dict(zip(fcs, design_conditions(_problems(ac, fcs), workers), strict=True))

    out.append('## Gust response (13th order, no pilot, σ = 5 ft/s)\n')
    gust_rows = gust_study(ac, designs)
    out.append(_table(['FC', 'q̄ (psf)', 'n_z rms (g)', '< 0.1 g', 'SAS off', 'thesis gains',
                       'σ = 2.82 ft/s', '|Zα|/g·σ (g)'],
                      [[r['fc'], f"{r['qbar']:.0f}", f"**{r['nz_rms']:.3f}**",
                        'yes' if r['meets'] else 'no', _f(r['nz_rms_sas_off']),
                        _f(r['nz_rms_thesis_gains']), _f(r['nz_rms_analog_gust']),
                        _f(r['feedthrough'])] for r in gust_rows]))

    out.append('\n## n_z step responses against the reconstructed envelopes (13th order)\n')
    steps = step_study(ac, designs)
    yes = {True: 'in', False: 'out'}
    out.append(_table(['FC', 'τ (s)', 'design', 'spike', 'peak', '+ pre-filter', 'spike',
                       'thesis gains', 'spike', 'peak', '+ pre-filter', 'spike'],
                      [[r['fc'], f"{r['tau']:g}", yes[r['inside']], _f(r['spike'], '.2f'),
                        _f(r['peak'], '.2f'), yes[r['inside_pf']], _f(r['spike_pf'], '.2f'),
                        yes[r['thesis_inside']], _f(r['thesis_spike'], '.2f'),
                        _f(r['thesis_peak'], '.2f'), yes[r['thesis_inside_pf']],
                        _f(r['thesis_spike_pf'], '.2f')] for r in steps]))

    out.append('\n## Future work 1: pitch-rate or n_z term in the rating\n')
    rating_rows = rating_term_study(ac, workers=workers)
    out.append(_table(['FC', 'W_q (s²)', 'W_nz (rad²/g²)', 'PR SAS off', 'PR', 'improvement',
                       'Kq (s)', 'Kn (rad/g)', 'Kδ', '3σδ̇e', 'TL (s)', 'ωsp (rad/s)', 'ζsp',
                       'bounds'],
                      [[r['fc'], f"{r['W_q']:g}", f"{r['W_nz']:g}", _f(r['rating_sas_off']),
                        _f(r['rating']), f"**{_f(r['improvement'])}**", _f(r['Kq']),
                        _f(r['Kn'], '.4f'), _f(r['Kdelta'], '.2f'), _f(r['rate_3sigma']),
                        _f(r['TL']), _f(r['omega_sp'], '.2f'), _f(r['zeta_sp'], '.2f'),
                        ', '.join(r['bound_active']) or '—']
                       for r in rating_rows]))

    out.append('\n## Future work 2: pilot lag optimised\n')
    lag = lag_study(ac, designs, workers=workers)
    out.append(_table(['FC', 'PR off, TI 0.1', 'PR off, TI free', 'TI* off (s)', 'PR SAS, TI 0.1',
                       'PR SAS, TI free', 'TI* SAS (s)'],
                      [[r['fc'], _f(r['off_rating_fixed']), _f(r['off_rating_free']),
                        _f(r['off_TI'], '.2f'), _f(r['sas_rating_fixed']),
                        _f(r['sas_rating_free']), _f(r['sas_TI'], '.2f')]
                       for r in lag['evaluations']]))
    out.append('')
    out.append(_table(['FC', 'Kq', 'Kn', 'Kδ', 'TI (s)', 'TL (s)', 'PR', 'PR (TI 0.1)',
                       'PR off', 'PR off (TI 0.1)', '3σδ̇e'],
                      [[r['fc'], _f(r['Kq']), _f(r['Kn'], '.4f'), _f(r['Kdelta'], '.2f'),
                        _f(r['TI']), _f(r['TL']), _f(r['rating']), _f(r['rating_fixed_TI']),
                        _f(r['rating_sas_off']), _f(r['rating_sas_off_fixed_TI']),
                        _f(r['rate_3sigma'])] for r in lag['designs']]))

    out.append('\n## Future work 3: SAS optimised with the pre-filter in the loop\n')
    pf_rows = prefilter_study(ac, designs, workers=workers)
    out.append(_table(['FC', 'PR 9th', '9th gains + pf', '3σδ̇e', 'thesis IX', 'Kq', 'Kn', 'Kδ',
                       'PR opt. with pf', '3σδ̇e', 'TL (s)', 'spike 9th gains', 'spike opt.',
                       'bounds'],
                      [[r['fc'], _f(r['rating_9']), _f(r['rating_9_in_14']), _f(r['rate_9_in_14']),
                        _f(r['thesis_ix_rating']), _f(r['Kq']), _f(r['Kn'], '.4f'),
                        _f(r['Kdelta'], '.2f'), f"**{_f(r['rating'])}**", _f(r['rate_3sigma']),
                        _f(r['TL']), _f(r['spike_9_gains'], '.2f'), _f(r['spike_14_gains'], '.2f'),
                        ', '.join(r['bound_active']) or '—']
                       for r in pf_rows]))

    out.append('\n## Table IX readings (ΔPR = PR with pre-filter − PR 9th; 3σδ̇e)\n')
    ix_rows = table_ix_variants(ac, designs)
    variants = list(PREFILTER_VARIANTS) + ['pilot-held']
    out.append(_table(['FC', 'thesis Δ', 'thesis 3σ'] + [f'{v} Δ / 3σ' for v in variants],
                      [[r['fc'], _f(r['thesis_delta'], '+.2f'), _f(r['thesis_rate'], '.2f')]
                       + [f"{_f(r[f'{v}_delta'], '+.2f')} / {_f(r[f'{v}_rate'], '.2f')}"
                          for v in variants] for r in ix_rows]))
    paths = (_figures(ac, designs, rating_rows, lag, pf_rows, ix_rows, gust_rows, figures_dir)
             if figures_dir else [])
    data = {'designs': list(designs.values()), 'gust': gust_rows, 'nz_steps': steps,
            'rating_terms': rating_rows, 'pilot_lag': lag, 'prefilter_design': pf_rows,
            'table_ix_readings': ix_rows}
    return Report('\n'.join(out), json_ready(data), paths,
                  all(r.success for r in designs.values()))
