"""Drop scenarios: the YAML schema, validation, and per-drop random draws.

A scenario file (``schema: agas.scenario/1``) fixes one drop, up to its seed::

    schema: agas.scenario/1
    name: default
    seed: 1                       # fixes every random draw of the drop
    canopy: C-9                   # agas_sim/data/canopies.yaml
    payload_kg: 136.078           # optional: the canopy's default payload
    drop_zone:                    # ENU origin (the ground under the target), WGS-84
      latitude_deg: 33.0178
      longitude_deg: -114.2530
      altitude_m: 100.0           # ellipsoidal height; also the ground height for density
    target_enu_m: [0.0, 0.0]      # impact point aimed at, east/north of the origin, m
    release:
      altitude_m: 1500.0          # planned release height above the ground, m
      offset_enu_m: [0, 0, 0]     # actual release point minus the CARP, m
      heading_deg: null           # ENU yaw at release, deg; null: uniform [0, 360)
    wind:
      forecast: yuma_shear_forecast  # plan on this: a file (relative to this scenario) or a
      actual: yuma_shear_actual      # shipped profile name; fly through this one
    turn_rate_deg_s: null         # constant turn rate; null: drawn from N(1.8, 1.0)
    sensors:
      gps: {model: sa, rate_hz: 1.0, outage: null}   # outage: {start_s, duration_s, mode}
      compass: {mode: paper, rate_hz: 1.0, bias_deg: null}   # bias null: U(-2, 2) deg
    guidance: {enabled: true, navigation: raw}
    pma: {gas_budget_inputs: 25, enforce_budget: true}
    sim: {step_s: 0.05}

Every key but ``schema`` has the default shown (see :data:`DEFAULTS`). The per-drop draws
(turn rate, compass bias, heading, in that order) come from the scenario seed's ``'scenario'``
stream (:func:`agas_sim.core.streams.stream`), so a seed fixes the drop in every shell.
"""
from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import yaml

from agas_sim.core.canopy import Canopy, get_canopy
from agas_sim.core.compass import COMPASS_BIAS_LIMIT_DEG, draw_compass_bias
from agas_sim.core.frames import GeodeticOrigin
from agas_sim.core.gps import GPS_KINDS
from agas_sim.core.streams import stream
from agas_sim.core.wind import WindProfile, resolve_wind_profile

SCHEMA = 'agas.scenario/1'
TURN_RATE_MEAN_DEG_S = 1.8   #: paper: N(1.8, 1.0) deg/s from G-12 drops
TURN_RATE_SIGMA_DEG_S = 1.0
NAV_MODES = ('raw', 'kalman')
COMPASS_MODES = ('paper', 'gaussian', 'perfect')
OUTAGE_MODES = ('no_fix', 'silent')

#: The schema with every default. ``None`` where the value is drawn per drop.
DEFAULTS = {
    'name': 'unnamed',
    'seed': 0,
    'canopy': 'C-9',
    'payload_kg': None,
    'drop_zone': {'latitude_deg': 33.0178, 'longitude_deg': -114.2530, 'altitude_m': 100.0},
    'target_enu_m': [0.0, 0.0],
    'release': {'altitude_m': 1500.0, 'offset_enu_m': [0.0, 0.0, 0.0], 'heading_deg': None},
    'wind': {'forecast': 'calm', 'actual': 'calm'},
    'turn_rate_deg_s': None,
    'sensors': {
        'gps': {'model': 'sa', 'rate_hz': 1.0, 'outage': None},
        'compass': {'mode': 'paper', 'rate_hz': 1.0, 'bias_deg': None},
    },
    'guidance': {'enabled': True, 'navigation': 'raw', 'cone_top_m': 182.88,
                 'cone_ground_m': 18.288, 'deadband_m': 9.144, 'axis_threshold': 0.3,
                 'command_timeout_s': 5.0},
    'pma': {'gas_budget_inputs': 25, 'enforce_budget': True},
    'sim': {'step_s': 0.05},
}


@dataclass(frozen=True)
class GpsOutage:
    """GPS outage window: sim time [start_s, start_s + duration_s)."""

    start_s: float
    duration_s: float
    mode: str = 'no_fix'

    def covers(self, t_s: float) -> bool:
        return self.start_s <= t_s < self.start_s + self.duration_s


@dataclass(frozen=True)
class Scenario:
    """One drop with every value resolved (no random draw left). SI units, ENU."""

    name: str
    seed: int
    canopy: Canopy
    payload_kg: float
    origin: GeodeticOrigin
    target_en: tuple[float, float]
    release_altitude_m: float
    release_offset_enu_m: tuple[float, float, float]
    initial_yaw_rad: float
    forecast: WindProfile
    actual: WindProfile
    turn_rate_deg_s: float
    gps_model: str
    gps_rate_hz: float
    gps_outage: GpsOutage | None
    compass_mode: str
    compass_rate_hz: float
    compass_bias_deg: float
    guidance_enabled: bool
    navigation: str
    cone_top_m: float
    cone_ground_m: float
    deadband_m: float
    axis_threshold: float
    command_timeout_s: float
    gas_budget_inputs: int
    enforce_budget: bool
    step_s: float

    @property
    def ground_altitude_m(self) -> float:
        """Ground height used for the air density (the drop-zone origin height)."""
        return self.origin.h_m


class ScenarioError(ValueError):
    """Invalid scenario; the message names the field (dotted path) and what is allowed."""


def load_yaml_file(path: Path, what: str, error: type[Exception], parse: Callable):
    """``parse`` the YAML document of ``path``; an unreadable file, invalid YAML or an
    ``error`` raised by ``parse`` is one ``error`` whose message starts ``'<what> <path>: '``."""
    try:
        doc = yaml.safe_load(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise error(f'{what} {path}: cannot read ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise error(f'{what} {path}: not valid YAML ({str(exc).splitlines()[0]})') from None
    try:
        return parse(doc)
    except error as exc:
        raise error(f'{what} {path}: {exc}') from None


def load_scenario(path: str | Path, seed: int | None = None) -> Scenario:
    """Load, validate and resolve a scenario file (``seed`` overrides the file's)."""
    path = Path(path)
    return load_yaml_file(path, 'scenario', ScenarioError,
                          lambda doc: scenario_from_dict(doc, base_dir=path.parent, seed=seed))


def scenario_from_dict(doc, base_dir: str | Path | None = None,
                       seed: int | None = None) -> Scenario:
    """Validate a scenario mapping (see the module docstring) and resolve its draws."""
    if not isinstance(doc, dict) or doc.get('schema') != SCHEMA:
        got = doc.get('schema') if isinstance(doc, dict) else type(doc).__name__
        raise ScenarioError(f"field 'schema' = {got!r}; allowed: {SCHEMA!r}")
    d = _merge(DEFAULTS, {k: v for k, v in doc.items() if k != 'schema'}, '')
    if seed is not None:
        d['seed'] = seed
    seed = _int(d, 'seed', 0, 2**63 - 1)
    try:
        canopy = get_canopy(str(d['canopy']))
    except ValueError as exc:
        raise ScenarioError(f"field 'canopy': {exc}") from None
    payload = canopy.payload_kg if d['payload_kg'] is None else _num(d, 'payload_kg', 0.1, 20000)
    dz = d['drop_zone']
    try:
        origin = GeodeticOrigin(_num(dz, 'latitude_deg', -90, 90, 'drop_zone.'),
                                _num(dz, 'longitude_deg', -180, 180, 'drop_zone.'),
                                _num(dz, 'altitude_m', -400, 5000, 'drop_zone.'),
                                name=str(d['name']))
    except ValueError as exc:
        raise ScenarioError(f"field 'drop_zone': {exc}") from None
    target = _vector(d, 'target_enu_m', 2, 1e5)
    rel = d['release']
    altitude = rel.get('altitude_m')
    if isinstance(altitude, (int, float)) and altitude <= 0.0:
        raise ScenarioError(f"field 'release.altitude_m' = {altitude!r} m: the release must be "
                            'above the target (on the ground, 0 m); allowed: [100, 15000] m')
    altitude = _num(rel, 'altitude_m', 100.0, 15000.0, 'release.')
    offset = _vector(rel, 'offset_enu_m', 3, 1e4, 'release.')
    if altitude + offset[2] < 100.0:
        raise ScenarioError(f"field 'release.offset_enu_m': release at {altitude + offset[2]:g} m "
                            'is below the 100 m minimum')
    winds = {}
    for kind in ('forecast', 'actual'):
        try:
            winds[kind] = resolve_wind_profile(str(d['wind'][kind]), base_dir)
        except ValueError as exc:
            raise ScenarioError(f"field 'wind.{kind}': {exc}") from None
        top = altitude + max(offset[2], 0.0)
        if winds[kind].top_m < top:
            raise ScenarioError(f"field 'wind.{kind}': profile '{winds[kind].name}' ends at "
                                f'{winds[kind].top_m:g} m, below the release at {top:g} m')
    gps = d['sensors']['gps']
    compass = d['sensors']['compass']
    guidance = d['guidance']
    gps_model = _choice(gps, 'model', GPS_KINDS, 'sensors.gps.')
    compass_mode = _choice(compass, 'mode', COMPASS_MODES, 'sensors.compass.')
    nav = _choice(guidance, 'navigation', NAV_MODES, 'guidance.')
    outage = _outage(gps.get('outage'))

    draws = stream(seed, 'scenario')           # fixed order: turn rate, bias, heading
    turn = draws.normal(TURN_RATE_MEAN_DEG_S, TURN_RATE_SIGMA_DEG_S)
    bias = float(draw_compass_bias(draws))
    heading = draws.uniform(0.0, 360.0)
    if d['turn_rate_deg_s'] is not None:
        turn = _num(d, 'turn_rate_deg_s', -30.0, 30.0)
    if compass.get('bias_deg') is not None:
        bias = _num(compass, 'bias_deg', -COMPASS_BIAS_LIMIT_DEG, COMPASS_BIAS_LIMIT_DEG,
                    'sensors.compass.')
    if compass_mode == 'perfect':
        bias = 0.0
    if rel.get('heading_deg') is not None:
        heading = _num(rel, 'heading_deg', -360.0, 360.0, 'release.')
    step = _num(d['sim'], 'step_s', 0.001, 0.5, 'sim.')
    return Scenario(
        name=str(d['name']), seed=seed, canopy=canopy, payload_kg=payload, origin=origin,
        target_en=(target[0], target[1]), release_altitude_m=altitude,
        release_offset_enu_m=tuple(offset),
        initial_yaw_rad=math.remainder(math.radians(heading), 2.0 * math.pi),
        forecast=winds['forecast'], actual=winds['actual'], turn_rate_deg_s=float(turn),
        gps_model=gps_model, gps_rate_hz=_num(gps, 'rate_hz', 0.01, 100.0, 'sensors.gps.'),
        gps_outage=outage, compass_mode=compass_mode,
        compass_rate_hz=_num(compass, 'rate_hz', 0.01, 100.0, 'sensors.compass.'),
        compass_bias_deg=bias, guidance_enabled=_bool(guidance, 'enabled', 'guidance.'),
        navigation=nav,
        cone_top_m=_num(guidance, 'cone_top_m', 1.0, 10000.0, 'guidance.'),
        cone_ground_m=_num(guidance, 'cone_ground_m', 0.1, 10000.0, 'guidance.'),
        deadband_m=_num(guidance, 'deadband_m', 0.0, 10000.0, 'guidance.'),
        axis_threshold=_num(guidance, 'axis_threshold', 0.0, 1.0, 'guidance.'),
        command_timeout_s=_num(guidance, 'command_timeout_s', 0.0, 3600.0, 'guidance.'),
        gas_budget_inputs=_int(d['pma'], 'gas_budget_inputs', 0, 10000, 'pma.'),
        enforce_budget=_bool(d['pma'], 'enforce_budget', 'pma.'),
        step_s=step)


def _merge(defaults: dict, given: dict, prefix: str) -> dict:
    if not isinstance(given, dict):
        raise ScenarioError(f"field '{prefix.rstrip('.')}' must be a mapping")
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise ScenarioError(f"unknown field '{prefix}{unknown[0]}'; allowed: "
                            f"{', '.join(prefix + k for k in defaults)}")
    out = copy.deepcopy(defaults)
    for key, value in given.items():
        if isinstance(defaults[key], dict) and value is not None:
            out[key] = _merge(defaults[key], value, f'{prefix}{key}.')
        else:
            out[key] = value
    return out


def _num(d: dict, key: str, lo: float, hi: float, prefix: str = '') -> float:
    value = d.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not lo <= value <= hi:
        raise ScenarioError(f"field '{prefix}{key}' = {value!r}; allowed: a number in "
                            f'[{lo:g}, {hi:g}]')
    return float(value)


def _int(d: dict, key: str, lo: int, hi: int, prefix: str = '') -> int:
    value = d.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ScenarioError(f"field '{prefix}{key}' = {value!r}; allowed: an integer in "
                            f'[{lo}, {hi}]')
    return value


def _bool(d: dict, key: str, prefix: str = '') -> bool:
    value = d.get(key)
    if not isinstance(value, bool):
        raise ScenarioError(f"field '{prefix}{key}' = {value!r}; allowed: true or false")
    return value


def _choice(d: dict, key: str, choices, prefix: str = '') -> str:
    value = d.get(key)
    if value not in choices:
        raise ScenarioError(f"field '{prefix}{key}' = {value!r}; allowed: {', '.join(choices)}")
    return value


def _vector(d: dict, key: str, size: int, limit: float, prefix: str = '') -> list[float]:
    value = d.get(key)
    if not (isinstance(value, list) and len(value) == size
            and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                    and math.isfinite(v) and abs(v) <= limit for v in value)):
        raise ScenarioError(f"field '{prefix}{key}' = {value!r}; allowed: {size} numbers "
                            f'within +/-{limit:g} m')
    return [float(v) for v in value]


def _outage(value) -> GpsOutage | None:
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) - {'start_s', 'duration_s', 'mode'}:
        raise ScenarioError("field 'sensors.gps.outage' must be null or a mapping with "
                            'start_s, duration_s, mode')
    p = 'sensors.gps.outage.'
    start = _num(value, 'start_s', 0.0, 1e5, p)
    duration = _num(value, 'duration_s', 0.0, 1e5, p)
    mode = _choice({'mode': value.get('mode', 'no_fix')}, 'mode', OUTAGE_MODES, p)
    return GpsOutage(start, duration, mode)
