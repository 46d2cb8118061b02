"""Altitude look-up tables of many drops, interpolated in one vectorised call.

Both the wind (AGAS eq. 16) and the planned trajectory (guidance: planned position as a
function of altitude) are piecewise-linear functions of altitude, one table per drop, with
end values held outside the table (as ``np.interp`` does).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: Tables of up to this many segments are searched by a scan, longer ones by bisection (faster
#: from about a hundred segments on).
_SCAN_MAX_SEGMENTS = 128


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
        self._segments = segments
        self._offset = np.arange(n) * (k - 1)               # first segment of each row
        self._row_start = np.arange(n) * k                  # first altitude of each row
        self._bottom = alt[:, 0].copy()
        self._hint = None           # (segments, starts, ends) of the last search

    def _segment(self, zc: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Flat index of the segment holding each clamped altitude ``zc``: for row i,
        ``offset_i + j`` with j the number of segment ends below ``zc`` (the last segment
        ends at the top, which ``zc`` never exceeds), i.e. the segment with start < zc <= end
        (the first segment: zc <= end). Found by a scan of the short tables (wind profiles)
        or by bisection of the long ones (planned trajectories, thousands of altitudes); both
        give the same integers. Kept as the hint of the next call with the segments' (start,
        end] (the first: (-inf, end]). ``rows``: search only these rows (``zc`` theirs) and
        update their hint."""
        every = rows is None
        rows = np.arange(self.n) if every else rows
        j = self._search(zc, rows)
        flat = self.altitude.reshape(-1)
        start = self._row_start[rows] + j
        found = (j + self._offset[rows], np.where(j == 0, -np.inf, flat[start]),
                 flat[start + 1])
        if every:
            self._hint = found
        else:
            for kept, new in zip(self._hint, found, strict=True):
                kept[rows] = new
        return self._hint[0]

    def _search(self, zc: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Segment j within each of the rows ``rows``: the number of segment ends below
        their ``zc``."""
        k = self.altitude.shape[1] - 1                      # segments (and ends) per row
        if k <= _SCAN_MAX_SEGMENTS:
            # ends increase along a row: the first end >= zc (there is one: zc <= top)
            return np.argmax(self.altitude[rows, 1:] >= zc[:, None], axis=1)
        flat = self.altitude.reshape(-1)
        row_start = self._row_start[rows]
        count = np.zeros(zc.shape[0], np.intp)
        step = 1 << k.bit_length()
        while step:
            cand = count + step
            probe = flat[row_start + np.minimum(cand, k)]               # end cand - 1
            count = np.where((cand <= k) & (probe < zc), cand, count)
            step >>= 1
        return count

    @property
    def n(self) -> int:
        return self.altitude.shape[0]

    def at(self, z: np.ndarray) -> np.ndarray:
        """Values (n, m) at altitudes ``z`` (n,), linear interpolation, end values held."""
        return self.at_columns(z).T

    def at_columns(self, z: np.ndarray) -> np.ndarray:
        """The values of :meth:`at` by component, (m, n)."""
        zc = np.maximum(z, self._bottom)
        hint = self._hint
        if hint is None or hint[0].shape != z.shape:
            zc = np.minimum(zc, self._top)
            j = self._segment(zc)
        else:
            # A descending canopy stays in its segment for many steps: search only the rows
            # that left the last call's segments (inside one, zc is below the top already).
            inside = (hint[1] < zc) & (zc <= hint[2])
            j = hint[0]
            if not inside.all():
                rows = np.flatnonzero(~inside)
                zc[rows] = np.minimum(zc[rows], self._top[rows])
                j = self._segment(zc[rows], rows)
        seg = self._segments.take(j, axis=1)
        return seg[:self._m] + seg[self._m:] * zc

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
