"""Aircraft data for Pitch Paper Pilot: flight conditions, actuator, sensors, bending modes.

Models are plain data (frozen dataclasses whose fields carry the unit and range of
:mod:`sas_optimizer.quantities`); the closed-loop builders in :mod:`sas_optimizer.models`
turn them into state-space matrices.  Data files are YAML (``sas_optimizer/data/*.yaml``,
format :class:`sas_optimizer.schemas.AircraftFile`) in which every number carries a
provenance tag (``seed``, ``seed-fix``, ``reconstructed``; see :mod:`sas_optimizer.schemas`).

Units follow the thesis: ft, ft/s, lbf/ft^2 (psf), rad, s, g.  Stability
derivatives are dimensional, in the body-axis short-period form of thesis
eqs. 9-10 (Zα, Zδ in 1/s; Mα, Mδ in 1/s^2; Mq in 1/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Annotated, Mapping

import yaml

from .quantities import (ACCELEROMETER_ARM, AIRSPEED, ALTITUDE, DYNAMIC_PRESSURE,
                         FILTER_OMEGA, INV_T_THETA2, M_ALPHA, M_DELTA, M_Q, MACH,
                         MODE_NZ_DISPLACEMENT, MODE_OMEGA, MODE_Q_SLOPE, MODE_ZETA, NZ_NOISE,
                         OMEGA_SP, PSI_COEFFICIENT, Q_NOISE, RATE_LIMIT, SERVO_OMEGA, Z_ALPHA,
                         Z_DELTA, ZETA_SP, SchemaError, check_fields, validate)
from .schemas import SCHEMA, TAGS, AircraftFile, FlightConditionEntry, TaggedValue

__all__ = [
    'TAGS', 'SCHEMA', 'Provenance', 'FlightCondition', 'Actuator', 'Sensors', 'BendingMode',
    'Bending', 'AircraftSystems', 'Aircraft', 'AircraftFileError',
    'flight_condition_from_short_period', 'load_aircraft', 'load_jacc', 'load_f8', 'data_path',
]

_DERIVATIVES = ('Z_alpha', 'M_alpha', 'M_q', 'Z_delta', 'M_delta')
# the libyaml-backed safe loader when available (the JACC file loads ~10x faster)
_YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


@dataclass(frozen=True)
class Provenance:
    """Where a data value comes from.

    Parameters
    ----------
    tag : {'seed', 'seed-fix', 'reconstructed'}
        See the module docstring.
    note : str
        Reason for a fix, or the reconstruction method.
    """

    tag: str
    note: str = ''

    def __post_init__(self):
        if self.tag not in TAGS:
            raise SchemaError('provenance.tag', f'must be one of {", ".join(TAGS)}',
                              value=self.tag)


@dataclass(frozen=True)
class FlightCondition:
    """One flight condition: speed, dynamic pressure and short-period derivatives.

    The rigid short period is thesis eqs. 9-10 (App. A eqs. 22-24)::

        α̇ = Zα α + q + Zδ δe,      q̇ = Mα α + Mq q + Mδ δe

    Parameters
    ----------
    id : int or str
        Flight-condition number (JACC Table IV) or case name (F-8 Table II).
    mach : float
        Mach number, >= 0.
    U0 : float
        True airspeed, ft/s, > 0.
    altitude : float
        Altitude, ft.
    qbar : float
        Dynamic pressure, lbf/ft^2, >= 0.
    Z_alpha, M_alpha, M_q, Z_delta, M_delta : float
        Dimensional derivatives (1/s, 1/s^2, 1/s, 1/s, 1/s^2).  M_delta must be non-zero.
    provenance : mapping of str to Provenance
        Per-field provenance (keys are field names, or ``reference.<key>``).
    reference : mapping of str to float
        Published results for this condition (e.g. thesis Table VI gains), for comparison.
    """

    id: int | str
    mach: Annotated[float, MACH]
    U0: Annotated[float, AIRSPEED]
    altitude: Annotated[float, ALTITUDE]
    qbar: Annotated[float, DYNAMIC_PRESSURE]
    Z_alpha: Annotated[float, Z_ALPHA]
    M_alpha: Annotated[float, M_ALPHA]
    M_q: Annotated[float, M_Q]
    Z_delta: Annotated[float, Z_DELTA]
    M_delta: Annotated[float, M_DELTA]
    provenance: Mapping[str, Provenance] = field(default_factory=dict, compare=False,
                                                 repr=False)
    reference: Mapping[str, float] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        if isinstance(self.id, bool) or not isinstance(self.id, (int, str)):
            raise SchemaError('flight condition id', 'must be an int or a str', value=self.id)
        check_fields(self, where=f'flight condition {self.id}')

    # Derived quantities (thesis App. A, eqs. 27-29) ------------------------------
    @property
    def M_w(self) -> float:
        """Mw = Mα / U0, 1/(ft s)."""
        return self.M_alpha / self.U0

    @property
    def Z_w(self) -> float:
        """Zw = Zα, 1/s."""
        return self.Z_alpha

    @property
    def Z_delta_prime(self) -> float:
        """Zδ' = U0 Zδ, ft/s^2 per rad."""
        return self.U0 * self.Z_delta

    @property
    def omega_sp(self) -> float:
        """Short-period natural frequency, rad/s: ω² = Zα Mq − Mα (NaN if not oscillatory)."""
        w2 = self.Z_alpha * self.M_q - self.M_alpha
        return math.sqrt(w2) if w2 > 0 else math.nan

    @property
    def zeta_sp(self) -> float:
        """Short-period damping ratio: 2ζω = −(Zα + Mq)."""
        return -(self.Z_alpha + self.M_q) / (2.0 * self.omega_sp)

    @property
    def inv_T_theta2(self) -> float:
        """Attitude numerator zero 1/Tθ2 = Zδ Mα/Mδ − Zα, 1/s (θ/δe zero)."""
        return self.Z_delta * self.M_alpha / self.M_delta - self.Z_alpha

    def with_derivatives(self, **derivatives: float) -> 'FlightCondition':
        """Return a copy with some derivatives replaced (validated)."""
        unknown = sorted(set(derivatives) - set(_DERIVATIVES))
        if unknown:
            raise SchemaError(f'derivatives.{unknown[0]}',
                              f'unknown derivative; allowed: {", ".join(_DERIVATIVES)}')
        return replace(self, **derivatives)


def flight_condition_from_short_period(id: int | str, omega_sp: float, zeta_sp: float,
                                       inv_T_theta2: float, M_delta: float, U0: float,
                                       mach: float = 0.0, altitude: float = 0.0,
                                       qbar: float = 0.0, **kwargs) -> FlightCondition:
    """Flight condition from short-period parameters, with Zδ = 0.

    With Zδ = 0 the pitch-attitude transfer function is
    θ/δe = Mδ (s + 1/Tθ2) / (s (s² + 2ζω s + ω²)), so (thesis §A, eqs. 22-24)::

        Zα = −1/Tθ2,   Mq = −2ζω + 1/Tθ2,   Mα = Zα Mq − ω²

    Parameters
    ----------
    omega_sp : float
        Short-period frequency, rad/s, > 0.
    zeta_sp : float
        Short-period damping ratio.
    inv_T_theta2 : float
        1/Tθ2, 1/s, > 0.
    M_delta : float
        Elevator effectiveness, 1/s^2 (only scales the pilot gain in a pure pitch loop).
    U0 : float
        Airspeed, ft/s (only enters n_z).
    **kwargs
        Passed to :class:`FlightCondition` (``provenance``, ``reference``).
    """
    w = OMEGA_SP.check(omega_sp, 'omega_sp')
    z = ZETA_SP.check(zeta_sp, 'zeta_sp')
    inv_t = INV_T_THETA2.check(inv_T_theta2, 'inv_T_theta2')
    z_alpha = -inv_t
    m_q = -2.0 * z * w + inv_t
    return FlightCondition(id=id, mach=mach, U0=U0, altitude=altitude, qbar=qbar,
                           Z_alpha=z_alpha, M_alpha=z_alpha * m_q - w * w, M_q=m_q,
                           Z_delta=0.0, M_delta=M_delta, **kwargs)


@dataclass(frozen=True)
class Actuator:
    """Elevator servo, thesis eqs. 17 and 30: δ̇e = −ω δe + ω δε.

    Parameters
    ----------
    omega : float
        Break frequency, rad/s (20 rad/s, i.e. a 0.05 s lag, in the thesis).
    rate_limit : float
        Limit on 3σ(δ̇e), rad/s (0.5 rad/s in the thesis SAS optimisation).
    """

    omega: Annotated[float, SERVO_OMEGA] = 20.0
    rate_limit: Annotated[float, RATE_LIMIT] = 0.5

    def __post_init__(self):
        check_fields(self, 'actuator')


@dataclass(frozen=True)
class Sensors:
    """Pitch-rate gyro and accelerometer, thesis eqs. 15-16, 31-34.

    Parameters
    ----------
    filter_omega : float
        SAS sensor-filter break frequency ωf, rad/s (8 rad/s, after Sherrard).
    L_z : float
        Accelerometer distance ahead of the c.g., ft.
    q_noise : float
        Intensity of the white rate-gyro noise qn, (rad/s)^2 s (thesis E(qn²) = 0.0005²).
    nz_noise : float
        Intensity of the white accelerometer noise nzn, g^2 s (thesis E(nzn²) = 0.01²).
    """

    filter_omega: Annotated[float, FILTER_OMEGA] = 8.0
    L_z: Annotated[float, ACCELEROMETER_ARM] = 10.0
    q_noise: Annotated[float, Q_NOISE] = 0.0005 ** 2
    nz_noise: Annotated[float, NZ_NOISE] = 0.01 ** 2

    def __post_init__(self):
        check_fields(self, 'sensors')


@dataclass(frozen=True)
class BendingMode:
    """One structural bending mode, thesis eqs. 12-16, 35-39.

    ξ̈ + 2ζω ξ̇ + ω² ξ = Ψ δe (ξ in ft); seen by the gyro as −λ ξ̇ and by the
    accelerometer as φn ξ̈ / g.

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Mode damping ratio.
    q_slope : float
        λ, mode slope at the gyro, rad/ft.
    nz_displacement : float
        φn, relative displacement at the accelerometer (dimensionless).
    """

    omega: Annotated[float, MODE_OMEGA]
    zeta: Annotated[float, MODE_ZETA]
    q_slope: Annotated[float, MODE_Q_SLOPE]
    nz_displacement: Annotated[float, MODE_NZ_DISPLACEMENT]

    def __post_init__(self):
        check_fields(self, 'bending')


@dataclass(frozen=True)
class Bending:
    """The bending modes and their forcing Ψ = psi_coefficient · U0 · Zδ (thesis: −4).

    Parameters
    ----------
    modes : tuple of BendingMode
    psi_coefficient : float
        Ψ / (U0 Zδ), dimensionless (thesis eqs. 12-14: Ψ = −4 U0 Zδ, ft/s^2 per rad).
    """

    modes: tuple[BendingMode, ...]
    psi_coefficient: Annotated[float, PSI_COEFFICIENT] = -4.0

    def __post_init__(self):
        if len(self.modes) == 0:
            raise SchemaError('bending.modes', 'must contain at least one mode')
        check_fields(self, 'bending')


@dataclass(frozen=True)
class AircraftSystems:
    """Everything of an aircraft except the flight condition: actuator, sensors, bending."""

    actuator: Actuator | None = None
    sensors: Sensors | None = None
    bending: Bending | None = None


@dataclass(frozen=True)
class Aircraft:
    """An aircraft file: flight conditions plus systems, with provenance.

    Index it by flight-condition id: ``aircraft[1]`` or ``aircraft['PA']``.
    """

    name: str
    flight_conditions: tuple[FlightCondition, ...]
    systems: AircraftSystems = AircraftSystems()
    source: str = field(default='', repr=False)
    provenance: Mapping[str, Provenance] = field(default_factory=dict, compare=False,
                                                 repr=False)
    notes: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __getitem__(self, fc_id: int | str) -> FlightCondition:
        for fc in self.flight_conditions:
            if fc.id == fc_id or str(fc.id) == str(fc_id):
                return fc
        ids = [fc.id for fc in self.flight_conditions]
        raise KeyError(f'flight condition {fc_id!r} not in {self.name} (ids: {ids})')

    @property
    def ids(self) -> list[int | str]:
        """Flight-condition ids in file order."""
        return [fc.id for fc in self.flight_conditions]


# --------------------------------------------------------------------------------------
# Loading: YAML -> schemas.AircraftFile -> Aircraft
# --------------------------------------------------------------------------------------

def data_path(name: str):
    """Path (a :mod:`importlib.resources` traversable) of a packaged data file."""
    return resources.files('sas_optimizer') / 'data' / name


class AircraftFileError(SchemaError):
    """A malformed aircraft file: ``aircraft <file>: <field> = <value>: <rule>``."""


def _values(section, prefix: str, notes: Mapping[str, str], prov: dict) -> dict[str, float]:
    """The tagged values of a schema section as {field: value}, provenance into ``prov``."""
    out = {}
    for name in type(section).model_fields:
        tv = getattr(section, name)
        if isinstance(tv, TaggedValue):
            out[name] = tv.value
            prov[f'{prefix}{name}'] = Provenance(tv.tag, notes.get(tv.note, tv.note))
    return out


def _flight_condition(entry: FlightConditionEntry, notes: Mapping[str, str]) -> FlightCondition:
    prov: dict[str, Provenance] = {}
    scalars = _values(entry, '', notes, prov)
    reference = {}
    for key, tv in (entry.reference or {}).items():
        reference[key] = tv.value
        prov[f'reference.{key}'] = Provenance(tv.tag, notes.get(tv.note, tv.note))
    if entry.derivatives is not None:
        derivs = _values(entry.derivatives, '', notes, prov)
        return FlightCondition(id=entry.id, **scalars, **derivs, provenance=prov,
                               reference=reference)
    sp = _values(entry.short_period, '', notes, prov)
    derived = Provenance('reconstructed', 'derived from (omega_sp, zeta_sp, inv_T_theta2) '
                                          'with Z_delta = 0')
    for name in ('Z_alpha', 'M_alpha', 'M_q', 'Z_delta'):
        prov[name] = derived
    return flight_condition_from_short_period(entry.id, **sp, **scalars, provenance=prov,
                                              reference=reference)


def _aircraft(doc: AircraftFile, label: str) -> Aircraft:
    notes = dict(doc.notes or {})
    prov: dict[str, Provenance] = {}
    actuator = sensors = bending = None
    if doc.actuator is not None:
        actuator = Actuator(**_values(doc.actuator, 'actuator.', notes, prov))
    if doc.sensors is not None:
        sensors = Sensors(**_values(doc.sensors, 'sensors.', notes, prov))
    if doc.bending is not None:
        modes = tuple(BendingMode(**_values(m, f'bending.modes[{i}].', notes, prov))
                      for i, m in enumerate(doc.bending.modes))
        bending = Bending(modes, **_values(doc.bending, 'bending.', notes, prov))
    return Aircraft(name=label if doc.name is None else doc.name, flight_conditions=tuple(
                        _flight_condition(fc, notes) for fc in doc.flight_conditions),
                    systems=AircraftSystems(actuator, sensors, bending), source=doc.source,
                    provenance=prov, notes=notes)


def load_aircraft(source: str | Path) -> Aircraft:
    """Load and validate an aircraft file.

    Parameters
    ----------
    source : str or Path
        A file path, or the name of a packaged file (``'jacc'``,
        ``'f8_powered_approach'``, with or without ``.yaml``).

    Returns
    -------
    Aircraft

    Raises
    ------
    AircraftFileError
        (a ``ValueError``) If the file is malformed: one line naming the file, the dotted
        field, the value and the allowed range.
    FileNotFoundError
        If no such file exists.
    """
    path = Path(source)
    if path.exists():
        text, where = path.read_text(), str(path)
    else:
        name = str(source) if str(source).endswith('.yaml') else f'{source}.yaml'
        res = data_path(name)
        if not res.is_file():
            raise FileNotFoundError(f'no aircraft file {source!r} (not a path, not packaged)')
        text, where = res.read_text(), name
    try:
        doc = yaml.load(text, Loader=_YAML_LOADER)
    except yaml.YAMLError as exc:
        problem = ' '.join(str(exc).split())
        raise AircraftFileError('', f'not valid YAML ({problem})',
                                where=f'aircraft {where}') from None
    return _aircraft(validate(AircraftFile, doc, where=f'aircraft {where}',
                              cls=AircraftFileError), where)


def load_jacc() -> Aircraft:
    """The JACC 1970 Design Challenge aircraft (16 flight conditions, Table IV)."""
    return load_aircraft('jacc')


def load_f8() -> Aircraft:
    """The Navy variable-stability F-8, powered-approach cases (thesis Table II)."""
    return load_aircraft('f8_powered_approach')
