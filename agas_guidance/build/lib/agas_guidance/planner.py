"""Pre-drop plan: the computed air release point (CARP) and the planned trajectory.

AGAS paper, "Guidance" (Figs 6-7): before the drop the trajectory is planned "with the same
equations of motion" as the plant and the best wind estimate (the forecast). The uncontrolled
canopy is propagated from the planned release altitude to the ground through the forecast
wind; shifting that trajectory so that it lands on the target gives the CARP (its start) and
the planned horizontal position as a function of altitude, which the tracking controller
follows. The propagation uses :class:`agas_sim.core.plant.Plant` itself, so planner and plant
cannot disagree.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from agas_sim.core import pma
from agas_sim.core.canopy import Canopy, get_canopy
from agas_sim.core.plant import PlantConfig, make_plant
from agas_sim.core.altitude_tables import AltitudeTable
from agas_sim.core.wind import WindProfile, as_wind_profile


@dataclass(frozen=True)
class PlanRequest:
    """What the planner needs for one drop (SI, ENU)."""

    canopy: Canopy
    payload_kg: float
    forecast: WindProfile
    release_altitude_m: float
    target_en: tuple[float, float]
    ground_altitude_m: float = 0.0

    @classmethod
    def from_parameters(cls, p: dict) -> 'PlanRequest':
        """What guidance_node plans from its parameters ``p`` (``forecast_wind``: a
        :class:`WindProfile`, or a file or shipped profile name)."""
        return cls(get_canopy(p['canopy']), p['payload_kg'], as_wind_profile(p['forecast_wind']),
                   p['release_altitude_m'], tuple(p['target_enu_m']), p['origin_altitude_m'])


@dataclass(frozen=True)
class Plan:
    """Plans of n drops.

    Attributes
    ----------
    trajectory : AltitudeTable
        Planned (east, north), m, as a function of height above the ground; above the
        planned release altitude it holds the CARP.
    carp_enu_m : ndarray (n, 3)
        Computed air release point: (east, north) and the planned release altitude, m.
    flight_time_s : ndarray (n,)
        Planned (uncontrolled, forecast-wind) flight time, s.
    """

    trajectory: AltitudeTable
    carp_enu_m: np.ndarray
    flight_time_s: np.ndarray

    def planned_en(self, altitude_m: np.ndarray) -> np.ndarray:
        """Planned (east, north), m, (n, 2), at the drops' current altitudes (n,)."""
        return self.trajectory.at(altitude_m)

    def release_altitude_m(self) -> np.ndarray:
        return self.carp_enu_m[:, 2]


def plan_drops(requests: Sequence[PlanRequest], dt_ns: int) -> Plan:
    """Plan n drops at once (vectorised over drops); see the module docstring.

    Parameters
    ----------
    requests : sequence of PlanRequest
    dt_ns : int
        Integration step, ns: the plant's own step, so the plan is the trajectory the plant
        would fly in the forecast wind.
    """
    configs = [PlantConfig(r.canopy, r.payload_kg, r.forecast, (0.0, 0.0, r.release_altitude_m),
                           0.0, 0.0, r.ground_altitude_m) for r in requests]
    plant = make_plant(configs, pma.PmaParams(), dt_ns)
    n = plant.n
    path = [plant.state.pos.copy()]
    while not plant.landed.all():
        plant.step()
        path.append(plant.state.pos.copy())
    path = np.stack(path, axis=1)                     # (n, steps, 3); landed rows frozen
    target = np.array([r.target_en for r in requests], dtype=float)
    shift = target - plant.impact_pos[:, :2]
    altitudes, values = [], []
    for i in range(n):
        z = path[i, :, 2]
        keep = np.flatnonzero(np.diff(z, prepend=np.inf) < 0.0)   # strictly descending part
        z_i = np.concatenate([[0.0], z[keep][::-1]])
        xy = np.concatenate([plant.impact_pos[i:i + 1, :2], path[i, keep, :2][::-1]])
        altitudes.append(z_i)
        values.append(xy + shift[i])
    carp = np.column_stack([shift, [r.release_altitude_m for r in requests]])
    return Plan(AltitudeTable(altitudes, values), carp, plant.impact_time_s.copy())
