"""The parameters of every node of a drop: one function from a scenario, for both shells.

:func:`drop_parameters` maps a resolved :class:`~agas_guidance.scenario.Scenario` (and its
planned release point) to what dynamics_node, pma_node, gps_node, compass_node and
guidance_node are given. ``agas drop`` starts the nodes with these parameters (plus the graph's
own: truth rate, lock-step, timeouts; wind profiles written to files); the batch engine builds
its plant, sensor models and guidance from the same mappings with the same core constructors
the nodes use (:meth:`agas_sim.core.plant.PlantConfig.from_parameters`,
:func:`agas_sim.core.gps.gps_model`, :func:`agas_sim.core.compass.compass_model`,
:meth:`agas_sim.core.pma.PmaParams.from_parameters`,
:meth:`agas_guidance.planner.PlanRequest.from_parameters`,
:meth:`agas_guidance.control.BangBangParams.from_parameters`). So a scenario field reaches both
shells through one mapping, and the graph cannot drift from the core.

Wind profiles are passed as :class:`~agas_sim.core.wind.WindProfile` objects (the nodes also
take a file or a shipped profile name).
"""
from __future__ import annotations

import numpy as np

from agas_sim.core import pma
from agas_sim.core.compass import COMPASS_BIAS_LIMIT_DEG, COMPASS_DYNAMIC_FRACTION

from .scenario import Scenario

DYNAMICS = ('agas_sim', 'dynamics_node')
PMA = ('agas_sim', 'pma_node')
GPS = ('agas_sim', 'gps_node')
COMPASS = ('agas_sim', 'compass_node')
GUIDANCE = ('agas_guidance', 'guidance_node')
#: The drop's nodes, by (package, executable), in start order.
NODES = (DYNAMICS, PMA, GPS, COMPASS, GUIDANCE)


def guidance_parameters(s: Scenario) -> dict:
    """guidance_node's parameters (what the plan needs; no release point yet)."""
    return {'enabled': s.guidance_enabled, 'navigation': s.navigation, 'canopy': s.canopy.name,
            'payload_kg': s.payload_kg, 'forecast_wind': s.forecast,
            'release_altitude_m': s.release_altitude_m,
            'target_enu_m': [float(v) for v in s.target_en], **_origin(s),
            'nav_rate_hz': s.gps_rate_hz, 'step_s': s.step_s, 'cone_top_m': s.cone_top_m,
            'cone_ground_m': s.cone_ground_m, 'deadband_m': s.deadband_m,
            'axis_threshold': s.axis_threshold, 'command_timeout_s': s.command_timeout_s,
            'law': s.law, 'input_price_m': s.input_price_m,
            'wind_correlation_length_m': s.wind_correlation_length_m,
            'gas_budget_inputs': s.gas_budget_inputs}


def drop_parameters(s: Scenario, carp_enu_m) -> dict[tuple[str, str], dict]:
    """The parameters of every node of the drop ``s`` planned to release at ``carp_enu_m``
    (the actual release is the CARP plus the scenario's offset), by (package, executable)."""
    release = np.asarray(carp_enu_m) + np.asarray(s.release_offset_enu_m)
    outage = s.gps_outage
    params = {
        DYNAMICS: {'canopy': s.canopy.name, 'payload_kg': s.payload_kg, 'wind_profile': s.actual,
                   'release_position_m': [float(v) for v in release],
                   'initial_yaw_rad': s.initial_yaw_rad, 'turn_rate_deg_s': s.turn_rate_deg_s,
                   'ground_altitude_m': s.ground_altitude_m, 'step_s': s.step_s,
                   'turbulence_w20_mps': s.turbulence_w20_mps, 'seed': s.seed},
        PMA: {'gas_budget_inputs': s.gas_budget_inputs, 'enforce_budget': s.enforce_budget,
              'vent_time_constant_s': pma.VENT_TIME_CONSTANT_S,
              'pressurise_time_constant_s': pma.PRESSURISE_TIME_CONSTANT_S},
        GPS: {'model': s.gps_model, 'rate_hz': s.gps_rate_hz, 'seed': s.seed, **_origin(s),
              'outage_start_s': outage.start_s if outage else -1.0,
              'outage_duration_s': outage.duration_s if outage else 0.0,
              'outage_mode': outage.mode if outage else 'no_fix'},
        COMPASS: {'mode': s.compass_mode, 'rate_hz': s.compass_rate_hz, 'seed': s.seed,
                  'bias_deg': s.compass_bias_deg, 'bias_limit_deg': COMPASS_BIAS_LIMIT_DEG,
                  'dynamic_fraction': COMPASS_DYNAMIC_FRACTION},
        GUIDANCE: guidance_parameters(s),
    }
    _add_faults(params, s)
    return params


#: The node publishing each topic a message-loss fault may name.
PUBLISHER = {'/sim/truth': DYNAMICS, '/gps/fix': GPS, '/gps/vel': GPS,
             '/compass/heading': COMPASS, '/pma/command': GUIDANCE, '/pma/state': PMA}


def _add_faults(params: dict, s: Scenario) -> None:
    """The scenario's faults as node parameters: the stuck valve to the actuators and to the
    plant (which extrapolates the valves between answers), the leak to the actuators, the bias
    jump to the compass, each lost topic to its publisher (``message_loss``: 'topic=p,...')."""
    f = s.faults
    stuck = {'stuck_riser': f.stuck_riser.riser if f.stuck_riser else -1,
             'stuck_from_s': f.stuck_riser.start_s if f.stuck_riser else 0.0}
    params[DYNAMICS].update(stuck)
    params[PMA].update(stuck, leak_rate_inputs_per_s=f.gas_leak.rate_inputs_per_s
                       if f.gas_leak else 0.0,
                       leak_from_s=f.gas_leak.start_s if f.gas_leak else 0.0)
    jump = f.compass_bias_jump
    params[COMPASS].update(bias_jump_start_s=jump.start_s if jump else -1.0,
                           bias_jump_deg=jump.size_deg if jump else 0.0)
    for node in set(PUBLISHER.values()):
        params[node]['message_loss'] = ','.join(
            f'{loss.topic}={loss.p!r}' for loss in f.message_loss if PUBLISHER[loss.topic] == node)


def _origin(s: Scenario) -> dict:
    return {'origin_latitude_deg': s.origin.lat_deg, 'origin_longitude_deg': s.origin.lon_deg,
            'origin_altitude_m': s.origin.h_m}
