"""The schema layer: declarative input models (pydantic v2) and one-line errors naming the field.

Every input document of the airdrop side (scenario, Monte Carlo config, wind profile, canopy
table) and every core parameter set with a range (GPS, compass, PMA) is a :class:`StrictModel`.
A field carries its type, default, range and unit (:func:`quantity`), so that

* :func:`validate` turns a mapping into the model or raises one :class:`InputError` line
  ``<dotted field> = <value>: must be <what is allowed>`` (e.g. ``guidance.cone_top_m = -5.0:
  must be a number in [1, 10000] m``), built from the field itself, never hand-written;
* :func:`json_schema_text` gives the JSON Schema (``agas schema``) an editor checks files with;
* :func:`param_spec` gives a node parameter the description and range of the file field it
  mirrors (``agas_common.params.Param``), so that a range is written once.

Models are strict: a number is not a string or a bool, an integer is not a float, NaN and
infinity are refused, unknown keys are refused (the message lists the allowed ones). numpy
scalars and arrays passed from Python are read as the plain numbers and lists they hold.
"""
from __future__ import annotations

import json
import types
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import annotated_types
import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator
from pydantic.fields import FieldInfo

__all__ = ['InputError', 'ParamsModel', 'StrictModel', 'allowed_text', 'check_value',
           'describe_error', 'first_error', 'json_schema_text', 'load_document', 'param_spec',
           'quantity', 'validate']

class InputError(ValueError):
    """Bad input: one line naming the dotted field, the value given and what is allowed."""


def _plain(value):
    """numpy scalars and arrays as the Python numbers and lists they hold (other values as is)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class StrictModel(BaseModel):
    """Base of every input model: strict types, finite numbers, no unknown keys, immutable."""

    model_config = ConfigDict(strict=True, extra='forbid', allow_inf_nan=False, frozen=True,
                              populate_by_name=False)

    @model_validator(mode='before')
    @classmethod
    def _plain_numbers(cls, data):
        if isinstance(data, dict):
            return {k: _plain(v) for k, v in data.items()}
        return data


class ParamsModel(StrictModel):
    """A core parameter set built directly in Python, never nested in a document: a bad value
    raises one :class:`InputError` line naming ``<Class>.<field>``."""

    def __init__(self, /, **values):
        try:
            super().__init__(**values)
        except ValidationError as exc:
            raise InputError(describe_error(type(self), first_error(exc),
                                            type(self).__name__)) from None


def quantity(default: Any = ..., description: str = '', unit: str = '', **constraints) -> Any:
    """A model field: ``description [unit]``, default, and the range (``ge``, ``le``, ``gt``,
    ``lt``, ``min_length``, ``max_length``) pydantic checks and the messages quote."""
    text = f'{description} [{unit}]' if unit else description
    extra = {'unit': unit} if unit else None
    return Field(default, description=text, json_schema_extra=extra, **constraints)


# ----------------------------------------------------------------------------------------
# What a field allows, in words
# ----------------------------------------------------------------------------------------
def _fmt(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int):
        return str(value)
    return f'{value:g}'


def _unwrap(annotation, metadata: list) -> Any:
    """The bare type of an ``Annotated`` annotation; its constraints appended to ``metadata``."""
    while typing.get_origin(annotation) is Annotated:
        args = typing.get_args(annotation)
        for item in args[1:]:
            if isinstance(item, FieldInfo):
                metadata.extend(item.metadata)
            else:
                metadata.append(item)
        annotation = args[0]
    return annotation


def _is_union(annotation) -> bool:
    return typing.get_origin(annotation) in (Union, types.UnionType)


def _bounds(metadata: list) -> str:
    """``in [lo, hi]``, ``>= lo``, ``< hi``, ... of the range constraints, or ''."""
    lo = hi = None
    lo_open = hi_open = False
    for m in metadata:
        if isinstance(m, annotated_types.Ge):
            lo = m.ge
        elif isinstance(m, annotated_types.Gt):
            lo, lo_open = m.gt, True
        elif isinstance(m, annotated_types.Le):
            hi = m.le
        elif isinstance(m, annotated_types.Lt):
            hi, hi_open = m.lt, True
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {_fmt(lo)}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {_fmt(hi)}"
    return ''


def _numbers(what: str, metadata: list, unit: str) -> str:
    """``a number in [0, 1] m``; ``a finite number [m]`` without bounds."""
    bounds = _bounds(metadata)
    if bounds:
        return f"{what} {bounds}{f' {unit}' if unit else ''}"
    return f"{'a finite number' if what == 'a number' else what}{f' [{unit}]' if unit else ''}"


def _length(metadata: list) -> tuple[int | None, int | None]:
    lo = next((m.min_length for m in metadata if isinstance(m, annotated_types.MinLen)), None)
    hi = next((m.max_length for m in metadata if isinstance(m, annotated_types.MaxLen)), None)
    return lo, hi


def allowed_text(annotation, metadata: list | tuple = (), unit: str = '') -> str:
    """What a field of type ``annotation`` with constraints ``metadata`` allows, in words."""
    metadata = list(metadata)
    annotation = _unwrap(annotation, metadata)
    if _is_union(annotation):
        members = [a for a in typing.get_args(annotation) if a is not type(None)]
        text = ' or '.join(allowed_text(a, metadata, unit) for a in members)
        return text + (', or null' if len(members) < len(typing.get_args(annotation)) else '')
    if typing.get_origin(annotation) is Literal:
        choices = typing.get_args(annotation)
        return repr(choices[0]) if len(choices) == 1 else \
            'one of ' + ', '.join(repr(c) for c in choices)
    if annotation is bool:
        return 'true or false'
    if annotation is int:
        return _numbers('an integer', metadata, unit)
    if annotation is float:
        return _numbers('a number', metadata, unit)
    if annotation is str:
        return 'a string'
    if typing.get_origin(annotation) in (list, tuple):
        lo, hi = _length(metadata)
        item_meta: list = []
        item = _unwrap(typing.get_args(annotation)[0], item_meta)
        words = {float: 'numbers', int: 'integers'}.get(item, 'items')
        count = f'{lo}' if lo == hi and lo is not None else (
            f'{lo} to {hi}' if lo is not None and hi is not None else
            f'at least {lo}' if lo is not None else 'any number of')
        if item in (float, int):
            return _numbers(f'a list of {count} {words}', item_meta, unit)
        return f'a list of {count} {allowed_text(item, item_meta, unit)}'
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return 'a mapping of ' + ', '.join(_keys(annotation))
    return f'a {getattr(annotation, "__name__", annotation)}'


def _keys(model: type[BaseModel]) -> list[str]:
    return [f.alias or name for name, f in model.model_fields.items()]


# ----------------------------------------------------------------------------------------
# One error line from a pydantic ValidationError
# ----------------------------------------------------------------------------------------
def _unit(field: FieldInfo) -> str:
    extra = field.json_schema_extra
    return extra.get('unit', '') if isinstance(extra, dict) else ''


def _model_in(annotation) -> type[BaseModel] | None:
    """The one model class an annotation holds (through Annotated and Optional), or None."""
    bare = _unwrap(annotation, [])
    if _is_union(bare):
        models = [m for a in typing.get_args(bare) if (m := _model_in(a)) is not None]
        return models[0] if len(models) == 1 else None
    return bare if isinstance(bare, type) and issubclass(bare, BaseModel) else None


def _tagged_member(annotation, tag: str):
    """The member of a tagged union (``Annotated[X, Tag(tag)]``) named ``tag``, or None."""
    bare = _unwrap(annotation, [])
    if not _is_union(bare):
        return None
    for member in typing.get_args(bare):
        if typing.get_origin(member) is Annotated and any(
                getattr(m, 'tag', None) == tag for m in typing.get_args(member)[1:]):
            return member
    return None


def _walk(model: type[BaseModel], loc: tuple):
    """Follow a pydantic error location through the model: (dotted path, the annotation
    reached, the field that holds it or None, its unit)."""
    parts: list[str] = []
    annotation: Any = model
    field: FieldInfo | None = None
    unit = ''
    for key in loc:
        if isinstance(key, int):
            bare = _unwrap(annotation, [])
            if _is_union(bare):
                bare = next(a for a in typing.get_args(bare) if a is not type(None))
                bare = _unwrap(bare, [])
            args = typing.get_args(bare)
            annotation = args[0] if args else Any
            parts[-1:] = [f'{parts[-1] if parts else ""}[{key}]']
            continue
        member = _tagged_member(annotation, key)
        if member is not None:
            annotation = member
            continue
        holder = _model_in(annotation)
        if holder is None:
            continue
        names = {f.alias or n: n for n, f in holder.model_fields.items()}
        if key not in names:
            continue
        field = holder.model_fields[names[key]]
        annotation, unit = field.annotation, _unit(field)
        parts.append(key)
    return '.'.join(parts), annotation, field, unit


def _override(info) -> str | None:
    """The ``allowed`` text a field (or an ``Annotated`` Field) gives itself, if any."""
    extra = getattr(info, 'json_schema_extra', None)
    return str(extra['allowed']) if isinstance(extra, dict) and 'allowed' in extra else None


def _allowed_at(annotation, field: FieldInfo | None, unit: str) -> str:
    if field is not None and annotation is field.annotation:
        return _override(field) or allowed_text(annotation, field.metadata, unit)
    if typing.get_origin(annotation) is Annotated:
        for item in typing.get_args(annotation)[1:]:
            if _override(item):
                return _override(item)
    return allowed_text(annotation, (), unit)


def first_error(exc: ValidationError) -> dict:
    """The error to report: an unknown key first (it usually explains a missing one)."""
    errors = exc.errors()
    return next((e for e in errors if e['type'] == 'extra_forbidden'), errors[0])


def describe_error(model: type[BaseModel], error: dict, root: str = '') -> str:
    """The one-line message of a pydantic error (an item of ``ValidationError.errors()``);
    ``root`` prefixes the dotted field (e.g. ``'SaParams'``)."""
    kind, loc, value = error['type'], tuple(error['loc']), error.get('input')

    def path(dotted: str) -> str:
        return '.'.join(p for p in (root, dotted) if p)

    if kind == 'extra_forbidden':
        dotted, annotation, _, _ = _walk(model, loc[:-1])
        holder = _model_in(annotation)
        keys = ', '.join(_keys(holder)) if holder is not None else ''
        return f"unknown field '{path(f'{dotted}.{loc[-1]}' if dotted else str(loc[-1]))}'; " \
            f'allowed: {keys}'
    dotted, annotation, field, unit = _walk(model, loc)
    if not dotted and kind in ('model_type', 'dict_type', 'model_attributes_type'):
        return f'expected a mapping of {", ".join(_keys(model))}; got {value!r}'
    dotted = path(dotted) or model.__name__
    allowed = _allowed_at(annotation, field, unit)
    if kind == 'missing':
        return f'{dotted}: missing; must be {allowed}'
    if kind in ('value_error', 'assertion_error'):
        # a validator's own reason; one starting with '.' names a sub-field ('.low = 3: ...')
        reason = str(error.get('ctx', {}).get('error', error['msg']))
        if reason.startswith('.'):
            return f'{dotted}{reason}'
        if dotted == model.__name__:
            return reason
        shown = '' if isinstance(value, (dict, list)) or value is None else f' = {value!r}'
        return f'{dotted}{shown}: {reason}'
    return f'{dotted} = {value!r}: must be {allowed}'


def validate(model: type[BaseModel], doc, error: type[Exception] = InputError,
             where: str = '', root: str = ''):
    """``model`` validated from ``doc``; else ``error`` with the first problem's one line,
    prefixed with ``where`` (e.g. ``'scenario s.yaml: '``), the field path with ``root``."""
    try:
        return model.model_validate(doc)
    except ValidationError as exc:
        raise error(where + describe_error(model, first_error(exc), root)) from None


def load_document(path: Path, what: str, error: type[Exception], parse: Callable):
    """``parse`` the YAML document of ``path``; an unreadable file, invalid YAML or an
    ``error`` raised by ``parse`` is one ``error`` whose message starts ``'<what> <path>: '``."""
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
    except OSError as exc:
        raise error(f'{what} {path}: cannot read ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise error(f'{what} {path}: not valid YAML ({str(exc).splitlines()[0]})') from None
    try:
        return parse(doc)
    except error as exc:
        raise error(f'{what} {path}: {exc}') from None


_ADAPTERS: dict = {}


def check_value(name: str, value, annotation, error: type[Exception] = InputError):
    """``value`` checked against ``annotation`` (e.g. ``Annotated[float, Field(gt=0)]``), for
    a lone argument that is no model field; ``error`` naming ``name`` otherwise."""
    adapter = _ADAPTERS.get(annotation)
    if adapter is None:
        adapter = _ADAPTERS[annotation] = TypeAdapter(
            annotation, config=ConfigDict(strict=True, allow_inf_nan=False))
    try:
        return adapter.validate_python(_plain(value))
    except ValidationError as exc:
        first = exc.errors()[0]
        if first['type'] == 'value_error':
            raise error(f"{name} = {value!r}: {first['ctx']['error']}") from None
        meta: list = []
        bare = _unwrap(annotation, meta)
        raise error(f'{name} = {value!r}: must be {allowed_text(bare, meta)}') from None


# ----------------------------------------------------------------------------------------
# JSON Schema and node parameters from the models
# ----------------------------------------------------------------------------------------
def _public(schema):
    """The JSON Schema without the ``allowed`` texts (message wording, not schema)."""
    if isinstance(schema, dict):
        return {k: _public(v) for k, v in schema.items() if k != 'allowed'}
    if isinstance(schema, list):
        return [_public(v) for v in schema]
    return schema


def json_schema_text(model: type[BaseModel]) -> str:
    """The JSON Schema of a document model (pydantic's, draft 2020-12) as committed in
    ``docs/schemas/``: 2-space JSON with sorted keys, the form every schema file there has."""
    return json.dumps(_public(model.model_json_schema()), indent=2, sort_keys=True) + '\n'


def _field(model: type[BaseModel], dotted: str) -> FieldInfo:
    field, holder = None, model
    for part in dotted.split('.'):
        names = {f.alias or n: n for n, f in holder.model_fields.items()}
        field = holder.model_fields[names[part]]
        holder = _model_in(field.annotation)
    return field


def param_spec(model: type[BaseModel], dotted: str, description: str | None = None) -> dict:
    """``description``, ``min``, ``max`` and ``choices`` of the field ``dotted`` of ``model``,
    as the keyword arguments of a node parameter (``agas_common.params.Param``) that mirrors
    it, so that the range is written once. A list field gives its items' range. ROS parameter
    ranges are closed: a mirrored field has ``ge``/``le`` bounds, never ``gt``/``lt``."""
    field = _field(model, dotted)
    meta = list(field.metadata)
    bare = _unwrap(field.annotation, meta)
    if _is_union(bare):
        bare = _unwrap(next(a for a in typing.get_args(bare) if a is not type(None)), meta)
    if typing.get_origin(bare) in (list, tuple):
        meta = []
        bare = _unwrap(typing.get_args(bare)[0], meta)
    spec: dict = {'description': description or field.description or dotted}
    if typing.get_origin(bare) is Literal:
        spec['choices'] = tuple(typing.get_args(bare))
    for m in meta:
        if isinstance(m, (annotated_types.Gt, annotated_types.Lt)):
            raise ValueError(f'{model.__name__}.{dotted}: an open bound cannot be mirrored '
                             'by a ROS parameter range')
        if isinstance(m, annotated_types.Ge):
            spec['min'] = m.ge
        elif isinstance(m, annotated_types.Le):
            spec['max'] = m.le
    return spec
