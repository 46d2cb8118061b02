"""The drops of a study: seeds, sampled factor values, scenarios, and export as scenario files.

See :mod:`agas_guidance.montecarlo` for the seeding: drop i of a root seed is fixed by its own
seed alone, whatever the run count, the chunking or the workers.
"""
from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import yaml

from agas_sim.core.schema_tools import param_spec
from agas_sim.core.settings import (CompassBiasJump, FaultSettings, GasLeakFault,
                                    StuckRiserFault)
from agas_sim.core.streams import stream

from .. import schemas
from ..scenario import SCHEMA as SCENARIO_SCHEMA
from ..scenario import GpsOutage, Scenario
from .config import DRAWS, WIND_FIELDS, MonteCarloConfig
from .wind_pairs import wind_pair

#: Per-drop factor columns of the results (:class:`agas_guidance.montecarlo.MonteCarloResult`)
#: and of the CSV, in order.
VALUE_COLUMNS = ('sa', 'release_offset_east_m', 'release_offset_north_m', 'turn_rate_deg_s',
                 'release_altitude_m', 'compass_bias_deg', 'heading_deg') + WIND_FIELDS


def drop_seed(root_seed: int, index: int) -> int:
    """Scenario seed of drop ``index`` of root seed ``root_seed``: 63 bits of the
    ``SeedSequence(root_seed, spawn_key=(index,))`` child (what ``spawn`` gives as child
    ``index``)."""
    child = np.random.SeedSequence(int(root_seed), spawn_key=(int(index),))
    return int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


@dataclass(frozen=True)
class McDrop:
    """One sampled drop: the resolved scenario and the factor values that made it."""

    index: int
    scenario: Scenario
    values: dict                           #: factor and wind sub-factor values, heading
    fault: str = 'none'                    #: the fault kind drawn (FAULT_KINDS)

    @property
    def forecast_error_mps(self) -> float:
        """RMS vector difference forecast - actual over the levels up to the release, m/s."""
        f, a = self.scenario.forecast, self.scenario.actual
        below = a.altitude_m <= self.scenario.release_altitude_m + 1e-9
        d2 = (f.east_mps - a.east_mps) ** 2 + (f.north_mps - a.north_mps) ** 2
        return float(np.sqrt(d2[below].mean()))


#: Fault kinds of a drop, by code (:attr:`McDrop.fault`, the results' ``fault_kind``).
FAULT_KINDS = ('none', *schemas.MC_FAULTS)
#: Order of the uniform variates of a drop's fault (stream 'faults'); append, never reorder.
FAULT_DRAWS = ('kind', 'riser') + tuple(f'{kind}.{name}' for kind, (_, fields) in
                                        schemas.MC_FAULTS.items() for name in fields)


def draw_fault(config: MonteCarloConfig, seed: int, scenario: Scenario) -> tuple[str, Scenario]:
    """The fault of the drop of seed ``seed`` (at most one kind, with the config's
    probabilities; own stream 'faults', so the factor draws do not change) and its scenario
    with it. Values are clipped to the fault fields' ranges."""
    u = dict(zip(FAULT_DRAWS, stream(seed, 'faults').random(len(FAULT_DRAWS)), strict=True))
    edge = 0.0
    for kind, (p, dists) in config.faults.items():
        edge += p
        if u['kind'] < edge:
            model = schemas.MC_FAULTS[kind][0]
            v = {name: float(np.clip(d.sample(u[f'{kind}.{name}']), *_range(model, name)))
                 for name, d in dists.items()}
            if kind == 'gps_outage':
                return kind, replace(scenario, gps_outage=GpsOutage(v['start_s'],
                                                                    v['duration_s']))
            if kind == 'stuck_riser':
                v['riser'] = min(int(4 * u['riser']), 3)
            block = {'stuck_riser': StuckRiserFault, 'gas_leak': GasLeakFault,
                     'compass_bias_jump': CompassBiasJump}[kind](**v)
            return kind, replace(scenario, faults=FaultSettings(**{kind: block}))
    return 'none', scenario


def _range(model, name: str) -> tuple[float, float]:
    spec = param_spec(model, name)
    return spec['min'], spec['max']


def sample_drops(config: MonteCarloConfig, indices: Sequence[int]) -> list[McDrop]:
    """The drops ``indices`` of the config (seeding: :mod:`agas_guidance.montecarlo`)."""
    drops = []
    levels = round(config.wind_top_m / config.wind_step_m) + 1
    base = config.base
    for i in indices:
        seed = drop_seed(config.seed, i)
        u = dict(zip(DRAWS, stream(seed, 'montecarlo').random(len(DRAWS)), strict=True))
        noise = stream(seed, 'wind').standard_normal((2, levels, 2))
        v = {}
        for name, dist in (*config.factors.items(), *config.wind.items()):
            key = 'release_offset_east' if name == 'release_offset_m' else name
            v[name] = float(np.clip(dist.sample(u[key]), *config.allowed(name)))
        offset = (v.pop('release_offset_m'), float(np.clip(config.factors[
            'release_offset_m'].sample(u['release_offset_north']),
            *config.allowed('release_offset_m'))), 0.0)
        v['release_offset_east_m'], v['release_offset_north_m'] = offset[:2]
        v['heading_deg'] = 360.0 * float(u['heading_deg'])
        name = f'{config.name}-{i:05d}'
        forecast, actual = wind_pair(v, noise, config.wind_top_m, config.wind_step_m, name)
        bias = 0.0 if base.compass_mode == 'perfect' else v['compass_bias_deg']
        scenario = replace(
            base, name=name, seed=seed, release_altitude_m=v['release_altitude_m'],
            release_offset_enu_m=offset,
            initial_yaw_rad=math.remainder(math.radians(v['heading_deg']), 2.0 * math.pi),
            forecast=forecast, actual=actual, turn_rate_deg_s=v['turn_rate_deg_s'],
            gps_model='sa' if v['sa'] >= 0.5 else 'no_sa', compass_bias_deg=bias)
        fault = 'none'
        if config.faults:
            fault, scenario = draw_fault(config, seed, scenario)
        drops.append(McDrop(int(i), scenario, v, fault))
    return drops


def scenario_document(drop: McDrop, config: MonteCarloConfig, forecast_file: str,
                      actual_file: str) -> dict:
    """The drop as an ``agas.scenario/1`` mapping naming its wind files: loaded with
    :func:`agas_guidance.scenario.load_scenario` it resolves to ``drop.scenario``."""
    s, v = drop.scenario, drop.values
    doc = {'schema': SCENARIO_SCHEMA, **copy.deepcopy(config.scenario)}
    doc['name'], doc['seed'] = s.name, s.seed
    doc['release'] = {**doc.get('release', {}), 'altitude_m': s.release_altitude_m,
                      'offset_enu_m': list(s.release_offset_enu_m),
                      'heading_deg': v['heading_deg']}
    doc['wind'] = {'forecast': forecast_file, 'actual': actual_file}
    doc['turn_rate_deg_s'] = s.turn_rate_deg_s
    sensors = doc.setdefault('sensors', {})
    sensors['gps'] = {**sensors.get('gps', {}), 'model': s.gps_model}
    sensors['compass'] = {**sensors.get('compass', {}), 'bias_deg': s.compass_bias_deg}
    if drop.fault == 'gps_outage':
        sensors['gps']['outage'] = {'start_s': s.gps_outage.start_s,
                                    'duration_s': s.gps_outage.duration_s}
    elif drop.fault != 'none':
        doc['faults'] = s.faults.model_dump(exclude_defaults=True)
    return doc


def write_drop(drop: McDrop, config: MonteCarloConfig, directory: str | Path) -> Path:
    """Write the drop as ``scenario.yaml`` with its two wind files into ``directory``; returns
    the scenario path (``agas drop --scenario PATH`` re-flies the drop)."""
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / 'wind_forecast.yaml').write_text(drop.scenario.forecast.to_yaml(),
                                               encoding='utf-8')
    (folder / 'wind_actual.yaml').write_text(drop.scenario.actual.to_yaml(), encoding='utf-8')
    doc = scenario_document(drop, config, 'wind_forecast.yaml', 'wind_actual.yaml')
    path = folder / 'scenario.yaml'
    path.write_text(f'# Drop {drop.index} of Monte Carlo {config.name!r} (root seed '
                    f'{config.seed}).\n' + yaml.safe_dump(doc, sort_keys=False),
                    encoding='utf-8')
    return path
