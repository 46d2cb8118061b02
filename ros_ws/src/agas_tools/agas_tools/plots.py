"""Plots of ``agas drop`` (matplotlib, PNG, no display needed)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

RISER_COLOURS = ('tab:red', 'tab:green', 'tab:blue', 'tab:orange')


def plot_drop(record, path: str | Path) -> Path:
    """Trajectory plot of one drop: plan vs flown (top view), tolerance cone, activations.

    Left: ground track, planned and flown, with the CARP, release point, target, impact and
    the points where risers were vented. Right: horizontal tracking error against the cone
    radius and the dead band over time, with the risers' vent intervals underneath.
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
        ax2.plot(t, ep['error_m'], color='tab:blue', label='tracking error |P_e|')
        ax2.plot(t, ep['cone_m'], color='k', label='tolerance cone')
        ax2.axhline(s.deadband_m, color='k', ls=':', label='dead band')
        top = max(float(np.nanmax(ep['error_m'])) if np.isfinite(ep['error_m']).any() else 0.0,
                  s.cone_top_m) * 1.1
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
        ax2.set_title(f'bang-bang tracking ({s.navigation} navigation, GPS {s.gps_model})')
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def scene_tracks(bag_path: str | Path) -> dict:
    """The recorded ``/viz/scene`` of a drop's bag as arrays: the load's track (t, x, y, z),
    the cone rings (one per scene), the wind arrows, and the last plan, target and CARP."""
    from rclpy.serialization import deserialize_message
    from visualization_msgs.msg import MarkerArray

    from . import bagfile
    reader = bagfile.open_reader(bag_path)
    track, rings, winds, last = [], [], [], {}
    try:
        conns = [c for c in reader.connections if c.topic == '/viz/scene']
        if not conns:
            raise bagfile.BagError(f"bag '{bag_path}' has no /viz/scene topic (recorded before "
                                   'viz_node existed?)')
        for _, _, raw in bagfile.messages(reader, conns):
            markers = {m.ns: m for m in deserialize_message(raw, MarkerArray).markers}
            if 'load' not in markers:
                continue
            m = markers['load']
            t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            track.append([t, m.pose.position.x, m.pose.position.y, m.pose.position.z])
            if 'cone' in markers:
                rings.append([[p.x, p.y, p.z] for p in markers['cone'].points])
            if 'wind' in markers:
                winds.append([[p.x, p.y, p.z] for p in markers['wind'].points])
            last.update(markers)
    finally:
        reader.close()
    pts = {ns: np.array([[p.x, p.y, p.z] for p in last[ns].points]) for ns in ('plan',)
           if ns in last}
    pos = {ns: np.array([last[ns].pose.position.x, last[ns].pose.position.y,
                         last[ns].pose.position.z]) for ns in ('target', 'carp') if ns in last}
    return {'track': np.array(track), 'rings': np.array(rings), 'winds': np.array(winds),
            **pts, **pos}


def plot_scene(bag_path: str | Path, path: str | Path, every: int = 10) -> Path:
    """The live view of a recorded drop, in two projections of the ``map`` frame: what RViz
    and Foxglove's 3D panel draw from ``/viz/scene``. Left: top view (ENU east/north) with the
    planned and flown tracks, the tolerance-cone rings every ``every`` scenes, the wind
    arrows, target and CARP. Right: east vs height, the same cone rings edge-on: the cone."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    s = scene_tracks(bag_path)
    track, rings, winds = s['track'], s['rings'], s['winds']
    fig, (top, side) = plt.subplots(1, 2, figsize=(13, 6))
    for ax, (i, j), labels in ((top, (0, 1), ('east [m]', 'north [m]')),
                               (side, (0, 2), ('east [m]', 'height above ground [m]'))):
        if 'plan' in s:
            ax.plot(s['plan'][:, i], s['plan'][:, j], '--', color='tab:blue', label='plan')
        ax.plot(track[:, 1 + i], track[:, 1 + j], color='tab:orange', label='canopy (load)')
        for k, ring in enumerate(rings[::every]):
            ax.plot(ring[:, i], ring[:, j], color='gold', lw=0.8,
                    label='tolerance cone' if k == 0 else None)
        if ax is top and len(winds):
            w = winds[::every]
            ax.quiver(w[:, 0, 0], w[:, 0, 1], w[:, 1, 0] - w[:, 0, 0], w[:, 1, 1] - w[:, 0, 1],
                      angles='xy', scale_units='xy', scale=1.0, color='tab:cyan', width=0.003,
                      label='wind (10 m per m/s)')
        for ns, style in (('target', 'g*'), ('carp', 'r^')):
            if ns in s:
                ax.plot(s[ns][i], s[ns][j], style, ms=12, label=ns.upper() if ns == 'carp'
                        else ns)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.grid(alpha=0.3)
    top.set_aspect('equal', adjustable='datalim')
    top.legend(loc='best', fontsize=8)
    top.set_title('/viz/scene, top view (map frame, ENU)')
    side.set_title('/viz/scene, side view')
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
