"""viz_node: the drop's live 3D scene as ``visualization_msgs/MarkerArray`` (RViz, Foxglove).

Thin shell over :func:`agas_guidance.scene.drop_scene`. Subscribes ``/sim/truth``,
``/sim/wind``, ``/guidance/plan`` (latched), ``/guidance/status`` and (law ``pip``)
``/guidance/predicted_impact``; publishes ``/viz/scene``
(every marker in the REP-105 ``world_frame``, stamped with the truth's sim time) with the
first truth message of every period of ``rate_hz`` (sim time), so it is recorded in the
drop's bag like every other topic. The markers that do not move
(:data:`agas_guidance.scene.STATIC`: plan, CARP, target) go out with the first scene that has
them and then every ``static_period_s`` of sim time (a viewer keeps a marker until it is
replaced; a late one gets them within that period), which keeps the topic small.
"""
from __future__ import annotations

import numpy as np
from agas_interfaces.msg import GuidanceStatus
from geometry_msgs.msg import Point, PointStamped, Vector3Stamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from visualization_msgs.msg import Marker, MarkerArray

from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import LATCHED, SIM_STREAM
from agas_guidance.scene import STATIC, drop_scene
from agas_guidance.schemas import ScenarioFields
from agas_sim.core.frames import yaw_to_quaternion
from agas_sim.core.schema_tools import param_spec
from agas_sim.nodes.message_arrays import odometry_to_arrays

PARAMS = (
    Param('target_enu_m', 'double_array', **param_spec(ScenarioFields, 'target_enu_m')),
    Param('world_frame', 'string', 'ENU world frame id of the markers (REP-105 map)'),
    Param('rate_hz', 'double', 'scene rate, Hz of sim time (at most the truth rate)', 0.01,
          1000.0),
    Param('static_period_s', 'double', 'sim time between two sends of the markers that do '
          'not move (plan, CARP, target), s', 0.1, 3600.0),
)


class VizNode(Node):
    """Scene publisher; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('viz_node', **kwargs)
        self._p = declare_parameters(self, 'agas_guidance', PARAMS)
        self._wind = None
        self._plan = None
        self._status: GuidanceStatus | None = None
        self._impact = None
        self._static_due_ns: int | None = None      # next send of the static markers
        self._period_ns = round(1e9 / self._p['rate_hz'])
        self._last_period: int | None = None
        self._pub = self.create_publisher(MarkerArray, '/viz/scene', SIM_STREAM)
        self.create_subscription(Odometry, '/sim/truth', self._on_truth, SIM_STREAM)
        self.create_subscription(Vector3Stamped, '/sim/wind', self._on_wind, SIM_STREAM)
        self.create_subscription(Path, '/guidance/plan', self._on_plan, LATCHED)
        self.create_subscription(GuidanceStatus, '/guidance/status', self._on_status,
                                 SIM_STREAM)
        self.create_subscription(PointStamped, '/guidance/predicted_impact', self._on_impact,
                                 SIM_STREAM)

    def _on_wind(self, msg: Vector3Stamped) -> None:
        self._wind = (msg.vector.x, msg.vector.y)

    def _on_plan(self, msg: Path) -> None:
        self._plan = np.array([[q.pose.position.x, q.pose.position.y, q.pose.position.z]
                               for q in msg.poses])
        self._static_due_ns = None                  # a new plan: send it with the next scene

    def _on_status(self, msg: GuidanceStatus) -> None:
        self._status = msg

    def _on_impact(self, msg: PointStamped) -> None:
        self._impact = (msg.point.x, msg.point.y)

    def _on_truth(self, msg: Odometry) -> None:
        ns, pos, _, yaw = odometry_to_arrays(msg)
        if self._last_period is not None and ns // self._period_ns <= self._last_period:
            return                                  # this period has its scene (or a re-send)
        self._last_period = ns // self._period_ns
        s = self._status
        items = drop_scene(
            pos, yaw, self._wind, self._plan,
            planned_en=None if s is None else (s.planned.x, s.planned.y),
            cone_radius_m=None if s is None else s.cone_radius_m,
            estimate=None if s is None else (s.estimate.x, s.estimate.y, s.estimate.z),
            target_en=self._p['target_enu_m'], predicted_impact_en=self._impact)
        if self._static_due_ns is not None and ns < self._static_due_ns:
            items = [i for i in items if i.ns not in STATIC]
        elif self._plan is not None:
            self._static_due_ns = ns + round(self._p['static_period_s'] * 1e9)
        self._pub.publish(marker_array(items, msg.header.stamp, self._p['world_frame']))


def marker_array(items, stamp, frame_id: str) -> MarkerArray:
    """The scene's items as markers (id = index within its namespace)."""
    out = MarkerArray()
    ids: dict[str, int] = {}
    for item in items:
        m = Marker()
        m.header.stamp = stamp
        m.header.frame_id = frame_id
        m.ns = item.ns
        m.id = ids[item.ns] = ids.get(item.ns, -1) + 1
        m.type = item.kind
        m.action = Marker.ADD
        m.pose.position.x, m.pose.position.y, m.pose.position.z = item.position
        o = m.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in yaw_to_quaternion(item.yaw))
        m.scale.x, m.scale.y, m.scale.z = item.scale
        m.color.r, m.color.g, m.color.b, m.color.a = item.color
        m.points = [Point(x=p[0], y=p[1], z=p[2]) for p in item.points]
        m.frame_locked = False
        out.markers.append(m)
    return out


def main(args=None) -> int:
    return spin_node(VizNode, args)
