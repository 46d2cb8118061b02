"""The two documents agas_guidance reads: the scenario file and the Monte Carlo config.

Declarative pydantic models (:mod:`agas_sim.core.schema_tools`): every field has its type,
default, range and unit; the loaders (:func:`agas_guidance.scenario.load_scenario`,
:func:`agas_guidance.montecarlo.load_config`) validate with them and report the first problem
as one line naming the dotted field. ``agas schema scenario|montecarlo`` prints their JSON
Schema (committed in ``docs/schemas/``). A new field is one line here (plus its use).

The scenario is made of the simulator's blocks (:mod:`agas_sim.core.settings`, mirrored by the
simulator nodes' parameters) and the guidance block below (mirrored by guidance_node's).
"""
from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (AfterValidator, ConfigDict, Discriminator, Field, Tag, create_model,
                      field_validator, model_validator)
from pydantic.json_schema import SkipJsonSchema

from agas_sim.core.pma import PmaSettings
from agas_sim.core.schema_tools import StrictModel, param_spec, quantity
from agas_sim.core.settings import (MAX_SEED, CompassBiasJump, CompassSettings, DropZone,
                                    FaultSettings, GasLeakFault, GpsOutageSettings,
                                    PlantSettings, SensorSettings, SimSettings,
                                    StuckRiserFault)

from .control import (AXIS_THRESHOLD, CONE_GROUND_M, CONE_TOP_M, DEADBAND_M, BangBangParams)

SCENARIO_SCHEMA = 'agas.scenario/1'
MONTECARLO_SCHEMA = 'agas.montecarlo/1'
NAV_MODES = ('raw', 'kalman')
LAWS = ('bang_bang', 'pip')
#: Lowest release height above the ground, m.
MIN_RELEASE_M = 100.0
MAX_RUNS = 1_000_000


# ----------------------------------------------------------------------------------------
# Scenario (agas.scenario/1)
# ----------------------------------------------------------------------------------------
class ReleaseSettings(StrictModel):
    """The release: planned height, where the canopy actually opens and its heading."""

    altitude_m: float = quantity(1500.0, 'planned release height above the ground (the '
                                 'target is on the ground, at 0 m); the CARP is planned for '
                                 'it', 'm', ge=MIN_RELEASE_M, le=15000.0)
    offset_enu_m: list[Annotated[float, Field(ge=-1.0e4, le=1.0e4)]] = quantity(
        [0.0, 0.0, 0.0], 'actual release point minus the CARP, east, north, up', 'm',
        min_length=3, max_length=3)
    heading_deg: float | None = quantity(None, 'ENU yaw at release, CCW from east (null: '
                                         'drawn per drop, uniform in [0, 360))', 'deg',
                                         ge=-360.0, le=360.0)

    @field_validator('altitude_m', mode='before')
    @classmethod
    def _above_the_target(cls, value):
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value <= 0.0:
            raise ValueError('the release must be above the target (on the ground, 0 m); '
                             f'must be a number in [{MIN_RELEASE_M:g}, 15000] m')
        return value


class WindSettings(StrictModel):
    """The wind pair: plan on the forecast, fly through the actual wind."""

    forecast: str = quantity('calm', "wind to plan on: a profile file (YAML/CSV, relative to "
                             "the scenario file), a shipped profile name, or 'calm'")
    actual: str = quantity('calm', "wind to fly through: a profile file, a shipped profile "
                           "name, or 'calm'")


class GuidanceSettings(StrictModel):
    """Guidance: navigation and the bang-bang tracking law (paper values by default)."""

    enabled: bool = quantity(True, 'steer; false: every epoch answered with all risers '
                             'pressurised')
    navigation: Literal[NAV_MODES] = quantity('raw', 'navigation estimate: raw GPS fixes (as '
                                              'the paper) or a Kalman filter')
    cone_top_m: float = quantity(CONE_TOP_M, 'tolerance-cone radius at the release altitude '
                                 '(paper: 600 ft)', 'm', ge=1.0, le=10000.0)
    cone_ground_m: float = quantity(CONE_GROUND_M, 'tolerance-cone radius at the ground '
                                    '(paper: 60 ft)', 'm', ge=0.1, le=10000.0)
    deadband_m: float = quantity(DEADBAND_M, 'control off within this distance of the plan '
                                 '(paper: 30 ft)', 'm', ge=0.0, le=10000.0)
    axis_threshold: float = quantity(AXIS_THRESHOLD, 'normalised body-axis error that fires a '
                                     'riser (paper: 0.3)', '', ge=0.0, le=0.999)
    command_timeout_s: float = quantity(5.0, 'actuator watchdog sent with each command: the '
                                        'risers re-pressurise if guidance goes silent (0: '
                                        'off)', 's', ge=0.0, le=3600.0)
    law: Literal[LAWS] = quantity('bang_bang', "guidance law: 'bang_bang' tracks the plan in "
                                  "the tolerance cone (the paper); 'pip' steers the predicted "
                                  'impact point')
    input_price_m: float = quantity(8.0, "law 'pip': predicted miss an input must gain to be "
                                    'spent', 'm', ge=0.0, le=10000.0)
    wind_correlation_length_m: float = quantity(
        300.0, "law 'pip': altitude over which the measured forecast error fades (Gauss-Markov "
        'correlation length)', 'm', ge=1.0, le=100000.0)

    @model_validator(mode='after')
    def _cone(self):
        BangBangParams(self.cone_top_m, self.cone_ground_m, self.deadband_m,
                       self.axis_threshold)
        return self


class ScenarioFields(PlantSettings):
    """The fields of a scenario (every one optional, with the default shown)."""

    name: str = quantity('unnamed', 'scenario name, for logs and reports')
    seed: int = quantity(0, 'fixes every random draw of the drop', '', ge=0, le=MAX_SEED)
    drop_zone: DropZone = quantity(DropZone(), 'ENU origin: the ground under the target')
    target_enu_m: list[Annotated[float, Field(ge=-1.0e5, le=1.0e5)]] = quantity(
        [0.0, 0.0], 'impact point aimed at, east and north of the origin', 'm',
        min_length=2, max_length=2)
    release: ReleaseSettings = quantity(ReleaseSettings(), 'the release')
    wind: WindSettings = quantity(WindSettings(), 'the forecast and actual winds')
    sensors: SensorSettings = quantity(SensorSettings(), 'the navigation sensors')
    guidance: GuidanceSettings = quantity(GuidanceSettings(), 'the guidance law')
    pma: PmaSettings = quantity(PmaSettings(), 'the actuators\' gas budget')
    sim: SimSettings = quantity(SimSettings(), 'the integration')
    faults: FaultSettings = quantity(FaultSettings(), 'injected faults (docs/faults.md); the '
                                     'GPS outage is sensors.gps.outage')

    @model_validator(mode='after')
    def _release_height(self):
        height = self.release.altitude_m + self.release.offset_enu_m[2]
        if height < MIN_RELEASE_M:
            raise ValueError(f'release.offset_enu_m: release at {height:g} m is below the '
                             f'{MIN_RELEASE_M:g} m minimum')
        return self


class ScenarioFile(ScenarioFields):
    """One guided drop, fixed up to its seed (``schema: agas.scenario/1``)."""

    schema_: Literal[SCENARIO_SCHEMA] = quantity(..., 'document type', alias='schema')


# ----------------------------------------------------------------------------------------
# Monte Carlo config (agas.montecarlo/1)
# ----------------------------------------------------------------------------------------
DIST_KINDS = ('constant', 'uniform', 'normal', 'bernoulli')
_DIST_FORMS = ('{dist: constant, value}, {dist: uniform, low, high}, {dist: normal, mean, '
               'sigma} or {dist: bernoulli, p}')


class ConstantDist(StrictModel):
    """A constant."""

    dist: Literal['constant']
    value: float = quantity(..., 'the value (in the factor\'s range)')


class UniformDist(StrictModel):
    """Uniform in [low, high]."""

    dist: Literal['uniform']
    low: float = quantity(..., 'lower end (in the factor\'s range)')
    high: float = quantity(..., 'upper end, >= low (in the factor\'s range)')

    @model_validator(mode='after')
    def _spread(self):
        if self.high < self.low:
            raise ValueError(f'high = {self.high:g} < low = {self.low:g}; the spread must not '
                             'be negative')
        return self


class NormalDist(StrictModel):
    """Normal N(mean, sigma^2)."""

    dist: Literal['normal']
    mean: float = quantity(..., 'mean (in the factor\'s range)')
    sigma: float = Field(..., ge=0.0, description='standard deviation, >= 0',
                         json_schema_extra={'allowed': 'a number >= 0 (the spread must not be '
                                                       'negative)'})


class BernoulliDist(StrictModel):
    """1 with probability p, else 0."""

    dist: Literal['bernoulli']
    p: float = quantity(..., 'probability of 1', '', ge=0.0, le=1.0)


class _UnknownDist(StrictModel):
    """A mapping whose ``dist`` is no known kind (reported as such; not in the JSON Schema)."""

    model_config = ConfigDict(extra='allow')
    dist: Literal[DIST_KINDS]


def _dist_kind(value) -> str:
    """The tag of a distribution spec: 'null', 'number', its ``dist``, or 'unknown'."""
    if isinstance(value, dict):
        return value['dist'] if value.get('dist') in DIST_KINDS else 'unknown'
    if isinstance(value, StrictModel):
        return value.dist
    return 'null' if value is None else 'number'


def _in_range(lo: float, hi: float, unit: str, nullable: bool):
    """After-validator: the values of a distribution lie in [lo, hi] (its draws are clipped
    to it); the message names the key (``.low = ...``). Null only where it has a meaning
    (``nullable``: the factor's default is null)."""
    def check(spec):
        if spec is None and not nullable:
            raise ValueError(f"null; must be a number in [{lo:g}, {hi:g}]"
                             f"{f' {unit}' if unit else ''} or a distribution {_DIST_FORMS}")
        for key in ('value', 'low', 'high', 'mean'):
            v = getattr(spec, key, None)
            if v is not None and not lo <= v <= hi:
                raise ValueError(f".{key} = {v!r}: must be a number in [{lo:g}, {hi:g}]"
                                 f"{f' {unit}' if unit else ''}")
        return spec
    return check


def distribution(lo: float, hi: float, unit: str, default: Any, description: str) -> Any:
    """The (annotation, field) of a scalar factor: a number (a constant) or a distribution
    whose values lie in ``[lo, hi]``; draws outside are clipped to it. Default null: see the
    description."""
    unit_text = f' {unit}' if unit else ''
    number = Annotated[float, Tag('number'), Field(ge=lo, le=hi, json_schema_extra={
        'allowed': f'a number in [{lo:g}, {hi:g}]{unit_text} or a distribution {_DIST_FORMS}'})]
    null = Annotated[None, Tag('null')] if default is None else \
        Annotated[SkipJsonSchema[None], Tag('null')]
    spec = Annotated[number | Annotated[ConstantDist, Tag('constant')]
                     | Annotated[UniformDist, Tag('uniform')]
                     | Annotated[NormalDist, Tag('normal')]
                     | Annotated[BernoulliDist, Tag('bernoulli')]
                     | Annotated[SkipJsonSchema[_UnknownDist], Tag('unknown')] | null,
                     Discriminator(_dist_kind),
                     AfterValidator(_in_range(lo, hi, unit, nullable=default is None))]
    text = f'{description}; values in [{lo:g}, {hi:g}]{unit_text}'
    return spec, Field(default, description=f'{text} [{unit}]' if unit else text,
                       validate_default=True, json_schema_extra={'unit': unit})


def _bounds(model, dotted: str) -> tuple[float, float]:
    spec = param_spec(model, dotted)
    return spec['min'], spec['max']


_WIND = {  # sub-factor: (low, high, unit, default, description)
    'surface_speed_mps': (0.0, 40.0, 'm/s', 0.0,
                          'mean wind speed at the ground'),
    'direction_deg': (-360.0, 720.0, 'deg', 0.0, 'bearing the mean wind blows '
                      'towards at the ground, clockwise from north'),
    'shear_mps_per_km': (-20.0, 20.0, 'm/s per km', 0.0, 'growth of the mean speed '
                         'with height'),
    'veer_deg_per_km': (-180.0, 180.0, 'deg per km', 0.0, 'clockwise turn of the mean '
                        'wind with height'),
    'layer_sigma_mps': (0.0, 10.0, 'm/s', 0.0, 'sigma per component of the '
                        'layered structure the forecast does not resolve'),
    'layer_length_m': (1.0, 1.0e5, 'm', 300.0, 'correlation length of the '
                       'layers along altitude'),
    'forecast_age_h': (0.0, 48.0, 'h', 0.0, 'age of the forecast (the paper\'s '
                       'dominant factor)'),
    'error_sigma_mps': (0.0, 20.0, 'm/s', 0.0, 'forecast error sigma per '
                        'component at age 0'),
    'error_growth_mps_per_h': (0.0, 10.0, 'm/s per h', 0.0, 'growth of the '
                               'forecast error sigma with the age'),
    'error_length_m': (1.0, 1.0e5, 'm', 1000.0, 'correlation length of the '
                       'forecast error along altitude'),
}

def _levels(wind):
    if wind.step_m > wind.top_m / 2 or abs(wind.top_m / wind.step_m
                                           - round(wind.top_m / wind.step_m)) > 1e-9:
        raise ValueError(f'.step_m = {wind.step_m:g}: must be in [10, top_m/2] m, dividing '
                         f'top_m = {wind.top_m:g} m')
    return wind


WindFactor = create_model(
    'WindFactor', __base__=StrictModel,
    __doc__='Factor (1): the synthetic forecast / actual wind pair of a drop '
            '(agas_guidance.montecarlo.wind_pairs.wind_pair); defaults: calm, a perfect '
            'forecast.',
    __namespace__={'levels': model_validator(mode='after')(_levels)},
    **{k: distribution(*v) for k, v in _WIND.items()},
    top_m=(float, quantity(3000.0, 'top of both profiles, above the ground', 'm',
                           ge=500.0, le=15000.0)),
    step_m=(float, quantity(100.0, 'altitude step of the profiles; at most top_m / 2 and '
                            'dividing top_m', 'm', ge=10.0, le=7500.0)))


_TURN = _bounds(PlantSettings, 'turn_rate_deg_s')
_ALTITUDE = _bounds(ReleaseSettings, 'altitude_m')
_BIAS = _bounds(CompassSettings, 'bias_deg')

_FACTORS = {  # scalar factor: (low, high, unit, default, description)
    'sa': (0.0, 1.0, '', 0.0, "(2) selective availability: 1 = on (GPS model 'sa'), 0 = off "
           "('no_sa')"),
    'release_offset_m': (-5000.0, 5000.0, 'm', 0.0, '(3) each horizontal component (east, '
                         'north) of the actual release point minus the CARP'),
    'turn_rate_deg_s': (*_TURN, 'deg/s', {'dist': 'normal', 'mean': 1.8, 'sigma': 1.0},
                        "(4) the canopy's turn rate (paper: N(1.8, 1.0) deg/s)"),
    'release_altitude_m': (*_ALTITUDE, 'm', None, '(5) planned release height above the '
                           "ground, at most factors.wind.top_m (null: the scenario block's)"),
    'compass_bias_deg': (*_BIAS, 'deg', 0.0, '(6) the static compass bias (paper: uniform '
                         'within +/-2 deg)'),
}
#: Range of the draws of every factor and wind sub-factor (draws outside are clipped to it;
#: the release altitude also to factors.wind.top_m).
FACTOR_BOUNDS = {name: spec[:2] for name, spec in (*_WIND.items(), *_FACTORS.items())}

Factors = create_model(
    'Factors', __base__=StrictModel,
    __doc__="The paper's six randomised factors, in the order of their draws. A factor is a "
            'number (constant) or a distribution; draws outside its range are clipped to it.',
    wind=(WindFactor, quantity(WindFactor(), '(1) the forecast / actual wind pair')),
    **{name: distribution(*spec) for name, spec in _FACTORS.items()})

#: Scenario fields a factor (or the drop seed) sets per drop: the scenario block may not.
PER_DROP_FIELDS = {'wind': 'factor wind', 'turn_rate_deg_s': 'factor turn_rate_deg_s',
                   'release.altitude_m': 'factor release_altitude_m',
                   'release.offset_enu_m': 'factor release_offset_m',
                   'release.heading_deg': 'the drawn heading', 'sensors.gps.model': 'factor sa',
                   'sensors.compass.bias_deg': 'factor compass_bias_deg',
                   'seed': 'the drop seed', 'faults': 'the faults section',
                   'sensors.gps.outage': 'the faults section'}


#: Fault kinds a Monte Carlo study draws per drop, with the scenario model whose fields they
#: draw (ranges from there) and the fields' defaults; a stuck riser's PMA is drawn uniformly.
MC_FAULTS = {
    'stuck_riser': (StuckRiserFault, {'start_s': 0.0}),
    'gas_leak': (GasLeakFault, {'rate_inputs_per_s': 0.1, 'start_s': 0.0}),
    'compass_bias_jump': (CompassBiasJump, {'start_s': 60.0, 'size_deg': 10.0}),
    'gps_outage': (GpsOutageSettings, {'start_s': 60.0, 'duration_s': 30.0}),
}


def _fault_kind(kind: str, model, defaults: dict):
    fields = {}
    for name, default in defaults.items():
        spec = param_spec(model, name)
        unit = model.model_fields[name].json_schema_extra or {}
        fields[name] = distribution(spec['min'], spec['max'], unit.get('unit', ''), default,
                                    model.model_fields[name].description.split(' [')[0])
    return create_model(
        f'Mc_{kind}', __base__=StrictModel,
        __doc__=f'Fault {kind!r} drawn per drop: with probability p, values drawn from the '
                'distributions.',
        p=(float, quantity(..., 'probability that a drop has this fault (the kinds are '
                           'exclusive: their p sum to at most 1)', '', ge=0.0, le=1.0)),
        **fields)


def _exclusive(faults):
    total = sum(getattr(faults, k).p for k in MC_FAULTS if getattr(faults, k) is not None)
    if total > 1.0 + 1e-12:
        raise ValueError(f'the fault probabilities p sum to {total:g}; must be at most 1 (a '
                         'drop has at most one fault)')
    return faults


McFaults = create_model(
    'McFaults', __base__=StrictModel,
    __doc__='Faults drawn per drop: at most one kind per drop (a drop without one is a '
            "'none' drop); the summary reports the CEP per kind.",
    __namespace__={'exclusive': model_validator(mode='after')(_exclusive)},
    **{kind: (_fault_kind(kind, *spec) | None,
              quantity(None, f'fault {kind} (null: never)'))
       for kind, spec in MC_FAULTS.items()})


def _is_set(model, dotted: str) -> bool:
    *path, last = dotted.split('.')
    for part in path:
        if part not in model.model_fields_set:
            return False
        model = getattr(model, part)
    return last in model.model_fields_set


#: What a sweep may vary: the scalar factors, the wind sub-factors (``wind.<name>``) and any
#: scenario field no factor sets per drop (``scenario.<dotted field>``).
SWEEPABLE = (*_FACTORS, *(f'wind.{k}' for k in _WIND),
             'scenario.<a field no factor sets, e.g. scenario.guidance.navigation>')
MAX_SWEEP_CELLS = 10_000


def _scenario_leaf(dotted: str) -> bool:
    """Whether ``dotted`` names a leaf field of the scenario block that no factor sets."""
    if dotted in PER_DROP_FIELDS:
        return False
    model, parts = ScenarioFields, dotted.split('.')
    for i, part in enumerate(parts):
        field = model.model_fields.get(part)
        if field is None or field.alias not in (None, part):
            return False
        inner = field.annotation
        is_model = isinstance(inner, type) and issubclass(inner, StrictModel)
        if i < len(parts) - 1:
            if not is_model:
                return False
            model = inner
        elif is_model:
            return False
    return True


def sweepable(name: str) -> bool:
    """Whether a sweep may vary ``name`` (:data:`SWEEPABLE`)."""
    if name.startswith('scenario.'):
        return _scenario_leaf(name[len('scenario.'):])
    return name in SWEEPABLE


class SweepAxis(StrictModel):
    """One swept factor and its grid: ``values``, or ``count`` points from ``low`` to
    ``high``."""

    factor: str = quantity(..., 'what to sweep: a factor (' + ', '.join(_FACTORS) + '), a '
                           'wind sub-factor (wind.forecast_age_h, ...) or a scenario field '
                           'no factor sets (scenario.guidance.navigation, ...); its '
                           'distribution becomes the grid value in each cell')
    values: list[bool | float | str] | None = quantity(
        None, 'the grid values (numbers, or the booleans / names a scenario field takes)',
        min_length=1, max_length=1000)
    low: float | None = quantity(None, 'first grid value (with high and count)')
    high: float | None = quantity(None, 'last grid value (with low and count)')
    count: int | None = quantity(None, 'number of grid values from low to high', '', ge=2,
                                 le=1000)

    @field_validator('factor')
    @classmethod
    def _known(cls, name: str) -> str:
        if not sweepable(name):
            raise ValueError('unknown factor; allowed: ' + ', '.join(SWEEPABLE))
        return name

    @model_validator(mode='after')
    def _one_grid(self):
        ranged = [k for k in ('low', 'high', 'count') if getattr(self, k) is not None]
        if (self.values is None) != (len(ranged) == 3) or (self.values is not None and ranged):
            raise ValueError('give either values or all of low, high and count')
        return self

    def grid(self) -> list:
        """The grid values, in order."""
        if self.values is not None:
            return list(self.values)
        step = (self.high - self.low) / (self.count - 1)
        return [self.low + i * step for i in range(self.count - 1)] + [self.high]


class Sweep(StrictModel):
    """A grid of one or two factors; every cell flies the config's drops (same seeds: common
    random numbers) with the swept factors set to the cell's values."""

    factors: list[SweepAxis] = quantity(..., 'the swept factors (one or two)', min_length=1,
                                        max_length=2)

    @model_validator(mode='after')
    def _distinct(self):
        names = [a.factor for a in self.factors]
        if len(set(names)) != len(names):
            raise ValueError(f'.factors: {names[0]} twice; sweep two different factors')
        cells = 1
        for a in self.factors:
            cells *= len(a.grid())
        if cells > MAX_SWEEP_CELLS:
            raise ValueError(f'.factors: {cells} cells; at most {MAX_SWEEP_CELLS}')
        return self


class MonteCarloFile(StrictModel):
    """A Monte Carlo study of guided drops (``schema: agas.montecarlo/1``): the paper's
    600-run study is agas_guidance/config/montecarlo_paper.yaml."""

    schema_: Literal[MONTECARLO_SCHEMA] = quantity(..., 'document type', alias='schema')
    name: str = quantity('montecarlo', 'study name (drop i is named <name>-<i>)')
    runs: int = quantity(600, 'number of drops', '', ge=1, le=MAX_RUNS)
    seed: int = quantity(0, 'root seed: fixes every drop', '', ge=0, le=MAX_SEED)
    scenario: ScenarioFields = quantity(ScenarioFields(), 'agas.scenario/1 fields shared by '
                                        'every drop, without those set per drop: '
                                        + ', '.join(PER_DROP_FIELDS))
    factors: Factors = quantity(Factors(), 'the randomised factors')
    sweep: Sweep | None = quantity(None, 'factors flown over a grid by agas montecarlo '
                                   '--sweep (null: none)')
    faults: McFaults = quantity(McFaults(), 'faults drawn per drop (none by default)')

    @model_validator(mode='after')
    def _per_drop_fields_and_wind_top(self):
        for dotted, by in PER_DROP_FIELDS.items():
            if _is_set(self.scenario, dotted):
                raise ValueError(f'scenario.{dotted} is set per drop by {by}; remove it from '
                                 'the scenario block')
        top = self.factors.wind.top_m
        altitude = self.factors.release_altitude_m
        if altitude is None:
            if self.scenario.release.altitude_m > top:
                raise ValueError(f'factors.release_altitude_m: releases at '
                                 f'{self.scenario.release.altitude_m:g} m, above the top of '
                                 f'the wind profiles (factors.wind.top_m = {top:g} m)')
            return self
        values = {'': altitude} if isinstance(altitude, float) else {
            f'.{k}': getattr(altitude, k) for k in ('value', 'low', 'high', 'mean')
            if hasattr(altitude, k)}
        for key, v in values.items():
            if v > top:
                raise ValueError(f'factors.release_altitude_m{key} = {v:g}: must be a number in '
                                 f'[{_ALTITUDE[0]:g}, {top:g}] m (at most factors.wind.top_m)')
        return self
