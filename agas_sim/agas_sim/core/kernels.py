"""Compiled inner loops (numba): the plant's RK4 stages, the altitude-table look-up, lfilter.

One code path: :meth:`agas_sim.core.altitude_tables.AltitudeTable.at_columns`,
:func:`agas_sim.core.dynamics.rk4_step` and :func:`agas_sim.core.dynamics.accelerations` call
these kernels for every drop, in the batch engine, the planner, pip's predictions and the
dynamics node alike, and the coloured noises of the sensors and winds filter through
:func:`linear_filter`; there is no interpreted fallback.

The kernels are written operation for operation as the vectorised numpy form they replaced
(same operands, same order, no fast-math contraction), so they give the same IEEE-754 numbers.
The one operation numpy and the compiled code do not evaluate alike is ``x ** y``: numpy's
SIMD power (and exp) and the C library's can differ in the last bit. The air density's power
is therefore left to numpy (:func:`agas_sim.core.dynamics.rk4_step` calls it between the
stages) and everything around it is here (numpy's float64 sin and cos are the C library's;
``tests/sim/test_kernels.py`` compares the whole step with the numpy form, bit for bit).

A call between compiled functions reference-counts every array it passes (inlined or not),
which costs more than a drop's arithmetic: the helper called per drop takes scalars only, the
ones that take arrays loop over all drops. All kernels live in this one file on purpose:
numba's on-disk cache (``cache=True``) is invalidated by a change of the file that defines a
kernel, not of the files of the kernels it calls.
"""
from __future__ import annotations

import numba
import numpy as np

from .atmosphere import LAPSE, T0

#: The troposphere's density is RHO0 * (1 - LAPSE / T0 * h) ** exponent (atmosphere module).
LAPSE_OVER_T0 = LAPSE / T0
#: Where :func:`rk4_stage` takes a stage's wind from: a table, a uniform grid, the caller.
WIND_TABLE, WIND_GRID, WIND_GIVEN = 0, 1, 2


@numba.njit(cache=True)
def segments_of(altitude, bottom, top, hint, rows, z, flat, zc):
    """Queries of an altitude table (:class:`~agas_sim.core.altitude_tables.AltitudeTable`):
    query q's height ``z[q]`` in row ``rows[q]``, clamped to that row's table, ``zc[q]``, and
    the flat index ``flat[q]`` of the segment j with start < zc <= end (the first segment:
    zc <= end). A descending canopy stays in its segment for many calls, so the search walks
    from the query's last segment (``hint[q]``, updated); without one (-1) it bisects. Walk
    and bisection find the same unique j, so the values never depend on the history of
    calls."""
    last = altitude.shape[1] - 2                   # segments per row minus one
    for q in range(z.shape[0]):
        i = rows[q]
        h = z[q]
        if h < bottom[i]:
            h = bottom[i]
        if h > top[i]:
            h = top[i]
        j = hint[q]
        if j < 0:
            lo, hi = 0, last
            while lo < hi:
                mid = (lo + hi) // 2
                if altitude[i, mid + 1] >= h:
                    hi = mid
                else:
                    lo = mid + 1
            j = lo
        else:
            while j > 0 and h <= altitude[i, j]:
                j -= 1
            while j < last and h > altitude[i, j + 1]:
                j += 1
        hint[q] = j
        flat[q] = i * (last + 1) + j
        zc[q] = h


@numba.njit(cache=True)
def lookup(altitude, bottom, top, segments, hint, rows, z, out):
    """Values (m, n) of an altitude table at the queries' heights ``z`` (n,) in their rows
    ``rows`` (n,) (:func:`segments_of`): linear in each segment, ``base + slope * zc``, from
    the table's (2m, segments) ``segments`` rows (m bases, then m slopes)."""
    n = z.shape[0]
    m = out.shape[0]
    flat, zc = np.empty(n, np.int64), np.empty(n)
    segments_of(altitude, bottom, top, hint, rows, z, flat, zc)
    for i in range(n):
        for c in range(m):
            out[c, i] = segments[c, flat[i]] + segments[m + c, flat[i]] * zc[i]


@numba.njit(cache=True, error_model='numpy', inline='always')
def accelerations_of(half_drag_area, mass, lateral_volume, axial_volume, force_ratio,
                     minus_weight, rho, u, v, w, wind_e, wind_n, drive_e, drive_n, driven):
    """Ground acceleration (m/s^2, ENU) of drop i: AGAS eqs 5, 7-17 (see
    :mod:`agas_sim.core.dynamics`).

    The drop's constants (a column of
    :attr:`~agas_sim.core.dynamics.PlantParams.kernel_constants`): C_D S / 2, m^2; m, kg; the
    lateral and axial added volumes, m^3; k_c; -m g, N. ``rho`` air density, kg/m^3; (u, v,
    w) ground velocity, m/s; wind east/north, m/s; the riser drive in ENU (dimensionless) if
    ``driven``. Scalars only: an inlined helper that takes arrays still reference-counts
    them at every call."""
    va_e = u - wind_e                                     # eq. 5: V_A = V_G - V_W
    va_n = v - wind_n
    speed = np.sqrt(va_e * va_e + va_n * va_n + w * w)
    d_over_v = half_drag_area * rho * speed               # eq. 10: D / |V_A|
    lateral = mass + rho * lateral_volume                 # eqs 7-8: m + alpha11
    axial = mass + rho * axial_volume                     # eq. 9: m + alpha33
    if driven:                                            # eqs 14-15 + eq. 17
        fc = force_ratio * d_over_v * speed
        a_e = (fc * drive_e - d_over_v * va_e) / lateral
        a_n = (fc * drive_n - d_over_v * va_n) / lateral
    else:                                                 # eqs 14-15
        a_e = (d_over_v * va_e) / -lateral
        a_n = (d_over_v * va_n) / -lateral
    return a_e, a_n, (minus_weight - d_over_v * w) / axial        # eqs 9, 11-13


@numba.njit(cache=True, error_model='numpy')
def derivative(constants, y, rho, wind_en, drive_enu, driven, k):
    """``k`` (6, n) = d/dt of the state ``y`` (6, n) = [x, y, z, u, v, w] by component, with
    the density ``rho`` (n,), the wind ``wind_en`` (2, n) and the drive ``drive_enu`` (2, n)
    (read only if ``driven``)."""
    for i in range(y.shape[1]):
        u, v, w = y[3, i], y[4, i], y[5, i]
        drive_e, drive_n = (drive_enu[0, i], drive_enu[1, i]) if driven else (0.0, 0.0)
        k[3, i], k[4, i], k[5, i] = accelerations_of(
            constants[0, i], constants[1, i], constants[2, i], constants[3, i],
            constants[4, i], constants[5, i], rho[i], u, v, w, wind_en[0, i], wind_en[1, i],
            drive_e, drive_n, driven)
        k[0, i], k[1, i], k[2, i] = u, v, w


@numba.njit(cache=True, error_model='numpy')
def rk4_stage(stage, h, constants, ground, y0, ys, power, rho_scale, wind_mode, wind_given,
              altitude, bottom, top, segments, hint, rows, gust, gusty, grid_wind, grid_base,
              grid_spacing, grid_last, drives, yaw, turn_rate, driven, drive_enu, k, y_next,
              base_next, h_next):
    """Stage ``stage`` (0-3) of a classical RK4 step of ``h`` s over n drops.

    The stage's state ``ys`` (6, n) has the density ``rho_scale * power`` (n,) (the
    troposphere: ``power = base ** exponent`` from numpy, ``rho_scale = RHO0``); its wind,
    by ``wind_mode``: :data:`WIND_TABLE`, looked up here in the table (``altitude``,
    ``bottom``, ``top``, ``segments``, ``hint``, ``rows``: an
    :class:`~agas_sim.core.altitude_tables.AltitudeTable`), plus ``gust`` (2, n) if ``gusty``;
    :data:`WIND_GRID`, interpolated here on a uniform grid per column (``grid_wind`` (N, 2)
    rows from ``grid_base`` (n,), spacing ``grid_spacing`` (n,) m, levels 0..``grid_last``:
    pip's predicted wind, ``agas_guidance.pip``); :data:`WIND_GIVEN`, ``wind_given`` (2, n)
    looked up by the caller. If ``driven``,
    the riser drive is ``drives`` (3, 2, n), body frame at the step's start, middle and end
    (:func:`agas_sim.core.dynamics.rk4_step`), rotated into ENU by the heading ``yaw + r c``
    at the sample (``turn_rate`` r, c = 0, h/2, h) as
    :func:`agas_sim.core.dynamics.drive_to_enu` does, into ``drive_enu`` (3, 2, n) at stage
    0, read by the later stages. The slope goes
    to ``k[stage]``; then either the next stage's state ``y_next = y0 + c k[stage]`` (c = h/2,
    h/2, h), its height above sea level ``h_next`` and density base ``base_next`` (1 - L h /
    T0), or, after the last stage, the new state ``y_next = y0 + h/6 (k1 + 2 k2 + 2 k3 + k4)``.
    Returns the largest ``h_next`` (for the troposphere check)."""
    n = ys.shape[1]
    table = wind_mode == WIND_TABLE
    ks = k[stage]
    top_h = -np.inf
    step = 0.5 * h if stage < 2 else h
    sample = (stage + 1) // 2                      # drive sample: start, middle, middle, end
    sixth = h / 6.0
    if table:
        flat, zc = np.empty(n, np.int64), np.empty(n)
        segments_of(altitude, bottom, top, hint, rows, ys[2], flat, zc)
    for i in range(n):
        if table:
            j = flat[i]
            wind_e = segments[0, j] + segments[2, j] * zc[i]
            wind_n = segments[1, j] + segments[3, j] * zc[i]
            if gusty:
                wind_e = wind_e + gust[0, i]
                wind_n = wind_n + gust[1, i]
        elif wind_mode == WIND_GRID:             # np.clip, astype(int), lo + f (hi - lo)
            u = ys[2, i] / grid_spacing[i]
            if u < 0.0:
                u = 0.0
            if u > grid_last:
                u = float(grid_last)
            j = min(int(u), grid_last - 1)
            f = u - j
            lo = grid_base[i] + j
            wind_e = grid_wind[lo, 0] + f * (grid_wind[lo + 1, 0] - grid_wind[lo, 0])
            wind_n = grid_wind[lo, 1] + f * (grid_wind[lo + 1, 1] - grid_wind[lo, 1])
        else:
            wind_e, wind_n = wind_given[0, i], wind_given[1, i]
        u, v, w = ys[3, i], ys[4, i], ys[5, i]
        drive_e, drive_n = 0.0, 0.0
        if driven:
            if stage == 0:            # drive_to_enu: east = x cos - y sin, north = y cos + x sin
                for q in range(3):
                    heading = yaw[i] + turn_rate[i] * (0.0, 0.5 * h, h)[q]
                    cos, sin = np.cos(heading), np.sin(heading)
                    drive_x, drive_y = drives[q, 0, i], drives[q, 1, i]
                    drive_enu[q, 0, i] = drive_x * cos - drive_y * sin
                    drive_enu[q, 1, i] = drive_y * cos + drive_x * sin
            drive_e, drive_n = drive_enu[sample, 0, i], drive_enu[sample, 1, i]
        ks[3, i], ks[4, i], ks[5, i] = accelerations_of(
            constants[0, i], constants[1, i], constants[2, i], constants[3, i],
            constants[4, i], constants[5, i], rho_scale * power[i], u, v, w, wind_e, wind_n,
            drive_e, drive_n, driven)
        ks[0, i], ks[1, i], ks[2, i] = u, v, w
        if stage < 3:
            for r in range(6):
                y_next[r, i] = y0[r, i] + step * ks[r, i]
            hi = y_next[2, i] + ground[i]
            h_next[i] = hi
            base_next[i] = 1.0 - LAPSE_OVER_T0 * hi
            if hi > top_h:
                top_h = hi
        else:
            for r in range(6):
                y_next[r, i] = y0[r, i] + sixth * (k[0, r, i] + 2.0 * k[1, r, i]
                                                   + 2.0 * k[2, r, i] + k[3, r, i])
    return top_h


@numba.njit(cache=True)
def density_base(z, ground, base, height):
    """``height = z + ground`` (n,), m above sea level, and ``base = 1 - L height / T0``,
    the troposphere's density base (its power is numpy's); returns the largest height."""
    top_h = -np.inf
    for i in range(z.shape[0]):
        hi = z[i] + ground[i]
        height[i] = hi
        base[i] = 1.0 - LAPSE_OVER_T0 * hi
        if hi > top_h:
            top_h = hi
    return top_h


def linear_filter(b, a, x, zi=None, axis: int = -1):
    """``y = lfilter(b, a, x)`` along ``axis`` with the initial state ``zi`` (zeros if None):
    the IIR filter ``a[0] y[k] = sum b[i] x[k-i] - sum_{i>=1} a[i] y[k-i]``, ``a[0] = 1``, in
    the direct form II transposed of ``scipy.signal.lfilter``, with its roundings
    (:func:`_direct_form_2t`): the same numbers, and the same state ``zf`` to continue a
    series block by block. Returns ``(y, zf)``; ``zi``, ``zf`` have the shape of ``x`` with
    ``max(len(a), len(b)) - 1`` along ``axis``. It is here rather than scipy.signal's because
    importing that takes about half a second, in every process that flies a drop."""
    b, a = np.asarray(b, dtype=float), np.asarray(a, dtype=float)
    order = max(b.size, a.size) - 1
    if order < 1 or a[0] != 1.0:
        raise ValueError(f'linear_filter needs a monic denominator of order >= 1; got a = {a}')
    b = np.concatenate([b, np.zeros(order + 1 - b.size)])
    a = np.concatenate([a, np.zeros(order + 1 - a.size)])
    x = np.moveaxis(np.asarray(x, dtype=float), axis, -1)
    shape = x.shape
    rows = np.ascontiguousarray(x).reshape(-1, shape[-1])
    state_shape = shape[:-1] + (order,)
    state = (np.zeros(state_shape) if zi is None
             else np.moveaxis(np.asarray(zi, dtype=float), axis, -1).reshape(state_shape))
    state = np.array(state.reshape(-1, order), dtype=float, order='C')      # a copy
    y = np.empty_like(rows)
    _direct_form_2t(b, a, rows, state, y)
    return (np.moveaxis(y.reshape(shape), -1, axis),
            np.moveaxis(state.reshape(state_shape), -1, axis))


@numba.njit(cache=True)
def _direct_form_2t(b, a, x, z, y):
    """The filter of :func:`linear_filter` over the rows of ``x`` (r, k) into ``y``, state
    ``z`` (r, order) updated in place; per sample, as scipy.signal.lfilter's C loop:
    ``y = z0 + b0 x``, ``z_i = (z_{i+1} + x b_{i+1}) - y a_{i+1}``, ``z_last = x b_n - y a_n``."""
    order = b.shape[0] - 1
    for r in range(x.shape[0]):
        for t in range(x.shape[1]):
            xn = x[r, t]
            yn = z[r, 0] + b[0] * xn
            for q in range(order - 1):
                z[r, q] = z[r, q + 1] + xn * b[q + 1] - yn * a[q + 1]
            z[r, order - 1] = xn * b[order] - yn * a[order]
            y[r, t] = yn
