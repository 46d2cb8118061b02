"""Statistics of GPS error runs: sample autocorrelation, 1/e correlation time, and the
three-axis sigma the paper quotes for its no-SA receiver."""
from __future__ import annotations

import math

import numpy as np


def autocorrelation(x, max_lag, axis=0):
    """Sample autocorrelation (biased estimator, mean removed) of series along ``axis``.

    Parameters
    ----------
    x : array_like
        Samples; time along ``axis``; other axes are independent series.
    max_lag : int
        Largest lag, samples.
    axis : int
        Time axis.

    Returns
    -------
    numpy.ndarray
        ``rho`` of shape ``(max_lag + 1, *other_axes)``; ``rho[0] = 1``.
    """
    a = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    a = a - a.mean(axis=0)
    n = a.shape[0]
    nfft = 1 << int(math.ceil(math.log2(2 * n)))
    spec = np.fft.rfft(a, nfft, axis=0)
    acov = np.fft.irfft(spec * np.conj(spec), nfft, axis=0)[:max_lag + 1]
    return acov / acov[0]


def correlation_time_1e(rho, dt=1.0):
    """First lag at which an autocorrelation falls to 1/e, linearly interpolated.

    Parameters
    ----------
    rho : array_like
        Autocorrelation at lags 0, 1, 2, ... (along the first axis).
    dt : float
        Lag spacing, s.

    Returns
    -------
    float or numpy.ndarray
        1/e correlation time, s (``nan`` if ``rho`` never falls to 1/e).
    """
    r = np.asarray(rho, dtype=float)
    flat = r.reshape(r.shape[0], -1)
    target = math.exp(-1.0)
    out = np.full(flat.shape[1], np.nan)
    for j in range(flat.shape[1]):
        below = np.nonzero(flat[:, j] <= target)[0]
        if below.size:
            k = below[0]
            r0, r1 = flat[k - 1, j], flat[k, j]
            out[j] = (k - 1 + (r0 - target) / (r0 - r1)) * dt
    out = out.reshape(r.shape[1:])
    return float(out) if out.ndim == 0 else out


def three_axis_sigma(errors, axis=0, ddof=1):
    """Three-axis standard deviation of a run of 3-D errors (the paper's no-SA statistic).

    Definition used throughout AGAS: the root-sum-square of the per-axis sample standard
    deviations over the run,

        S = sqrt(s_x^2 + s_y^2 + s_z^2),  s_i = std(e_i over the run, ddof=1),

    i.e. the square root of the trace of the run's sample covariance: the standard
    deviation of the error *vector* about its run mean. Why: (a) it is the natural scalar
    spread of a vector error and what a 3-D "sigma" spec means; (b) it is consistent with
    the paper's own statement that its 30-ft guidance dead band covers "approximately
    1 sigma of the GPS errors (each axis, no SA)": 56.3 ft / sqrt(3) = 32.5 ft per axis.
    Pooling the three axes into one sample would instead give ~56.3 ft *per axis*,
    contradicting that, and the standard deviation of the error magnitude |e| is not a
    spread measure of the error itself.

    Parameters
    ----------
    errors : array_like
        Errors, m, with time along ``axis`` and the 3 components on the last axis.
    axis : int
        Time axis (not the last).
    ddof : int
        Delta degrees of freedom of the per-axis sample variance (1: unbiased).

    Returns
    -------
    float or numpy.ndarray
        ``S``, m, one per run (the shape of ``errors`` without ``axis`` and the last
        axis).
    """
    e = np.asarray(errors, dtype=float)
    if e.shape[-1] != 3:
        raise ValueError(f'errors must have 3 components on the last axis, got {e.shape}')
    s = np.sqrt(np.sum(np.var(e, axis=axis, ddof=ddof), axis=-1))
    return float(s) if np.ndim(s) == 0 else s
