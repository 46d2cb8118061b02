"""bag_player: publish a rosbag2 bag's messages on their topics, paced by the bag time.

The stand-in for ``ros2 bag play --clock`` (docs/bags.md). Messages are published serialised,
as stored (never deserialised), in bag-time order, each on its recorded topic (or its
``remap`` target) with the recorded QoS (:func:`~agas_tools.bagfile.playback_qos`: the
recorded offer when the publishers agreed, else reliable/volatile; KEEP_LAST ``queue_depth``).

Pacing: bag time advances at ``rate`` bag seconds per wall second (steady clock) from the
bag's first stamp; at every tick (``clock_rate_hz``, wall) the player publishes ``/clock`` at
the current bag time (``publish_clock``), then every message stamped up to it. With
``publish_clock`` a recorded ``/clock`` topic is not played (it would be a second clock).
Before the first message the player waits until every played topic has a matched
subscriber, at most ``start_delay_s`` (wall): a message published before its subscribers are
matched is lost, and DDS discovery between two processes takes up to about 2.5 s here.
``start_paused`` holds the bag time at its start until ``~/resume`` (std_srvs/Trigger)
instead; ``~/pause`` holds it again.
At the end the player waits (at most ``ack_timeout_s``) until reliable subscribers have
acknowledged everything and, with ``exit_at_end``, shuts its context down (exit code 0).
"""
from __future__ import annotations

import time

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from agas_common.node_main import spin_node
from agas_common.params import ConfigError, Param, declare_parameters
from agas_common.qos import CLOCK
from agas_sim.nodes.message_arrays import ns_to_stamp

from . import bagfile

PARAMS = (
    Param('bag', 'string', 'bag to play: a rosbag2 bag directory, or a .mcap or .db3 file'),
    Param('rate', 'double', 'playback speed: bag seconds per wall second', 0.001, 100000.0),
    Param('topics', 'string', "topics to play, separated by spaces or commas; '' = all"),
    Param('remap', 'string', "topic remappings OLD:=NEW, separated by spaces or commas"),
    Param('start_paused', 'bool', 'hold the bag time at its start until ~/resume'),
    Param('exit_at_end', 'bool', 'shut down after the last message (exit code 0)'),
    Param('publish_clock', 'bool', 'publish /clock from the bag time (a recorded /clock topic '
          'is then not played)'),
    Param('clock_rate_hz', 'double', 'playback ticks per wall second: /clock and the due '
          'messages go out at each tick, Hz', 1.0, 10000.0),
    Param('start_delay_s', 'double', 'longest wall time to wait for every played topic to '
          'have a matched subscriber before the bag time starts to run, s', 0.0, 3600.0),
    Param('queue_depth', 'integer', 'KEEP_LAST depth of every publisher', 1, 1_000_000),
    Param('ack_timeout_s', 'double', 'longest wall time to wait at the end until reliable '
          'subscribers acknowledged every message (a burst lost on the way is re-sent at '
          "Fast DDS's 3 s heartbeat), s", 0.0, 3600.0),
)

#: Wall time between "every topic has a matched subscriber" and the first message, s: the
#: subscriber's side of a match can lag the publisher's (DDS participant discovery is not
#: symmetric; up to ~1 s measured, as for drop.ANNOUNCE_SETTLE_S), and a message sent in
#: between is lost (seen: the first 8 fixes of a replay with 0.5 s).
MATCH_SETTLE_S = 1.5


def qos_profile(q, depth: int) -> QoSProfile:
    """rclpy profile of a bag QoS (:class:`rosbags.interfaces.Qos`) with KEEP_LAST ``depth``."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy(q.reliability.value),
        durability=DurabilityPolicy(q.durability.value),
        deadline=Duration(nanoseconds=bagfile.qos_ns(q.deadline)),
        lifespan=Duration(nanoseconds=bagfile.qos_ns(q.lifespan)),
        liveliness=LivelinessPolicy(q.liveliness.value),
        liveliness_lease_duration=Duration(nanoseconds=bagfile.qos_ns(
            q.liveliness_lease_duration)),
        avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions)


class BagPlayer(Node):
    """rosbag2 player; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('bag_player', **kwargs)
        p = declare_parameters(self, 'agas_tools', PARAMS)
        if not p['bag']:
            raise ConfigError("parameter 'bag' is empty; give the bag to play")
        allow = set(bagfile.parse_topics(p['topics']))
        remaps = bagfile.parse_remaps(p['remap'])
        self._clock_topic = remaps.get('/clock', '/clock') if p['publish_clock'] else None
        self._reader = bagfile.open_reader(p['bag'])
        try:
            connections = [c for c in self._reader.connections
                           if (not allow or c.topic in allow)
                           and not (self._clock_topic and c.topic == '/clock')]
            missing = sorted(allow - {c.topic for c in self._reader.connections})
            if missing:
                raise ConfigError(f"parameter 'topics': {', '.join(missing)} not in bag "
                                  f"'{p['bag']}'")
            self._outputs = {}
            for topic in sorted({c.topic for c in connections}):
                mine = [c for c in connections if c.topic == topic]
                cls = bagfile.message_class(mine[0].msgtype)
                offers = [q for c in mine for q in c.ext.offered_qos_profiles]
                self._outputs[topic] = self.create_publisher(
                    cls, remaps.get(topic, topic),
                    qos_profile(bagfile.playback_qos(offers), p['queue_depth']))
            self._stream = bagfile.messages(self._reader, connections)
            self._next = next(self._stream, None)
        except ValueError:
            self._reader.close()
            raise
        self._clock_pub = self.create_publisher(ClockMsg, self._clock_topic, CLOCK) \
            if self._clock_topic else None
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.start_ns = self._next[1] if self._next else 0    # first stamp of the bag, ns
        self._pacer = bagfile.Pacer(p['rate'], self.start_ns)
        # wall time until which the start waits for subscribers; None: no automatic start
        self._start_by = None if p['start_paused'] else self._wall() + p['start_delay_s']
        self._matched_at: float | None = None   # wall time every topic had a subscriber, s
        self._exit_at_end = p['exit_at_end']
        self._ack_timeout_s = p['ack_timeout_s']
        self._last_clock_ns: int | None = None
        self.played = 0                         # messages published so far
        self.done = False
        self._first_wall: float | None = None   # wall time of the first message, s
        self.create_service(Trigger, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/resume', self._on_resume)
        self._timer = self.create_timer(1.0 / p['clock_rate_hz'], self._tick,
                                        clock=self._steady)
        self.get_logger().info(
            f"playing {p['bag']}: {len(self._outputs)} topic(s) at {p['rate']:g}x"
            + (' (paused)' if p['start_paused'] else ''))

    def _wall(self) -> float:
        return self._steady.now().nanoseconds * 1e-9

    @property
    def paused(self) -> bool:
        return self._pacer.paused

    def matched(self) -> bool:
        """Whether every topic's publisher has at least one subscription matched."""
        return all(pub.get_subscription_count() > 0 for pub in self._outputs.values())

    def pause(self) -> None:
        self._pacer.pause(self._wall())

    def resume(self) -> None:
        self._start_by = None
        self._pacer.resume(self._wall())

    def _on_pause(self, _request, response):
        response.success = not self.paused
        response.message = 'paused' if response.success else 'already paused'
        self.pause()
        return response

    def _on_resume(self, _request, response):
        response.success = self.paused and not self.done
        response.message = 'resumed' if response.success else 'not paused'
        self.resume()
        return response

    def _tick(self) -> None:
        wall = self._wall()
        if self._start_by is not None:
            if self._matched_at is None and self.matched():
                self._matched_at = wall
            if wall >= self._start_by or (self._matched_at is not None
                                          and wall >= self._matched_at + MATCH_SETTLE_S):
                self._start_by = None
                self._pacer.resume(wall)
        if not self._pacer.paused:
            self.play_until(self._pacer.now_ns(wall))

    def play_until(self, bag_ns: int) -> int:
        """Publish ``/clock`` at ``bag_ns`` (if it moved) and every message stamped up to it;
        returns how many messages went out. The timer calls it with the paced bag time; a
        caller that paces playback itself (e.g. :mod:`agas_tools.replay`) keeps the player
        paused and calls it directly."""
        if self.done:
            return 0
        if self._clock_pub is not None and bag_ns != self._last_clock_ns:
            self._clock_pub.publish(ClockMsg(clock=ns_to_stamp(bag_ns)))
            self._last_clock_ns = bag_ns
        before = self.played
        if self._first_wall is None and self._next is not None and self._next[1] <= bag_ns:
            self._first_wall = self._wall()
        try:
            while self._next is not None and self._next[1] <= bag_ns:
                connection, _, raw = self._next
                self._outputs[connection.topic].publish(raw)
                self.played += 1
                self._next = next(self._stream, None)
        except bagfile.BagError as exc:
            self.get_logger().error(f'stopping playback: {exc}')
            self._next = None
        if self._next is None:
            self._finish()
        return self.played - before

    def _finish(self) -> None:
        self.done = True
        self._timer.cancel()
        now = self._wall()
        wall = now - (self._first_wall if self._first_wall is not None else now)
        self.get_logger().info(f'played {self.played} messages in {wall:.3f} s' + (
            f' ({self.played / wall:.0f} msg/s)' if wall > 0 else ''))
        deadline = time.monotonic() + self._ack_timeout_s
        late = [topic for topic, pub in self._outputs.items() if not pub.wait_for_all_acked(
            Duration(seconds=max(0.0, deadline - time.monotonic())))]
        if late:
            self.get_logger().warning(
                f"not every subscriber acknowledged the end of {', '.join(late)} within "
                f'{self._ack_timeout_s:g} s')
        if self._exit_at_end:
            self.context.try_shutdown()

    def destroy_node(self) -> None:
        self._reader.close()
        super().destroy_node()


def main(args=None) -> int:
    return spin_node(BagPlayer, args)
