"""Design and evaluation requests, shared by the ROS 2 service node and the ``agas sas`` CLI.

A request arrives as a flat mapping of fields (the ``DesignSas.srv`` request fields, or the
CLI's options), declared by the model :class:`DesignSasRequest` (type, unit, range and default
of each field); :func:`parse_request` validates it into a hashable :class:`DesignRequest`
(the node's cache key) or raises :class:`RequestError`, one line naming the field, its value
and the allowed range; :func:`run_request` runs it with the engine and returns a
JSON-friendly dict (the ``DesignSas.srv`` response fields, with the :meth:`SASResult.to_dict`
key names).  Zero options take the defaults, as in the service definition.  No ROS here.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import Field, PlainValidator, WithJsonSchema, model_validator

from .aircraft import Aircraft, FlightCondition, load_aircraft
from .models import GAIN_NAMES, ORDERS, PREFILTER_BREAK_FREQUENCY, SASGains
from .optimal_pilot import DEFAULT_TL_BOUNDS
from .pilot import TI_BOUNDS
from .problem import jacc_problem
from .quantities import (AIRSPEED, ALTITUDE, DYNAMIC_PRESSURE, KDELTA, KN, KP_BOUNDS, KQ,
                         M_ALPHA, M_DELTA, M_Q, MACH, MAX_EVALS, N_STARTS, PREFILTER_OMEGA,
                         RATE_LIMIT, TI_BOUNDS_RANGE, TL_BOUNDS, W_NZ, W_Q, Z_ALPHA, Z_DELTA,
                         Quantity, SchemaError, validate)
from .rating import RatingWeights
from .sas_search import SASResult, SearchOptions, design_sas, evaluate_sas
from .schemas import StrictModel

__all__ = ['RequestError', 'DesignSasRequest', 'DesignRequest', 'CUSTOM_FIELDS', 'GAIN_NAMES',
           'parse_request', 'run_request', 'get_aircraft', 'warm_up']

#: Request fields of a custom flight condition (used with fc = 0): (field, FlightCondition
#: attribute, quantity: unit and range).
CUSTOM_FIELDS = (
    ('u0_ft_s', 'U0', AIRSPEED),
    ('qbar_psf', 'qbar', DYNAMIC_PRESSURE),
    ('mach', 'mach', MACH),
    ('altitude_ft', 'altitude', ALTITUDE),
    ('z_alpha', 'Z_alpha', Z_ALPHA),
    ('m_alpha', 'M_alpha', M_ALPHA),
    ('m_q', 'M_q', M_Q),
    ('z_delta', 'Z_delta', Z_DELTA),
    ('m_delta', 'M_delta', M_DELTA),
)
#: Orders a request may ask for (the original order-5 loop has no SAS).
REQUEST_ORDERS = tuple(o for o in ORDERS if o != 5)

_DEFAULT_N_STARTS = 3
_DEFAULT_MAX_EVALS = SearchOptions().max_evals


class RequestError(SchemaError):
    """A malformed request; ``field`` is the offending request field, the message
    ``<field> = <value>: <rule>``."""


def _custom(quantity: Quantity) -> Quantity:
    """A custom-condition field: any finite number; ``quantity``'s range applies with fc = 0."""
    return Quantity(quantity.name, f'custom flight condition: {quantity.description} '
                                   f'({quantity.rule()} with fc = 0, else 0)', quantity.unit)


def _fc(value):
    if isinstance(value, bool) or not isinstance(value, (int, str)) or value == '':
        raise SchemaError('', 'must be an integer (a string for named conditions)', value=value)
    return 0 if value == '0' else value


def _hold(value):
    names = list(value.tolist() if hasattr(value, 'tolist') else value) \
        if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') else None
    allowed = ', '.join(GAIN_NAMES)
    if names is None or not all(isinstance(n, str) for n in names):
        raise SchemaError('', f'must be a list of gain names of {allowed}', value=value)
    for n in names:
        if n not in GAIN_NAMES:
            raise SchemaError('', f'unknown gain {n!r}; allowed {allowed}', value=names)
    if len(set(names)) != len(names):
        raise SchemaError('', 'repeated gain', value=names)
    return tuple(names)


class DesignSasRequest(StrictModel):
    """The request fields of ``agas_interfaces/srv/DesignSas`` (``/sas/design``,
    ``/sas/evaluate``; also what ``agas sas design|evaluate`` asks).

    A zero (or [0, 0]) option takes its default, as in the service definition.  With the
    validation context ``{'aircraft': Aircraft}`` the flight-condition id is checked against
    the aircraft's.
    """

    fc: Annotated[int | str, PlainValidator(_fc), WithJsonSchema(
        {'type': ['integer', 'string'], 'description': 'flight-condition id of the node\'s '
         'aircraft (JACC: 1-16); 0 = the custom condition of the fields u0_ft_s ... m_delta'})
    ] = 0
    u0_ft_s: Annotated[float, _custom(AIRSPEED)] = 0.0
    qbar_psf: Annotated[float, _custom(DYNAMIC_PRESSURE)] = 0.0
    mach: Annotated[float, _custom(MACH)] = 0.0
    altitude_ft: Annotated[float, _custom(ALTITUDE)] = 0.0
    z_alpha: Annotated[float, _custom(Z_ALPHA)] = 0.0
    m_alpha: Annotated[float, _custom(M_ALPHA)] = 0.0
    m_q: Annotated[float, _custom(M_Q)] = 0.0
    z_delta: Annotated[float, _custom(Z_DELTA)] = 0.0
    m_delta: Annotated[float, _custom(M_DELTA)] = 0.0
    order: Annotated[int, Quantity('Order', 'model order: 9 rigid, 13 with the bending modes, '
                                            '14 with the pre-filter', integer=True,
                                   choices=REQUEST_ORDERS, zero='9')] = 0
    prefilter_omega_rad_s: Annotated[float, PREFILTER_OMEGA.or_zero(
        f'{PREFILTER_BREAK_FREQUENCY:g} rad/s')] = 0.0
    evaluate: bool = Field(False, description='evaluate kq, kn, kdelta instead of optimising')
    kq: Annotated[float, KQ] = 0.0
    kn: Annotated[float, KN] = 0.0
    kdelta: Annotated[float, KDELTA] = 0.0
    hold: Annotated[tuple[str, ...], PlainValidator(_hold), WithJsonSchema(
        {'type': 'array', 'items': {'enum': list(GAIN_NAMES)}, 'uniqueItems': True,
         'description': 'design: gains held at the values of kq, kn, kdelta'})] = ()
    n_starts: Annotated[int, N_STARTS.or_zero(str(_DEFAULT_N_STARTS))] = 0
    seed: Annotated[int, Quantity('Seed', 'seed of the random starts', integer=True, ge=0,
                                  le=2 ** 32 - 1)] = 0
    max_evals: Annotated[int, MAX_EVALS.or_zero(str(_DEFAULT_MAX_EVALS))] = 0
    rate_limit_rad_s: Annotated[float, RATE_LIMIT.or_zero("the aircraft's")] = 0.0
    kp_bounds: Annotated[tuple[float, float] | None, KP_BOUNDS.or_zero(
        'automatic: the sign of M_delta, 1e-3 ... 1e3 times a reference gain')] = \
        Field((0.0, 0.0), validate_default=True)
    tl_bounds_s: Annotated[tuple[float, float] | None, TL_BOUNDS.or_zero(
        f'[{DEFAULT_TL_BOUNDS[0]:g}, {DEFAULT_TL_BOUNDS[1]:g}]')] = \
        Field((0.0, 0.0), validate_default=True)
    rating_w_q: Annotated[float, W_Q] = 0.0
    rating_w_nz: Annotated[float, W_NZ] = 0.0
    optimize_ti: bool = Field(False, description='optimise the pilot lag TI with Kp and TL '
                                                 '(thesis future work 2)')
    ti_bounds_s: Annotated[tuple[float, float] | None, TI_BOUNDS_RANGE.or_zero(
        f'[{TI_BOUNDS[0]:g}, {TI_BOUNDS[1]:g}] with optimize_ti')] = \
        Field((0.0, 0.0), validate_default=True)

    @model_validator(mode='after')
    def _combinations(self, info):
        aircraft = (info.context or {}).get('aircraft')
        if self.fc == 0:
            for name, _, quantity in CUSTOM_FIELDS:
                try:
                    quantity.check(getattr(self, name), name)
                except SchemaError as exc:
                    raise SchemaError(name, f'{exc.rule} for a custom flight condition '
                                            f'(fc = 0)', value=exc.value) from None
        else:
            if aircraft is not None and str(self.fc) not in map(str, aircraft.ids):
                raise SchemaError('fc', f'unknown flight condition of {aircraft.name}; '
                                        f'allowed {_id_range(aircraft)}, or 0 with the '
                                        f'custom fields', value=self.fc)
            for name, _, _ in CUSTOM_FIELDS:
                if getattr(self, name) != 0.0:
                    raise SchemaError(name, f'custom flight-condition fields need fc = 0 '
                                            f'(got fc = {self.fc})', value=getattr(self, name))
        if not self.evaluate and len(self.hold) == len(GAIN_NAMES):
            raise SchemaError('hold', 'holds every gain: use evaluate instead',
                              value=list(self.hold))
        if self.ti_bounds_s is not None and not self.optimize_ti:
            raise SchemaError('ti_bounds_s', 'bounds on TI need optimize_ti = true',
                              value=list(self.ti_bounds_s))
        return self


@dataclass(frozen=True)
class DesignRequest:
    """A validated request (hashable: the node caches responses by it).

    Attributes
    ----------
    aircraft : str
        Aircraft file (packaged name or path) of ``fc``.
    fc : int or str
        Flight-condition id, or ``'custom'`` with ``custom`` set.
    custom : tuple of (str, float)
        FlightCondition attributes of a custom condition (empty otherwise).
    order : int
        9, 13 or 14.
    omega_p : float
        Pre-filter break frequency, rad/s.
    evaluate : bool
        Evaluate ``gains`` instead of designing.
    gains : tuple of float
        (Kq, Kn, Kδ): evaluated, or the values of the ``hold`` gains.
    hold : tuple of str
        Gains held during a design.
    n_starts, seed, max_evals : int
    rate_limit : float or None
        rad/s (None: the aircraft's).
    kp_bounds, tl_bounds, ti_bounds : tuple of float or None
        None: the engine defaults; ``ti_bounds`` is None unless the lag is optimised.
    W_q, W_nz : float
        Extra rating weights (s², rad²/g²).
    """

    aircraft: str = 'jacc'
    fc: int | str = 1
    custom: tuple = ()
    order: int = 9
    omega_p: float = PREFILTER_BREAK_FREQUENCY
    evaluate: bool = False
    gains: tuple[float, float, float] = (0.0, 0.0, 0.0)
    hold: tuple[str, ...] = ()
    n_starts: int = _DEFAULT_N_STARTS
    seed: int = 0
    max_evals: int = _DEFAULT_MAX_EVALS
    rate_limit: float | None = None
    kp_bounds: tuple[float, float] | None = None
    tl_bounds: tuple[float, float] | None = None
    ti_bounds: tuple[float, float] | None = None
    W_q: float = 0.0
    W_nz: float = 0.0

    @property
    def mode(self) -> str:
        """``'evaluate'`` or ``'design'``."""
        return 'evaluate' if self.evaluate else 'design'


def parse_request(fields: Mapping, *, evaluate: bool | None = None,
                  aircraft: str = 'jacc') -> DesignRequest:
    """Validate request ``fields`` (``DesignSas.srv`` names) into a :class:`DesignRequest`.

    Parameters
    ----------
    fields : mapping
        Request fields (:class:`DesignSasRequest`); missing ones take the defaults (zero =
        default).
    evaluate : bool, optional
        Force evaluation (``/sas/evaluate``) or design; default: the ``evaluate`` field.
    aircraft : str
        Aircraft file whose flight conditions ``fc`` refers to.

    Returns
    -------
    DesignRequest

    Raises
    ------
    RequestError
        Naming the first offending field, its value and what is allowed.
    """
    ac = get_aircraft(aircraft)
    if evaluate is not None:
        fields = {**fields, 'evaluate': evaluate}
    r = validate(DesignSasRequest, fields, context={'aircraft': ac}, cls=RequestError)
    if r.fc == 0:
        fc: int | str = 'custom'
        custom = tuple((attr, float(getattr(r, name))) for name, attr, _ in CUSTOM_FIELDS)
    else:
        fc, custom = ac[r.fc].id, ()
    ev = r.evaluate
    ti_bounds = TI_BOUNDS if r.optimize_ti and r.ti_bounds_s is None else r.ti_bounds_s
    return DesignRequest(
        aircraft=aircraft, fc=fc, custom=custom, order=r.order or 9,
        omega_p=float(r.prefilter_omega_rad_s) or PREFILTER_BREAK_FREQUENCY, evaluate=ev,
        gains=(float(r.kq), float(r.kn), float(r.kdelta)) if (ev or r.hold) else
        (0.0, 0.0, 0.0),
        hold=tuple(sorted(r.hold, key=GAIN_NAMES.index)) if not ev else (),
        n_starts=(r.n_starts or _DEFAULT_N_STARTS) if not ev else _DEFAULT_N_STARTS,
        seed=r.seed if not ev else 0,
        max_evals=(r.max_evals or _DEFAULT_MAX_EVALS) if not ev else _DEFAULT_MAX_EVALS,
        rate_limit=float(r.rate_limit_rad_s) or None, kp_bounds=r.kp_bounds,
        tl_bounds=r.tl_bounds_s, ti_bounds=ti_bounds, W_q=float(r.rating_w_q),
        W_nz=float(r.rating_w_nz))


def _id_range(ac: Aircraft) -> str:
    ids = ac.ids
    if all(isinstance(i, int) for i in ids) and ids == list(range(ids[0], ids[-1] + 1)):
        return f'{ids[0]}-{ids[-1]}'
    return ', '.join(map(str, ids))


@functools.lru_cache(maxsize=8)
def get_aircraft(source: str) -> Aircraft:
    """The aircraft file ``source`` (packaged name or path), loaded once per process.

    Raises
    ------
    RequestError
        If it cannot be read or is malformed (field ``aircraft``).
    """
    try:
        return load_aircraft(source)
    except SchemaError as exc:
        raise RequestError('aircraft', str(exc.renamed(where='')), value=source) from None
    except (OSError, ValueError) as exc:
        raise RequestError('aircraft', str(exc), value=source) from None


def warm_up(aircraft: str = 'jacc') -> None:
    """Load ``aircraft`` (worker-process initializer: the first request is not slower)."""
    get_aircraft(aircraft)


def _flight_condition(request: DesignRequest, ac: Aircraft) -> FlightCondition:
    if request.fc != 'custom':
        return ac[request.fc]
    return FlightCondition(id='custom', **dict(request.custom))


def run_request(request: DesignRequest) -> dict:
    """Run a validated request with the engine.

    Returns
    -------
    dict
        :meth:`SASResult.to_dict` keys (``success``, ``message``, ``fc``, ``order``, ``Kq``,
        ``Kn``, ``Kdelta``, ``Kp``, ``TL``, ``TI``, ``rating``, ``rate_3sigma``, ...; the
        random-start log removed) plus ``mode`` and ``compute_time_s``.  Numerical failures
        and arguments the engine rejects are ``success = False`` with the message; never
        raises for them.
    """
    t0 = time.perf_counter()
    try:
        result = _run(request)
        out = result.to_dict()
    except ValueError as exc:
        out = SASResult(False, str(exc), fc=request.fc, order=request.order).to_dict()
    out.pop('starts', None)
    out['mode'] = request.mode
    out['compute_time_s'] = time.perf_counter() - t0
    return out


def _run(request: DesignRequest) -> SASResult:
    ac = get_aircraft(request.aircraft)
    problem = jacc_problem(_flight_condition(request, ac), aircraft=ac, order=request.order,
                           omega_p=request.omega_p, rate_limit=request.rate_limit,
                           weights=RatingWeights(W_q=request.W_q, W_nz=request.W_nz))
    pilot_kwargs = {}
    if request.kp_bounds is not None:
        pilot_kwargs['kp_bounds'] = request.kp_bounds
    if request.tl_bounds is not None:
        pilot_kwargs['tl_bounds'] = request.tl_bounds
    if request.ti_bounds is not None:
        pilot_kwargs['ti_bounds'] = request.ti_bounds
    if request.evaluate:
        return evaluate_sas(problem, SASGains(*request.gains), **pilot_kwargs)
    held = dict(zip(GAIN_NAMES, request.gains, strict=True))
    return design_sas(problem, n_starts=request.n_starts,
                      rng=np.random.default_rng(request.seed),
                      fixed={name: held[name] for name in request.hold},
                      options=SearchOptions(max_evals=request.max_evals),
                      **pilot_kwargs)
