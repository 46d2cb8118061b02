"""Drop scenarios: the resolved drop (:class:`Scenario`), its loading and per-drop draws.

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

(an example; every key but ``schema`` may be omitted). The fields, their defaults, ranges and
units are the model :class:`agas_guidance.schemas.ScenarioFile` (JSON Schema: ``agas schema
scenario``, ``docs/schemas/scenario.schema.json``). The per-drop draws (turn rate, compass
bias, heading, in that order) come from the scenario seed's ``'scenario'`` stream
(:func:`agas_sim.core.streams.stream`), so a seed fixes the drop in every shell.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from agas_sim.core.canopy import Canopy, get_canopy
from agas_sim.core.compass import draw_compass_bias
from agas_sim.core.frames import GeodeticOrigin
from agas_sim.core.schema_tools import InputError, load_document, validate
from agas_sim.core.settings import FaultSettings
from agas_sim.core.streams import stream
from agas_sim.core.wind import WindProfile, resolve_wind_profile

from .schemas import SCENARIO_SCHEMA, ScenarioFields, ScenarioFile

SCHEMA = SCENARIO_SCHEMA
TURN_RATE_MEAN_DEG_S = 1.8   #: paper: N(1.8, 1.0) deg/s from G-12 drops
TURN_RATE_SIGMA_DEG_S = 1.0


@dataclass(frozen=True)
class GpsOutage:
    """GPS outage window: sim time [start_s, start_s + duration_s)."""

    start_s: float
    duration_s: float
    mode: str = 'no_fix'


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
    turbulence_w20_mps: float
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
    law: str
    input_price_m: float
    wind_correlation_length_m: float
    gas_budget_inputs: int
    enforce_budget: bool
    step_s: float
    faults: FaultSettings = FaultSettings()     #: injected faults (none by default)

    @property
    def ground_altitude_m(self) -> float:
        """Ground height used for the air density (the drop-zone origin height)."""
        return self.origin.h_m


class ScenarioError(InputError):
    """Invalid scenario; the message names the field (dotted path) and what is allowed."""


def load_scenario(path: str | Path, seed: int | None = None) -> Scenario:
    """Load, validate and resolve a scenario file (``seed`` overrides the file's)."""
    path = Path(path)
    return load_document(path, 'scenario', ScenarioError,
                         lambda doc: scenario_from_dict(doc, base_dir=path.parent, seed=seed))


def scenario_from_dict(doc, base_dir: str | Path | None = None,
                       seed: int | None = None) -> Scenario:
    """Validate a scenario mapping (:class:`~agas_guidance.schemas.ScenarioFile`) and resolve
    its draws; ``seed`` overrides the mapping's."""
    if seed is not None and isinstance(doc, dict):
        doc = {**doc, 'seed': seed}
    return resolve_scenario(validate(ScenarioFile, doc, ScenarioError), base_dir)


def resolve_scenario(f: ScenarioFields, base_dir: str | Path | None = None) -> Scenario:
    """The drop a validated scenario describes: canopy, winds (files relative to ``base_dir``)
    and the seed's draws resolved."""
    canopy = get_canopy(f.canopy)
    release = f.release
    offset = tuple(release.offset_enu_m)
    winds = {}
    for kind in ('forecast', 'actual'):
        try:
            winds[kind] = resolve_wind_profile(getattr(f.wind, kind), base_dir)
        except ValueError as exc:
            raise ScenarioError(f'wind.{kind}: {exc}') from None
        top = release.altitude_m + max(offset[2], 0.0)
        if winds[kind].top_m < top:
            raise ScenarioError(f"wind.{kind}: profile '{winds[kind].name}' ends at "
                                f'{winds[kind].top_m:g} m, below the release at {top:g} m')
    gps, compass, guidance = f.sensors.gps, f.sensors.compass, f.guidance
    outage = None if gps.outage is None else GpsOutage(gps.outage.start_s,
                                                       gps.outage.duration_s, gps.outage.mode)

    draws = stream(f.seed, 'scenario')         # fixed order: turn rate, bias, heading
    turn = draws.normal(TURN_RATE_MEAN_DEG_S, TURN_RATE_SIGMA_DEG_S)
    bias = float(draw_compass_bias(draws))
    heading = draws.uniform(0.0, 360.0)
    if f.turn_rate_deg_s is not None:
        turn = f.turn_rate_deg_s
    if compass.bias_deg is not None:
        bias = compass.bias_deg
    if compass.mode == 'perfect':
        bias = 0.0
    if release.heading_deg is not None:
        heading = release.heading_deg
    dz = f.drop_zone
    return Scenario(
        name=f.name, seed=f.seed, canopy=canopy,
        payload_kg=canopy.payload_kg if f.payload_kg is None else f.payload_kg,
        origin=GeodeticOrigin(dz.latitude_deg, dz.longitude_deg, dz.altitude_m, name=f.name),
        target_en=tuple(f.target_enu_m), release_altitude_m=release.altitude_m,
        release_offset_enu_m=offset,
        initial_yaw_rad=math.remainder(math.radians(heading), 2.0 * math.pi),
        forecast=winds['forecast'], actual=winds['actual'], turn_rate_deg_s=float(turn),
        turbulence_w20_mps=f.turbulence_w20_mps,
        gps_model=gps.model, gps_rate_hz=gps.rate_hz, gps_outage=outage,
        compass_mode=compass.mode, compass_rate_hz=compass.rate_hz, compass_bias_deg=bias,
        guidance_enabled=guidance.enabled, navigation=guidance.navigation,
        cone_top_m=guidance.cone_top_m, cone_ground_m=guidance.cone_ground_m,
        deadband_m=guidance.deadband_m, axis_threshold=guidance.axis_threshold,
        command_timeout_s=guidance.command_timeout_s, law=guidance.law,
        input_price_m=guidance.input_price_m,
        wind_correlation_length_m=guidance.wind_correlation_length_m,
        gas_budget_inputs=f.pma.gas_budget_inputs, enforce_budget=f.pma.enforce_budget,
        step_s=f.sim.step_s, faults=f.faults)
