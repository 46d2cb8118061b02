"""The live 3D scene of a drop, as plain data (no ROS): what ``viz_node`` publishes as a
``visualization_msgs/MarkerArray`` for RViz and Foxglove.

Everything is in the REP-105 world frame ``map`` (ENU, origin at the drop-zone reference
point, z = height above the ground, REP-103 SI units). :func:`drop_scene` returns one
:class:`Item` per marker:

==========  ============  =====================================================================
namespace   shape         what
==========  ============  =====================================================================
canopy      sphere        the canopy, 8 m across, :data:`RISER_LENGTH_M` above the load
load        cube          the payload at the true position, turned to the true heading
risers      line list     load to canopy
plan        line strip    the planned trajectory (``/guidance/plan``)
cone        line strip    the tolerance-cone circle at the current altitude, around the planned
                          point (AGAS paper, Figs 6-7: radius from ``/guidance/status``)
estimate    sphere        the navigation estimate (``/guidance/status``)
wind        arrow         the true wind at the canopy, 10 m long per m/s (``/sim/wind``)
target      cylinder      the target on the ground, :data:`TARGET_M` across
carp        sphere        the computed air release point (the plan's top)
impact      cylinder      law ``pip`` only: the predicted impact point of the neutral action
                          (``/guidance/predicted_impact``), on the ground
==========  ============  =====================================================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Marker shapes, the ``visualization_msgs/Marker`` type constants.
ARROW, CUBE, SPHERE, CYLINDER, LINE_STRIP, LINE_LIST = 0, 1, 2, 3, 4, 5
#: Drawn distance from the load up to the canopy, m (the C-9's suspension lines are ~ 8.5 m).
RISER_LENGTH_M = 8.5
#: Wind arrow length per m/s of wind, m.
WIND_ARROW_M_PER_MPS = 10.0
#: Points of the cone circle.
CIRCLE_POINTS = 32
#: Most points of the drawn plan (the plan has one per integration step: thousands).
PLAN_POINTS = 40
COLORS = {'canopy': (0.95, 0.55, 0.1, 0.9), 'load': (0.4, 0.3, 0.2, 1.0),
          'risers': (0.8, 0.8, 0.8, 1.0), 'plan': (0.2, 0.6, 1.0, 1.0),
          'cone': (1.0, 0.85, 0.0, 1.0), 'estimate': (0.9, 0.1, 0.9, 0.9),
          'wind': (0.3, 0.9, 0.9, 1.0), 'target': (0.1, 0.8, 0.2, 1.0),
          'carp': (1.0, 0.2, 0.2, 1.0), 'impact': (1.0, 0.1, 0.1, 0.8)}
#: Markers that do not move during a drop: a viewer keeps a marker until it is replaced, so
#: viz_node sends these only now and then (``static_period_s``), not with every scene.
STATIC = ('plan', 'carp', 'target')
#: Drawn size of the target disc, m across (the paper's 30 ft dead band is 9 m).
TARGET_M = 10.0
#: Drawn size of the predicted impact point, m across.
IMPACT_M = 6.0


@dataclass(frozen=True)
class Item:
    """One marker: a shape at a pose (position, yaw about z) with a size, or a polyline."""

    ns: str
    kind: int
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    points: tuple[tuple[float, float, float], ...] = ()

    @property
    def color(self) -> tuple[float, float, float, float]:
        return COLORS[self.ns]


def _p(v) -> tuple[float, float, float]:
    return tuple(float(c) for c in v)


def circle(center_en, radius_m: float, z: float, n: int = CIRCLE_POINTS) -> np.ndarray:
    """A closed horizontal circle, (n + 1, 3)."""
    a = np.linspace(0.0, 2.0 * math.pi, n + 1)
    return np.column_stack([center_en[0] + radius_m * np.cos(a),
                            center_en[1] + radius_m * np.sin(a), np.full(n + 1, float(z))])


def thin(points: np.ndarray, n: int) -> np.ndarray:
    """At most ``n`` of ``points`` (k, 3), evenly spaced, the first and the last kept."""
    if len(points) <= n:
        return points
    return points[np.unique(np.linspace(0, len(points) - 1, n).round().astype(int))]


def drop_scene(position=None, yaw: float = 0.0, wind_en=None, plan_xyz=None,
               planned_en=None, cone_radius_m: float | None = None, estimate=None,
               target_en=None, predicted_impact_en=None) -> list[Item]:
    """The markers of what is known so far (a missing input leaves its markers out).

    ``position`` the true ENU position, m; ``yaw`` the true heading, rad CCW from east;
    ``wind_en`` the true wind (east, north), m/s; ``plan_xyz`` the planned trajectory (k, 3);
    ``planned_en`` and ``cone_radius_m`` the planned point and cone radius at the current
    altitude; ``estimate`` the navigation estimate; ``target_en`` the target (east, north);
    ``predicted_impact_en`` guidance's predicted impact point (east, north), law ``pip``.
    """
    items: list[Item] = []
    if position is not None:
        pos = np.asarray(position, dtype=float)
        top = pos + (0.0, 0.0, RISER_LENGTH_M)
        items += [Item('canopy', SPHERE, _p(top), yaw, (8.0, 8.0, 3.0)),
                  Item('load', CUBE, _p(pos), yaw, (1.2, 1.2, 1.2)),
                  Item('risers', LINE_LIST, scale=(0.1, 0.0, 0.0),
                       points=(_p(pos), _p(top)))]
        if wind_en is not None:
            tip = top + WIND_ARROW_M_PER_MPS * np.array([wind_en[0], wind_en[1], 0.0])
            items.append(Item('wind', ARROW, scale=(0.5, 1.0, 1.5), points=(_p(top), _p(tip))))
        if planned_en is not None and cone_radius_m is not None:
            ring = circle(planned_en, cone_radius_m, pos[2])
            items.append(Item('cone', LINE_STRIP, scale=(0.6, 0.0, 0.0),
                              points=tuple(_p(q) for q in ring)))
    if estimate is not None and np.all(np.isfinite(estimate)):
        items.append(Item('estimate', SPHERE, _p(estimate), 0.0, (3.0, 3.0, 3.0)))
    if plan_xyz is not None and len(plan_xyz):
        plan = np.asarray(plan_xyz, dtype=float)
        items.append(Item('plan', LINE_STRIP, scale=(0.5, 0.0, 0.0),
                          points=tuple(_p(q) for q in thin(plan, PLAN_POINTS))))
        items.append(Item('carp', SPHERE, _p(plan[np.argmax(plan[:, 2])]), 0.0,
                          (6.0, 6.0, 6.0)))
    if target_en is not None:
        items.append(Item('target', CYLINDER, (float(target_en[0]), float(target_en[1]), 0.05),
                          0.0, (TARGET_M, TARGET_M, 0.1)))
    if predicted_impact_en is not None and np.all(np.isfinite(predicted_impact_en)):
        items.append(Item('impact', CYLINDER, (float(predicted_impact_en[0]),
                                               float(predicted_impact_en[1]), 0.1),
                          0.0, (IMPACT_M, IMPACT_M, 0.2)))
    return items
