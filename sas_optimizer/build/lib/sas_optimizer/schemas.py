"""Schema of the aircraft file (pydantic v2): the YAML format of ``sas_optimizer/data/*.yaml``
and of ``agas sas design --aircraft FILE``.

:class:`AircraftFile` is the whole document.  Every number is a *tagged value*
``{value, tag, note}``: the value with its unit and range (the shared declarations of
:mod:`sas_optimizer.quantities`), and where it comes from:

``seed``
    legible in the thesis OCR (Denaro & Greenleaf, AFIT GGC/EE/73-3, 1972);
``seed-fix``
    a thesis value with an obvious OCR slip corrected (the note says which);
``reconstructed``
    not recoverable from the thesis; the note gives the method.

A note that is a key of the document's ``notes`` is expanded by the loader
(:func:`sas_optimizer.aircraft.load_aircraft`).  Units follow the thesis: ft, ft/s, psf, rad,
s, g.  ``AircraftFile.model_json_schema()`` is the JSON Schema that editors use
(``docs/schemas/aircraft.schema.json``; ``agas schema aircraft`` prints it); a YAML file
starting with ``# yaml-language-server: $schema=<path to it>`` is checked as it is typed.
"""

from __future__ import annotations

from functools import cache
from typing import Annotated, Any, Literal

from pydantic import (BaseModel, ConfigDict, Field, PlainValidator, WithJsonSchema,
                      create_model, model_validator)

from . import quantities as q
from .quantities import Quantity, SchemaError

__all__ = ['SCHEMA', 'TAGS', 'TaggedValue', 'tagged', 'Derivatives', 'ShortPeriod',
           'FlightConditionEntry', 'ActuatorEntry', 'SensorsEntry', 'BendingModeEntry',
           'BendingEntry', 'AircraftFile', 'StrictModel']

#: Schema identifier of the ``schema`` key of an aircraft file.
SCHEMA = 'sas_optimizer/aircraft/1'
#: Allowed provenance tags of a value.
TAGS = ('seed', 'seed-fix', 'reconstructed')


class StrictModel(BaseModel):
    """A document section: unknown keys are errors that list the allowed ones."""

    model_config = ConfigDict(extra='forbid', frozen=True, populate_by_name=True)

    @model_validator(mode='before')
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict):
            allowed = [f.alias or name for name, f in cls.model_fields.items()]
            unknown = [k for k in data if k not in allowed and k not in cls.model_fields]
            if unknown:
                raise SchemaError(str(unknown[0]), f"unknown key; allowed: {', '.join(allowed)}",
                                  value=data[unknown[0]])
        return data


class TaggedValue(StrictModel):
    """A number with its provenance tag (the base of every :func:`tagged` model)."""

    @model_validator(mode='after')
    def _needs_note(self):
        if self.tag != 'seed' and not self.note:
            raise SchemaError('note', f'a {self.tag!r} value needs a note')
        return self


@cache
def tagged(quantity: Quantity) -> type[TaggedValue]:
    """The tagged-value model of ``quantity`` (its JSON Schema title is ``quantity.name``)."""
    return create_model(
        quantity.name, __base__=TaggedValue,
        __doc__=f'{quantity.description}, with its provenance',
        value=(Annotated[float, quantity], Field(description=quantity.describe())),
        tag=(Literal[TAGS], Field(description='provenance: seed (legible in the thesis), '
                                              'seed-fix (an OCR slip corrected), '
                                              'reconstructed (the note gives the method)')),
        note=(str, Field('', description='reason for a fix or the reconstruction method (a '
                                         'key of the document\'s notes is expanded); needed '
                                         'unless the tag is seed')))


def _flight_condition_id(value: Any) -> int | str:
    if isinstance(value, bool) or not isinstance(value, (int, str)) or value == '':
        raise SchemaError('', 'must be an integer or a non-empty string', value=value)
    return value


FlightConditionId = Annotated[int | str, PlainValidator(_flight_condition_id), WithJsonSchema(
    {'type': ['integer', 'string'], 'minLength': 1,
     'description': 'flight-condition number (JACC Table IV) or case name (F-8 Table II)'})]


class Derivatives(StrictModel):
    """Dimensional short-period derivatives, body axes (thesis eqs. 9-10)."""

    Z_alpha: tagged(q.Z_ALPHA)
    M_alpha: tagged(q.M_ALPHA)
    M_q: tagged(q.M_Q)
    Z_delta: tagged(q.Z_DELTA)
    M_delta: tagged(q.M_DELTA)


class ShortPeriod(StrictModel):
    """Short-period parameters; the derivatives follow with Z_delta = 0
    (sas_optimizer.aircraft.flight_condition_from_short_period)."""

    omega_sp: tagged(q.OMEGA_SP)
    zeta_sp: tagged(q.ZETA_SP)
    inv_T_theta2: tagged(q.INV_T_THETA2)
    M_delta: tagged(q.M_DELTA)


class FlightConditionEntry(StrictModel):
    """One flight condition: speed, dynamic pressure, and either the derivatives or the
    short-period parameters."""

    id: FlightConditionId
    mach: tagged(q.MACH)
    U0: tagged(q.AIRSPEED)
    altitude: tagged(q.ALTITUDE)
    qbar: tagged(q.DYNAMIC_PRESSURE)
    derivatives: Derivatives | None = Field(None, description='give this or short_period')
    short_period: ShortPeriod | None = Field(None, description='give this or derivatives')
    reference: dict[str, tagged(q.REFERENCE_VALUE)] | None = Field(
        None, description='published results for this condition (e.g. thesis Table VI '
                          'gains), for comparison only')

    @model_validator(mode='after')
    def _one_model(self):
        if (self.derivatives is None) == (self.short_period is None):
            raise SchemaError('', 'give exactly one of "derivatives" or "short_period"')
        return self


class ActuatorEntry(StrictModel):
    """Elevator servo, thesis eqs. 17 and 30 (a missing value takes the thesis default)."""

    omega: tagged(q.SERVO_OMEGA) | None = None
    rate_limit: tagged(q.RATE_LIMIT) | None = None


class SensorsEntry(StrictModel):
    """Rate gyro and accelerometer with the SAS filters, thesis eqs. 15-16, 31-34 (a missing
    value takes the thesis default)."""

    filter_omega: tagged(q.FILTER_OMEGA) | None = None
    L_z: tagged(q.ACCELEROMETER_ARM) | None = None
    q_noise: tagged(q.Q_NOISE) | None = None
    nz_noise: tagged(q.NZ_NOISE) | None = None


class BendingModeEntry(StrictModel):
    """One structural bending mode, thesis eqs. 12-16, 35-39."""

    omega: tagged(q.MODE_OMEGA)
    zeta: tagged(q.MODE_ZETA)
    q_slope: tagged(q.MODE_Q_SLOPE)
    nz_displacement: tagged(q.MODE_NZ_DISPLACEMENT)


class BendingEntry(StrictModel):
    """Bending modes (orders 13 and 14) and their forcing Psi = psi_coefficient U0 Z_delta."""

    psi_coefficient: tagged(q.PSI_COEFFICIENT)
    modes: list[BendingModeEntry] = Field(min_length=1)


class AircraftFile(StrictModel):
    """An aircraft file: flight conditions and systems, every number with its provenance.

    Orders 9-14 of the Paper Pilot models need actuator and sensors, orders 13 and 14 also
    bending; the original (order 5) loop needs only the flight conditions.
    """

    model_config = ConfigDict(title='sas_optimizer aircraft file')

    schema_id: Literal[SCHEMA] = Field(alias='schema', description='format identifier')
    name: str | None = Field(None, description='aircraft name (default: the file name)')
    source: str = Field('', description='where the data come from')
    notes: dict[str, str] | None = Field(None, description='texts that notes may refer to '
                                                           'by key')
    actuator: ActuatorEntry | None = None
    sensors: SensorsEntry | None = None
    bending: BendingEntry | None = None
    flight_conditions: list[FlightConditionEntry] = Field(min_length=1)

    @model_validator(mode='after')
    def _unique_ids(self):
        ids = [str(fc.id) for fc in self.flight_conditions]
        if len(set(ids)) != len(ids):
            raise SchemaError('flight_conditions', 'ids must be unique',
                              value=[fc.id for fc in self.flight_conditions])
        return self
