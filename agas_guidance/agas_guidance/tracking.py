"""The guidance computer of n drops: navigation filter + guidance law + outage hold.

The same object runs inside ``guidance_node`` (n = 1) and inside the batch engine (a group of
drops), so both shells take the same decisions from the same measurements.
:func:`make_guidance` builds it from guidance_node's parameters for either law:
:class:`TrackingGuidance` (``bang_bang``, the paper) or
:class:`~agas_guidance.pip.PipGuidance` (``pip``).
"""
from __future__ import annotations

import numpy as np

from agas_sim.core.altitude_tables import AltitudeTable

from agas_sim.core.dynamics import PlantParams
from agas_sim.core.wind import WindTable

from .control import BangBangParams, bang_bang, stuck_risers
from .navigation import Navigator
from .pip import PipGuidance, PipParams
from .planner import PlanRequest


class TrackingGuidance:
    """Bang-bang trajectory tracking of n drops (see :mod:`agas_guidance.control`).

    Parameters
    ----------
    params : BangBangParams
    plan : AltitudeTable
        Planned (east, north) vs altitude of these drops.
    release_altitude_m : ndarray (n,)
        Planned release altitudes (top of the tolerance cone).
    navigator : Navigator
    enabled : ndarray (n,) bool
        False: the drop is flown uncontrolled (all risers kept pressurised).
    """

    law = 'bang_bang'

    def __init__(self, params: BangBangParams, plan: AltitudeTable,
                 release_altitude_m: np.ndarray, navigator: Navigator, enabled: np.ndarray):
        self.params = params
        self.plan = plan
        self.release_altitude_m = np.asarray(release_altitude_m, dtype=float)
        self.nav = navigator
        self.enabled = np.asarray(enabled, dtype=bool)
        n = navigator.n
        self.active = np.zeros(n, bool)
        self.error_m = np.full(n, np.nan)
        self.cone_m = np.full(n, np.nan)
        self.planned_en = np.full((n, 2), np.nan)
        self.gps_valid = np.zeros(n, bool)
        self.commanded: np.ndarray | None = None   #: (n, 4) last command, for stuck valves
        self.stuck = np.zeros((n, 4), bool)          #: risers found stuck so far

    def resume(self, vented: np.ndarray) -> None:
        """Continue a flight in progress (a restarted guidance node): the actuators report
        ``vented`` (n, 4); control was on where a riser is vented."""
        vented = np.asarray(vented, dtype=bool)
        self.commanded = vented.copy()
        self.active = vented.any(axis=1) & self.enabled

    def epoch(self, fix_enu: np.ndarray, fix_ok: np.ndarray, velocity_enu: np.ndarray,
              yaw_meas: np.ndarray, sigmas: tuple, vented: np.ndarray,
              remaining: np.ndarray) -> np.ndarray:
        """One navigation update; returns the risers (n, 4) to have vented.

        ``sigmas`` = (fix (n, 3), velocity (n, 3), yaw (n,)) as the sensors report them.
        ``vented`` (n, 4) and ``remaining`` (n,) come from the actuators' last answer
        (``remaining`` < 0: not limited). Without a valid fix the previous state holds: the
        vented risers stay vented and the cone logic is frozen (paper: guidance "holds").
        """
        if self.commanded is not None:
            self.stuck |= stuck_risers(self.commanded, vented, remaining)
        self.nav.update(fix_enu, fix_ok, velocity_enu, yaw_meas, *sigmas)
        est = self.nav.position
        alt = np.where(np.isfinite(est[:, 2]), est[:, 2], self.release_altitude_m)
        self.planned_en = self.plan.at(alt)
        vent, active, self.error_m, self.cone_m = bang_bang(
            self.params, self.active, self.planned_en, np.nan_to_num(est[:, :2]), alt,
            self.release_altitude_m, self.nav.yaw, vented, remaining,
            self.stuck if self.stuck.any() else None)
        self.gps_valid = fix_ok & self.nav.valid
        hold = ~self.gps_valid
        vent = np.where(hold[:, None], vented, vent) & self.enabled[:, None]
        self.active = np.where(hold, self.active, active) & self.enabled
        self.commanded = vent
        return vent


def make_guidance(params: list[dict], plan: AltitudeTable, release_altitude_m: np.ndarray,
                  navigator: Navigator) -> 'TrackingGuidance | PipGuidance':
    """The guidance computer of the drops whose guidance_node parameters are ``params`` (one
    dict per drop; law and law constants shared: those of ``params[0]``)."""
    p = params[0]
    enabled = np.array([q['enabled'] for q in params])
    if p['law'] == 'bang_bang':
        return TrackingGuidance(BangBangParams.from_parameters(p), plan, release_altitude_m,
                                navigator, enabled)
    if p['law'] != 'pip':
        raise ValueError(f"law = {p['law']!r}: must be one of bang_bang, pip")
    requests = [PlanRequest.from_parameters(q) for q in params]
    plant = PlantParams.stack([PlantParams.from_canopy(r.canopy, r.payload_kg, 0.0,
                                                       r.ground_altitude_m) for r in requests])
    return PipGuidance(PipParams.from_parameters(p), plan, release_altitude_m, navigator, enabled,
                       np.array([r.target_en for r in requests]),
                       WindTable([r.forecast for r in requests]), plant)
