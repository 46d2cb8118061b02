"""The compiled kernels (agas_sim.core.kernels) give the numbers of the vectorised numpy forms
they replaced, bit for bit: the RK4 step of the plant (eqs 5, 7-17) and scipy's lfilter.

The numpy RK4 below is the plant's integrator as it was before the kernels (kept here as the
oracle, not in the package): every figure of the project was computed with it.
"""
from __future__ import annotations

import numba
import numpy as np
import pytest
import scipy.signal

from agas_sim.core import atmosphere, kernels
from agas_sim.core.canopy import get_canopy
from agas_sim.core.dynamics import PlantParams, PlantState, drive_to_enu, rk4_step
from agas_sim.core.turbulence import GustyWind
from agas_sim.core.wind import WindProfile, WindTable
from agas_guidance.pip import _GridWind


def numpy_derivative(params: PlantParams, y, drive_enu, wind_en):
    rho = atmosphere.density_unchecked(y[2] + params.ground_altitude_m)
    va = y[3:5] - wind_en
    vaz = y[5]
    sq = va * va
    speed = np.sqrt(sq[0] + sq[1] + vaz * vaz)
    d_over_v = params.half_drag_area_m2 * rho * speed
    mass = (np.stack([params.mass_kg, params.mass_kg]) + rho * np.stack(
        [params.lateral_added_volume_m3, params.axial_added_volume_m3]))
    if drive_enu is None:
        horizontal = (d_over_v * va) / -mass[0]
    else:
        fc = params.control_force_ratio * d_over_v * speed
        horizontal = (fc * drive_enu - d_over_v * va) / mass[0]
    vertical = (params.minus_weight_n - d_over_v * vaz) / mass[1]
    return np.concatenate([y[3:], horizontal, vertical[None]])


def numpy_rk4_step(params, state, h, wind, drives):
    r = params.turn_rate_rad_s
    y0 = np.concatenate([state.pos.T, state.vel.T])
    if drives is None:
        yaw_end = state.yaw + r * h
        enu = (None, None, None)
    else:
        yaws = state.yaw + r * np.array([[0.0], [0.5 * h], [h]])
        yaw_end = yaws[2]
        enu = drive_to_enu(drives, np.cos(yaws), np.sin(yaws))

    def f(stage, y):
        return numpy_derivative(params, y, enu[stage], wind.at_columns(y[2]))

    k1 = f(0, y0)
    k2 = f(1, y0 + (0.5 * h) * k1)
    k3 = f(1, y0 + (0.5 * h) * k2)
    k4 = f(2, y0 + h * k3)
    y1 = y0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return PlantState(pos=y1[:3].T, vel=y1[3:].T, yaw=yaw_end)


class UniformGrid:
    """A wind that is not a table (as pip's predicted wind): looked up outside the kernel."""

    def __init__(self, wind: WindTable):
        self.wind = wind

    def at_columns(self, z):
        return 1.0001 * np.asfortranarray(self.wind.at_columns(z))


def drops(n: int, rng):
    canopy = get_canopy('C-9')
    params = PlantParams.stack([PlantParams.from_canopy(
        canopy, rng.uniform(50, 500), rng.normal(0.03, 0.02), rng.uniform(-100, 1500))
        for _ in range(n)])
    profiles = [WindProfile(np.linspace(0, 3000, 31), rng.normal(0, 4, 31),
                            rng.normal(0, 4, 31), f'w{i}') for i in range(n)]
    state = PlantState(pos=np.column_stack([rng.normal(0, 300, (n, 2)),
                                            rng.uniform(-5, 2900, n)]),
                       vel=np.column_stack([rng.normal(0, 4, (n, 2)), rng.uniform(-9, -3, n)]),
                       yaw=rng.uniform(-np.pi, np.pi, n))
    return params, WindTable(profiles), state


@pytest.mark.parametrize('n', [1, 7, 300])
@pytest.mark.parametrize('driven', [False, True])
@pytest.mark.parametrize('wind_kind', ['table', 'gusty', 'grid', 'given'])
def test_the_rk4_step_is_the_numpy_one_bit_for_bit(n, driven, wind_kind):
    rng = np.random.default_rng(n + 10 * driven)
    params, table, state = drops(n, rng)
    grid = _GridWind(rng.normal(0, 4, (n, 41, 2)), rng.uniform(20, 80, n), 1)  # pip's
    wind = {'table': table, 'gusty': GustyWind(table, rng.normal(0, 2, (n, 2))),
            'grid': grid, 'given': UniformGrid(table)}[wind_kind]
    for _ in range(40):                                  # the hints walk with the descent
        drives = rng.uniform(-1, 1, (3, 2, n)) if driven else None
        got = rk4_step(params, state, 0.0, 0.05, wind, drives)
        want = numpy_rk4_step(params, state, 0.05, wind, drives)
        for name in ('pos', 'vel', 'yaw'):
            assert np.array_equal(getattr(got, name), getattr(want, name)), name
        state = got


def test_pips_grid_wind_is_interpolated_in_the_kernel_as_in_numpy():
    """The grid case above flies through the kernel's own interpolation; the numpy oracle
    calls the grid's ``at_columns``: both agree above, here a few columns of a longer grid
    (pip integrates a prefix of its candidate columns)."""
    rng = np.random.default_rng(2)
    params, _, state = drops(6, rng)
    grid = _GridWind(rng.normal(0, 4, (3, 41, 2)), rng.uniform(20, 80, 3), 2)   # 6 columns
    sub = PlantParams(*(getattr(params, f)[:4] for f in PlantParams.__dataclass_fields__))
    head = PlantState(pos=state.pos[:4], vel=state.vel[:4], yaw=state.yaw[:4])
    got = rk4_step(sub, head, 0.0, 1.0, grid, None)
    want = numpy_rk4_step(sub, head, 1.0, grid, None)
    assert np.array_equal(got.pos, want.pos) and np.array_equal(got.vel, want.vel)


def test_a_step_through_the_tropopause_takes_the_full_atmosphere():
    rng = np.random.default_rng(4)
    params, table, state = drops(5, rng)
    state.pos[:, 2] = 10995.0 - params.ground_altitude_m     # stage heights cross 11 km
    state.vel[:, 2] = 150.0
    profiles = [WindProfile(np.array([0.0, 20000.0]), np.array([1.0, 2.0]),
                            np.array([0.0, -1.0]), 'high')] * 5
    high = WindTable(profiles)
    got = rk4_step(params, state, 0.0, 0.1, high, None)
    want = numpy_rk4_step(params, state, 0.1, high, None)
    assert np.array_equal(got.pos, want.pos) and np.array_equal(got.vel, want.vel)


def test_the_linear_filter_is_scipys_lfilter_bit_for_bit():
    rng = np.random.default_rng(3)
    for _ in range(100):
        order = int(rng.integers(1, 6))
        a = np.concatenate([[1.0], rng.uniform(-0.5, 0.5, order)])
        b = rng.normal(size=int(rng.integers(1, order + 2)))
        shape = tuple(int(s) for s in rng.integers(1, 6, size=int(rng.integers(1, 4))))
        axis = int(rng.integers(0, len(shape)))
        x = rng.normal(size=shape)
        zi_shape = list(shape)
        zi_shape[axis] = max(a.size, b.size) - 1
        zi = rng.normal(size=zi_shape)
        y, zf = kernels.linear_filter(b, a, x, zi, axis=axis)
        y_ref, zf_ref = scipy.signal.lfilter(b, a, x, axis=axis, zi=zi)
        assert np.array_equal(y, y_ref) and np.array_equal(zf, zf_ref)
        assert np.array_equal(kernels.linear_filter(b, a, x, None, axis)[0],
                              scipy.signal.lfilter(b, a, x, axis=axis))
    with pytest.raises(ValueError, match='monic'):
        kernels.linear_filter([1.0], [2.0, 1.0], np.ones(3))


def test_every_kernel_is_compiled():
    """No interpreted fallback: the kernels are numba dispatchers (and the JIT is on)."""
    assert not numba.config.DISABLE_JIT
    for name in ('segments_of', 'lookup', 'accelerations_of', 'derivative', 'rk4_stage',
                 'density_base', '_direct_form_2t'):
        assert isinstance(getattr(kernels, name), numba.core.registry.CPUDispatcher), name
