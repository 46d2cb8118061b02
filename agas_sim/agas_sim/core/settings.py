"""Settings of a simulated drop: the scenario blocks the simulator's nodes mirror.

The scenario file (:class:`agas_guidance.schemas.ScenarioFile`) is made of these blocks, the
PMA gas budget (:class:`agas_sim.core.pma.PmaSettings`) and the guidance block. gps_node,
compass_node, pma_node and dynamics_node declare the parameters that mirror these fields with
the fields' descriptions and ranges (:func:`agas_sim.core.schema_tools.param_spec`), so that a
range is written once. Units: SI, angles in degrees where the field name says so.
"""
from __future__ import annotations

from typing import Literal

from .canopy import load_canopies
from .compass import COMPASS_BIAS_LIMIT_DEG, COMPASS_MODES
from .frames import YPG_DROP_ZONE
from .gps import GPS_KINDS
from .schema_tools import StrictModel, quantity

#: Canopy types of the shipped table (``agas_sim/data/canopies.yaml``).
CANOPIES = tuple(sorted(load_canopies()))
#: Compass modes of a scenario: the core model's, and 'perfect' (no error at all).
SCENARIO_COMPASS_MODES = (*COMPASS_MODES, 'perfect')
OUTAGE_MODES = ('no_fix', 'silent')
#: Most seeds: a scenario seed is a non-negative 63-bit integer.
MAX_SEED = 2**63 - 1


class PlantSettings(StrictModel):
    """The canopy, its payload and turn rate (top-level fields of the scenario file)."""

    canopy: Literal[CANOPIES] = quantity('C-9', 'canopy type from agas_sim/data/canopies.yaml')
    payload_kg: float | None = quantity(None, "suspended payload mass (null: the canopy's "
                                        'default payload)', 'kg', ge=0.1, le=20000.0)
    turn_rate_deg_s: float | None = quantity(None, 'constant canopy turn rate, CCW positive '
                                             '(null: drawn per drop from the paper\'s '
                                             'N(1.8, 1.0) deg/s)', 'deg/s', ge=-30.0, le=30.0)
    turbulence_w20_mps: float = quantity(
        0.0, 'Dryden turbulence (MIL-F-8785C low-altitude form) of this intensity: the mean '
        'wind at 20 ft (light 7.7, moderate 15.4, severe 23.1); 0: off', 'm/s',
        ge=0.0, le=40.0)


class DropZone(StrictModel):
    """The drop zone: origin of the ENU world frame, the ground under the target (WGS-84)."""

    latitude_deg: float = quantity(YPG_DROP_ZONE.lat_deg, 'WGS-84 latitude of the ENU '
                                   'world-frame origin', 'deg', ge=-90.0, le=90.0)
    longitude_deg: float = quantity(YPG_DROP_ZONE.lon_deg, 'WGS-84 longitude of the ENU '
                                    'world-frame origin, east', 'deg', ge=-180.0, le=180.0)
    altitude_m: float = quantity(YPG_DROP_ZONE.h_m, 'ellipsoidal height of the origin, also '
                                 'the ground height for the air density', 'm',
                                 ge=-400.0, le=5000.0)


class GpsOutageSettings(StrictModel):
    """A GPS outage: sim time window [start_s, start_s + duration_s)."""

    start_s: float = quantity(..., 'start of the outage window, sim time', 's',
                              ge=0.0, le=1.0e5)
    duration_s: float = quantity(..., 'length of the outage window', 's', ge=0.0, le=1.0e5)
    mode: Literal[OUTAGE_MODES] = quantity('no_fix', "output inside the outage: 'no_fix' "
                                           "(NavSatFix with STATUS_NO_FIX, no /gps/vel) or "
                                           "'silent' (nothing)")


class GpsSettings(StrictModel):
    """The GPS receiver."""

    model: Literal[GPS_KINDS] = quantity('sa', "GPS error model: 'sa' (Selective Availability "
                                         "on, ARMAX), 'no_sa' (SA off, Draper-style), "
                                         "'perfect' (no error)")
    rate_hz: float = quantity(1.0, 'fix rate, sim time; 1/rate_hz must be a whole number of '
                              "ns and, for model 'sa', divide the 15-s ARMAX interval", 'Hz',
                              ge=0.01, le=100.0)
    outage: GpsOutageSettings | None = quantity(None, 'outage window (null: none)')


class CompassSettings(StrictModel):
    """The heading sensor (compass / AHRS)."""

    mode: Literal[SCENARIO_COMPASS_MODES] = quantity(
        'paper', "dynamic error: 'paper' (literal: + 2 % of the bearing in deg), 'gaussian' "
        "(zero-mean noise of the same spread), 'perfect' (no error, no bias)")
    rate_hz: float = quantity(1.0, 'heading rate, sim time; 1/rate_hz must be a whole number '
                              'of ns', 'Hz', ge=0.01, le=100.0)
    bias_deg: float | None = quantity(None, 'static bias added to the bearing (null: drawn '
                                      'per drop, uniform within the limit)', 'deg',
                                      ge=-COMPASS_BIAS_LIMIT_DEG, le=COMPASS_BIAS_LIMIT_DEG)


class SensorSettings(StrictModel):
    """The navigation sensors."""

    gps: GpsSettings = quantity(GpsSettings(), 'the GPS receiver')
    compass: CompassSettings = quantity(CompassSettings(), 'the heading sensor')


class SimSettings(StrictModel):
    """The integration."""

    step_s: float = quantity(0.05, 'integration step (RK4), the same in every shell', 's',
                             ge=0.001, le=0.5)


# ----------------------------------------------------------------------------------------
# Faults (the scenario's ``faults`` block; the GPS outage stays in sensors.gps.outage)
# ----------------------------------------------------------------------------------------
#: Topics a ``faults.message_loss`` entry may name: what the drop's nodes publish in the
#: lock-step loop.
LOSSY_TOPICS = ('/sim/truth', '/gps/fix', '/gps/vel', '/compass/heading', '/pma/command',
                '/pma/state')
#: Highest loss probability of a topic (at 1 nothing would ever arrive).
MAX_LOSS_P = 0.9


class StuckRiserFault(StrictModel):
    """One PMA whose valve sticks: from ``start_s`` on it neither vents nor re-pressurises."""

    riser: int = quantity(..., 'index of the stuck PMA: 0 = A (body +x), 1 = B (+y), 2 = C '
                          '(-x), 3 = D (-y)', '', ge=0, le=3)
    start_s: float = quantity(0.0, 'sim time from which the valve is stuck in the state it '
                              'has then', 's', ge=0.0, le=1.0e5)


class GasLeakFault(StrictModel):
    """A leaking gas supply: the budget shrinks at a constant rate from ``start_s`` on."""

    rate_inputs_per_s: float = quantity(..., 'gas lost, in control inputs per second',
                                        'inputs/s', ge=0.0, le=100.0)
    start_s: float = quantity(0.0, 'sim time at which the leak starts', 's', ge=0.0, le=1.0e5)


class CompassBiasJump(StrictModel):
    """A step in the compass bias: from ``start_s`` on the bearing is off by ``size_deg`` more."""

    start_s: float = quantity(..., 'sim time of the jump', 's', ge=0.0, le=1.0e5)
    size_deg: float = quantity(..., 'bias added to the bearing from then on', 'deg',
                               ge=-180.0, le=180.0)


class MessageLossFault(StrictModel):
    """Messages of one topic lost with probability ``p`` each (every publication, re-sends
    included), drawn from the scenario seed."""

    topic: Literal[LOSSY_TOPICS] = quantity(..., 'topic whose messages are lost')
    p: float = quantity(..., 'probability that a message is lost', '', ge=0.0, le=MAX_LOSS_P)


class FaultSettings(StrictModel):
    """Injected faults (every one off by default)."""

    stuck_riser: StuckRiserFault | None = quantity(None, 'a stuck PMA valve (null: none)')
    gas_leak: GasLeakFault | None = quantity(None, 'a leaking gas supply (null: none)')
    compass_bias_jump: CompassBiasJump | None = quantity(None, 'a step in the compass bias '
                                                         '(null: none)')
    message_loss: list[MessageLossFault] = quantity([], 'lost messages, per topic (graph '
                                                    'only: the lock-step re-sends absorb '
                                                    'them, see docs/faults.md)',
                                                    max_length=len(LOSSY_TOPICS))
