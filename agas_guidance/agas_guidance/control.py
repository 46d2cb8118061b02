"""Bang-bang trajectory tracking inside a tolerance cone (AGAS paper, Figs 6-7, eqs 1-2).

At each navigation update:

1. P_e = planned - estimated horizontal position at the current altitude (ENU), so P_e
   points from the canopy towards where it should be.
2. Tolerance cone: radius from CONE_TOP_M (600 ft) at the planned release altitude down to
   CONE_GROUND_M (60 ft) at the ground, linear in altitude (the paper says "gradually";
   linear is the reconstruction) and held above the release altitude. Outside the cone
   control is switched on; within DEADBAND_M (30 ft) of the plan it is switched off and the
   canopy drifts; in between the current state holds.
3. Eq. 1: P_b = R(psi)^T P_e, the error in body axes from the measured heading only.
4. Eq. 2 with normalisation: u = P_b / |P_b|; riser A fires if u_x > 0.3, C if u_x < -0.3,
   B if u_y > 0.3, D if u_y < -0.3 (+x -> A, -x -> C, +y -> B, -y -> D), so one or two
   adjacent risers fire.
5. Gas: a riser not yet vented costs one input; when the actuators report fewer inputs left
   than new vents wanted, the risers with the larger normalised components are kept, so the
   guidance never commands what the gas could not undo.
6. Stuck risers (not in the paper; the ``faults`` of docs/faults.md): a riser whose valve did
   not follow the last command is stuck (:func:`stuck_risers`); it is left as it is, and a
   riser stuck vented that the law does not want is cancelled by venting the opposite one
   (:func:`around_stuck`), so the canopy is steered with the others.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CONE_TOP_M = 182.88      #: 600 ft, cone radius at the release altitude [paper]
CONE_GROUND_M = 18.288   #: 60 ft, cone radius at the ground [paper]
DEADBAND_M = 9.144       #: 30 ft, control off within this distance of the plan [paper]
AXIS_THRESHOLD = 0.3     #: normalised body-axis component that fires a riser [paper]


@dataclass(frozen=True)
class BangBangParams:
    """Tracking-law constants (paper values by default)."""

    cone_top_m: float = CONE_TOP_M
    cone_ground_m: float = CONE_GROUND_M
    deadband_m: float = DEADBAND_M
    axis_threshold: float = AXIS_THRESHOLD

    def __post_init__(self):
        if not 0.0 < self.cone_ground_m <= self.cone_top_m:
            raise ValueError(f'cone radii: need 0 < cone_ground_m ({self.cone_ground_m:g}) <= '
                             f'cone_top_m ({self.cone_top_m:g})')
        if not 0.0 <= self.deadband_m < self.cone_ground_m:
            raise ValueError(f'deadband_m = {self.deadband_m:g} m; allowed: [0, cone_ground_m '
                             f'= {self.cone_ground_m:g}) m')
        if not 0.0 <= self.axis_threshold < 1.0:
            raise ValueError(f'axis_threshold = {self.axis_threshold:g}; allowed: [0, 1)')

    @classmethod
    def from_parameters(cls, p: dict) -> 'BangBangParams':
        """The tracking-law constants of guidance_node's parameters ``p``."""
        return cls(p['cone_top_m'], p['cone_ground_m'], p['deadband_m'], p['axis_threshold'])


def cone_radius(params: BangBangParams, altitude_m, release_altitude_m) -> np.ndarray:
    """Tolerance-cone radius, m, linear from the ground to the release altitude, held above."""
    frac = np.clip(np.asarray(altitude_m, dtype=float) / np.asarray(release_altitude_m), 0.0, 1.0)
    return params.cone_ground_m + (params.cone_top_m - params.cone_ground_m) * frac


def body_error(error_en: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Eq. 1: P_b = R(psi)^T P_e, (n, 2), for headings ``yaw`` (rad, CCW from east)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * error_en[:, 0] + s * error_en[:, 1],
                            -s * error_en[:, 0] + c * error_en[:, 1]])


def select_risers(p_body: np.ndarray, threshold: float = AXIS_THRESHOLD) -> np.ndarray:
    """Eq. 2 after normalisation: risers (n, 4) A, B, C, D to vent for body errors (n, 2)."""
    norm = np.hypot(p_body[:, 0], p_body[:, 1])
    u = p_body / np.where(norm > 0.0, norm, 1.0)[:, None]
    return np.column_stack([u[:, 0] > threshold, u[:, 1] > threshold,
                            u[:, 0] < -threshold, u[:, 1] < -threshold])


def update_active(active: np.ndarray, error_m: np.ndarray, cone_m: np.ndarray,
                  deadband_m: float) -> np.ndarray:
    """Cone logic: on outside the cone, off inside the dead band, else unchanged."""
    return np.where(error_m > cone_m, True, np.where(error_m < deadband_m, False, active))


def limit_to_gas(want: np.ndarray, vented: np.ndarray, remaining: np.ndarray,
                 p_body: np.ndarray) -> np.ndarray:
    """Drop new vents the gas could not undo (``remaining`` < 0: unlimited), keeping the
    risers with the larger normalised body-error components."""
    new = want & ~vented
    strength = np.abs(np.column_stack([p_body[:, 0], p_body[:, 1], p_body[:, 0], p_body[:, 1]]))
    rank = np.argsort(np.argsort(-np.where(new, strength, -np.inf), axis=1, kind='stable'),
                      axis=1, kind='stable')           # 0 = strongest new vent
    allowed = (remaining[:, None] < 0) | (rank < remaining[:, None])
    return want & ~(new & ~allowed)


def stuck_risers(commanded: np.ndarray, vented: np.ndarray,
                 remaining: np.ndarray) -> np.ndarray:
    """Risers (n, 4) whose valve did not follow the last command ``commanded``: reported
    vented although commanded pressurised (nothing else keeps a riser vented), or reported
    pressurised although commanded vented while gas is left (``remaining`` != 0: a vent
    refused for gas leaves none)."""
    return (vented & ~commanded) | (commanded & ~vented & (remaining != 0)[:, None])


#: The riser opposite each riser A, B, C, D (its drive cancels: x = A - C, y = B - D).
OPPOSITE = np.array([2, 3, 0, 1])


def around_stuck(want: np.ndarray, vented: np.ndarray, stuck: np.ndarray) -> np.ndarray:
    """The vent command given stuck risers: a stuck riser stays as it is, and one stuck vented
    that ``want`` does not want is cancelled by venting its opposite riser (if not stuck)."""
    out = np.where(stuck, vented, want)
    cancel = (stuck & vented & ~want)[:, OPPOSITE] & ~stuck
    return out | cancel


def bang_bang(params: BangBangParams, active: np.ndarray, planned_en: np.ndarray,
              estimate_en: np.ndarray, altitude_m: np.ndarray, release_altitude_m: np.ndarray,
              yaw: np.ndarray, vented: np.ndarray, remaining: np.ndarray,
              stuck: np.ndarray | None = None):
    """One tracking update for n drops (module docstring).

    Returns
    -------
    vent : ndarray (n, 4) bool
        Risers to have vented after this update.
    active : ndarray (n,) bool
        Control state after the update.
    error_m, cone_m : ndarray (n,)
        |P_e| and the cone radius, m.

    ``stuck`` (n, 4), optional: risers known to be stuck (:func:`around_stuck`).
    """
    error = planned_en - estimate_en
    error_m = np.hypot(error[:, 0], error[:, 1])
    cone_m = cone_radius(params, altitude_m, release_altitude_m)
    active = update_active(active, error_m, cone_m, params.deadband_m)
    p_body = body_error(error, yaw)
    want = select_risers(p_body, params.axis_threshold) & active[:, None]
    if stuck is not None:
        want = around_stuck(want, vented, stuck)
    return limit_to_gas(want, vented, remaining, p_body), active, error_m, cone_m
