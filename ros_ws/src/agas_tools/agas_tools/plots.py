"""Plots of ``agas drop`` (matplotlib, PNG, no display needed)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

RISER_COLOURS = ('tab:red', 'tab:green', 'tab:blue', 'tab:orange')


def plot_drop(record, path: str | Path) -> Path:
    """Trajectory plot of one drop: plan vs flown (top view), tolerance cone, activations.

    Left: ground track, planned and flown, with the CARP, release point, target, impact and
    the points where risers were vented (law ``pip``: also its predicted impact points, the
    neutral action's, at each decision). Right: horizontal tracking error against the cone
    radius and the dead band over time (law ``pip``: the predicted miss), with the risers'
    vent intervals underneath.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    s = record.scenario
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 6), gridspec_kw={'width_ratios': [1, 1.3]})
    if len(record.plan):
        ax.plot(record.plan[:, 0], record.plan[:, 1], '--', color='0.4', label='planned')
    if len(record.truth):
        ax.plot(record.truth[:, 1], record.truth[:, 2], color='tab:blue', label='flown')
    ep = record.epochs
    if ep and len(ep['t_s']):
        est = ep['estimate']
        ax.plot(est[:, 0], est[:, 1], '.', ms=2, color='tab:gray', alpha=0.5,
                label='navigation estimate')
        for i, name in enumerate('ABCD'):
            on = ep['risers'][:, i]
            if on.any():
                ax.plot(est[on, 0], est[on, 1], 'o', ms=3, color=RISER_COLOURS[i],
                        label=f'riser {name} vented')
    pip = s.law == 'pip'
    if pip and ep and len(ep['t_s']):
        pred = ep['predicted_impact']
        ax.scatter(pred[:, 0], pred[:, 1], c=ep['t_s'], s=8, cmap='viridis', marker='s',
                   label='predicted impact (colour: time)')
    ax.plot(*record.carp_enu_m[:2], 'k^', label='CARP')
    ax.plot(*record.release_enu_m[:2], 'kv', label='release')
    ax.plot(*s.target_en, 'r+', ms=14, mew=2, label='target')
    ax.plot(*record.impact_enu_m[:2], 'kx', ms=10, mew=2,
            label=f'impact, miss {record.miss_m:.1f} m')
    ax.set_xlabel('east (m)')
    ax.set_ylabel('north (m)')
    ax.set_aspect('equal', adjustable='datalim')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc='best')
    ax.set_title(f'{s.name} (seed {s.seed}): {record.control_inputs} inputs, '
                 f'{record.flight_time_s:.0f} s')

    if ep and len(ep['t_s']):
        t = ep['t_s']
        if pip:
            ax2.plot(t, ep['error_m'], '.', ms=3, color='tab:blue',
                     label='predicted miss (neutral action)')
        else:
            ax2.plot(t, ep['error_m'], color='tab:blue', label='tracking error |P_e|')
            ax2.plot(t, ep['cone_m'], color='k', label='tolerance cone')
            ax2.axhline(s.deadband_m, color='k', ls=':', label='dead band')
        top = max(float(np.nanmax(ep['error_m'])) if np.isfinite(ep['error_m']).any() else 0.0,
                  0.0 if pip else s.cone_top_m, 10.0) * 1.1
        for i, name in enumerate('ABCD'):
            on = ep['risers'][:, i]
            y = -top * (0.05 + 0.04 * i)
            ax2.fill_between(t, y - 0.015 * top, y + 0.015 * top, where=on, step='post',
                             color=RISER_COLOURS[i], label=f'{name} vented')
        ax2.set_ylim(-top * 0.22, top)
        ax2.set_xlabel('time since release (s)')
        ax2.set_ylabel('m')
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize=8, loc='upper right')
        ax2.set_title(f"{'predicted-impact guidance' if pip else 'bang-bang tracking'} "
                      f'({s.navigation} navigation, GPS {s.gps_model})')
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
