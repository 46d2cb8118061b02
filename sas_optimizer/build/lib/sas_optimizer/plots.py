"""Figures of the SAS design and of the thesis study (matplotlib, Agg backend, PNG files).

Each function takes results (or the problem to evaluate) and a path, writes one PNG and
returns its path.  Used by ``agas sas design --out DIR`` and by
``agas sas studies --figures DIR`` (``docs/figures/sas_*.png``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from .aircraft import Aircraft
from .models import GRAVITY, SASGains
from .optimal_pilot import evaluate_pilot
from .problem import PaperPilotProblem
from .responses import (GUST_NZ_LIMIT, GustResult, envelope, normalising_time,
                        nz_step_response)
from .sas_search import SASResult

__all__ = ['gain_schedule', 'pr_contour', 'nz_steps', 'gust_bars', 'bars']


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: str) -> str:
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    _pyplot().close(fig)
    return path


def thesis_gains(aircraft: Aircraft, fc_id) -> SASGains | None:
    """Thesis Table VI gains of a flight condition, if the aircraft file has them."""
    ref = aircraft[fc_id].reference
    keys = ('table_vi_Kq', 'table_vi_Kn', 'table_vi_Kdelta')
    if not all(k in ref for k in keys):
        return None
    return SASGains(*(ref[k] for k in keys))


def gain_schedule(results: Sequence[SASResult], aircraft: Aircraft, path: str) -> str:
    """Kq, Kn, Kδ against 1/q̄ (thesis Figs. 10-11), with thesis Table VI where known."""
    plt = _pyplot()
    ok = [r for r in results if r.success]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    inv_q = np.array([1e3 / aircraft[r.fc].qbar for r in ok])
    for ax, name, key, unit in zip(axes, ('Kq', 'Kn', 'Kdelta'),
                                   ('table_vi_Kq', 'table_vi_Kn', 'table_vi_Kdelta'),
                                   ('s', 'rad/g', '-'), strict=True):
        ax.plot(inv_q, [getattr(r, name) for r in ok], 'o', label='this design')
        ref = [(x, aircraft[r.fc].reference[key]) for x, r in zip(inv_q, ok, strict=True)
               if key in aircraft[r.fc].reference]
        if ref:
            ax.plot(*zip(*ref, strict=True), 'kx', label='thesis Table VI')
            if name == 'Kn':    # the thesis column reads as rad per ft/s² (paper_pilot.md §5)
                ax.plot([x for x, _ in ref], [GRAVITY * y for _, y in ref], 'k+', ms=9,
                        label='thesis × 32.2')
                ax.legend(fontsize=7)
        for x, r in zip(inv_q, ok, strict=True):
            ax.annotate(str(r.fc), (x, getattr(r, name)), fontsize=7, xytext=(3, 2),
                        textcoords='offset points')
        ax.set_xlabel('1/q̄ (1/1000 psf)')
        ax.set_ylabel(f'{"Kδ" if name == "Kdelta" else name} ({unit})')
        ax.axhline(0.0, color='0.7', lw=0.8)
    axes[0].legend(fontsize=8)
    fig.suptitle(f'SAS gain schedule, order {ok[0].order if ok else "-"} '
                 '(thesis Figs. 10-11: Kq against 1/q̄; Kδ, Kn)', fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def pr_contour(problem: PaperPilotProblem, result: SASResult, path: str, *,
               n_kp: int = 60, n_tl: int = 41) -> str:
    """Pilot rating PR(Kp, TL) at the SAS gains of ``result``, optimum marked."""
    plt = _pyplot()
    kp0 = abs(result.Kp)
    sign = math.copysign(1.0, result.Kp)
    mags = np.exp(np.linspace(math.log(kp0 / 20.0), math.log(kp0 * 5.0), n_kp))
    tls = np.linspace(0.0, max(1.0, 3.0 * result.TL), n_tl)
    pr = np.array([[evaluate_pilot(problem, sign * k, tl, result.gains).rating for k in mags]
                   for tl in tls])
    fig, ax = plt.subplots(figsize=(5.8, 4.2))
    levels = np.round(result.rating + np.array([0.05, 0.2, 0.5, 1.0, 2.0, 3.0]), 2)
    cs = ax.contour(mags, tls, pr, levels=levels)
    ax.clabel(cs, fontsize=7)
    ax.plot(kp0, result.TL, 'k*', ms=11, label=f'optimum PR = {result.rating:.3f} '
                                               f'(Kp = {result.Kp:.3f}, TL = {result.TL:.3f} s)')
    ax.set_xscale('log')
    ax.set_xlabel('|Kp| (rad/rad)' + (' (Kp < 0)' if sign < 0 else ''))
    ax.set_ylabel('TL (s)')
    ax.set_title(f'FC {result.fc}, order {result.order}, SAS Kq = {result.Kq:.3f}, '
                 f'Kn = {result.Kn:.4f}, Kδ = {result.Kdelta:.2f}\nPR(Kp, TL); blank = '
                 'unstable or remnant ratio unreachable', fontsize=9)
    ax.legend(fontsize=7, loc='upper right')
    fig.tight_layout()
    return _save(fig, path)


def nz_steps(cases: Sequence[tuple], path: str, *, title: str = '') -> str:
    """Normalised n_z step responses against the reconstructed envelopes.

    Parameters
    ----------
    cases : sequence of (label, problem without pre-filter, problem with pre-filter,
        gains, reference gains or None)
        One panel each; the reference gains (e.g. thesis Table VI) are drawn dotted.
    """
    plt = _pyplot()
    n = len(cases)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.3 * cols, 3.3 * rows), squeeze=False)
    T = np.linspace(0.0, 3.0, 301)
    lo, hi = envelope(T)
    for ax, (label, p_plain, p_pf, gains, ref) in zip(axes.flat, cases, strict=False):
        ax.fill_between(T, lo, hi, color='0.9', label='envelope (reconstructed)')
        ax.plot(T, lo, color='0.5', lw=0.8)
        ax.plot(T, hi, color='0.5', lw=0.8)
        for prob, style, name in ((p_plain, '-', 'no pre-filter'),
                                  (p_pf, '-', f'pre-filter {p_pf.omega_p:g} rad/s')):
            s = nz_step_response(prob, gains)
            ax.plot(s.t / s.tau, s.nz, style, lw=1.3, label=name)
        if ref is not None:
            for prob, name in ((p_plain, 'thesis gains'), (p_pf, 'thesis gains + pre-filter')):
                s = nz_step_response(prob, ref)
                ax.plot(s.t / s.tau, s.nz, ':', lw=1.0, label=name)
        tau = normalising_time(p_plain.fc.qbar)
        ax.set_title(f'{label} (q̄ {p_plain.fc.qbar:.0f} psf, τ = {tau:g} s)', fontsize=9)
        ax.set_xlabel('t/τ')
        ax.set_ylabel('n_z / n_z,ss')
        ax.set_ylim(-0.4, 2.0)
        ax.axhline(0.0, color='0.7', lw=0.6)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=6, loc='lower right')
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def gust_bars(with_sas: Sequence[GustResult], without_sas: Sequence[GustResult] | None,
              path: str) -> str:
    """Vertical-gust n_z rms per flight condition against the 0.1 g requirement."""
    plt = _pyplot()
    ids = [g.fc for g in with_sas]
    x = np.arange(len(ids))
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    if without_sas is not None:
        ax.bar(x - 0.2, [g.nz_rms for g in without_sas], 0.4, color='0.7', label='SAS off')
        ax.bar(x + 0.2, [g.nz_rms for g in with_sas], 0.4, label='optimal SAS')
    else:
        ax.bar(x, [g.nz_rms for g in with_sas], 0.6, label='SAS')
    ax.axhline(GUST_NZ_LIMIT, color='r', lw=1.2, label=f'requirement {GUST_NZ_LIMIT:g} g rms')
    ax.set_xticks(x, [str(i) for i in ids])
    ax.set_xlabel('flight condition')
    ax.set_ylabel('n_z rms (g)')
    g0 = with_sas[0]
    ax.set_title(f'Vertical gust, first-order PSD, σ = {g0.gust_rms:g} ft/s, ωc = U0/1000; '
                 'no pilot input', fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def bars(labels: Sequence[str], series: dict, path: str, *, ylabel: str, title: str,
         hline: float | None = None) -> str:
    """Grouped bars: ``series`` maps a legend label to one value per x label."""
    plt = _pyplot()
    x = np.arange(len(labels))
    k = len(series)
    width = 0.8 / max(k, 1)
    fig, ax = plt.subplots(figsize=(min(14.0, max(6.0, 0.12 * len(labels) * k + 3.0)), 4.0))
    for j, (name, values) in enumerate(series.items()):
        ax.bar(x - 0.4 + width * (j + 0.5), values, width, label=name)
    if hline is not None:
        ax.axhline(hline, color='k', lw=0.8)
    ax.set_xticks(x, labels)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)
