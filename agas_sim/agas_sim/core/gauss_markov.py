"""The first-order Gauss-Markov (AR(1)) process: every coloured noise of AGAS.

    x_k = phi x_{k-1} + sigma sqrt(1 - phi^2) w_k,    phi = exp(-dt / tau),

with ``w_k`` standard normal, is the exact discretisation at step ``dt`` of the exponentially
correlated process ``dx/dt = -x / tau + white noise`` of stationary standard deviation
``sigma`` (autocorrelation ``exp(-|lag| / tau)``). AGAS uses it for the SA-off GPS accuracy and
jitter errors (paper Table 1, the Draper model), the compass's 'gaussian' noise with a
correlation time, and, along altitude (``dt`` = the level step, ``tau`` = a correlation
length), the Monte Carlo wind layers and forecast errors.

The recursion runs in :func:`agas_sim.core.kernels.linear_filter` (scipy.signal.lfilter's
direct form II transposed, compiled; ``b = [1]``, ``a = [1, -phi]``) along one axis, over all
the others. It evaluates ``phi x_{k-1} + drive w_k`` with the same roundings as the textbook
loop, so it gives the same bits, whether a series is filtered in one block or continued block
by block from its last value.
"""
from __future__ import annotations

import math

import numpy as np

from .kernels import linear_filter

__all__ = ['gauss_markov', 'gauss_markov_coefficients', 'stationary_gauss_markov']


def gauss_markov_coefficients(dt: float, tau: float, sigma=1.0):
    """``(phi, drive)`` of the process: ``phi = exp(-dt / tau)`` and ``drive = sigma
    sqrt(1 - phi^2)`` (``sigma`` a number or an array, e.g. one per axis)."""
    phi = math.exp(-dt / tau)
    return phi, sigma * math.sqrt(1.0 - phi * phi)


def gauss_markov(noise: np.ndarray, phi: float, drive, previous, axis: int = -1) -> np.ndarray:
    """The process continued from ``previous`` (the value before the first sample) over the
    standard normals ``noise`` along ``axis``; ``drive`` broadcasts against ``noise``,
    ``previous`` has the shape of ``noise`` without ``axis``."""
    zi = np.expand_dims(phi * np.asarray(previous, dtype=float), axis)
    x, _ = linear_filter([1.0], [1.0, -phi], drive * noise, zi, axis=axis)
    return x


def stationary_gauss_markov(noise: np.ndarray, phi: float, sigma=1.0,
                            axis: int = 0) -> np.ndarray:
    """The process started in its stationary distribution: ``x_0 = sigma w_0``, then the
    recursion over the rest of ``noise`` along ``axis``."""
    noise = np.moveaxis(np.asarray(noise, dtype=float), axis, 0)
    out = np.empty_like(noise)
    out[0] = sigma * noise[0]
    out[1:] = gauss_markov(noise[1:], phi, sigma * math.sqrt(1.0 - phi * phi), out[0], axis=0)
    return np.moveaxis(out, 0, axis)
