"""Tables and figures of ``docs/paper_pilot.md``: the JACC design against the thesis.

``agas sas report [--figures DIR]`` prints :func:`jacc_report`: the Markdown tables (Table V
reconstruction, Table VI side by side with the active bounds, the Kn = 0 variant, the trends
of Figs. 10-11, the unit of the thesis's Kn column, Tables VII, VIII and IX) and the figures
``paper_pilot_*.png``.  The Table II calibration figures come from
:mod:`sas_optimizer.calibration`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
from scipy.stats import spearmanr

from .aircraft import Aircraft, load_jacc
from .analysis import json_ready
from .models import GRAVITY, SASGains
from .problem import jacc_problem
from .reconstruction import fragment_check
from .sas_search import SASResult, design_sas, evaluate_sas
from .schedule import TABLE_VI_FLIGHT_CONDITIONS, design_all

__all__ = ['Report', 'table_v', 'table_vi', 'trends', 'kn_units', 'higher_order',
           'jacc_report']

#: Thesis Table VIII: the conditions re-optimised at order 13.
TABLE_VIII_FLIGHT_CONDITIONS = (1, 5, 9)


def _fmt(v, spec):
    return '—' if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def table_v(ac: Aircraft) -> str:
    """Markdown: reconstructed derivatives with the provenance of each value."""
    short = {'seed': 's', 'seed-fix': 'f', 'reconstructed': 'r'}
    lines = ['| FC | Mach | q̄ (psf) | Zα (1/s) | Mα (1/s²) | Mq (1/s) | Zδ (1/s) | Mδ (1/s²) '
             '| ωsp (rad/s) | ζsp | 1/Tθ2 (1/s) |', '|' + '---|' * 11]
    for fc in ac.flight_conditions:
        cells = []
        for name, spec in (('Z_alpha', '.4f'), ('M_alpha', '.3f'), ('M_q', '.4f'),
                           ('Z_delta', '.4f'), ('M_delta', '.3f')):
            tag = short[fc.provenance[name].tag]
            cells.append(f'{getattr(fc, name):{spec}} {tag}')
        anchor = '**' if 'table_xii_omega_sp' in fc.reference else ''
        lines.append(f'| {fc.id} | {fc.mach:.2f} | {fc.qbar:.0f} | ' + ' | '.join(cells)
                     + f' | {anchor}{fc.omega_sp:.3f}{anchor} | {anchor}{fc.zeta_sp:.3f}{anchor}'
                     f' | {fc.inv_T_theta2:.3f} |')
    lines.append('')
    lines.append('| fragment | OCR | reading | scaled model | ratio | use |')
    lines.append('|---|---|---|---|---|---|')
    for f in fragment_check(ac):
        use = 'scaling knot' if f['knot'] else ('used' if f['used'] else 'rejected')
        lines.append(f"| FC {f['fc']} {f['derivative']} | `{f['raw']}` | {f['reading']:.4g} | "
                     f"{f['model']:.4g} | {f['ratio']:.3f} | {use} |")
    return '\n'.join(lines)


def table_vi(ac: Aircraft, designs: dict, title: str = '') -> str:
    """Markdown: our 9th-order optimum next to thesis Table VI, with the active bounds."""
    lines = [title] if title else []
    lines += ['| FC | q̄ | Kq (s) | thesis | Kn (rad/g) | thesis | Kδ | thesis | 3σδ̇e (rad/s) '
              '| thesis | PR | thesis | PR SAS off | Kp | TL (s) | bounds |', '|' + '---|' * 16]
    for fc_id, r in designs.items():
        ref = ac[fc_id].reference
        lines.append(
            f"| {fc_id} | {ac[fc_id].qbar:.0f} | {r.Kq:.3f} | {ref['table_vi_Kq']:.2f} | "
            f"{r.Kn:.4f} | {ref['table_vi_Kn']:.4f} | {r.Kdelta:.2f} | "
            f"{ref['table_vi_Kdelta']:.2f} | {r.rate_3sigma:.3f} | "
            f"{ref['table_vi_rate_3sigma']:.3f} | **{r.rating:.3f}** | "
            f"{ref['table_vi_rating']:.3f} | {r.rating_sas_off:.3f} | {r.Kp:.3f} | {r.TL:.3f} | "
            f"{', '.join(r.bound_active) or '—'} |")
    return '\n'.join(lines)


def trends(ac: Aircraft, designs: dict) -> dict:
    """Figs. 10-11 and the Table VI ratings as numbers, ours and the thesis's: Spearman of
    −Kq with 1/q̄ and the log-log slope (all conditions, and without FC 16, the thesis's
    outlier), Kδ against 1/q̄ and against the thesis values, PR against Table VI."""
    fcs = list(designs)
    inv_q = np.array([1.0 / ac[fc].qbar for fc in fcs])
    keep = np.array([fc != 16 for fc in fcs])
    out = {}
    for who, get in (('ours', lambda fc, k: getattr(designs[fc], k)),
                     ('thesis', lambda fc, k: ac[fc].reference[f'table_vi_{k}'])):
        kq = -np.array([get(fc, 'Kq') for fc in fcs])
        kd = np.array([get(fc, 'Kdelta') for fc in fcs])
        out[who] = {
            'kq_spearman': float(spearmanr(kq, inv_q).statistic),
            'kq_spearman_without_16': float(spearmanr(kq[keep], inv_q[keep]).statistic),
            'kq_slope': float(np.polyfit(np.log(inv_q), np.log(kq), 1)[0]),
            'kq_slope_without_16': float(np.polyfit(np.log(inv_q[keep]), np.log(kq[keep]),
                                                    1)[0]),
            'kdelta_spearman': float(spearmanr(kd, inv_q).statistic)}
    ours = np.array([designs[fc].rating for fc in fcs])
    thesis = np.array([ac[fc].reference['table_vi_rating'] for fc in fcs])
    kd_ours = [designs[fc].Kdelta for fc in fcs]
    kd_thesis = [ac[fc].reference['table_vi_Kdelta'] for fc in fcs]
    out['kq_ratio'] = [float(designs[fc].Kq / ac[fc].reference['table_vi_Kq']) for fc in fcs]
    out['kdelta_pearson_with_thesis'] = float(np.corrcoef(kd_ours, kd_thesis)[0, 1])
    out['rating_pearson_with_thesis'] = float(np.corrcoef(ours, thesis)[0, 1])
    out['rating_offset'] = {'mean': float(np.mean(ours - thesis)),
                            'min': float(np.min(ours - thesis)),
                            'max': float(np.max(ours - thesis)),
                            'offset_free_rms': float(np.std(ours - thesis))}
    out['on_rate_limit'] = int(sum(designs[fc].constraint_active for fc in fcs))
    out['on_a_bound'] = [fc for fc in fcs if designs[fc].bound_active]
    return out


def _trends_markdown(t: dict) -> str:
    o, th = t['ours'], t['thesis']
    rows = ['| | Spearman −Kq, 1/q̄ (all / without FC 16) | log-log slope (all / without FC 16) '
            '| Spearman Kδ, 1/q̄ |', '|---|---|---|---|']
    for who, d in (('thesis Table VI', th), ('these optima', o)):
        rows.append(f"| {who} | {d['kq_spearman']:.2f} / {d['kq_spearman_without_16']:.2f} | "
                    f"{d['kq_slope']:.2f} / {d['kq_slope_without_16']:.2f} | "
                    f"{d['kdelta_spearman']:.2f} |")
    off = t['rating_offset']
    ratio = t['kq_ratio']
    rows += ['', f"Kq / thesis Kq: {min(ratio[:-1]):.2f}-{max(ratio[:-1]):.2f} (FC 16: "
             f"{ratio[-1]:.1f}); Kδ against the thesis values: Pearson "
             f"{t['kdelta_pearson_with_thesis']:.2f}; PR against Table VI: Pearson "
             f"{t['rating_pearson_with_thesis']:.2f}, PR − thesis mean {off['mean']:+.2f} "
             f"({off['min']:+.2f} … {off['max']:+.2f}, offset-free RMS "
             f"{off['offset_free_rms']:.2f}); on the rate limit {t['on_rate_limit']} of "
             f"{len(ratio)}; on a bound: {t['on_a_bound'] or 'none'}."]
    return '\n'.join(rows)


def kn_units(ac: Aircraft, designs: dict) -> list[dict]:
    """The unit of the thesis's Kn column.  Per condition: the thesis Kn as printed, our
    optimum's Kn and its ratio to 32.2 × the thesis's (rad per ft/s² read as rad/g), the
    pilot-optimal PR and 3σ(δ̇e) of the thesis Table VI gains with Kn as printed and × 32.2,
    and the best Kn given the thesis's Kq and Kδ (Kn searched alone under the rate limit)."""
    rows = []
    for fc_id, r in designs.items():
        ref = ac[fc_id].reference
        kq, kn, kd = ref['table_vi_Kq'], ref['table_vi_Kn'], ref['table_vi_Kdelta']
        p = jacc_problem(fc_id, aircraft=ac)
        printed = evaluate_sas(p, SASGains(kq, kn, kd))
        scaled = evaluate_sas(p, SASGains(kq, kn * GRAVITY, kd))
        best = design_sas(p, fixed={'Kq': kq, 'Kdelta': kd}, n_starts=2)
        rows.append(dict(fc=fc_id, thesis_Kn=kn, Kn=r.Kn,
                         ratio_to_thesis_x32=r.Kn / (kn * GRAVITY) if kn else math.nan,
                         rating_as_printed=printed.rating, rate_as_printed=printed.rate_3sigma,
                         rating_x32=scaled.rating, rate_x32=scaled.rate_3sigma,
                         best_Kn_given_thesis=best.Kn, best_rating=best.rating))
    return rows


def _kn_markdown(rows: list[dict]) -> str:
    lines = ['| FC | thesis Kn | × 32.2 | Kn here (rad/g) | here / (32.2 × thesis) | PR thesis '
             'gains, Kn as printed | 3σδ̇e | Kn × 32.2 | 3σδ̇e | best Kn for the thesis Kq, Kδ | '
             'its PR |', '|' + '---|' * 11]
    for q in rows:
        best = '—' if not math.isfinite(q['best_rating']) else \
            f"{q['best_Kn_given_thesis']:+.4f} | {q['best_rating']:.3f}"
        lines.append(f"| {q['fc']} | {q['thesis_Kn']:+.4f} | {q['thesis_Kn'] * GRAVITY:+.4f} | "
                     f"{q['Kn']:.4f} | {_fmt(q['ratio_to_thesis_x32'], '.2f')} | "
                     f"{_fmt(q['rating_as_printed'], '.3f')} | {_fmt(q['rate_as_printed'], '.2f')}"
                     f" | {_fmt(q['rating_x32'], '.3f')} | {_fmt(q['rate_x32'], '.2f')} | "
                     f"{best if '|' in best else best + ' | —'} |")
    return '\n'.join(lines)


def table_viii(ac: Aircraft, designs: dict, fcs=TABLE_VIII_FLIGHT_CONDITIONS) -> list[SASResult]:
    """Thesis Table VIII: the SAS re-optimised in the 13th-order model."""
    return [design_sas(jacc_problem(fc, aircraft=ac, order=13),
                       x0=designs[fc].gains) for fc in fcs]


def higher_order(ac: Aircraft, designs: dict, omega_p: float = 5.0) -> dict:
    """13th- and 14th-order evaluations at the 9th-order gains (thesis Tables VII, IX)."""
    out = {}
    for fc_id, r in designs.items():
        for order in (13, 14):
            p = jacc_problem(fc_id, aircraft=ac, order=order, omega_p=omega_p)
            out[fc_id, order] = evaluate_sas(p, r.gains, x0=(r.Kp, r.TL))
    return out


def _table_vii_ix(ac: Aircraft, designs: dict, ho: dict) -> str:
    lines = ['| FC | PR 9th | PR 13th | Δ | thesis VII Δ | 3σδ̇e 13th | PR 14th | Δ | thesis IX Δ '
             '| 3σδ̇e 14th | thesis IX 3σδ̇e | TL 9th → 14th |', '|' + '---|' * 12]
    for fc_id, r in designs.items():
        ref = ac[fc_id].reference
        r13, r14 = ho[fc_id, 13], ho[fc_id, 14]
        t7 = ref['table_vii_rating'] - ref['table_vi_rating']
        t9 = ref.get('table_ix_rating', math.nan) - ref['table_vi_rating']
        lines.append(
            f'| {fc_id} | {r.rating:.3f} | {r13.rating:.3f} | {r13.rating - r.rating:+.3f} | '
            f'{t7:+.3f} | {r13.rate_3sigma:.3f} | {r14.rating:.3f} | '
            f'{r14.rating - r.rating:+.3f} | {_fmt(t9, "+.3f")} | {r14.rate_3sigma:.3f} | '
            f"{_fmt(ref.get('table_ix_rate_3sigma', math.nan), '.3f')} | "
            f'{r.TL:.3f} → {r14.TL:.3f} |')
    return '\n'.join(lines)


def _figures(ac: Aircraft, designs: dict, designs_kn0: dict, directory: str) -> list[str]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from .optimal_pilot import evaluate_pilot

    os.makedirs(directory, exist_ok=True)
    paths = []
    ids = list(designs)
    inv_q = np.array([1e3 / ac[i].qbar for i in ids])

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    ax.plot(inv_q, [designs[i].Kq for i in ids], 'o', label='optimum (Kn free)')
    ax.plot(inv_q, [designs_kn0[i].Kq for i in ids], 's', mfc='none', label='optimum, Kn = 0')
    ax.plot(inv_q, [ac[i].reference['table_vi_Kq'] for i in ids], 'kx', label='thesis Table VI')
    bx.plot(inv_q, [designs[i].Kn for i in ids], 'o', label='optimum')
    bx.plot(inv_q, [GRAVITY * ac[i].reference['table_vi_Kn'] for i in ids], 'k+', ms=9,
            label='thesis × 32.2 (read as rad per ft/s²)')
    bx.plot(inv_q, [ac[i].reference['table_vi_Kn'] for i in ids], 'kx', ms=4,
            label='thesis as printed (rad/g)')
    for i, x in zip(ids, inv_q, strict=True):
        ax.annotate(str(i), (x, designs[i].Kq), fontsize=7, xytext=(3, 2),
                    textcoords='offset points')
        bx.annotate(str(i), (x, designs[i].Kn), fontsize=7, xytext=(3, 2),
                    textcoords='offset points')
    for a, label, title in ((ax, 'Kq (s)', 'Pitch-rate gain (thesis Fig. 10)'),
                            (bx, 'Kn (rad/g)', 'Normal-acceleration gain')):
        a.set_xlabel('1/q̄ (1/1000 psf)')
        a.set_ylabel(label)
        a.set_title(title, fontsize=10)
        a.axhline(0.0, color='0.7', lw=0.8)
        a.legend(fontsize=7)
    fig.tight_layout()
    paths.append(os.path.join(directory, 'paper_pilot_kq_vs_inv_qbar.png'))
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 3.6))
    x = np.arange(len(ids))
    ax.bar(x - 0.3, [designs[i].rating_sas_off for i in ids], 0.2, label='SAS off')
    ax.bar(x - 0.1, [designs[i].rating for i in ids], 0.2, label='optimal SAS (Kn free)')
    ax.bar(x + 0.1, [designs_kn0[i].rating for i in ids], 0.2, label='optimal SAS, Kn = 0')
    ax.bar(x + 0.3, [ac[i].reference['table_vi_rating'] for i in ids], 0.2,
           label='thesis Table VI')
    ax.set_xticks(x, [str(i) for i in ids])
    ax.set_xlabel('flight condition')
    ax.set_ylabel('pilot rating PR')
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    paths.append(os.path.join(directory, 'paper_pilot_ratings.png'))
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    # PR contours over the pilot parameters, FC 1 with its optimal SAS
    r = designs[1]
    p = jacc_problem(1, aircraft=ac)
    kps = -np.exp(np.linspace(np.log(0.05), np.log(2.0), 60))
    tls = np.linspace(0.0, 1.0, 41)
    pr = np.array([[evaluate_pilot(p, kp, tl, r.gains).rating for kp in kps] for tl in tls])
    fig, ax = plt.subplots(figsize=(5.5, 4))
    cs = ax.contour(-kps, tls, pr, levels=np.round(r.rating + np.array(
        [0.05, 0.2, 0.5, 1, 2, 3]), 2))
    ax.clabel(cs, fontsize=7)
    ax.plot(-r.Kp, r.TL, 'k*', ms=10, label=f'optimum PR = {r.rating:.2f}')
    ax.set_xscale('log')
    ax.set_xlabel('−Kp (rad/rad)')
    ax.set_ylabel('TL (s)')
    ax.set_title('FC 1, optimal SAS: PR(Kp, TL); blank = unstable', fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(os.path.join(directory, 'paper_pilot_pr_contours_fc1.png'))
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


@dataclass(frozen=True)
class Report:
    """A report of the docs: its Markdown tables, the same results as JSON-ready data
    (:func:`~sas_optimizer.analysis.json_ready`), the figures it wrote and whether every
    design succeeded."""

    markdown: str
    data: dict
    figures: list[str]
    success: bool


def jacc_report(workers: int = 2, figures_dir: str | None = None) -> Report:
    """The Markdown tables of ``docs/paper_pilot.md`` (Table V reconstruction, Table VI side
    by side, the Kn = 0 variant, Figs. 10-11, the Kn unit, Tables VII, VIII and IX); with
    ``figures_dir`` also its figures ``paper_pilot_*.png``."""
    ac = load_jacc()
    fcs = TABLE_VI_FLIGHT_CONDITIONS
    designs = dict(zip(fcs, design_all(ac, fcs, workers=workers), strict=True))
    kn0 = dict(zip(fcs, design_all(ac, fcs, workers=workers, fixed={'Kn': 0.0}),
                   strict=True))
    ho = higher_order(ac, designs)
    tr = trends(ac, designs)
    kn = kn_units(ac, designs)
    viii = table_viii(ac, designs)
    viii_lines = ['| FC | order 9: Kq, Kn, Kδ | PR | order 13 re-optimised: Kq, Kn, Kδ | PR | '
                  '3σδ̇e | bounds |', '|' + '---|' * 7]
    for r in viii:
        d = designs[r.fc]
        viii_lines.append(f'| {r.fc} | {d.Kq:.3f}, {d.Kn:.4f}, {d.Kdelta:.2f} | {d.rating:.3f} | '
                          f'{r.Kq:.3f}, {r.Kn:.4f}, {r.Kdelta:.2f} | {r.rating:.3f} | '
                          f"{r.rate_3sigma:.3f} | {', '.join(r.bound_active) or '—'} |")
    parts = ['## Table V (reconstructed)\n', table_v(ac),
             '\n## Table VI, 9th order\n', table_vi(ac, designs),
             '\n## Table VI, 9th order, Kn = 0\n', table_vi(ac, kn0),
             '\n## Figs. 10-11 and the Table VI ratings\n', _trends_markdown(tr),
             '\n## The unit of the thesis Kn column\n', _kn_markdown(kn),
             '\n## Tables VII and IX (9th-order gains in the 13th- and 14th-order models)\n',
             _table_vii_ix(ac, designs, ho),
             '\n## Table VIII (re-optimised at order 13)\n', '\n'.join(viii_lines)]
    ok = all(isinstance(r, SASResult) and r.success
             for r in list(designs.values()) + list(kn0.values()) + viii)
    paths = _figures(ac, designs, kn0, figures_dir) if figures_dir else []
    data = {'table_vi': list(designs.values()), 'table_vi_kn0': list(kn0.values()),
            'trends': tr, 'kn_units': kn, 'table_viii': viii,
            'order_13': [ho[fc, 13] for fc in fcs], 'order_14': [ho[fc, 14] for fc in fcs]}
    return Report('\n'.join(parts), json_ready(data), paths, ok)
