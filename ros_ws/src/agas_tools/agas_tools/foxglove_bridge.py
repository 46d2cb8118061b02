"""foxglove_bridge: serve the running graph live over the Foxglove WebSocket protocol.

The Foxglove WebSocket protocol (``foxglove.websocket.v1``; the pinned foxglove-sdk negotiates
it under its current subprotocol name ``foxglove.sdk.v1``, the same messages) is served by
foxglove-sdk (``foxglove.start_server``) on ``host``:``port``.
Like the bag recorder (:mod:`agas_tools.bag_recorder`) the node lists the
graph's topics every ``discovery_period_s`` (wall) and gives each new, not hidden topic a
*raw* subscription (the QoS every publisher offers: :func:`agas_tools.bagtopics.request_qos`);
each becomes a Foxglove channel with message encoding ``cdr`` and its ``ros2msg`` schema (the
full message definition, :class:`agas_tools.bagtopics.TypeRegistry`), exactly what Foxglove
reads from a ROS 2 bag, so every panel works: the 3D panel draws ``/viz/scene``
(visualization_msgs/MarkerArray), the Map panel ``/gps/fix`` (NavSatFix), the Plot panel any
field (e.g. ``/sim/truth.pose.pose.position.z``). Messages are forwarded as received, never
deserialised, with the node's clock (sim time) as log time.

Release hold: the node announces the topics it serves on ``~/topics`` (std_msgs/String,
latched, one per line, as the recorder does) only once a Foxglove client has subscribed to a
channel, or ``client_timeout_s`` (wall) after it started with none (then it logs a warning);
``agas drop --foxglove`` waits for that announcement before it releases the canopy, so a
viewer misses nothing.
"""
from __future__ import annotations

import threading
import time

import foxglove
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import LATCHED

from . import bagtopics

PARAMS = (
    Param('host', 'string', 'address the WebSocket server binds (127.0.0.1: this machine only; '
          '0.0.0.0: every interface)'),
    Param('port', 'integer', 'TCP port of the WebSocket server (0: any free port, logged)', 0,
          65535),
    Param('client_timeout_s', 'double', 'wall time to wait for a subscribing client before '
          'announcing the topics anyway (the release hold of agas drop --foxglove), s', 0.0,
          3600.0),
    Param('discovery_period_s', 'double', 'wall time between two looks at the graph for new '
          'topics, s', 0.01, 60.0),
    Param('queue_depth', 'integer', 'KEEP_LAST depth of each forwarding subscription', 1,
          100_000),
)


class _Listener:
    """foxglove-sdk server callbacks (called from the server's thread)."""

    def __init__(self):
        self.subscribed = threading.Event()
        self.subscriptions: set[tuple[int, str]] = set()

    def on_subscribe(self, client, channel) -> None:
        self.subscriptions.add((client.id, channel.topic))
        self.subscribed.set()

    def on_unsubscribe(self, client, channel) -> None:
        self.subscriptions.discard((client.id, channel.topic))


class FoxgloveBridge(Node):
    """Foxglove WebSocket server of the graph; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('foxglove_bridge', **kwargs)
        p = declare_parameters(self, 'agas_tools', PARAMS)
        self._p = p
        self._types = bagtopics.TypeRegistry()
        self._own = {self.resolve_topic_name('~/topics')}
        self._channels: dict[str, foxglove.Channel] = {}
        self._refused: set[str] = set()
        self._listener = _Listener()
        self._fox_context = foxglove.Context()
        self._server = foxglove.start_server(
            name='agas', host=p['host'], port=p['port'], context=self._fox_context,
            server_listener=self._listener)
        self._started = time.monotonic()
        self._announcing = False
        self._status = self.create_publisher(String, '~/topics', LATCHED)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p['discovery_period_s'], self._discover, clock=steady)
        self.create_timer(0.05, self._check_release, clock=steady)
        self.get_logger().info(f"Foxglove WebSocket server on ws://{p['host']}:"
                               f'{self._server.port} (subprotocol foxglove.sdk.v1)')
        self._discover()

    @property
    def port(self) -> int:
        return self._server.port

    def _check_release(self) -> None:
        if self._announcing:
            return
        waited = time.monotonic() - self._started
        if self._listener.subscribed.is_set():
            self.get_logger().info('a Foxglove client subscribed')
        elif waited > self._p['client_timeout_s']:
            if self._p['client_timeout_s'] > 0.0:
                self.get_logger().warning(
                    f"no Foxglove client subscribed within {self._p['client_timeout_s']:g} s; "
                    'going on without one')
        else:
            return
        self._announcing = True
        self._announce()

    def _announce(self) -> None:
        if self._announcing:
            self._status.publish(String(data='\n'.join(sorted(self._channels))))

    def _discover(self) -> None:
        added = False
        for topic, types in self.get_topic_names_and_types():
            if (topic in self._channels or topic in self._refused or topic in self._own
                    or bagtopics.is_hidden(topic)):
                continue
            offers = [bagtopics.offered_qos(i.qos_profile)
                      for i in self.get_publishers_info_by_topic(topic)]
            if offers:
                added |= self._serve(topic, types, offers)
        if added:
            self._announce()

    def _serve(self, topic: str, types: list[str], offers: list) -> bool:
        try:
            if len(types) != 1:
                raise bagtopics.BagError(f'it has several types ({", ".join(types)})')
            cls = bagtopics.message_class(types[0])
            msgdef, _ = self._types.describe(types[0])
        except bagtopics.BagError as exc:
            self._refused.add(topic)
            self.get_logger().warning(f'not serving {topic}: {exc}')
            return False
        channel = foxglove.Channel(topic, message_encoding='cdr', context=self._fox_context,
                                   schema=foxglove.Schema(name=types[0], encoding='ros2msg',
                                                          data=msgdef.encode()))
        reliability, durability = bagtopics.request_qos(offers)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self._p['queue_depth'],
                         reliability=ReliabilityPolicy(reliability.value),
                         durability=DurabilityPolicy(durability.value))
        self.create_subscription(cls, topic, lambda raw, c=channel: c.log(
            raw, log_time=self.get_clock().now().nanoseconds), qos, raw=True)
        self._channels[topic] = channel
        return True

    def destroy_node(self) -> None:
        self._server.stop()
        super().destroy_node()


def main(args=None) -> int:
    return spin_node(FoxgloveBridge, args)
