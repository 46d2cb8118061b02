"""Plots of a Monte Carlo run (matplotlib, Agg backend, PNG; no display needed).

:func:`plot_montecarlo` draws the four panels of ``agas montecarlo --plot``: impacts around
the target with the CEP circle, the miss-distance CDF, the control-input histogram, and a few
sample trajectories from release to impact (as the paper's Fig. 20). Reference lines are the
paper's results (CEP 210 ft, mean miss 309 ft, inputs 15 on average and 33 at most, budget 25).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .runner import MonteCarloResult
from .statistics import FT_M

PAPER_CEP_M = 210 * FT_M
PAPER_MEAN_MISS_M = 309 * FT_M
PAPER_MEAN_INPUTS = 15
PAPER_MAX_INPUTS = 33


def plot_montecarlo(r: MonteCarloResult, tracks: list[dict], path: str | Path) -> Path:
    """The four-panel figure of a run (module docstring); ``tracks`` from
    :func:`agas_guidance.montecarlo.sample_tracks`. Returns the path written."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 11))
    cfg = r.config
    fig.suptitle(f"Monte Carlo '{cfg.name}': {r.n} drops, seed {cfg.seed}, "
                 f'{cfg.base.navigation} navigation', fontsize=13)
    _impacts(fig.add_subplot(2, 2, 1), r)
    _cdf(fig.add_subplot(2, 2, 2), r)
    _inputs(fig.add_subplot(2, 2, 3), r)
    _tracks(fig.add_subplot(2, 2, 4, projection='3d'), tracks, cfg.base.target_en)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _circle(ax, radius: float, centre, **style) -> None:
    a = np.linspace(0.0, 2.0 * np.pi, 200)
    ax.plot(centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), **style)


def _impacts(ax, r: MonteCarloResult) -> None:
    target = np.asarray(r.config.base.target_en)
    rel = r.impact_enu_m[:, :2] - target
    sa = r.values['sa'] >= 0.5
    for mask, label, colour in ((~sa, 'SA off', 'tab:blue'), (sa, 'SA on', 'tab:orange')):
        if mask.any():
            ax.plot(rel[mask, 0], rel[mask, 1], '.', ms=4, color=colour, alpha=0.6,
                    label=f'{label} ({mask.sum()})')
    cep = float(np.median(r.miss_m))
    _circle(ax, cep, (0.0, 0.0), color='k', lw=1.5, label=f'CEP {cep:.0f} m')
    _circle(ax, PAPER_CEP_M, (0.0, 0.0), color='tab:red', ls='--', lw=1.2,
            label=f'paper CEP {PAPER_CEP_M:.0f} m')
    p95 = float(np.percentile(r.miss_m, 95))
    _circle(ax, p95, (0.0, 0.0), color='0.5', ls=':', lw=1.0, label=f'95 % {p95:.0f} m')
    ax.plot(0.0, 0.0, 'r+', ms=14, mew=2)
    lim = 1.1 * max(p95, PAPER_CEP_M)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect('equal')
    ax.set_xlabel('east of target (m)')
    ax.set_ylabel('north of target (m)')
    ax.set_title(f'impact points ({(r.miss_m > lim).sum()} beyond the frame)')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc='upper right')


def _cdf(ax, r: MonteCarloResult) -> None:
    miss = np.sort(r.miss_m)
    frac = np.arange(1, miss.size + 1) / miss.size
    sa = r.values['sa'] >= 0.5
    ax.plot(miss, frac, color='k', lw=2, label='all drops')
    for mask, label, colour in ((~sa, 'SA off', 'tab:blue'), (sa, 'SA on', 'tab:orange')):
        if mask.any():
            m = np.sort(r.miss_m[mask])
            ax.plot(m, np.arange(1, m.size + 1) / m.size, color=colour, lw=1, label=label)
    cep, mean = float(np.median(r.miss_m)), float(r.miss_m.mean())
    ax.axvline(cep, color='k', ls=':', lw=1)
    ax.axvline(PAPER_CEP_M, color='tab:red', ls='--', lw=1.2,
               label=f'paper CEP {PAPER_CEP_M:.0f} m (this run {cep:.0f} m)')
    ax.axvline(PAPER_MEAN_MISS_M, color='tab:red', ls='-.', lw=1.2,
               label=f'paper mean {PAPER_MEAN_MISS_M:.0f} m (this run {mean:.0f} m)')
    ax.axhline(0.5, color='0.6', lw=0.8)
    ax.set_xscale('log')
    ax.set_xlim(max(1.0, miss[0]), miss[-1] * 1.2)
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel('miss distance (m)')
    ax.set_ylabel('fraction of drops')
    ax.set_title('miss-distance CDF')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8, loc='lower right')


def _inputs(ax, r: MonteCarloResult) -> None:
    inputs = r.control_inputs
    budget = r.config.base.gas_budget_inputs
    bins = np.arange(-0.5, max(int(inputs.max()), PAPER_MAX_INPUTS) + 1.5)
    ax.hist(inputs, bins=bins, color='tab:blue', alpha=0.8)
    ax.axvline(budget + 0.5, color='k', lw=1.5,
               label=f'gas budget {budget} ({(inputs > budget).mean():.1%} of drops over)')
    ax.axvline(inputs.mean(), color='tab:blue', ls=':', lw=1.5,
               label=f'mean {inputs.mean():.1f}, max {inputs.max()}')
    ax.axvline(PAPER_MEAN_INPUTS, color='tab:red', ls='--', lw=1.2,
               label=f'paper mean {PAPER_MEAN_INPUTS}')
    ax.axvline(PAPER_MAX_INPUTS, color='tab:red', ls='-.', lw=1.2,
               label=f'paper max {PAPER_MAX_INPUTS}')
    ax.set_xlabel('control inputs (PMA vents) per drop')
    ax.set_ylabel('drops')
    ax.set_title('control inputs')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc='upper right')


def _tracks(ax, tracks: list[dict], target) -> None:
    for tr in tracks:
        xyz = tr['track']
        line, = ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], lw=1.2,
                        label=f"drop {tr['index']}: miss {tr['miss_m']:.0f} m, "
                              f"{tr['inputs']} inputs")
        ax.plot([xyz[0, 0]], [xyz[0, 1]], [xyz[0, 2]], 'v', color=line.get_color())
        ax.plot([xyz[-1, 0]], [xyz[-1, 1]], [0.0], 'x', color=line.get_color())
    ax.plot([target[0]], [target[1]], [0.0], 'r+', ms=14, mew=2)
    ax.set_xlabel('east (m)')
    ax.set_ylabel('north (m)')
    ax.set_zlabel('height (m)')
    ax.set_title('sample trajectories, release to impact')
    ax.legend(fontsize=7, loc='upper left')
