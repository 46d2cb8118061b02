"""Altitude tables: the segment search (scan, bisection, last-call hint) is exact."""
from __future__ import annotations

import numpy as np
import pytest

from agas_sim.core.altitude_tables import AltitudeTable


def brute_force(table: AltitudeTable, z: np.ndarray) -> np.ndarray:
    """Linear interpolation with end values held, segment by counting altitudes below z."""
    zc = np.clip(z, table.altitude[:, 0], table._top)
    k = table.altitude.shape[1]
    j = np.clip((table.altitude < zc[:, None]).sum(axis=1) - 1, 0, k - 2)
    rows = np.arange(table.n)
    a0, a1 = table.altitude[rows, j], table.altitude[rows, j + 1]
    v0, v1 = table.values[rows, j], table.values[rows, j + 1]
    return v0 + (v1 - v0) * ((zc - a0) / (a1 - a0))[:, None]


@pytest.mark.parametrize('points', [3, 40, 400])          # scan, scan, bisection
def test_lookups_match_interpolation_at_knots_between_and_outside(points):
    rng = np.random.default_rng(points)
    n = 50
    alts = [np.concatenate([[0.0], np.sort(rng.uniform(1, 3000, rng.integers(1, points)))])
            for _ in range(n)]
    vals = [rng.normal(size=(a.size, 2)) for a in alts]
    table = AltitudeTable(alts, vals)
    for trial in range(60):
        z = (np.array([rng.choice(a) for a in alts]) if trial % 3 == 0
             else rng.uniform(-100.0, 3200.0, n))
        for zz in (z, z + rng.normal(scale=0.05, size=n)):        # second: the hint path
            got = table.at(zz)
            np.testing.assert_allclose(got, brute_force(table, zz), rtol=0, atol=1e-9)
            ref = [[np.interp(zz[i], alts[i], vals[i][:, c]) for c in range(2)]
                   for i in range(n)]
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
            assert np.array_equal(table.at_columns(zz), got.T)


def test_a_row_alone_gives_bit_identical_values():
    rng = np.random.default_rng(1)
    alts = [np.array([0.0, 100.0, 250.0, 3000.0]), np.linspace(0.0, 3000.0, 400)]
    vals = [rng.normal(size=(a.size, 2)) for a in alts]
    both = AltitudeTable(alts, vals)
    z = np.array([180.0, 1234.5])
    for i in range(2):
        one = AltitudeTable([alts[i]], [vals[i]])
        assert np.array_equal(one.at(z[i:i + 1])[0], both.at(z)[i])
        assert np.array_equal(both.take([i]).at(z[i:i + 1])[0], both.at(z)[i])
    assert np.array_equal(both.take(slice(None)).at(z), both.at(z))


def test_a_descent_through_the_knots_and_below_the_ground():
    """Step by step as a plant calls it: rows cross knots at different steps (the hint of
    those rows alone is renewed), landed rows sit below the ground (clamped), one is NaN."""
    rng = np.random.default_rng(7)
    n = 30
    alts = [np.concatenate([[0.0], np.sort(rng.uniform(1, 1000, rng.integers(2, 30)))])
            for _ in range(n)]
    vals = [rng.normal(size=(a.size, 2)) for a in alts]
    table = AltitudeTable(alts, vals)
    z = rng.uniform(200.0, 1100.0, n)
    rate = rng.uniform(5.0, 9.0, n)
    for _ in range(400):
        z = z - rate * 0.5
        probe = z.copy()
        probe[3] = np.nan
        got = table.at(probe)
        ref = brute_force(table, probe)
        assert np.isnan(got[3]).all()
        keep = np.arange(n) != 3
        np.testing.assert_allclose(got[keep], ref[keep], rtol=0, atol=1e-9)
    assert (z < 0.0).all()


def test_rows_looked_up_in_place_equal_the_taken_table():
    """at_rows (pip's predicted-wind grid: each drop's table at many levels) gives the numbers
    of take(rows).at(z), rows repeated, without building the taken table."""
    rng = np.random.default_rng(11)
    alts = [np.concatenate([[0.0], np.sort(rng.uniform(1, 3000, rng.integers(1, 40)))])
            for _ in range(9)]
    table = AltitudeTable(alts, [rng.normal(size=(a.size, 2)) for a in alts])
    rows = np.repeat(np.arange(9), 41)[rng.permutation(9 * 41)]
    z = rng.uniform(-50.0, 3100.0, rows.size)
    assert np.array_equal(table.at_rows(rows, z), table.take(rows).at(z))
    with pytest.raises(ValueError, match='out of range'):
        table.at_rows(np.array([9]), np.array([1.0]))
