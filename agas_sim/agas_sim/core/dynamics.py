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

from . import atmosphere, kernels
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
    def kernel_constants(self) -> np.ndarray:
        """The per-drop constants of the compiled derivative, (6, n): C_D S / 2, m, the
        lateral and axial added volumes, k_c, -m g."""
        return np.stack([self.half_drag_area_m2, self.mass_kg, self.lateral_added_volume_m3,
                         self.axial_added_volume_m3, self.control_force_ratio,
                         self.minus_weight_n]).astype(float)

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
    accelerations of :func:`accelerations` (:func:`agas_sim.core.kernels.derivative`).
    ``drive_enu`` (2, n): riser drive in ENU (:func:`drive_to_enu`), None for none;
    ``wind_en`` (2, n)."""
    y = np.ascontiguousarray(y, dtype=float)
    k = np.empty_like(y)
    rho = atmosphere.density_unchecked(y[2] + params.ground_altitude_m)
    kernels.derivative(params.kernel_constants, y, rho, np.ascontiguousarray(wind_en, float),
                       _NO_DRIVE if drive_enu is None else np.ascontiguousarray(drive_enu),
                       drive_enu is not None, k)
    return k


#: Stand-ins for the kernels' unused arguments: no drive, no gust, no wind given, no table.
_NO_DRIVE = np.zeros((2, 1))
_NO_DRIVES = np.zeros((3, 2, 1))
_NO_WIND = np.zeros((2, 0))
_NO_TABLE = (np.zeros((1, 2)), np.zeros(1), np.zeros(1), np.zeros((4, 1)),
             np.zeros(1, np.int64), np.zeros(1, np.int64))
_NO_GRID = (np.zeros((2, 2)), np.zeros(1, np.int64), np.ones(1), 1)
#: The troposphere's density exponent: rho = RHO0 * (1 - L h / T0) ** this.
_DENSITY_EXPONENT = atmosphere.G0 / (atmosphere.R_AIR * atmosphere.LAPSE) - 1.0


def rk4_step(params: PlantParams, state: PlantState, t: float, h: float, wind: WindTable,
             drives: np.ndarray | None) -> PlantState:
    """Advance the plant by one classical Runge-Kutta step of ``h`` seconds from time ``t``.

    ``drives`` (3, 2, n) is the body-frame drive (x, y rows) at ``t``, ``t + h/2`` and ``t + h``
    (the PMA state is a closed-form function of time, so sub-steps see the exact actuator
    response); None: no drive (every riser pressurised since the release). Yaw is integrated
    exactly. ``wind``: a :class:`WindTable` (or a table with gusts,
    :class:`~agas_sim.core.turbulence.GustyWind`) or a uniform grid (``kernel_grid()``, pip's
    predicted wind), looked up inside the compiled stages, or anything with an
    ``at_columns(z)`` giving the wind (2, n) at heights z (n,). The stages
    run in :func:`agas_sim.core.kernels.rk4_stage`; the density's power is taken by numpy
    between them. The new position and velocity are views of one (6, n) array.
    """
    y0 = np.concatenate([state.pos.T, state.vel.T])          # (6, n), by component
    n = y0.shape[1]
    turn_rate = params.turn_rate_rad_s
    yaw_end = state.yaw + turn_rate * h
    driven = drives is not None
    table, gust, grid = None, None, _NO_GRID
    if hasattr(wind, 'kernel_wind'):
        table, gust = wind.kernel_wind()
        mode = kernels.WIND_TABLE
    elif hasattr(wind, 'kernel_grid'):
        flat, base_rows, spacing, last = wind.kernel_grid()
        grid = (np.ascontiguousarray(flat, dtype=float), np.ascontiguousarray(base_rows),
                np.ascontiguousarray(spacing, dtype=float), int(last))
        mode = kernels.WIND_GRID
    else:
        mode = kernels.WIND_GIVEN
    arrays = _NO_TABLE if table is None else table.kernel_arrays()
    gusty = gust is not None
    gust = np.ascontiguousarray(gust) if gusty else _NO_DRIVE
    ground = params.ground_altitude_m
    k = np.empty((4, 6, n))
    buffers = (np.empty_like(y0), np.empty_like(y0))
    base, height = np.empty(n), np.empty(n)
    drive_enu = np.empty((3, 2, n)) if driven else _NO_DRIVES
    ys, top = y0, kernels.density_base(y0[2], ground, base, height)
    for stage in range(4):
        if top <= atmosphere.H_TROPOPAUSE:      # the stage's density: numpy's power
            power, scale = np.power(base, _DENSITY_EXPONENT), atmosphere.RHO0
        else:
            power, scale = atmosphere.density_unchecked(height), 1.0
        y_next = buffers[stage % 2] if stage < 3 else np.empty_like(y0)
        given = (np.ascontiguousarray(wind.at_columns(ys[2]), dtype=float)
                 if mode == kernels.WIND_GIVEN else _NO_WIND)
        top = kernels.rk4_stage(stage, h, params.kernel_constants, ground, y0, ys, power,
                                scale, mode, given, *arrays, gust, gusty, *grid,
                                np.ascontiguousarray(drives) if driven else _NO_DRIVES,
                                np.ascontiguousarray(state.yaw), turn_rate, driven,
                                drive_enu, k, y_next, base, height)
        ys = y_next
    return PlantState(pos=y_next[:3].T, vel=y_next[3:].T, yaw=yaw_end)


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
