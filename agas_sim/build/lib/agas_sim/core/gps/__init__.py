"""GPS position and velocity error models of the AGAS paper (pure core, no rclpy).

Three models, built by :func:`make_gps_model`:

``'sa'``
    Selective Availability on: the paper's 4th-order ARMAX transfer function driven by
    white noise [1]_, made stable by reflecting its unstable pole inside the unit circle
    (which keeps the shape of the power spectrum), scaled per axis to the measured
    standard deviations (56, 94, 69 ft in the paper's x, y, z) and sampled every
    :data:`SA_ARMAX_DT_S` seconds, linearly interpolated to the output interval.
``'no_sa'``
    Selective Availability off: the Draper P-code noise structure adapted to a C/A
    receiver (paper Table 1): per axis an exponentially correlated "accuracy" error plus
    "jitter" = a faster exponentially correlated error + uniform quantisation noise of
    standard deviation ``q / (2 sqrt 3)``.
``'perfect'``
    Zero error, for tests.

Every model is stateful, vectorised over ``n`` drops (arrays ``(n, 3)``, ENU, metres
and m/s), seeded by one :class:`numpy.random.Generator` per drop (from
:func:`agas_sim.core.streams.streams` with purpose ``'gps'``), and deterministic *per
drop*: drop ``i`` of a model built on ``[g_0, ..., g_{n-1}]`` yields bit for bit the
stream of a one-drop model built on an identically seeded ``g_i``, for any ``n``. To
make this hold with block-drawn innovations, every random number a model consumes is a
standard normal drawn in a fixed per-epoch order from the drop's own generator
(position) or from one child generator spawned from it (velocity noise); the uniform
quantisation noise is obtained from a normal by the probability integral transform
``U = Phi(Z)``. So the stream depends neither on ``n`` nor on the block length
(NumPy's ``standard_normal`` yields the same values drawn in one block or in pieces),
and no operation that may differ between SIMD and scalar code paths (``exp``,
``sin``, BLAS products) touches the random arrays.

Where the paper's value is lost (OCR of Table 1, sample interval, axis convention) the
value here is a named, documented *reconstruction*; see ``docs/sensors.md``.

Modules: :mod:`.sa` (the ARMAX model and its analysis), :mod:`.no_sa` (the Draper-style
model), :mod:`.base` (constants, the error record, buffered generation, the zero-error model),
:mod:`.statistics` (autocorrelation, correlation time, three-axis sigma). This package holds
the factory :func:`make_gps_model` and re-exports the public names.

References
----------
.. [1] S. Dellicker, R. Benney, G. Brown, "Guidance and Control for Flat-Circular
   Parachutes", J. Aircraft 38(5), 2001, section "Sensor Models" (ARMAX transfer
   function, measured SA statistics, Table 1, 50-s run), and project reference
   ``agas.md`` §2.1-2.2.
"""
from __future__ import annotations

from ..streams import stream
from .base import (DEFAULT_DT_S, FT_M, PAPER_AXIS_OF_ENU, BufferedGpsModel, GpsError,
                   PerfectGpsModel)
from .no_sa import (NO_SA_ACCURACY_SIGMA_M, NO_SA_ACCURACY_TAU_S, NO_SA_JITTER_SIGMA_M,
                    NO_SA_JITTER_TAU_S, NO_SA_QUANTISATION_M, NO_SA_RUN_S,
                    NO_SA_THREE_AXIS_SIGMA_PAPER_M, NO_SA_VELOCITY_SIGMA_MPS, NoSaGpsModel,
                    NoSaParams, expected_three_axis_sigma)
from .sa import (ARMAX_DENOMINATOR_PRINTED, ARMAX_NUMERATOR_PRINTED, DOPPLER_SIGMA_MPS,
                 SA_ARMAX_DT_S, SA_SIGMA_ENU_M, SA_SIGMA_PAPER_FT, SaGpsModel, SaParams,
                 armax_autocorrelation, armax_stable_denominator, reflect_unstable_roots)
from .statistics import autocorrelation, correlation_time_1e, three_axis_sigma

__all__ = [
    'ARMAX_DENOMINATOR_PRINTED', 'ARMAX_NUMERATOR_PRINTED', 'DEFAULT_DT_S', 'DOPPLER_SIGMA_MPS',
    'FT_M', 'GPS_KINDS', 'NO_SA_ACCURACY_SIGMA_M', 'NO_SA_ACCURACY_TAU_S',
    'NO_SA_JITTER_SIGMA_M', 'NO_SA_JITTER_TAU_S', 'NO_SA_QUANTISATION_M', 'NO_SA_RUN_S',
    'NO_SA_THREE_AXIS_SIGMA_PAPER_M', 'NO_SA_VELOCITY_SIGMA_MPS', 'PAPER_AXIS_OF_ENU',
    'SA_ARMAX_DT_S', 'SA_SIGMA_ENU_M', 'SA_SIGMA_PAPER_FT', 'BufferedGpsModel', 'GpsError',
    'NoSaGpsModel', 'NoSaParams', 'PerfectGpsModel', 'SaGpsModel', 'SaParams',
    'armax_autocorrelation', 'armax_stable_denominator', 'autocorrelation',
    'correlation_time_1e', 'expected_three_axis_sigma', 'gps_model', 'make_gps_model',
    'outage_window_ns', 'reflect_unstable_roots', 'three_axis_sigma',
]

GPS_KINDS = ('sa', 'no_sa', 'perfect')


_PARAM_CLASSES = {'sa': SaParams, 'no_sa': NoSaParams}


def make_gps_model(kind, rngs, dt=DEFAULT_DT_S, **params):
    """Build a GPS error model.

    Parameters
    ----------
    kind : {'sa', 'no_sa', 'perfect'}
        ``'sa'``: :class:`SaGpsModel` (Selective Availability on, ARMAX);
        ``'no_sa'``: :class:`NoSaGpsModel` (SA off, Draper-style, Table 1);
        ``'perfect'``: :class:`PerfectGpsModel` (zero error).
    rngs : numpy.random.Generator or sequence of them
        One generator per drop, e.g. ``streams(seeds, 'gps')``; for ``'perfect'`` it may
        be None (then pass ``n``).
    dt : float
        Output sample interval, s (default :data:`DEFAULT_DT_S` = 1 s). For ``'sa'``,
        ``armax_dt_s / dt`` must be an integer.
    **params
        Fields of :class:`SaParams` (``'sa'``) or :class:`NoSaParams` (``'no_sa'``);
        ``n`` for ``'perfect'``.

    Returns
    -------
    SaGpsModel or NoSaGpsModel or PerfectGpsModel
        Model with ``step()``, ``run(n_steps)``, ``position_sigma_m``,
        ``velocity_sigma_mps``, ``dt``, ``n``, ``kind``.

    Raises
    ------
    ValueError
        Unknown ``kind`` or parameter name (the message lists the allowed ones), or a
        parameter out of range (the message names the field and its range).
    """
    if kind not in GPS_KINDS:
        raise ValueError(f'GPS model kind {kind!r} unknown; allowed: {list(GPS_KINDS)}')
    if kind == 'perfect':
        unknown = sorted(set(params) - {'n'})
        if unknown:
            raise ValueError(f"unknown parameter(s) {unknown} for GPS model 'perfect'; "
                             "allowed: ['n']")
        return PerfectGpsModel(rngs, dt=dt, n=params.get('n'))
    p = _PARAM_CLASSES[kind](**params)
    if kind == 'sa':
        return SaGpsModel(rngs, dt=dt, params=p)
    return NoSaGpsModel(rngs, dt=dt, params=p)


def gps_model(parameters, dt: float):
    """The GPS error model of the drops whose gps_node parameters are ``parameters`` (one
    model kind), an epoch every ``dt`` s, as the node and the batch engine build it."""
    return make_gps_model(parameters[0]['model'], [stream(p['seed'], 'gps') for p in parameters],
                          dt=dt)


def outage_window_ns(p: dict) -> tuple[int, int] | None:
    """The outage window ``[start, end)`` (ns of sim time) of gps_node parameters ``p``, or
    None (``outage_start_s`` < 0: no outage)."""
    if p['outage_start_s'] < 0.0:
        return None
    start = round(p['outage_start_s'] * 1e9)
    return start, start + round(p['outage_duration_s'] * 1e9)
