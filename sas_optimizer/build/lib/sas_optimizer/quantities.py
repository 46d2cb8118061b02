"""Input quantities declared once: each field's meaning, unit and allowed range.

A :class:`Quantity` (a real or integer number) or a :class:`Bounds` (a [lower, upper] pair)
is the single declaration of a field's range.  It is used three ways:

* as pydantic metadata, ``Annotated[float, AIRSPEED]``, on the fields of the document
  models (:mod:`sas_optimizer.schemas`, the service request): it validates the field and
  writes its JSON Schema (type, unit in the description, range);
* on the fields of the engine's frozen dataclasses, checked by :func:`check_fields` in their
  ``__post_init__``;
* directly, for function arguments: ``PREFILTER_OMEGA.check(omega_p, 'omega_p')``.

Every violation is a :class:`SchemaError` (a ``ValueError``) with a one-line message naming
the dotted field, the value and the allowed range::

    aircraft jacc.yaml: flight_conditions[3].qbar = -2.0: must be >= 0 psf

No ROS, no other sas_optimizer module: everything else imports this one.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import typing
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from pydantic import ValidationError
from pydantic_core import core_schema

__all__ = [
    'SchemaError', 'Quantity', 'Bounds', 'check_fields', 'validate', 'error_from_validation',
    'MACH', 'AIRSPEED', 'ALTITUDE', 'DYNAMIC_PRESSURE', 'Z_ALPHA', 'M_ALPHA', 'M_Q', 'Z_DELTA',
    'M_DELTA', 'OMEGA_SP', 'ZETA_SP', 'INV_T_THETA2', 'SERVO_OMEGA', 'RATE_LIMIT',
    'FILTER_OMEGA', 'ACCELEROMETER_ARM', 'Q_NOISE', 'NZ_NOISE', 'MODE_OMEGA', 'MODE_ZETA',
    'MODE_Q_SLOPE', 'MODE_NZ_DISPLACEMENT', 'PSI_COEFFICIENT', 'REFERENCE_VALUE', 'KQ', 'KN',
    'KDELTA', 'SAS_GAINS', 'N_STARTS', 'MAX_EVALS', 'PILOT_GAIN', 'PILOT_LEAD', 'PILOT_LAG',
    'PREFILTER_OMEGA', 'W_Q', 'W_NZ', 'KP_BOUNDS', 'TL_BOUNDS', 'TI_BOUNDS_RANGE',
]

_NO_VALUE = object()


def _show(value: Any) -> str:
    """A value as the messages print it (Python literals; numpy scalars and arrays as such)."""
    if hasattr(value, 'tolist'):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        inner = ', '.join(_show(v) for v in value)
        return f'[{inner}]' if isinstance(value, list) else f'({inner})'
    return repr(value)


class SchemaError(ValueError):
    """An input outside its schema: ``<where>: <field> = <value>: <rule>`` on one line.

    Attributes
    ----------
    field : str
        Dotted path of the offending field (``flight_conditions[3].qbar``; '' for the
        document itself).
    rule : str
        What is allowed (``must be >= 0 psf``).
    value : object
        The offending value (absent for a missing field or a rule on several fields).
    where : str
        The document (``aircraft jacc.yaml``; '' for a request or an argument).
    """

    def __init__(self, field: str, rule: str, *, value: Any = _NO_VALUE, where: str = ''):
        self.field, self.rule, self.where = field, rule, where
        self._value = value
        head = field if value is _NO_VALUE or not field else f'{field} = {_show(value)}'
        super().__init__(': '.join(p for p in (where, head, rule) if p))

    @property
    def value(self) -> Any:
        """The offending value, or None if the error has none."""
        return None if self._value is _NO_VALUE else self._value

    @property
    def has_value(self) -> bool:
        return self._value is not _NO_VALUE

    def renamed(self, field: str | None = None, *, where: str | None = None,
                cls: type[SchemaError] | None = None) -> SchemaError:
        """The same error with another field name, document or class (e.g. a CLI option for a
        request field)."""
        return (cls or type(self))(self.field if field is None else field, self.rule,
                                   value=self._value, where=self.where if where is None else where)


def _fmt(x: float) -> str:
    return f'{x:g}'


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


class _Spec:
    """What :class:`Quantity` and :class:`Bounds` share: the description, the request form
    (0 selects a default) and validation by ``check`` inside pydantic models."""

    def describe(self) -> str:
        """Description with unit and range (the JSON Schema description)."""
        unit = f', {self.unit}' if self.unit else ''
        return f'{self.description}{unit}; {self.rule()}'

    def or_zero(self, default: str):
        """This declaration as a request field in which 0 (or [0, 0]) selects ``default``."""
        return replace(self, zero=default)

    def __get_pydantic_core_schema__(self, source, handler):
        return core_schema.no_info_plain_validator_function(self.check)


@dataclass(frozen=True)
class Quantity(_Spec):
    """A real (or integer) input field: name, meaning, unit and allowed values.

    Parameters
    ----------
    name : str
        Short name (the JSON Schema title of a tagged value of an aircraft file).
    description : str
        Meaning of the field (the unit is added by :meth:`describe`).
    unit : str
        SI or thesis unit ('' for dimensionless).
    gt, ge, lt, le : float, optional
        Strict and non-strict bounds.
    nonzero : bool
        Zero is not allowed.
    allow_inf : bool
        ``+inf``/``-inf`` allowed where the bounds allow them (NaN never is).
    integer : bool
        An integer (a float with an integral value is accepted).
    choices : tuple of int
        Allowed values (integers).
    zero : str, optional
        Request fields: 0 is allowed and selects this default (text, e.g. ``'5 rad/s'``),
        whatever the bounds say.
    """

    name: str
    description: str
    unit: str = ''
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    nonzero: bool = False
    allow_inf: bool = False
    integer: bool = False
    choices: tuple[int, ...] = ()
    zero: str | None = None

    def _range(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(map(str, self.choices))
        low = (self.gt, '(', '>') if self.gt is not None else (self.ge, '[', '>=') \
            if self.ge is not None else None
        high = (self.lt, ')', '<') if self.lt is not None else (self.le, ']', '<=') \
            if self.le is not None else None
        kind = 'an integer' if self.integer else ''
        if low and high:
            text = f'in {low[1]}{_fmt(low[0])}, {_fmt(high[0])}{high[1]}'
            text = f'{kind} {text}' if kind else text
        elif low or high:
            bound = low or high
            text = f'{bound[2]} {_fmt(bound[0])}'
            text = f'{kind} {text}' if kind else text
        else:
            text = kind or ('a non-zero finite number' if self.nonzero else 'a finite number')
            return text + (f' ({self.unit})' if self.unit else '')
        if self.nonzero:
            text += ' and non-zero'
        return text + (f' {self.unit}' if self.unit else '')

    def rule(self) -> str:
        """The allowed values as the error messages say them (``must be > 0 ft/s``)."""
        text = f'must be {self._range()}'
        if self.allow_inf:
            text += ' (inf allowed)'
        if self.zero is not None:
            text += f' (0: {self.zero})'
        return text

    def check(self, value: Any, field: str = '', where: str = '') -> Any:
        """Return ``value`` (unchanged; numpy scalars as Python numbers) if allowed.

        Raises
        ------
        SchemaError
            Naming ``field`` (in ``where``), the value and :meth:`rule`.
        """
        if not _is_number(value):
            raise SchemaError(field, self.rule(), value=value, where=where)
        if hasattr(value, 'item'):
            value = value.item()
        x = float(value)
        bad = math.isnan(x) or (math.isinf(x) and not self.allow_inf)
        if self.zero is not None and x == 0.0:
            return value
        if self.integer and not bad:
            bad = not x.is_integer()
        if self.choices:
            bad = bad or x not in self.choices
        bad = bad or (self.gt is not None and not x > self.gt) or (
            self.ge is not None and not x >= self.ge) or (
            self.lt is not None and not x < self.lt) or (
            self.le is not None and not x <= self.le) or (self.nonzero and x == 0.0)
        if bad:
            raise SchemaError(field, self.rule(), value=value, where=where)
        return int(x) if self.integer else value

    def __get_pydantic_json_schema__(self, schema, handler) -> dict:
        out: dict = {'type': 'integer' if self.integer else 'number',
                     'description': self.describe()}
        if self.choices:
            out['enum'] = sorted(set(self.choices) | ({0} if self.zero is not None else set()))
        elif self.zero is None:
            for key, name in (('gt', 'exclusiveMinimum'), ('ge', 'minimum'),
                              ('lt', 'exclusiveMaximum'), ('le', 'maximum')):
                if getattr(self, key) is not None:
                    out[name] = getattr(self, key)
        else:   # 0 selects the default: the bounds hold for the other values only
            low = self.gt if self.gt is not None else self.ge
            if low is not None and low >= 0.0:
                out['minimum'] = 0
            if self.le is not None:
                out['maximum'] = self.le
        if self.nonzero:
            out['not'] = {'const': 0}
        return out


@dataclass(frozen=True)
class Bounds(_Spec):
    """A pair [lower, upper] of finite numbers with lower < upper (search bounds).

    Parameters
    ----------
    name, description, unit : str
        As for :class:`Quantity`.
    lower_gt, lower_ge : float, optional
        Bound on the lower value.
    same_sign : bool
        Both non-zero with the same sign.
    zero : str, optional
        Request fields: [0, 0] selects this default (validated to None).
    """

    name: str
    description: str
    unit: str = ''
    lower_gt: float | None = None
    lower_ge: float | None = None
    same_sign: bool = False
    zero: str | None = None

    def rule(self) -> str:
        text = 'must be a pair [lower, upper] of finite numbers'
        if self.unit:
            text += f' ({self.unit})'
        text += ' with lower < upper'
        if self.lower_gt is not None:
            text += f', lower > {_fmt(self.lower_gt)}'
        if self.lower_ge is not None:
            text += f', lower >= {_fmt(self.lower_ge)}'
        if self.same_sign:
            text += ', both non-zero with the same sign'
        if self.zero is not None:
            text += f' ([0, 0]: {self.zero})'
        return text

    def check(self, value: Any, field: str = '', where: str = '') -> tuple[float, float] | None:
        """Return ``(lower, upper)`` as floats (None for [0, 0] with ``zero``).

        Raises
        ------
        SchemaError
            What is wrong with the pair (``lower must be < upper`` ...) and :meth:`rule`.
        """
        def fail(why: str):
            raise SchemaError(field, why or self.rule(), value=value, where=where)
        if hasattr(value, 'tolist'):
            value = value.tolist()
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)) \
                or len(value) != 2 or not all(_is_number(v) for v in value):
            fail('')
        lo, hi = (float(v) for v in value)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            fail('')
        if self.zero is not None and lo == 0.0 and hi == 0.0:
            return None
        if not lo < hi:
            fail('lower must be < upper')
        unit = f' {self.unit}' if self.unit else ''
        if self.lower_gt is not None and not lo > self.lower_gt:
            fail(f'lower must be > {_fmt(self.lower_gt)}{unit}')
        if self.lower_ge is not None and not lo >= self.lower_ge:
            fail(f'lower must be >= {_fmt(self.lower_ge)}{unit}')
        if self.same_sign and lo * hi <= 0.0:
            fail('both bounds must be non-zero with the same sign')
        return lo, hi

    def __get_pydantic_json_schema__(self, schema, handler) -> dict:
        return {'type': 'array', 'items': {'type': 'number'}, 'minItems': 2, 'maxItems': 2,
                'description': self.describe()}


_SPECS: dict[type, tuple] = {}


def check_fields(obj: Any, prefix: str = '', *, where: str = '') -> None:
    """Check every field of dataclass ``obj`` annotated ``Annotated[..., Quantity|Bounds]``.

    ``prefix`` names the object in the dotted field (``gains`` -> ``gains.Kq``), ``where``
    the document or object the fields belong to (``flight condition 1``).

    Raises
    ------
    SchemaError
        For the first field outside its range (``<where>: <field> = <value>: <rule>``).
    """
    cls = type(obj)
    specs = _SPECS.get(cls)
    if specs is None:
        hints = typing.get_type_hints(cls, include_extras=True)
        specs = tuple((f.name, m) for f in dataclasses.fields(cls)
                      for m in getattr(hints[f.name], '__metadata__', ())
                      if isinstance(m, (Quantity, Bounds)))
        _SPECS[cls] = specs
    for name, spec in specs:
        spec.check(getattr(obj, name), f'{prefix}.{name}' if prefix else name, where)


# --------------------------------------------------------------------------------------
# pydantic errors as SchemaError
# --------------------------------------------------------------------------------------

def _path(loc: tuple) -> str:
    """``('flight_conditions', 3, 'qbar', 'value')`` -> ``flight_conditions[3].qbar`` (the
    ``value`` of a tagged number is the number's own field)."""
    if len(loc) > 1 and loc[-1] == 'value':
        loc = loc[:-1]
    out = ''
    for part in loc:
        out += f'[{part}]' if isinstance(part, int) else (f'.{part}' if out else str(part))
    return out


_RULES = {'missing': 'missing (required)', 'model_type': 'must be a mapping',
          'dict_type': 'must be a mapping', 'model_attributes_type': 'must be a mapping',
          'list_type': 'must be a list', 'string_type': 'must be a string',
          'bool_type': 'must be true or false', 'bool_parsing': 'must be true or false'}


def _one(err: dict) -> SchemaError:
    exc = (err.get('ctx') or {}).get('error')
    loc = tuple(err['loc'])
    if isinstance(exc, SchemaError):
        field = '.'.join(p for p in (_path(loc), exc.field) if p)
        return SchemaError(field, exc.rule, value=exc._value)
    kind = err['type']
    if kind in _RULES:
        rule = _RULES[kind]
    elif kind == 'literal_error':
        rule = f"must be {err['ctx']['expected']}"
    else:
        rule = err['msg'].removeprefix('Value error, ').replace('Input should', 'must')
        rule = rule[:1].lower() + rule[1:]
    value = err.get('input', _NO_VALUE)
    if kind == 'missing' or isinstance(value, Mapping):
        value = _NO_VALUE
    return SchemaError(_path(loc), rule, value=value)


def error_from_validation(exc: ValidationError, where: str = '',
                          cls: type[SchemaError] = SchemaError) -> SchemaError:
    """The first error of a pydantic ``ValidationError`` as one line (and how many more)."""
    errors = exc.errors()
    first = _one(errors[0])
    more = len(errors) - 1
    rule = first.rule + (f' (and {more} more error{"s" if more > 1 else ""})' if more else '')
    return cls(first.field, rule, value=first._value, where=where)


def validate(model, data: Any, *, where: str = '', context: dict | None = None,
             cls: type[SchemaError] = SchemaError):
    """``model.model_validate(data)``, failures as a one-line :class:`SchemaError` ``cls``."""
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        raise error_from_validation(exc, where, cls) from None


# --------------------------------------------------------------------------------------
# The quantities shared by the aircraft file, the service request and the engine
# --------------------------------------------------------------------------------------

# flight condition (thesis Table IV, eqs. 9-10, App. A)
MACH = Quantity('Mach', 'Mach number', ge=0.0)
AIRSPEED = Quantity('Airspeed', 'true airspeed U0', 'ft/s', gt=0.0)
ALTITUDE = Quantity('Altitude', 'altitude', 'ft')
DYNAMIC_PRESSURE = Quantity('DynamicPressure', 'dynamic pressure qbar', 'psf', ge=0.0)
Z_ALPHA = Quantity('ZAlpha', 'dimensional derivative Z_alpha (alpha-dot per alpha)', '1/s')
M_ALPHA = Quantity('MAlpha', 'dimensional derivative M_alpha (q-dot per alpha)', '1/s^2')
M_Q = Quantity('MQ', 'dimensional derivative M_q (pitch damping)', '1/s')
Z_DELTA = Quantity('ZDelta', 'dimensional derivative Z_delta (alpha-dot per elevator)', '1/s')
M_DELTA = Quantity('MDelta', 'dimensional derivative M_delta (elevator effectiveness; the '
                   'elevator must act on q)', '1/s^2', nonzero=True)
# short-period form of a flight condition (thesis Table II, App. A with Z_delta = 0)
OMEGA_SP = Quantity('ShortPeriodFrequency', 'short-period natural frequency', 'rad/s', gt=0.0)
ZETA_SP = Quantity('ShortPeriodDamping', 'short-period damping ratio')
INV_T_THETA2 = Quantity('InverseTTheta2', 'attitude numerator zero 1/T_theta2', '1/s',
                        gt=0.0)
# servo, sensors, bending (thesis eqs. 12-17, 30-39)
SERVO_OMEGA = Quantity('ServoFrequency', 'elevator servo break frequency (thesis 20 rad/s, '
                       'a 0.05 s lag)', 'rad/s', gt=0.0)
RATE_LIMIT = Quantity('RateLimit', 'bound on 3 sigma of the elevator rate (thesis 0.5 rad/s)',
                      'rad/s', gt=0.0)
FILTER_OMEGA = Quantity('SensorFilterFrequency', 'SAS sensor-filter break frequency omega_f '
                        '(thesis 8 rad/s)', 'rad/s', gt=0.0)
ACCELEROMETER_ARM = Quantity('AccelerometerArm', 'accelerometer distance ahead of the c.g. '
                             'L_z', 'ft')
Q_NOISE = Quantity('GyroNoise', 'intensity of the white rate-gyro noise', '(rad/s)^2 s',
                   ge=0.0)
NZ_NOISE = Quantity('AccelerometerNoise', 'intensity of the white accelerometer noise',
                    'g^2 s', ge=0.0)
MODE_OMEGA = Quantity('ModeFrequency', 'bending-mode frequency', 'rad/s', gt=0.0)
MODE_ZETA = Quantity('ModeDamping', 'bending-mode damping ratio', ge=0.0)
MODE_Q_SLOPE = Quantity('ModeSlope', 'mode slope at the rate gyro lambda', 'rad/ft')
MODE_NZ_DISPLACEMENT = Quantity('ModeDisplacement', 'relative mode displacement at the '
                                'accelerometer phi_n')
PSI_COEFFICIENT = Quantity('BendingForcing', 'bending forcing Psi / (U0 Z_delta) (thesis -4)')
REFERENCE_VALUE = Quantity('ReferenceValue', 'a published result for comparison (thesis '
                           'tables), in the unit of the quantity it names')
# SAS gains (thesis eqs. 40-45), pilot, model options
KQ = Quantity('Kq', 'pitch-rate gain Kq', 's')
KN = Quantity('Kn', 'normal-acceleration gain Kn', 'rad/g')
KDELTA = Quantity('Kdelta', 'elevator-position gain Kdelta')
#: The SAS gains by name (the fields of :class:`sas_optimizer.models.SASGains`).
SAS_GAINS = {'Kq': KQ, 'Kn': KN, 'Kdelta': KDELTA}
PILOT_GAIN = Quantity('Kp', 'pilot gain Kp', 'rad/rad')
PILOT_LEAD = Quantity('TL', 'pilot lead time constant TL', 's', ge=0.0)
PILOT_LAG = Quantity('TI', 'pilot lag time constant TI', 's', gt=0.0)
PREFILTER_OMEGA = Quantity('PrefilterFrequency', 'pre-filter break frequency omega_p of the '
                           '14th-order model', 'rad/s', gt=0.0)
W_Q = Quantity('WQ', 'weight of sigma_q^2/sigma_c^2 in the rating (thesis future work 1)',
               's^2', ge=0.0)
N_STARTS = Quantity('NStarts', 'starts of the SAS search: the local start and the global '
                    'confirmation starts (1: no confirmation)', integer=True, ge=1, le=1000)
MAX_EVALS = Quantity('MaxEvals', 'pilot optimisations per start of the SAS search',
                     integer=True, ge=1, le=10 ** 7)
W_NZ = Quantity('WNz', 'weight of sigma_nz^2/sigma_c^2 in the rating (thesis future work 1)',
                'rad^2/g^2', ge=0.0)
KP_BOUNDS = Bounds('KpBounds', 'signed bounds on the pilot gain Kp (the pilot closes the loop '
                   'in one sense)', 'rad/rad', same_sign=True)
TL_BOUNDS = Bounds('TLBounds', 'bounds on the pilot lead TL', 's', lower_ge=0.0)
TI_BOUNDS_RANGE = Bounds('TIBounds', 'bounds on the pilot lag TI', 's', lower_gt=0.0)
