"""bag_recorder: record the running graph to a rosbag2 bag (format 9, mcap or sqlite3).

The stand-in for ``ros2 bag record`` (docs/bags.md). Every ``discovery_period_s`` (wall) it
lists the graph's topics; each new topic it is asked for (:class:`~agas_tools.bagfile.
TopicSelection`: all, a list, a regex) gets a *raw* subscription, so messages are written as
received, never deserialised. The subscription requests what every publisher offers
(RELIABLE unless one is BEST_EFFORT; TRANSIENT_LOCAL if all are, so latched topics such as
``/sim/touchdown`` and ``/guidance/plan`` deliver their last message) with KEEP_LAST
``queue_depth``. The bag stores each topic's offered profiles, its message definition and its
RIHS01 type hash (:class:`~agas_tools.bagfile.TypeRegistry`: Jazzy's standard types plus the
installed ``share/<pkg>/msg`` files, e.g. ``agas_interfaces``), so it is self-describing.

Time stamps are the node's clock at reception: sim time with ``use_sim_time`` (the default), so
messages received before the first ``/clock`` are stamped 0, the sim-time epoch (an AGAS drop
is released at sim time 0). With ``use_sim_time: false`` they are wall time, as
``ros2 bag record`` writes.

Lost messages are counted, not silently dropped: every message carries its publisher's
sequence number (rmw message info), and a jump in it on a topic with a single publisher is
that many messages published but never recorded (the subscription queue overflowed while the
recorder waited for CPU, or the middleware dropped them); the middleware's own message-lost
event is counted too, where the RMW reports it (Fast DDS does, for samples it knows it lost).
A topic's loss is the larger of the two. A topic with several publishers is not checked by
sequence (rclpy's message info does not say which publisher sent a message). The counts are
logged when they first grow and when the bag is closed, and stored in its metadata
(``custom_data`` key ``agas.lost_messages``, JSON ``{topic: count}``), which ``agas bag
info`` shows.

After each discovery that added topics the node publishes the sorted list of recorded topics,
one per line, on ``~/topics`` (std_msgs/String, latched): ``agas drop --bag`` waits for it
before it releases the canopy, so that no epoch is missed.

No message that reached the recorder is lost: a SIGINT or SIGTERM never interrupts a write
(``spin_node`` only flags it and stops spinning between callbacks), and when the node is
destroyed (``spin_node`` does it on SIGINT, SIGTERM or shutdown) it first writes what its
subscriptions still have queued, then closes the bag (storage flushed, metadata.yaml written).
Every ``flush_period_s`` (wall) the data written so far is made durable
(:func:`~agas_tools.bagfile.flush_writer`: the mcap chunk closed and handed to the kernel, the
sqlite3 transaction committed), so a SIGKILL loses at most the messages of the last period;
``agas bag recover`` turns what it leaves into a complete bag.
"""
from __future__ import annotations

import json
from functools import partial
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks, UnsupportedEventTypeError
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import LATCHED

from . import bagfile, bagscan

PARAMS = (
    Param('output', 'string', "bag directory to create; '' = rosbag2_YYYY_MM_DD-HH_MM_SS in the "
          'working directory'),
    Param('storage', 'string', 'rosbag2 storage plugin', choices=tuple(bagfile.STORAGES)),
    Param('overwrite', 'bool', 'replace an existing bag at output (never a directory that is '
          'not a bag)'),
    Param('topics', 'string', "topics to record, separated by spaces or commas; '' = every "
          'topic that is not hidden, unless regex is set'),
    Param('regex', 'string', "also record the topics this Python regular expression finds "
          "(re.search); '' = none"),
    Param('exclude_regex', 'string', "never record the topics this regular expression finds; "
          "'' = none"),
    Param('discovery_period_s', 'double', 'wall time between two looks at the graph for new '
          'topics, s', 0.01, 60.0),
    Param('queue_depth', 'integer', 'KEEP_LAST depth of each recording subscription: messages '
          'a topic may queue between two executor passes without loss', 1, 1_000_000),
    Param('flush_period_s', 'double', 'wall time between two flushes of the bag (mcap chunk '
          'closed and written out, sqlite3 transaction committed): at most this much '
          'recording is lost if the recorder is killed (SIGKILL), s', 0.01, 3600.0),
)

#: Most messages one callback writes from a subscription's queue (then other topics' turn).
MAX_BATCH = 1000
#: rmw's "no sequence number" (RMW_MESSAGE_INFO_SEQUENCE_NUMBER_UNSUPPORTED) and rclpy's None.
_NO_SEQUENCE = (None, 0, 2**64 - 1)


class TopicLoss:
    """Lost messages of one recorded topic: sequence-number gaps and the RMW's count.

    A jump in the publisher's sequence numbers is a loss only while the topic is known to
    have a single publisher (``checked``). Until the first discovery that counts its
    publishers the numbers are followed but jumps not counted; a second publisher (seen in
    the count, or as a number that does not increase: a new publisher starts at 1) stops the
    check until a count finds one publisher again, which restarts it from its next message.
    """

    __slots__ = ('last', 'state', 'gaps', 'rmw', 'reported')

    def __init__(self):
        self.last, self.state, self.gaps, self.rmw, self.reported = None, 'new', 0, 0, 0

    @property
    def checked(self) -> bool:
        return self.state == 'single'

    def seen(self, sequence) -> None:
        if sequence in _NO_SEQUENCE:
            return
        last, self.last = self.last, sequence
        if last is None or self.state == 'several':
            return
        if sequence <= last:
            self.state = 'several'
        elif sequence > last + 1 and self.state == 'single':
            self.gaps += sequence - last - 1

    def publishers(self, count: int) -> None:
        if count > 1:
            self.state = 'several'
        elif count == 1 and self.state != 'single':
            if self.state == 'several':
                self.last = None
            self.state = 'single'

    @property
    def lost(self) -> int:
        return max(self.gaps, self.rmw)


class BagRecorder(Node):
    """Generic rosbag2 recorder; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('bag_recorder', **kwargs)
        p = declare_parameters(self, 'agas_tools', PARAMS)
        self._selection = bagfile.TopicSelection.from_params(p['topics'], p['regex'],
                                                             p['exclude_regex'])
        self._depth = p['queue_depth']
        self._types = bagfile.TypeRegistry()
        self._path = Path(p['output']) if p['output'] else bagfile.default_output()
        self._own = {self.resolve_topic_name('~/topics')}
        self._recording: dict[str, tuple] = {}          # topic: (subscription, connection)
        self._loss: dict[str, TopicLoss] = {}
        self._refused: set[str] = set()
        self._status = self.create_publisher(String, '~/topics', LATCHED)
        self.create_timer(p['discovery_period_s'], self._discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._writer = bagfile.open_writer(self._path, p['storage'], p['overwrite'])
        self.create_timer(p['flush_period_s'], self._flush,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"recording to {self._path} ({p['storage']})")
        self._discover()

    @property
    def path(self) -> Path:
        """The bag directory."""
        return self._path

    @property
    def topics(self) -> list[str]:
        """Topics being recorded."""
        return sorted(self._recording)

    def counts(self) -> dict[str, int]:
        """Messages written so far, by topic (empty once closed)."""
        if self._writer is None:
            return {}
        return {t: self._writer.counts[c.id] for t, (_, c) in self._recording.items()}

    def loss_of(self, topic: str) -> TopicLoss:
        """The lost-message bookkeeping of a recorded topic."""
        return self._loss[topic]

    def lost(self) -> dict[str, int]:
        """Messages lost so far, by topic (only topics that lost some)."""
        return {t: loss.lost for t, loss in sorted(self._loss.items()) if loss.lost}

    def _discover(self) -> None:
        for topic, (subscription, _) in self._recording.items():
            loss = self._loss[topic]
            loss.publishers(subscription.get_publisher_count())
            if loss.lost > loss.reported:
                if not loss.reported:
                    self.get_logger().warning(
                        f'{topic}: {loss.lost} messages lost so far: the recorder does not keep '
                        f'up (a larger queue_depth than {self._depth} absorbs longer bursts)')
                loss.reported = loss.lost
        added = False
        for topic, types in self.get_topic_names_and_types():
            if (topic in self._recording or topic in self._refused or topic in self._own
                    or not self._selection.wants(topic)):
                continue
            offers = [bagfile.offered_qos(i.qos_profile)
                      for i in self.get_publishers_info_by_topic(topic)]
            if not offers:
                continue                # only subscribers so far: wait for a publisher
            added |= self._record(topic, types, offers)
        if added:
            self._status.publish(String(data='\n'.join(self.topics)))

    def _record(self, topic: str, types: list[str], offers: list) -> bool:
        if len(types) != 1:
            return self._refuse(topic, f'it has several types ({", ".join(types)})')
        msgtype = types[0]
        try:
            cls = bagfile.message_class(msgtype)
            self._types.ensure(msgtype)
        except bagfile.BagError as exc:
            return self._refuse(topic, str(exc))
        reliability, durability = bagfile.request_qos(offers)
        connection = self._writer.add_connection(topic, msgtype, typestore=self._types.store,
                                                 offered_qos_profiles=offers)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self._depth,
                         reliability=ReliabilityPolicy(reliability.value),
                         durability=DurabilityPolicy(durability.value))
        loss = self._loss[topic] = TopicLoss()

        def on_lost(info):
            loss.rmw = info.total_count

        # the callback needs its own subscription (to take what else is queued): set after
        try:
            subscription = self.create_subscription(
                cls, topic, lambda raw: None, qos, raw=True,
                event_callbacks=SubscriptionEventCallbacks(message_lost=on_lost))
        except UnsupportedEventTypeError:      # this RMW has no message-lost event
            subscription = self.create_subscription(cls, topic, lambda raw: None, qos, raw=True)
        subscription.callback = partial(self._write, subscription, connection, loss)
        self._recording[topic] = (subscription, connection)
        self.get_logger().info(f'recording {topic} ({msgtype}, {reliability.name.lower()}, '
                               f'{durability.name.lower()})')
        return True

    def _refuse(self, topic: str, why: str) -> bool:
        self._refused.add(topic)
        self.get_logger().warning(f'not recording {topic}: {why}')
        return False

    def _write(self, subscription, connection, loss: TopicLoss, raw: bytes, info: dict) -> None:
        """Write ``raw``, then whatever else the subscription has queued (up to MAX_BATCH);
        every message's sequence number goes to ``loss``.

        Taking the queue here, with the executor's own call (rclpy 7.1
        ``Subscription.handle.take_message``), spreads the executor's per-wake-up cost (a
        wait set of every entity of the node) over a batch: when the recorder falls behind,
        it catches up faster instead of overflowing its queues.
        """
        if self._writer is None:
            return                      # closed: nothing is recorded any more
        self._writer.write(connection, self.get_clock().now().nanoseconds, raw)
        loss.seen(info['publication_sequence_number'])
        self._take_queued(subscription, connection, MAX_BATCH)

    def _take_queued(self, subscription, connection, limit: int) -> None:
        clock, write = self.get_clock(), self._writer.write
        seen = self._loss[connection.topic].seen
        with subscription.handle:
            for _ in range(limit):
                message = subscription.handle.take_message(subscription.msg_type, True)
                if message is None:
                    return
                write(connection, clock.now().nanoseconds, message[0])
                seen(message[1]['publication_sequence_number'])

    def _flush(self) -> None:
        if self._writer is not None:
            bagfile.flush_writer(self._writer)

    def close(self) -> int | None:
        """Write what the subscriptions still hold (at most a full queue each), then flush and
        close the bag (metadata.yaml is complete afterwards); returns the number of messages
        written, or None if it was closed already. Works after the context has been shut
        down."""
        if self._writer is None:
            return None
        for subscription, connection in self._recording.values():
            self._take_queued(subscription, connection, self._depth)
        writer, self._writer = self._writer, None
        writer.set_custom_data(bagscan.LOST_KEY, json.dumps(self.lost()))
        writer.close()
        return sum(writer.counts.values())

    def destroy_node(self) -> None:
        count = self.close()
        topics, lost = len(self._recording), self.lost()
        super().destroy_node()
        if count is None:       # logged after destroy_node: no /rosout, whose context may be gone
            return
        text = f'bag {self._path} closed: {count} messages on {topics} topics'
        if lost:
            self.get_logger().warning(f'{text}; {sum(lost.values())} messages lost: ' +
                                      ', '.join(f'{t} {n}' for t, n in lost.items()))
        else:
            self.get_logger().info(f'{text}; no message lost')


def main(args=None) -> int:
    return spin_node(BagRecorder, args)
