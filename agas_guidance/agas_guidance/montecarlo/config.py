"""Monte Carlo configs: the validated study (:class:`MonteCarloConfig`) and its factor
distributions.

The file format is :class:`agas_guidance.schemas.MonteCarloFile` (fields, ranges, defaults;
``agas schema montecarlo``); :func:`config_from_dict` validates a mapping with it and resolves
the shared scenario block and the factors into :class:`Distribution` objects.
"""
from __future__ import annotations

import copy
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import scipy.special

from agas_sim.core.schema_tools import InputError, load_document, validate

from .. import schemas
from ..scenario import Scenario, ScenarioError, resolve_scenario

SCHEMA = schemas.MONTECARLO_SCHEMA

#: The six factors of the paper, in the order of their draws.
FACTORS = ('wind', 'sa', 'release_offset_m', 'turn_rate_deg_s', 'release_altitude_m',
           'compass_bias_deg')
#: Sub-factors of the wind factor (the wind pair generator,
#: :func:`agas_guidance.montecarlo.wind_pairs.wind_pair`).
WIND_FIELDS = ('surface_speed_mps', 'direction_deg', 'shear_mps_per_km', 'veer_deg_per_km',
               'layer_sigma_mps', 'layer_length_m', 'forecast_age_h',
               'error_sigma_mps', 'error_growth_mps_per_h', 'error_length_m')
#: Value :func:`freeze` (and :func:`agas_guidance.montecarlo.one_at_a_time`) fixes a factor
#: at (None: the mean of its distribution); the wind factor freezes its forecast age at 0 h.
FROZEN = {'sa': 0.0, 'release_offset_m': 0.0, 'turn_rate_deg_s': None,
          'release_altitude_m': None, 'compass_bias_deg': 0.0}
#: Order of the uniform variates of a drop (stream 'montecarlo'); append, never reorder.
DRAWS = ('sa', 'release_offset_east', 'release_offset_north', 'turn_rate_deg_s',
         'release_altitude_m', 'compass_bias_deg', 'heading_deg') + WIND_FIELDS


class MonteCarloError(InputError):
    """Invalid Monte Carlo config; the message names the field and what is allowed."""


@dataclass(frozen=True)
class Distribution:
    """A scalar distribution, sampled from one uniform variate by its inverse CDF.

    ``kind`` 'constant' (``a`` = value), 'uniform' (``a`` = low, ``b`` = high), 'normal'
    (``a`` = mean, ``b`` = sigma) or 'bernoulli' (``a`` = p; 1 with probability p, else 0).
    """

    kind: str
    a: float
    b: float = 0.0

    def sample(self, u: np.ndarray) -> np.ndarray:
        """Values for uniform variates ``u`` in [0, 1) (one per drop)."""
        u = np.asarray(u, dtype=float)
        if self.kind == 'constant':
            return np.full(u.shape, self.a)
        if self.kind == 'uniform':
            return self.a + (self.b - self.a) * u
        if self.kind == 'normal':
            return self.a + self.b * scipy.special.ndtri(u)
        return (u < self.a).astype(float)

    @property
    def mean(self) -> float:
        return {'constant': self.a, 'uniform': 0.5 * (self.a + self.b), 'normal': self.a,
                'bernoulli': self.a}[self.kind]

    @property
    def random(self) -> bool:
        """Whether the draws vary."""
        return {'constant': False, 'uniform': self.b > self.a, 'normal': self.b > 0.0,
                'bernoulli': 0.0 < self.a < 1.0}[self.kind]

    def to_doc(self):
        if self.kind == 'constant':
            return self.a
        keys = {'uniform': ('low', 'high'), 'normal': ('mean', 'sigma'),
                'bernoulli': ('p',)}[self.kind]
        return {'dist': self.kind, **dict(zip(keys, (self.a, self.b)[:len(keys)], strict=True))}


def constant(value: float) -> Distribution:
    return Distribution('constant', float(value))


def distribution_of(spec) -> Distribution:
    """The :class:`Distribution` of a validated factor (a number or a distribution model of
    :mod:`agas_guidance.schemas`)."""
    if isinstance(spec, float):
        return constant(spec)
    return {'constant': lambda: constant(spec.value),
            'uniform': lambda: Distribution('uniform', spec.low, spec.high),
            'normal': lambda: Distribution('normal', spec.mean, spec.sigma),
            'bernoulli': lambda: Distribution('bernoulli', spec.p)}[spec.dist]()


@dataclass(frozen=True)
class MonteCarloConfig:
    """A validated Monte Carlo config (:mod:`agas_guidance.montecarlo`)."""

    name: str
    runs: int
    seed: int
    scenario: dict                         #: the shared scenario block (agas.scenario/1)
    factors: dict                          #: factor name -> Distribution
    wind: dict                             #: wind sub-factor -> Distribution
    wind_top_m: float
    wind_step_m: float
    base: Scenario                         #: the shared scenario, resolved
    #: swept factors and their grids, ``((factor, (value, ...)), ...)`` (:mod:`.sweep`)
    sweep: tuple = ()
    #: fault kind -> (probability, {field: Distribution}) (schemas.MC_FAULTS; empty: none)
    faults: dict = field(default_factory=dict)

    def allowed(self, name: str) -> tuple[float, float]:
        """Range the draws of factor or wind sub-factor ``name`` are clipped to."""
        return _allowed(name, self.wind_top_m)

    def to_doc(self) -> dict:
        """The config as a mapping :func:`config_from_dict` accepts."""
        factors = {name: d.to_doc() for name, d in self.factors.items()}
        factors['wind'] = {**{k: d.to_doc() for k, d in self.wind.items()},
                           'top_m': self.wind_top_m, 'step_m': self.wind_step_m}
        doc = {'schema': SCHEMA, 'name': self.name, 'runs': self.runs, 'seed': self.seed,
               'scenario': copy.deepcopy(self.scenario), 'factors': factors}
        if self.sweep:
            doc['sweep'] = {'factors': [{'factor': name, 'values': list(values)}
                                        for name, values in self.sweep]}
        if self.faults:
            doc['faults'] = {kind: {'p': p, **{k: d.to_doc() for k, d in values.items()}}
                             for kind, (p, values) in self.faults.items()}
        return doc


def load_config(path: str | Path) -> MonteCarloConfig:
    """Load and validate a Monte Carlo config file."""
    return load_document(Path(path), 'config', MonteCarloError, config_from_dict)


def default_config_path() -> Path:
    """The paper study, ``montecarlo_paper.yaml``: the installed config (ament index; else
    ``<prefix>/share`` of a plain ``pip install``, no ROS), else the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = Path(get_package_share_directory('agas_guidance')) / 'config'
    except (ImportError, LookupError, OSError, ValueError):
        path = Path(sys.prefix) / 'share' / 'agas_guidance' / 'config'
        if not path.is_dir():
            path = Path(__file__).resolve().parents[2] / 'config'
    return path / 'montecarlo_paper.yaml'


def config_from_dict(doc, runs: int | None = None, seed: int | None = None,
                     navigation: str | None = None, law: str | None = None) -> MonteCarloConfig:
    """Validate a config mapping (:class:`agas_guidance.schemas.MonteCarloFile`); ``runs``,
    ``seed``, ``navigation``, ``law`` (the guidance law) override the file's."""
    if isinstance(doc, dict):
        doc = copy.deepcopy(doc)
        for key, value in (('runs', runs), ('seed', seed)):
            if value is not None:
                doc[key] = value
        for key, value in (('navigation', navigation), ('law', law)):
            if value is not None and isinstance(doc.setdefault('scenario', {}), dict):
                guidance = doc['scenario'].setdefault('guidance', {})
                if isinstance(guidance, dict):
                    guidance[key] = value
    f = validate(schemas.MonteCarloFile, doc, MonteCarloError)
    try:
        base = resolve_scenario(f.scenario)
    except ScenarioError as exc:
        raise MonteCarloError(f'scenario: {exc}') from None
    factors = {name: (constant(base.release_altitude_m) if spec is None
                      else distribution_of(spec))
               for name in FACTORS[1:] for spec in [getattr(f.factors, name)]}
    wind = {name: distribution_of(getattr(f.factors.wind, name)) for name in WIND_FIELDS}
    faults = {kind: (spec.p, {name: distribution_of(getattr(spec, name))
                              for name in schemas.MC_FAULTS[kind][1]})
              for kind in schemas.MC_FAULTS for spec in [getattr(f.faults, kind)]
              if spec is not None and spec.p > 0.0}
    sweep = () if f.sweep is None else tuple((a.factor, tuple(a.grid()))
                                             for a in f.sweep.factors)
    return MonteCarloConfig(f.name, f.runs, f.seed, copy.deepcopy(doc.get('scenario') or {}),
                            factors, wind, f.factors.wind.top_m, f.factors.wind.step_m, base,
                            sweep, faults)


def _allowed(name: str, wind_top_m: float) -> tuple[float, float]:
    lo, hi = schemas.FACTOR_BOUNDS[name]
    return (lo, min(hi, wind_top_m)) if name == 'release_altitude_m' else (lo, hi)


def freeze(config: MonteCarloConfig, factor: str) -> MonteCarloConfig:
    """The config with ``factor`` fixed (:data:`FROZEN`; the wind factor freezes the forecast
    age at 0 h, the freshest forecast); every other draw of every drop is unchanged."""
    if factor == 'wind':
        return replace(config, wind={**config.wind, 'forecast_age_h': constant(0.0)})
    if factor not in config.factors:
        raise ValueError(f"unknown factor '{factor}'; allowed: {', '.join(FACTORS)}")
    value = config.factors[factor].mean if FROZEN[factor] is None else FROZEN[factor]
    return replace(config, factors={**config.factors, factor: constant(value)})
