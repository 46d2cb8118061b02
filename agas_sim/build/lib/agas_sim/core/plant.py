"""Fixed-step simulation of the plant (dynamics + PMAs) for n drops, with touchdown detection.

One class for both shells: the dynamics node runs a :class:`Plant` of one drop, the batch
engine one of many; the same seed and inputs give the same numbers. Time is kept as an integer
step count times an integer step in nanoseconds (the resolution of ROS time stamps), so the
navigation epochs of both shells fall on exactly the same instants.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from . import pma
from .canopy import Canopy, get_canopy
from .dynamics import (PlantParams, PlantState, dual_scale, ground_crossing, release_state,
                       riser_drive, rk4_step)
from .wind import WindProfile, WindTable, as_wind_profile


def ns_to_s(ns: int) -> float:
    """Nanoseconds (int) to seconds (float): the one conversion every shell uses."""
    return int(ns) * 1e-9


def period_ns(rate_hz: float, name: str = 'rate_hz') -> int:
    """Period of ``rate_hz`` in whole nanoseconds of sim time, the epoch grid of a sensor or
    the navigation in every shell; ``ValueError`` naming ``name`` unless ``1e9 / rate_hz`` is
    a whole number (>= 1) of ns."""
    exact = 1e9 / rate_hz
    period = round(exact)
    if period < 1 or abs(exact - period) > 1e-3:
        raise ValueError(f'{name} = {rate_hz:g} Hz not allowed: its period 1/rate = '
                         f'{exact:.3f} ns is not a whole number of ns; allowed: rates with a '
                         'whole-ns period, e.g. 0.5, 1, 2, 4, 5, 10, 20 Hz')
    return period


class Plant:
    """Plant of n drops integrated with a fixed RK4 step.

    Parameters
    ----------
    params : PlantParams
        Per-drop parameters (n,).
    wind : WindTable
        Actual wind of each drop.
    state : PlantState
        Initial state (release), e.g. :func:`agas_sim.core.dynamics.release_state`.
    pma_params : PmaParams
        Actuator parameters.
    dt_ns : int
        Integration step, ns (e.g. 50_000_000 for 0.05 s).
    start_ns : int
        Sim time of the release, ns.
    """

    def __init__(self, params: PlantParams, wind: WindTable, state: PlantState,
                 pma_params: pma.PmaParams, dt_ns: int, start_ns: int = 0):
        if not (isinstance(dt_ns, (int, np.integer)) and 1_000_000 <= dt_ns <= 1_000_000_000):
            raise ValueError(f'dt = {dt_ns!r} ns out of range [1e6, 1e9] ns (0.001-1 s)')
        self.params = params
        self.wind = wind
        self.state = state
        self.pma_params = pma_params
        self.actuators = pma.initial_state(params.n, ns_to_s(start_ns))
        self._untouched = True                  # no command and no actuator state given yet
        self._response_of = None                # actuator state whose closed form is cached
        self._response = None
        self._scale = None
        self.dt_ns = int(dt_ns)
        self.start_ns = int(start_ns)
        self.steps = 0
        n = params.n
        self.landed = np.zeros(n, bool)
        self.impact_pos = np.full((n, 3), np.nan)
        self.impact_vel = np.full((n, 3), np.nan)
        self.impact_time_s = np.full(n, np.nan)    #: flight time at touchdown, s

    @property
    def n(self) -> int:
        return self.params.n

    @property
    def now_ns(self) -> int:
        """Current sim time, ns."""
        return self.start_ns + self.steps * self.dt_ns

    @property
    def t(self) -> float:
        """Current sim time, s."""
        return ns_to_s(self.now_ns)

    @property
    def flight_time_s(self) -> float:
        return ns_to_s(self.steps * self.dt_ns)

    def command(self, vent: np.ndarray, timeout_s=0.0) -> tuple[np.ndarray, np.ndarray]:
        """Apply PMA valve commands now (see :func:`agas_sim.core.pma.apply_command`)."""
        self.actuators, status, refused = pma.apply_command(
            self.actuators, self.pma_params, self.t, vent, timeout_s)
        self._untouched = False
        return status, refused

    def drives_at(self, times) -> np.ndarray | None:
        """Body-frame riser drive at the increasing times ``times`` (k,) from the current
        actuator state, by component: (k, 2, n), the x and y rows of :func:`riser_drive` of
        :func:`agas_sim.core.pma.at_times`. None (no drive) until the first command or
        actuator state: all risers pressurised since the release, for which it is zero."""
        if self._untouched:
            return None
        if self._response_of is not self.actuators:     # closed form of the new valve state
            self._response = pma.response(self.actuators, self.pma_params)
            self._scale = dual_scale(self.actuators.vented, self.params.dual_input_factor)
            self._response_of = self.actuators
        times = np.asarray(times, dtype=float)
        if times[-1] > self._response.first_deadline:    # a watchdog fires within the times
            vented, contraction = pma.at_times(self.actuators, self.pma_params, times)
            return riser_drive(vented, contraction,
                               self.params.dual_input_factor).transpose(0, 2, 1)
        free = 1.0 - self._response.contraction(times[:, None, None])      # (k, 4, n)
        # riser_drive's product with RISER_DIRECTIONS, row by row: x = A - C, y = B - D
        return (free[:, 0:2] - free[:, 2:4]) * self._scale

    def step(self) -> np.ndarray:
        """Advance one step; return the mask of drops that touched down during it."""
        h = self.dt_ns * 1e-9
        before = self.state
        t = self.t
        after = rk4_step(self.params, before, t, h, self.wind,
                         self.drives_at((t, t + 0.5 * h, t + h)))
        touched = np.zeros(self.n, bool)
        below = after.pos[:, 2] <= 0.0
        if below.any():                         # flying drops that crossed the ground
            touched = below & (before.pos[:, 2] > 0.0) & ~self.landed
        if touched.any():
            frac = ground_crossing(before, after)
            f = frac[touched, None]
            self.impact_pos[touched] = before.pos[touched] + f * (after.pos[touched]
                                                                 - before.pos[touched])
            self.impact_pos[touched, 2] = 0.0
            self.impact_vel[touched] = before.vel[touched] + f * (after.vel[touched]
                                                                 - before.vel[touched])
            self.impact_time_s[touched] = ns_to_s(self.steps * self.dt_ns) + frac[touched] * h
            self.landed |= touched
        if self.landed.any():                   # landed drops stay where they touched down
            keep = ~self.landed
            after = PlantState(pos=np.where(keep[:, None], after.pos, before.pos),
                               vel=np.where(keep[:, None], after.vel, before.vel),
                               yaw=np.where(keep, after.yaw, before.yaw))
        self.state = after
        self.steps += 1
        return touched

    def run_to_ground(self, max_steps: int = 10_000_000) -> None:
        """Step until every drop has landed (uncontrolled unless commands were given)."""
        for _ in range(max_steps):
            if self.landed.all():
                return
            self.step()
        raise RuntimeError(f'not all drops landed within {max_steps} steps')

    def set_actuators(self, actuators: pma.PmaState,
                      pma_params: pma.PmaParams | None = None) -> None:
        """Replace the actuator state (the dynamics node takes it from the PMA node) and, if
        given, the actuator model it evolves with (the PMA node's time constants)."""
        if pma_params is not None:
            self.pma_params = pma_params
        self.actuators = replace(actuators)
        self._untouched = False


@dataclass(frozen=True)
class PlantConfig:
    """Everything the plant needs for one drop (SI, ENU)."""

    canopy: Canopy
    payload_kg: float
    wind: WindProfile                 #: actual wind
    release_enu_m: tuple[float, float, float]
    initial_yaw_rad: float
    turn_rate_rad_s: float
    ground_altitude_m: float = 0.0

    @classmethod
    def from_parameters(cls, p: dict) -> 'PlantConfig':
        """The plant dynamics_node builds from its parameters ``p`` (``wind_profile``: a
        :class:`WindProfile`, or a file or shipped profile name)."""
        return cls(get_canopy(p['canopy']), p['payload_kg'], as_wind_profile(p['wind_profile']),
                   tuple(p['release_position_m']), p['initial_yaw_rad'],
                   math.radians(p['turn_rate_deg_s']), p['ground_altitude_m'])

    def validate(self) -> None:
        """Raise ``ValueError`` naming the field when the configuration cannot be flown."""
        z = float(self.release_enu_m[2])
        if not all(np.isfinite(self.release_enu_m)):
            raise ValueError(f'release position {self.release_enu_m} m not finite')
        if not 1.0 <= z <= 15000.0:
            raise ValueError(f'release altitude {z:g} m above the ground out of range '
                             '[1, 15000] m')
        if z > self.wind.top_m:
            raise ValueError(f"wind profile '{self.wind.name}' ends at {self.wind.top_m:g} m, "
                             f'below the release altitude {z:g} m')
        if not np.isfinite(self.initial_yaw_rad):
            raise ValueError(f'initial yaw {self.initial_yaw_rad!r} rad not finite')


def make_plant(configs: Sequence[PlantConfig], pma_params: pma.PmaParams, dt_ns: int,
               start_ns: int = 0) -> Plant:
    """A :class:`Plant` of ``len(configs)`` drops at their release states."""
    for c in configs:
        c.validate()
    params = PlantParams.stack([PlantParams.from_canopy(c.canopy, c.payload_kg,
                                                        c.turn_rate_rad_s, c.ground_altitude_m)
                                for c in configs])
    wind = WindTable([c.wind for c in configs])
    state = release_state(params, np.array([c.release_enu_m for c in configs], dtype=float),
                          np.array([c.initial_yaw_rad for c in configs]), wind)
    return Plant(params, wind, state, pma_params, dt_ns, start_ns)
