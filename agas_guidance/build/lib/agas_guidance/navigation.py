"""Navigation estimate for guidance: raw GPS fixes (as the paper) or a Kalman filter.

``raw``: the estimate is the latest GPS fix (position; altitude from the fix) and the
compass heading, as in the AGAS simulation.

``kalman``: a linear Kalman filter per drop over the GPS position and velocity with a
constant-velocity model (state [e, n, u, ve, vn, vu]; white acceleration noise of
ACCEL_SIGMA_MPS2, discretised with filterpy's ``Q_discrete_white_noise``), measurement noise
from the covariances the sensors report with each measurement; and a two-state filter
[yaw, yaw rate] over the compass heading (constant turn rate, innovations wrapped to
(-pi, pi]). Filtering cannot remove the slowly varying SA error (it is correlated over
~100 s, far longer than the filter's memory); it removes the fast jitter and the velocity
noise.

The filters run vectorised over drops with the textbook predict/update equations (Joseph form
for the covariance); ``tests/guidance/test_navigation.py`` checks them against filterpy's
``KalmanFilter`` step by step. filterpy itself holds one filter per object, which the batch
engine cannot vectorise.
"""
from __future__ import annotations

import numpy as np
from filterpy.common import Q_discrete_white_noise

#: Process noise of the position filter: white acceleration, m/s^2 per axis [chosen: the
#: canopy's control and gust accelerations are of this order].
ACCEL_SIGMA_MPS2 = 0.3
#: Process noise of the heading filter: white turn acceleration, rad/s^2 [chosen: the paper's
#: turn rate is constant per drop, with changes under control].
YAW_ACCEL_SIGMA_RAD_S2 = 0.002
#: Initial uncertainty of the velocity states, m/s, and of the yaw rate, rad/s.
INITIAL_VELOCITY_SIGMA_MPS = 3.0
INITIAL_YAW_RATE_SIGMA_RAD_S = 0.05


def _cv_matrices(dt: float, dim: int, accel_sigma: float):
    """F and Q of ``dim`` independent constant-velocity axes, state [pos..., vel...]."""
    f = np.eye(2 * dim)
    f[:dim, dim:] = dt * np.eye(dim)
    q1 = Q_discrete_white_noise(dim=2, dt=dt, var=accel_sigma ** 2)   # [[p, pv], [pv, v]]
    q = np.zeros((2 * dim, 2 * dim))
    for a in range(dim):
        q[np.ix_([a, dim + a], [a, dim + a])] = q1
    return f, q


class BatchKalman:
    """Linear Kalman filters of n drops sharing F, Q, H, R (arrays x (n, d), P (n, d, d))."""

    def __init__(self, x0: np.ndarray, p0: np.ndarray):
        self.x = np.array(x0, dtype=float)
        self.P = np.array(p0, dtype=float)

    def predict(self, f: np.ndarray, q: np.ndarray, rows=slice(None)) -> None:
        """x = F x, P = F P F' + Q for the drops ``rows``."""
        self.x[rows] = self.x[rows] @ f.T
        self.P[rows] = f @ self.P[rows] @ f.T + q

    def update(self, z: np.ndarray, h: np.ndarray, r: np.ndarray, rows=slice(None),
               innovation=None) -> None:
        """Measurement update of the drops ``rows`` with z (m, k); Joseph-form covariance.

        ``innovation(y)`` post-processes the residual (e.g. wraps an angle).
        """
        x, p = self.x[rows], self.P[rows]
        y = z - x @ h.T                                   # y = z - H x
        if innovation is not None:
            y = innovation(y)
        s = h @ p @ h.T + r                               # S = H P H' + R
        k = np.linalg.solve(s, h @ p).transpose(0, 2, 1)  # K = P H' S^-1 (S, P symmetric)
        self.x[rows] = x + np.einsum('nij,nj->ni', k, y)
        i_kh = np.eye(p.shape[1]) - k @ h
        self.P[rows] = i_kh @ p @ i_kh.transpose(0, 2, 1) + k @ r @ k.transpose(0, 2, 1)


def _wrap(a):
    return np.mod(a + np.pi, 2.0 * np.pi) - np.pi


class Navigator:
    """Navigation estimate of n drops (see the module docstring).

    Parameters
    ----------
    mode : {'raw', 'kalman'}
    n : int
        Number of drops.
    dt : float
        Navigation update interval, s (the GPS period).

    The measurement noise comes with each update, as the sensors report it (NavSatFix and
    twist covariances, the compass orientation covariance).
    """

    def __init__(self, mode: str, n: int, dt: float):
        if mode not in ('raw', 'kalman'):
            raise ValueError(f"navigation mode '{mode}' unknown; allowed: raw, kalman")
        self.mode = mode
        self.n = n
        self.dt = dt
        self.position = np.full((n, 3), np.nan)
        self.yaw = np.full(n, np.nan)
        self.valid = np.zeros(n, bool)          # a fix has been received since the start
        if mode == 'kalman':
            self._f, self._q = _cv_matrices(dt, 3, ACCEL_SIGMA_MPS2)
            self._h = np.eye(6)
            self._kf = BatchKalman(np.zeros((n, 6)), np.zeros((n, 6, 6)))
            self._hf, self._hq = _cv_matrices(dt, 1, YAW_ACCEL_SIGMA_RAD_S2)
            self._hh = np.array([[1.0, 0.0]])
            self._hkf = BatchKalman(np.zeros((n, 2)), np.zeros((n, 2, 2)))
            self._heading_started = np.zeros(n, bool)

    def update(self, fix_enu: np.ndarray, fix_ok: np.ndarray, velocity_enu: np.ndarray,
               yaw_meas: np.ndarray, fix_sigma_m: np.ndarray, velocity_sigma_mps: np.ndarray,
               yaw_sigma_rad: np.ndarray, rows: np.ndarray | None = None) -> None:
        """One navigation epoch for the drops ``rows`` (default all; m drops).

        Parameters
        ----------
        fix_enu, velocity_enu : ndarray (m, 3)
            GPS position and velocity (ENU); ignored where ``fix_ok`` is false.
        fix_ok : ndarray (m,) bool
            A valid fix was received this epoch.
        yaw_meas : ndarray (m,)
            Compass heading as ENU yaw, rad.
        fix_sigma_m, velocity_sigma_mps : ndarray (m, 3)
            Reported per-axis standard deviations of the fix and velocity (ENU).
        yaw_sigma_rad : ndarray (m,)
            Reported standard deviation of the heading, rad.
        """
        rows = np.arange(self.n) if rows is None else np.asarray(rows)
        if self.mode == 'raw':
            ok = rows[fix_ok]
            self.position[ok] = fix_enu[fix_ok]
            self.valid[ok] = True
            self.yaw[rows] = yaw_meas
            return
        sp = np.maximum(fix_sigma_m, 1e-3)
        sv = np.maximum(velocity_sigma_mps, 1e-3)
        started = rows[self.valid[rows]]
        self._kf.predict(self._f, self._q, started)
        first = fix_ok & ~self.valid[rows]
        if first.any():                          # initialise on the first fix
            init = rows[first]
            self._kf.x[init] = np.column_stack([fix_enu[first], velocity_enu[first]])
            spread = np.concatenate([sp[first], np.full((init.size, 3),
                                                        INITIAL_VELOCITY_SIGMA_MPS)], axis=1)
            self._kf.P[init] = _diag(spread ** 2)
        later = fix_ok & self.valid[rows]
        if later.any():
            z = np.column_stack([fix_enu[later], velocity_enu[later]])
            r = _diag(np.concatenate([sp[later], sv[later]], axis=1) ** 2)
            self._kf.update(z, self._h, r, rows[later])
        self.valid[rows[fix_ok]] = True
        known = rows[self.valid[rows]]
        self.position[known] = self._kf.x[known, :3]

        sh = np.maximum(yaw_sigma_rad, 1e-4)
        hs = self._heading_started[rows]
        self._hkf.predict(self._hf, self._hq, rows[hs])
        if (~hs).any():
            new = rows[~hs]
            self._hkf.x[new, 0] = yaw_meas[~hs]
            self._hkf.P[new] = _diag(np.column_stack(
                [sh[~hs] ** 2, np.full(new.size, INITIAL_YAW_RATE_SIGMA_RAD_S ** 2)]))
        if hs.any():
            self._hkf.update(yaw_meas[hs, None], self._hh, (sh[hs] ** 2)[:, None, None],
                             rows[hs], innovation=_wrap)
            self._hkf.x[rows[hs], 0] = _wrap(self._hkf.x[rows[hs], 0])
        self._heading_started[rows] = True
        self.yaw[rows] = self._hkf.x[rows, 0]


def _diag(values: np.ndarray) -> np.ndarray:
    """Stack of diagonal matrices (m, d, d) from rows of diagonals (m, d)."""
    out = np.zeros(values.shape + values.shape[-1:])
    idx = np.arange(values.shape[-1])
    out[:, idx, idx] = values
    return out
