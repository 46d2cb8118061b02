"""3-DOF point-mass parachute with apparent mass (AGAS paper eqs 5-17), vectorised over drops.

World frame ENU (x east, y north, z up, REP-103); z is the height above the drop-zone ground.
The paper writes the model with z down; only the sign of the weight changes.

Equations, per drop (paper numbering):

* (5)  V_G = V_A + V_W: ground velocity = air-relative velocity + wind (wind from the altitude
  table, eq. 16; horizontal).
* (10) D = 1/2 rho V_A^2 S C_D, rho from the standard atmosphere at the altitude.
* (14-15) the drag opposes V_A exactly: F_D = -D V_A / |V_A|.
* (11-13) weight W = m g along -z.
* (17) control force F_c added to the horizontal rows (its form is lost in the OCR; model
  below).
* (7-9) per-axis apparent mass: (m + alpha_ii) dV_G,i/dt = F_i, alpha11 = alpha22 (lateral),
  alpha33 (axial), alpha = rho * added volume (see :mod:`agas_sim.core.canopy`). As in the paper
  the apparent-mass term multiplies the ground acceleration (the wind-gradient term is
  neglected).
* Heading: constant turn rate per drop (paper: N(1.8, 1.0) deg/s), psi' = r.

Control force [reconstructed]: the vented risers' drive vector in the body frame is
``d = f_dual * sum_i (1 - c_i) e_i``, with e_i the unit vector of riser i (A, B, C, D at 0, 90,
180, 270 deg counter-clockwise from body x), c_i its contraction and f_dual the dual-input
factor when two or more valves are vented. The force is horizontal, towards d rotated into ENU
by the heading, of magnitude ``k_c |d| D`` with ``k_c = g_c / sqrt(1 + g_c^2)``: at steady state
the drag's horizontal share balances it, so one fully vented riser yields the commanded glide
ratio g_c (air-relative horizontal speed / descent rate). Scaling with D keeps the drive
proportional to the dynamic pressure, as an aerodynamic force of a deformed canopy is.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import atmosphere
from .canopy import Canopy
from .wind import WindTable

#: Unit drive vectors of risers A, B, C, D in the body frame (x forward, y left).
RISER_DIRECTIONS = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@dataclass(frozen=True)
class PlantParams:
    """Per-drop plant parameters, arrays of shape (n,). Build with :meth:`from_canopy`."""

    mass_kg: np.ndarray
    drag_area_m2: np.ndarray
    axial_added_volume_m3: np.ndarray
    lateral_added_volume_m3: np.ndarray
    control_force_ratio: np.ndarray   #: k_c = g_c / sqrt(1 + g_c^2)
    dual_input_factor: np.ndarray
    turn_rate_rad_s: np.ndarray
    ground_altitude_m: np.ndarray     #: drop-zone ground above mean sea level (for density)

    @property
    def n(self) -> int:
        return self.mass_kg.shape[0]

    @cached_property
    def half_drag_area_m2(self) -> np.ndarray:
        """C_D S / 2, m^2 (eq. 10: D = rho V^2 times this)."""
        return 0.5 * self.drag_area_m2

    @cached_property
    def minus_weight_n(self) -> np.ndarray:
        """Minus the payload weight, -m g, N: the weight along ENU z (eqs 11-13)."""
        return -(self.mass_kg * atmosphere.G0)

    @cached_property
    def mass_kg2(self) -> np.ndarray:
        """The payload mass twice, (2, n): the lateral and the axial rows of eqs 7-9."""
        return np.stack([self.mass_kg, self.mass_kg])

    @cached_property
    def added_volumes_m3(self) -> np.ndarray:
        """Lateral and axial added volumes, (2, n): alpha11 = alpha22, alpha33 over rho."""
        return np.stack([self.lateral_added_volume_m3, self.axial_added_volume_m3])

    @classmethod
    def from_canopy(cls, canopy: Canopy, payload_kg: float, turn_rate_rad_s: float,
                    ground_altitude_m: float = 0.0) -> 'PlantParams':
        """Parameters of one drop (arrays of length 1)."""
        if not (np.isfinite(payload_kg) and 0.1 <= payload_kg <= 20000.0):
            raise ValueError(f'payload_kg = {payload_kg!r} out of range [0.1, 20000] kg')
        if not (np.isfinite(turn_rate_rad_s) and abs(turn_rate_rad_s) <= 1.0):
            raise ValueError(f'turn_rate = {turn_rate_rad_s!r} rad/s out of range [-1, 1] rad/s')
        if not (np.isfinite(ground_altitude_m) and -400.0 <= ground_altitude_m <= 5000.0):
            raise ValueError(f'ground_altitude_m = {ground_altitude_m!r} out of range '
                             '[-400, 5000] m')
        g = canopy.control_glide_ratio
        return cls(*(np.array([float(v)]) for v in (
            payload_kg, canopy.drag_area_m2, canopy.axial_added_volume_m3,
            canopy.lateral_added_volume_m3, g / np.sqrt(1.0 + g * g), canopy.dual_input_factor,
            turn_rate_rad_s, ground_altitude_m)))

    @classmethod
    def stack(cls, drops: list['PlantParams']) -> 'PlantParams':
        """Concatenate per-drop parameters into one batch."""
        return cls(*(np.concatenate([getattr(d, f) for d in drops])
                     for f in cls.__dataclass_fields__))


@dataclass(frozen=True)
class PlantState:
    """Plant state of n drops: ENU position (n, 3) m, ground velocity (n, 3) m/s, yaw (n,) rad."""

    pos: np.ndarray
    vel: np.ndarray
    yaw: np.ndarray


def riser_drive(vented: np.ndarray, contraction: np.ndarray,
                dual_input_factor: np.ndarray) -> np.ndarray:
    """Body-frame drive vector (n, 2) of the risers (see the module docstring), dimensionless.

    ``|d| = 1`` for one fully vented riser; two fully vented adjacent risers give
    ``dual_input_factor * sqrt(2)`` (= 1 with the default 1/sqrt(2): no more drive than one).
    Leading axes before the drops are allowed: ``contraction`` (..., n, 4) gives (..., n, 2),
    with ``vented`` (n, 4) (valves unchanged along the leading axes) or (..., n, 4).
    """
    return (1.0 - contraction) @ RISER_DIRECTIONS * dual_scale(vented, dual_input_factor)[
        ..., None]


def dual_scale(vented: np.ndarray, dual_input_factor: np.ndarray) -> np.ndarray:
    """Factor on the drive of :func:`riser_drive`: ``dual_input_factor`` where two or more
    valves are vented, else 1 (shape of ``vented`` without its last axis)."""
    return np.where(vented.sum(axis=-1) >= 2, dual_input_factor, 1.0)


def accelerations(params: PlantParams, pos: np.ndarray, vel: np.ndarray, yaw: np.ndarray,
                  drive_body: np.ndarray, wind_en: np.ndarray) -> np.ndarray:
    """Ground acceleration (n, 3), m/s^2: AGAS eqs 5, 7-17 in ENU (see module docstring).

    Parameters
    ----------
    params : PlantParams
    pos, vel : ndarray (n, 3)
        ENU position (m; z above the ground) and ground velocity (m/s).
    yaw : ndarray (n,)
        Heading of the body x axis, rad, counter-clockwise from east.
    drive_body : ndarray (n, 2)
        Riser drive vector in the body frame (:func:`riser_drive`).
    wind_en : ndarray (n, 2)
        Wind east/north at the canopy, m/s.
    """
    y = np.concatenate([pos.T, vel.T])
    drive = drive_to_enu(drive_body.T, np.cos(yaw), np.sin(yaw))
    return _derivative(params, y, drive, wind_en.T)[3:].T


#: Signs of the swapped components in a rotation: east = x cos - y sin, north = y cos + x sin.
_ROTATION_SIGNS = np.array([[-1.0], [1.0]])


def drive_to_enu(drive_body: np.ndarray, cos_yaw: np.ndarray, sin_yaw: np.ndarray):
    """Body-frame drive vectors by component, (..., 2, n) (x, y rows), rotated into ENU by
    the headings of cosines and sines (..., n): (..., 2, n) (east, north rows)."""
    return drive_body * cos_yaw[..., None, :] + drive_body[..., ::-1, :] * (
        sin_yaw[..., None, :] * _ROTATION_SIGNS)


def _derivative(params: PlantParams, y: np.ndarray, drive_enu: np.ndarray | None,
                wind_en: np.ndarray) -> np.ndarray:
    """d/dt of the state y = [x, y, z, u, v, w] stored by component, (6, n): velocity and the
    accelerations of :func:`accelerations`, written out on contiguous component rows (this
    is the inner loop). ``drive_enu`` (2, n): riser drive in ENU (:func:`drive_to_enu`), None
    for none; ``wind_en`` (2, n)."""
    rho = atmosphere.density_unchecked(y[2] + params.ground_altitude_m)
    va = y[3:5] - wind_en                                   # eq. 5: V_A = V_G - V_W
    vaz = y[5]
    sq = va * va
    speed = np.sqrt(sq[0] + sq[1] + vaz * vaz)
    d_over_v = params.half_drag_area_m2 * rho * speed       # eq. 10: D / |V_A|
    mass = params.mass_kg2 + rho * params.added_volumes_m3  # (m + alpha11, m + alpha33)
    if drive_enu is None:                                   # eqs 7-8, 14-15
        horizontal = (d_over_v * va) / -mass[0]
    else:                                                   # + eq. 17 (reconstructed form)
        fc = params.control_force_ratio * d_over_v * speed
        horizontal = (fc * drive_enu - d_over_v * va) / mass[0]
    vertical = (params.minus_weight_n - d_over_v * vaz) / mass[1]           # eqs 9, 11-13
    return np.concatenate([y[3:], horizontal, vertical[None]])


def rk4_step(params: PlantParams, state: PlantState, t: float, h: float, wind: WindTable,
             drives: np.ndarray | None) -> PlantState:
    """Advance the plant by one classical Runge-Kutta step of ``h`` seconds from time ``t``.

    ``drives`` (3, 2, n) is the body-frame drive (x, y rows) at ``t``, ``t + h/2`` and ``t + h``
    (the PMA state is a closed-form function of time, so sub-steps see the exact actuator
    response); None: no drive (every riser pressurised since the release). Yaw is integrated
    exactly. The new position and velocity are views of one (6, n) array.
    """
    r = params.turn_rate_rad_s
    y0 = np.concatenate([state.pos.T, state.vel.T])          # (6, n), by component
    if drives is None:
        yaw_end = state.yaw + r * h
        enu = (None, None, None)
    else:
        yaws = state.yaw + r * np.array([[0.0], [0.5 * h], [h]])     # start, middle, end
        yaw_end = yaws[2]
        enu = drive_to_enu(drives, np.cos(yaws), np.sin(yaws))

    def f(stage: int, y):
        return _derivative(params, y, enu[stage], wind.at_columns(y[2]))

    k1 = f(0, y0)
    k2 = f(1, y0 + (0.5 * h) * k1)
    k3 = f(1, y0 + (0.5 * h) * k2)
    k4 = f(2, y0 + h * k3)
    y1 = y0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return PlantState(pos=y1[:3].T, vel=y1[3:].T, yaw=yaw_end)


def steady_descent_rate(params: PlantParams, altitude_m) -> np.ndarray:
    """Uncontrolled equilibrium descent rate (n,), m/s: W = 1/2 rho V^2 S C_D (AGAS eq. 10)."""
    rho = atmosphere.density(np.asarray(altitude_m) + params.ground_altitude_m)
    return np.sqrt(2.0 * params.mass_kg * atmosphere.G0 / (rho * params.drag_area_m2))


def release_state(params: PlantParams, position: np.ndarray, yaw: np.ndarray,
                  wind: WindTable) -> PlantState:
    """State at the end of canopy inflation: drifting with the wind at steady descent.

    The paper's simulation starts from an inflated canopy; the opening transient is not part
    of the 3-DOF model.
    """
    pos = np.asarray(position, dtype=float).reshape(-1, 3).copy()
    vel = np.zeros_like(pos)
    vel[:, :2] = wind.at(pos[:, 2])
    vel[:, 2] = -steady_descent_rate(params, pos[:, 2])
    return PlantState(pos=pos, vel=vel, yaw=np.asarray(yaw, dtype=float).reshape(-1).copy())


def ground_crossing(before: PlantState, after: PlantState) -> np.ndarray:
    """Fraction (n,) of the step at which z crosses 0 (linear), NaN where it does not."""
    z0, z1 = before.pos[:, 2], after.pos[:, 2]
    crossed = (z0 > 0.0) & (z1 <= 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        frac = z0 / (z0 - z1)
    return np.where(crossed, frac, np.nan)
