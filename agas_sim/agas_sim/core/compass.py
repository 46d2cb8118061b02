"""Heading-sensor (magnetic compass / AHRS) error model of the AGAS paper (pure core).

The paper [1]_ ("Sensor Models", Fig. 12) models the heading sensor with two errors:

* a **static error (bias)**, "a uniform random variable at the start of each
  simulation", within the AHRS specification of 2 deg (KVH low-cost digital compass
  similar): drawn here once per drop by :func:`draw_compass_bias`, uniform in
  ``[-limit, +limit]`` with ``limit = 2 deg`` (the natural reading of "static error of
  2 deg"; ``agas.md`` §2.3);
* a **dynamic (noise) component** of the AHRS specification "+/-2 %", which the paper
  implements by "adding 2 % of the current heading reading".

Two modes implement the dynamic component:

``'paper'`` (literal, as written)
    ``e_dyn = f * h`` with ``f = dynamic_fraction = 0.02`` and ``h`` the current heading
    reading in degrees, ``h`` in ``[0, 360)``. Deterministic: a sawtooth in time while
    the canopy turns (0 at north, 7.2 deg just before the 360/0 wrap, where it jumps
    back), mean ``180 f = 3.6 deg`` and standard deviation ``360 f / sqrt(12) =
    2.08 deg`` over a full turn. The OCR gives no more than "Figure 12 presents a 400-s
    simulation of the heading error" (image lost); at the paper's mean turn rate of
    1.8 deg/s, 400 s are two turns, i.e. two sawtooth teeth on top of the bias under
    this reading. We adopt the lead's reading (heading in degrees, wrapped to
    ``[0, 360)``, the heading *before* errors, i.e. the true bearing) because it is the
    only one the words support; the alternatives (a heading not wrapped, growing
    without bound; the reading *after* errors, ``h = (b + bias) / (1 - f)``) change the
    error by at most ``f * bias = 0.04 deg`` or make it unbounded.
``'gaussian'`` (alternative)
    Zero-mean Gaussian noise, independent of the heading, with the same spread as the
    literal model over a full turn: ``sigma = gaussian_sigma_deg``, default
    ``360 f / sqrt(12) = 2.08 deg``. White by default; a first-order Gauss-Markov
    process when ``correlation_time_s > 0``. It has no wrap jump and no heading-
    dependent mean (the literal model's mean 3.6 deg acts as a second bias that depends
    on where "north" is, which no physical sensor does).

Bearings are degrees clockwise from north in ``[0, 360)``, what a compass reports;
convert to REP-103 ENU yaw with :func:`agas_sim.core.frames.bearing_deg_to_enu_yaw`.
Declination is taken as zero (the sensor is assumed to report true bearing, as an AHRS
with the local declination configured does).

References
----------
.. [1] S. Dellicker, R. Benney, G. Brown, "Guidance and Control for Flat-Circular
   Parachutes", J. Aircraft 38(5), 2001, section "Sensor Models", Fig. 12; project
   reference ``agas.md`` §2.3.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np

from .frames import wrap_bearing_deg
from .gauss_markov import gauss_markov, gauss_markov_coefficients, stationary_gauss_markov
from .schema_tools import StrictModel, quantity, validate
from .streams import as_generators, stream

__all__ = [
    'COMPASS_BIAS_LIMIT_DEG',
    'COMPASS_DYNAMIC_FRACTION',
    'COMPASS_MODES',
    'CompassModel',
    'CompassParams',
    'compass_model',
    'draw_compass_bias',
]

#: Static-error limit, deg: AHRS specification "static error of 2 deg" (+/-1 deg with
#: velocity aiding; not modelled). Paper value; uniform distribution per the paper.
COMPASS_BIAS_LIMIT_DEG = 2.0

#: Dynamic component, fraction of the heading reading: "+/-2 %". Paper value.
COMPASS_DYNAMIC_FRACTION = 0.02

COMPASS_MODES = ('paper', 'gaussian')

#: Normals drawn per block and drop (block length never changes the values).
_BLOCK = 1024


class CompassParams(StrictModel):
    """Parameters of :class:`CompassModel` (what the compass node's parameters mirror)."""

    mode: Literal[COMPASS_MODES] = quantity('paper', "dynamic error: 'paper' (literal: + "
                                            "dynamic_fraction x the bearing in deg) or "
                                            "'gaussian' (zero-mean noise of the same spread)")
    dynamic_fraction: float = quantity(COMPASS_DYNAMIC_FRACTION, "dynamic error fraction f "
                                       "('paper': f x bearing; 'gaussian': sigma 360 f / "
                                       "sqrt(12) deg; paper: 2 %)", '', ge=0.0, le=0.5)
    gaussian_sigma_deg: float | None = quantity(None, "sigma of mode 'gaussian' (null: "
                                                '360 f / sqrt(12))', 'deg', ge=0.0)
    correlation_time_s: float = quantity(0.0, "correlation time of the 'gaussian' noise "
                                         '(0: white)', 's', ge=0.0)
    dt: float = quantity(1.0, 'interval between measurements (for the correlation)', 's',
                         gt=0.0)
    bias_limit_deg: float = quantity(COMPASS_BIAS_LIMIT_DEG, 'limit of the static-bias '
                                     'distribution (enters the nominal heading sigma; paper: '
                                     'AHRS static error 2 deg)', 'deg', ge=0.0, le=30.0)


def draw_compass_bias(rng, limit_deg=COMPASS_BIAS_LIMIT_DEG):
    """Draw the static compass bias of one or several drops, uniform in ``[-limit, +limit]``.

    Use the drop's ``'scenario'`` stream (:func:`agas_sim.core.streams.stream`) when a
    scenario does not fix the bias (paper: "set as a uniform random variable at the
    start of each simulation").

    Parameters
    ----------
    rng : numpy.random.Generator or sequence of them
        One generator (-> float) or one per drop (-> array ``(n,)``); one
        ``uniform`` draw from each.
    limit_deg : float
        Half-width of the distribution, deg (>= 0); default
        :data:`COMPASS_BIAS_LIMIT_DEG` = 2.

    Returns
    -------
    float or numpy.ndarray
        Bias(es), deg.
    """
    try:
        lim = float(limit_deg)
    except (TypeError, ValueError):
        raise ValueError(f'limit_deg must be a number >= 0, got {limit_deg!r}') from None
    if not (math.isfinite(lim) and lim >= 0.0):
        raise ValueError(f'limit_deg must be finite and >= 0, got {limit_deg!r}')
    if isinstance(rng, np.random.Generator):
        return float(rng.uniform(-lim, lim))
    gens = as_generators(rng)
    return np.array([g.uniform(-lim, lim) for g in gens])


class CompassModel:
    """Compass (heading) error model: static bias + dynamic component (paper, Fig. 12).

    ``measured = wrap360(true + bias + e_dyn)`` per drop, with ``e_dyn`` from ``mode``
    (see the module docstring).

    Parameters
    ----------
    rngs : numpy.random.Generator, sequence of them, or None
        One generator per drop (``streams(seeds, 'compass')``). Mode ``'paper'`` draws
        nothing and accepts None (``n`` then comes from ``bias_deg``). Mode
        ``'gaussian'`` draws, per drop and in order: one normal for the initial state if
        ``correlation_time_s > 0``, then one normal per :meth:`measure` call.
    bias_deg : float or array_like
        Static bias per drop, deg (scalar or ``(n,)``); e.g. from
        :func:`draw_compass_bias`.
    mode : {'paper', 'gaussian'}
        Dynamic-error model.
    dynamic_fraction : float
        ``f`` of mode ``'paper'`` (and of the default gaussian sigma), in ``[0, 0.5]``;
        default 0.02.
    gaussian_sigma_deg : float, optional
        Sigma of mode ``'gaussian'``, deg (>= 0); default ``360 f / sqrt(12)``.
    correlation_time_s : float
        Correlation time of the gaussian noise, s (>= 0; 0 = white, the default).
    dt : float
        Interval between :meth:`measure` calls, s (> 0), used only when
        ``correlation_time_s > 0``; default 1 s.
    bias_limit_deg : float
        Limit of the bias *distribution*, deg, in ``[0, 30]``, used only for the nominal
        :attr:`heading_sigma_deg`; default 2.

    Raises
    ------
    ValueError
        Naming the field and its allowed values or range (:class:`CompassParams`).
    """

    def __init__(self, rngs, bias_deg, mode='paper', dynamic_fraction=COMPASS_DYNAMIC_FRACTION,
                 gaussian_sigma_deg=None, correlation_time_s=0.0, dt=1.0,
                 bias_limit_deg=COMPASS_BIAS_LIMIT_DEG):
        p = validate(CompassParams, dict(
            mode=mode, dynamic_fraction=dynamic_fraction, gaussian_sigma_deg=gaussian_sigma_deg,
            correlation_time_s=correlation_time_s, dt=dt, bias_limit_deg=bias_limit_deg),
            ValueError, root='CompassModel')
        self.mode = p.mode
        self.dynamic_fraction = p.dynamic_fraction
        self.dt = p.dt
        self.correlation_time_s = p.correlation_time_s
        self.bias_limit_deg = p.bias_limit_deg
        self.gaussian_sigma_deg = (360.0 * p.dynamic_fraction / math.sqrt(12.0)
                                   if p.gaussian_sigma_deg is None else p.gaussian_sigma_deg)

        bias = np.asarray(bias_deg, dtype=float)
        if bias.ndim > 1 or not np.all(np.isfinite(bias)):
            raise ValueError(f'bias_deg must be a finite number or a 1-D array (n,), got '
                             f'{bias_deg!r}')
        if rngs is None:
            if mode == 'gaussian':
                raise ValueError("rngs is required for mode 'gaussian' (one generator per drop)")
            self._gens = None
            self.n = 1 if bias.ndim == 0 else bias.shape[0]
        else:
            self._gens = as_generators(rngs)
            self.n = len(self._gens)
        if bias.ndim == 1 and bias.shape[0] != self.n:
            raise ValueError(f'bias_deg has {bias.shape[0]} values for {self.n} drops')
        self.bias_deg = np.broadcast_to(bias, (self.n,)).copy()

        self._phi = self._drive = 0.0
        if self.correlation_time_s > 0.0:
            self._phi, self._drive = gauss_markov_coefficients(
                self.dt, self.correlation_time_s, self.gaussian_sigma_deg)
        self._errors = np.zeros((self.n, 0))   # dynamic errors of the 'gaussian' mode, deg
        self._i = 0
        self._last = None                      # the error before self._errors (correlated)

    # --- random numbers -------------------------------------------------------------
    def _next_errors(self):
        """The next dynamic errors of mode 'gaussian' (n,), deg. Normals are drawn per drop in
        blocks of :data:`_BLOCK`; a correlated process starts stationary on the first one."""
        if self._i >= self._errors.shape[1]:
            z = np.stack([g.standard_normal(_BLOCK) for g in self._gens])
            sigma = self.gaussian_sigma_deg
            if self._phi == 0.0:
                self._errors = sigma * z
            elif self._last is None:
                x = stationary_gauss_markov(z, self._phi, sigma, axis=1)
                self._errors = x[:, 1:]
            else:
                self._errors = gauss_markov(z, self._phi, self._drive, self._last, axis=1)
            self._last = self._errors[:, -1]
            self._i = 0
        e = self._errors[:, self._i]
        self._i += 1
        return e

    # --- public API -----------------------------------------------------------------
    @property
    def dynamic_sigma_deg(self):
        """Standard deviation of the dynamic error, deg.

        ``'paper'``: ``360 f / sqrt(12)`` over a full turn (uniform heading);
        ``'gaussian'``: ``gaussian_sigma_deg``.
        """
        if self.mode == 'paper':
            return 360.0 * self.dynamic_fraction / math.sqrt(12.0)
        return self.gaussian_sigma_deg

    @property
    def dynamic_mean_deg(self):
        """Mean of the dynamic error over a full turn, deg (``180 f`` in ``'paper'``, else 0)."""
        return 180.0 * self.dynamic_fraction if self.mode == 'paper' else 0.0

    @property
    def heading_sigma_deg(self):
        """Nominal RMS heading error about the truth, deg, for covariance / filter tuning.

        ``sqrt(limit^2 / 3 + mean_dyn^2 + sigma_dyn^2)``: uniform bias in
        ``[-bias_limit_deg, +bias_limit_deg]`` plus the dynamic error over a full turn
        (paper mode: 4.31 deg; gaussian mode: 2.38 deg with the defaults).
        """
        return math.sqrt(self.bias_limit_deg ** 2 / 3.0 + self.dynamic_mean_deg ** 2
                         + self.dynamic_sigma_deg ** 2)

    @property
    def heading_sigma_rad(self):
        """:attr:`heading_sigma_deg` in rad (for an ENU-yaw covariance)."""
        return math.radians(self.heading_sigma_deg)

    def measure(self, true_bearing_deg):
        """Measured bearing for the current true bearing (one epoch).

        Parameters
        ----------
        true_bearing_deg : float or array_like
            True bearing per drop, deg clockwise from north (scalar or ``(n,)``; any
            range).

        Returns
        -------
        numpy.ndarray
            Measured bearing per drop, deg, ``(n,)``, in ``[0, 360)``.
        """
        b = np.asarray(true_bearing_deg, dtype=float)
        if b.ndim > 1 or (b.ndim == 1 and b.shape[0] != self.n):
            raise ValueError(f'true_bearing_deg must be a number or shape ({self.n},), '
                             f'got shape {b.shape}')
        b = np.broadcast_to(wrap_bearing_deg(b), (self.n,))
        dyn = self.dynamic_fraction * b if self.mode == 'paper' else self._next_errors()
        return wrap_bearing_deg(b + self.bias_deg + dyn)

    def __repr__(self):
        return f'CompassModel(n={self.n}, mode={self.mode!r})'


def compass_model(parameters, dt: float) -> CompassModel:
    """The compass of the drops whose compass_node parameters are ``parameters`` (sharing mode,
    dynamic fraction and bias limit), measuring every ``dt`` s, as the node and the batch
    engine build it. Mode 'perfect': no bias, no dynamic error, zero nominal sigma, no draws."""
    p = parameters[0]
    if p['mode'] == 'perfect':
        return CompassModel(None, np.zeros(len(parameters)), mode='paper', dynamic_fraction=0.0,
                            bias_limit_deg=0.0, dt=dt)
    return CompassModel([stream(q['seed'], 'compass') for q in parameters],
                        np.array([q['bias_deg'] for q in parameters], dtype=float),
                        mode=p['mode'], dynamic_fraction=p['dynamic_fraction'], dt=dt,
                        bias_limit_deg=p['bias_limit_deg'])


def bias_jump(parameters) -> tuple[np.ndarray, np.ndarray] | None:
    """The compass-bias jump fault (``faults.compass_bias_jump``) of the drops whose
    compass_node parameters are ``parameters``: (start s (n,), size deg (n,)), start -1 for a
    drop without one; None if no drop has one."""
    start = np.array([float(q.get('bias_jump_start_s', -1.0)) for q in parameters])
    if (start < 0.0).all():
        return None
    return start, np.array([float(q.get('bias_jump_deg', 0.0)) for q in parameters])


def with_bias_jump(bearing_deg: np.ndarray, jump, t_s: float) -> np.ndarray:
    """Measured bearings (n,) deg with the bias jump ``jump`` (:func:`bias_jump`) added from
    its start on: a step in the static error at sim time ``t_s``; unchanged without one."""
    if jump is None:
        return bearing_deg
    start, size = jump
    return wrap_bearing_deg(bearing_deg + np.where((start >= 0.0) & (t_s >= start), size, 0.0))
