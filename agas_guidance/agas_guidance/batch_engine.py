"""The whole guided drop in the pure core, vectorised over drops: the batch engine.

One function, :func:`run_drops`, flies n drops at once with exactly the steps the node graph
takes (docs/architecture.md): at every navigation epoch (the GPS period) the truth is read
back as Odometry would carry it, the GPS and compass models measure it, the measurements go
through their message round trips (:mod:`agas_sim.core.message_roundtrip`), the navigation
filter and the bang-bang law compute the vent command, and the actuators apply it; between
epochs the plant integrates with the fixed RK4 step. The set-up comes from the same per-node
parameters the nodes get (:mod:`agas_guidance.drop_parameters`). The same scenario and seed
therefore give the same drop here and through the nodes, and drop i of a batch is the drop
its scenario gives alone.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from agas_sim.core import pma
from agas_sim.core.compass import bias_jump, compass_model, with_bias_jump
from agas_sim.core.frames import GeodeticOrigin, enu_yaw_to_bearing_deg
from agas_sim.core.gps import gps_model, outage_window_ns
from agas_sim.core.message_roundtrip import (compass_yaw_received, fix_received, sigma_received,
                                             truth_received)
from agas_sim.core.plant import Plant, PlantConfig, make_plant, ns_to_s, period_ns

from .drop_parameters import COMPASS, DYNAMICS, GPS, GUIDANCE, PMA, drop_parameters
from .drop_parameters import guidance_parameters
from .navigation import Navigator
from .planner import Plan, PlanRequest, plan_drops
from .scenario import Scenario
from .tracking import make_guidance

#: Longest flight the engine integrates before giving up, s.
MAX_FLIGHT_S = 7200.0


@dataclass
class EpochLog:
    """Per-epoch record of the drops (arrays (n, epochs, ...)), for plots and tests."""

    t_s: list = field(default_factory=list)
    truth_enu: list = field(default_factory=list)
    estimate_enu: list = field(default_factory=list)
    planned_en: list = field(default_factory=list)
    error_m: list = field(default_factory=list)
    cone_m: list = field(default_factory=list)
    active: list = field(default_factory=list)
    vent: list = field(default_factory=list)
    gps_ok: list = field(default_factory=list)
    flying: list = field(default_factory=list)
    predicted_impact_en: list = field(default_factory=list)   #: law pip, else NaN
    wind_en: list = field(default_factory=list)               #: law pip's estimate, else NaN

    def arrays(self) -> dict[str, np.ndarray]:
        """The log as arrays, drops first: ``{'t_s': (E,), 'truth_enu': (n, E, 3), ...}``."""
        out = {'t_s': np.array(self.t_s)}
        for name in self.__dataclass_fields__:
            if name != 't_s':
                out[name] = np.stack(getattr(self, name), axis=1)
        return out


@dataclass
class DropResults:
    """Outcome of n drops."""

    scenarios: list[Scenario]
    impact_enu_m: np.ndarray      #: (n, 3)
    miss_m: np.ndarray            #: (n,) horizontal distance from the target
    control_inputs: np.ndarray    #: (n,) PMA inputs (vents) used
    flight_time_s: np.ndarray     #: (n,)
    release_enu_m: np.ndarray     #: (n, 3) actual release point
    carp_enu_m: np.ndarray        #: (n, 3) planned release point
    plan: Plan
    log: EpochLog | None = None

    @property
    def n(self) -> int:
        return len(self.scenarios)


class _Group:
    """Drops sharing navigation mode, compass model, guidance constants and drop zone (their GPS
    models may differ: one model per kind, each over its own drops). Built from the drops' node
    parameters (:func:`~agas_guidance.drop_parameters.drop_parameters`) as the nodes build
    theirs."""

    def __init__(self, rows: np.ndarray, params: Sequence[dict], plan: Plan):
        g = params[0][GUIDANCE]
        self.rows = rows
        self.origin = GeodeticOrigin(g['origin_latitude_deg'], g['origin_longitude_deg'],
                                     g['origin_altitude_m'])
        gps = [p[GPS] for p in params]
        gps_dt = ns_to_s(period_ns(gps[0]['rate_hz'], 'sensors.gps.rate_hz'))
        kinds = np.array([q['model'] for q in gps])
        self.gps = [(np.flatnonzero(kinds == kind),
                     gps_model([q for q in gps if q['model'] == kind], gps_dt))
                    for kind in dict.fromkeys(kinds)]
        compass = [p[COMPASS] for p in params]
        self.compass = compass_model(compass, ns_to_s(period_ns(compass[0]['rate_hz'],
                                                                'sensors.compass.rate_hz')))
        nav = Navigator(g['navigation'], len(rows), gps_dt)
        m = len(rows)
        position_sigma, velocity_sigma = np.empty((m, 3)), np.empty((m, 3))
        for sub, model in self.gps:
            position_sigma[sub] = sigma_received(model.position_sigma_m)
            velocity_sigma[sub] = sigma_received(model.velocity_sigma_mps)
        self.sigmas = (position_sigma, velocity_sigma,
                       np.full(m, sigma_received(self.compass.heading_sigma_rad)))
        self.guidance = make_guidance([p[GUIDANCE] for p in params], plan.trajectory.take(rows),
                                      plan.carp_enu_m[rows, 2], nav)
        self.outages = [outage_window_ns(q) for q in gps]
        self.jump = bias_jump(compass)
        self.yaw_meas = np.zeros(len(rows))

    @staticmethod
    def key(p: dict) -> tuple:
        """What the drops of a group share."""
        g, c = p[GUIDANCE], p[COMPASS]
        return (c['mode'], c['dynamic_fraction'], c['bias_limit_deg'], g['navigation'],
                g['cone_top_m'], g['cone_ground_m'], g['deadband_m'], g['axis_threshold'],
                g['origin_latitude_deg'], g['origin_longitude_deg'], g['origin_altitude_m'],
                g['law'], g['input_price_m'], g['wind_correlation_length_m'],
                g['gas_budget_inputs'])

    def epoch(self, t_ns: int, pos, vel, vented, remaining) -> np.ndarray:
        """Measure, estimate, decide: the vent command of the group's drops at ``t_ns``."""
        r = self.rows
        err_pos, err_vel = np.empty((r.size, 3)), np.empty((r.size, 3))
        for sub, model in self.gps:
            err = model.step()
            err_pos[sub], err_vel[sub] = err.position, err.velocity
        fix = fix_received(pos[r] + err_pos, self.origin)
        ok = np.array([w is None or not w[0] <= t_ns < w[1] for w in self.outages])
        return self.guidance.epoch(fix, ok, vel[r] + err_vel, self.yaw_meas, self.sigmas,
                                   vented[r], remaining[r])


def _common(values, name: str):
    values = set(values)
    if len(values) != 1:
        raise ValueError(f'all drops of a batch need the same {name}; got {sorted(values)}')
    return values.pop()


def check_rates(params: Sequence[dict]) -> tuple[int, int, int]:
    """Integration step, GPS and compass periods (ns) of a batch of drops (their node
    parameters); ``ValueError`` naming the field unless the GPS period is a multiple of the
    compass period and both of the step."""
    step_ns = round(_common((p[DYNAMICS]['step_s'] for p in params), 'step_s') * 1e9)
    gps_ns = period_ns(_common((p[GPS]['rate_hz'] for p in params), 'gps_rate_hz'),
                       'sensors.gps.rate_hz')
    compass_ns = period_ns(_common((p[COMPASS]['rate_hz'] for p in params), 'compass_rate_hz'),
                           'sensors.compass.rate_hz')
    if gps_ns % step_ns or compass_ns % step_ns or gps_ns % compass_ns:
        raise ValueError('sensors.gps.rate_hz, sensors.compass.rate_hz, sim.step_s: the GPS '
                         'period must be a multiple of the compass period, and both a multiple '
                         'of sim.step_s')
    return step_ns, gps_ns, compass_ns


def build_plant(params: Sequence[dict]) -> Plant:
    """The plant of the drops (their node parameters), released at their CARP plus offset."""
    step_ns = round(_common((p[DYNAMICS]['step_s'] for p in params), 'step_s') * 1e9)
    actuators = _common((tuple((k, p[PMA][k]) for k in pma.PmaParams.model_fields)
                         for p in params), 'PMA parameters')
    plant = make_plant([PlantConfig.from_parameters(p[DYNAMICS]) for p in params],
                       pma.PmaParams.from_parameters(dict(actuators)), step_ns)
    faults = pma.PmaFaults.from_parameters(p[PMA] for p in params)
    if faults is not None:                  # the drops' stuck valves and leaks
        plant.actuators = pma.initial_state(plant.n, plant.t, faults)
    return plant


def plan_scenarios(scenarios: Sequence[Scenario]) -> Plan:
    """Pre-drop plans (CARP, planned trajectory) of the drops, as guidance_node plans."""
    step_ns = round(_common((s.step_s for s in scenarios), 'step_s') * 1e9)
    return plan_drops([PlanRequest.from_parameters(guidance_parameters(s)) for s in scenarios],
                      step_ns)


def run_drops(scenarios: Sequence[Scenario], record: bool = False,
              progress: Callable[[int], None] | None = None) -> DropResults:
    """Fly the drops to touchdown; see the module docstring.

    Parameters
    ----------
    scenarios : sequence of Scenario
        Resolved scenarios; all must share the integration step, the sensor rates and the gas
        budget (different sensor models, navigation modes and winds are fine).
    record : bool
        Keep an :class:`EpochLog` (for plots and tests).
    progress : callable, optional
        Called with the number of drops landed so far, whenever it grows.
    """
    scenarios = list(scenarios)
    n = len(scenarios)
    if n == 0:
        raise ValueError('run_drops needs at least one scenario')
    plan = plan_scenarios(scenarios)
    params = [drop_parameters(s, plan.carp_enu_m[i]) for i, s in enumerate(scenarios)]
    step_ns, gps_ns, compass_ns = check_rates(params)
    gps_every, compass_every = gps_ns // step_ns, compass_ns // step_ns
    timeouts = np.array([p[GUIDANCE]['command_timeout_s'] for p in params])

    plant = build_plant(params)
    release = plant.state.pos.copy()
    target = np.array([p[GUIDANCE]['target_enu_m'] for p in params])
    by_key: dict = {}
    for i, p in enumerate(params):
        by_key.setdefault(_Group.key(p), []).append(i)
    groups = [_Group(np.array(rows), [params[i] for i in rows], plan)
              for rows in by_key.values()]

    commanded = False                       # no actuator answer before the first command
    log = EpochLog() if record else None
    landed_count = 0
    max_steps = int(MAX_FLIGHT_S * 1e9) // step_ns
    while not plant.landed.all():
        if plant.steps > max_steps:
            raise RuntimeError(f'drops still flying after {MAX_FLIGHT_S:g} s')
        k = plant.steps
        if k % compass_every == 0:
            t_ns = plant.now_ns
            pos, vel, yaw = truth_received(plant.state.pos, plant.state.vel, plant.state.yaw)
            for g in groups:
                g.yaw_meas = compass_yaw_received(with_bias_jump(
                    g.compass.measure(enu_yaw_to_bearing_deg(yaw[g.rows])), g.jump,
                    ns_to_s(t_ns)))
            if k % gps_every == 0:
                vented = plant.actuators.vented
                remaining = (pma.inputs_remaining(plant.actuators, plant.pma_params)
                             if commanded else np.full(n, -1))
                vent = vented.copy()
                for g in groups:
                    vent[g.rows] = g.epoch(t_ns, pos, vel, vented, remaining)
                vent[plant.landed] = vented[plant.landed]
                plant.command(vent, timeouts)
                commanded = True
                if record:
                    _record(log, ns_to_s(t_ns), plant, pos, groups, vent)
        plant.step()
        if progress is not None and plant.landed.sum() > landed_count:
            landed_count = int(plant.landed.sum())
            progress(landed_count)

    miss = np.hypot(*(plant.impact_pos[:, :2] - target).T)
    return DropResults(scenarios, plant.impact_pos.copy(), miss,
                       plant.actuators.inputs_used.copy(), plant.impact_time_s.copy(),
                       release, plan.carp_enu_m.copy(), plan, log)


def _record(log: EpochLog, t, plant: Plant, pos, groups, vent) -> None:
    n = plant.n
    est, planned = np.full((n, 3), np.nan), np.full((n, 2), np.nan)
    error, cone = np.full(n, np.nan), np.full(n, np.nan)
    active, ok = np.zeros(n, bool), np.zeros(n, bool)
    predicted, wind = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
    for g in groups:
        tg = g.guidance
        if tg.law == 'pip':
            predicted[g.rows], wind[g.rows] = tg.predicted_impact_en, tg.wind.wind_en
        est[g.rows], planned[g.rows] = tg.nav.position, tg.planned_en
        error[g.rows], cone[g.rows] = tg.error_m, tg.cone_m
        active[g.rows], ok[g.rows] = tg.active, tg.gps_valid
    log.t_s.append(t)
    log.truth_enu.append(pos.copy())
    log.estimate_enu.append(est)
    log.planned_en.append(planned)
    log.error_m.append(error)
    log.cone_m.append(cone)
    log.active.append(active)
    log.vent.append(vent.copy())
    log.gps_ok.append(ok)
    log.flying.append(~plant.landed)
    log.predicted_impact_en.append(predicted)
    log.wind_en.append(wind)
