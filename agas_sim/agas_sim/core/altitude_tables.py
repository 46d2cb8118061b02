"""Altitude look-up tables of many drops, interpolated in one vectorised call.

Both the wind (AGAS eq. 16) and the planned trajectory (guidance: planned position as a
function of altitude) are piecewise-linear functions of altitude, one table per drop, with
end values held outside the table (as ``np.interp`` does).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import kernels



class AltitudeTable:
    """Row ``i`` holds drop ``i``'s table ``y_i(z)``; values are vectors of width m.

    Tables of different lengths are padded to a common length by repeating their last value
    at dummy altitudes far above, which keeps the end-value hold exact.

    Parameters
    ----------
    altitudes : sequence of ndarray (k_i,)
        Strictly increasing altitudes of each drop's table, m.
    values : sequence of ndarray (k_i, m)
        Table values at those altitudes.
    """

    def __init__(self, altitudes: Sequence[np.ndarray], values: Sequence[np.ndarray]):
        if not altitudes or len(altitudes) != len(values):
            raise ValueError('AltitudeTable needs one (altitudes, values) pair per drop')
        k = max(len(a) for a in altitudes)
        m = np.asarray(values[0]).shape[1]
        n = len(altitudes)
        self.altitude = np.empty((n, k))
        self.values = np.empty((n, k, m))
        self._top = np.array([np.asarray(a, dtype=float)[-1] for a in altitudes])
        for i, (a, v) in enumerate(zip(altitudes, values, strict=True)):
            a = np.asarray(a, dtype=float)
            size = a.size
            self.altitude[i, :size] = a
            self.altitude[i, size:] = a[-1] + 1e6 * np.arange(1, k - size + 1)
            self.values[i, :size] = v
            self.values[i, size:] = self.values[i, size - 1]
        self._prepare()

    def _prepare(self) -> None:
        # Segment j of row i: y = base + slope * z for altitude[i, j] <= z <= altitude[i, j+1],
        # z clamped to the row's own table (end values held). One flat (2m, segments) array
        # of (base, slope) rows: one gather a call. Written in place (planned trajectories
        # are large tables).
        alt = self.altitude
        n, k, m = self.values.shape
        seg = np.empty((2, m, n, k - 1))
        step = np.diff(alt, axis=1)
        for c in range(m):
            v = self.values[:, :, c]
            slope, base = seg[1, c], seg[0, c]
            np.subtract(v[:, 1:], v[:, :-1], out=slope)
            slope /= step
            np.multiply(slope, alt[:, :-1], out=base)
            np.subtract(v[:, :-1], base, out=base)
        self._set_segments(seg.reshape(2 * m, n * (k - 1)))

    def _set_segments(self, segments: np.ndarray) -> None:
        alt = self.altitude
        n, k = alt.shape
        self._m = segments.shape[0] // 2
        self._segments = np.ascontiguousarray(segments)
        self._bottom = alt[:, 0].copy()
        self._hint = np.full(n, -1, np.int64)   # each row's segment at the last call (-1: none)
        self._rows = np.arange(n)

    @property
    def n(self) -> int:
        return self.altitude.shape[0]

    def at(self, z: np.ndarray) -> np.ndarray:
        """Values (n, m) at altitudes ``z`` (n,), linear interpolation, end values held."""
        return self.at_columns(z).T

    def at_columns(self, z: np.ndarray) -> np.ndarray:
        """The values of :meth:`at` by component, (m, n)."""
        z = np.ascontiguousarray(z, dtype=float)
        if z.shape != (self.n,):
            raise ValueError(f'altitudes of shape {z.shape} for a table of {self.n} rows')
        out = np.empty((self._m, self.n))
        kernels.lookup(*self.kernel_arrays(), z, out)
        return out

    def at_rows(self, rows: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Values (k, m) of the rows ``rows`` (k,) at the altitudes ``z`` (k,), the same
        numbers as ``take(rows).at(z)`` without building that table (a row may repeat)."""
        rows = np.ascontiguousarray(rows, dtype=np.int64)
        z = np.ascontiguousarray(z, dtype=float)
        if rows.shape != z.shape or rows.ndim != 1:
            raise ValueError(f'rows of shape {rows.shape} for altitudes of shape {z.shape}')
        if rows.size and not 0 <= rows.min() <= rows.max() < self.n:
            raise ValueError(f'rows out of range [0, {self.n})')
        out = np.empty((self._m, z.size))
        kernels.lookup(self.altitude, self._bottom, self._top, self._segments,
                       np.full(z.size, -1, np.int64), rows, z, out)
        return out.T

    def kernel_arrays(self) -> tuple:
        """The table as the compiled look-up (:func:`agas_sim.core.kernels.segments_of`)
        reads it: altitudes, bottoms, tops, segments, the per-row search hints and the rows
        (each query of a row's own altitude)."""
        return self.altitude, self._bottom, self._top, self._segments, self._hint, self._rows

    def take(self, rows) -> 'AltitudeTable':
        """The tables of the drops ``rows`` (index array or mask)."""
        rows = np.arange(self.n)[rows]
        if np.array_equal(rows, np.arange(self.n)):
            rows = slice(None)                   # all of them: share the arrays (read only)
        t = object.__new__(type(self))
        t.altitude = self.altitude[rows]
        t.values = self.values[rows]
        t._top = self._top[rows]
        k = self.altitude.shape[1]
        segments = self._segments.reshape(2 * self._m, self.n, k - 1)[:, rows]
        t._set_segments(segments.reshape(2 * self._m, -1))
        return t

