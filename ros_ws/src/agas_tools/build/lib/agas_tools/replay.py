"""Open-loop guidance replay: a recorded drop's sensor inputs into a fresh guidance_node.

guidance_node processes an epoch only when every input of that epoch is in (GPS fix and
velocity, compass heading, and the actuator answer to its previous command), whatever the
order they arrive in. Replaying the recorded ``/gps/fix``, ``/gps/vel``, ``/compass/heading``
and ``/pma/state`` of a drop into a new guidance_node, with no plant, sensors or actuators,
must therefore reproduce the recorded ``/pma/command`` message for message (byte for byte)
if guidance is unchanged. The recorded ``/sim/truth`` and ``/sim/touchdown`` are replayed too,
so the impact point (hence the miss distance) can be taken from the replayed truth.

Everything runs in one process, one SingleThreadedExecutor: the bag_player, the
guidance_node with the scenario's parameters (the ones ``agas drop`` gives it), and a probe
that collects the output. The player is paced by the replay itself, not by the wall clock:
it publishes the bag up to :data:`LOOKAHEAD_NS` of bag time past the last command guidance
has sent, so guidance's input queues (KEEP_LAST 50) never overflow, however loaded the
machine; the result does not depend on timing.
"""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agas_guidance.batch_engine import plan_scenarios
from agas_guidance.scenario import Scenario

from . import bagfile
from .drop_launcher import DropFailed, node_parameters

#: Guidance inputs replayed from the bag.
SENSOR_TOPICS = ('/gps/fix', '/gps/vel', '/compass/heading', '/pma/state')
#: Ground truth replayed for the impact point.
TRUTH_TOPICS = ('/sim/truth', '/sim/touchdown')
#: Bag time published ahead of guidance's last command, ns: about 20 /pma/state messages.
LOOKAHEAD_NS = 10 * 10**9
#: Wall time without a new command after which the replay moves on (an epoch guidance does
#: not answer, e.g. in a silent GPS outage, or the end of the flight), s.
STALL_S = 0.5


@dataclass
class GuidanceReplay:
    """Result of :func:`replay_guidance`. Positions ENU, m."""

    recorded: list[bytes]           # /pma/command as recorded, in bag order
    replayed: list[bytes]           # /pma/command of the fresh guidance_node, in order
    impact_enu_m: np.ndarray        # last replayed /sim/truth position (the touchdown state)
    touchdown_enu_m: np.ndarray     # replayed /sim/touchdown position
    target_enu_m: np.ndarray
    played: int                     # messages the player published

    @property
    def identical(self) -> bool:
        return self.recorded == self.replayed

    @property
    def first_difference(self) -> int | None:
        """Index of the first command that differs (or is missing), None if identical."""
        for i, (a, b) in enumerate(zip(self.recorded, self.replayed, strict=False)):
            if a != b:
                return i
        n, m = len(self.recorded), len(self.replayed)
        return None if n == m else min(n, m)

    @property
    def miss_m(self) -> float:
        """Horizontal miss distance of the replayed truth's impact, m."""
        return float(np.hypot(*(self.impact_enu_m[:2] - self.target_enu_m)))

    def summary(self) -> dict:
        return {'commands_recorded': len(self.recorded), 'commands_replayed': len(self.replayed),
                'identical': self.identical, 'first_difference': self.first_difference,
                'miss_m': round(self.miss_m, 3),
                'impact_enu_m': [round(float(v), 3) for v in self.impact_enu_m],
                'messages_played': self.played}


def recorded_messages(bag: Path, topic: str) -> list[bytes]:
    """Serialized messages of ``topic`` in ``bag``, in bag order."""
    reader = bagfile.open_reader(bag)
    try:
        return [raw for _, _, raw in bagfile.messages(
            reader, [c for c in reader.connections if c.topic == topic])]
    finally:
        reader.close()


def replay_guidance(bag: Path, scenario: Scenario, context,
                    timeout_s: float = 60.0) -> GuidanceReplay:
    """Replay ``bag``'s sensor topics into a fresh guidance_node configured for ``scenario``.

    Parameters
    ----------
    bag : Path
        A bag of a drop (``agas drop --bag``).
    scenario : Scenario
        The scenario the drop flew (same seed): it gives guidance_node its parameters.
    context : rclpy.context.Context
        An initialised context; the nodes are created on it and destroyed before returning.
    timeout_s : float
        Wall-time limit of the whole replay, s.

    Raises
    ------
    BagError
        The bag cannot be read, or lacks one of the replayed topics.
    DropFailed
        The replay did not finish within ``timeout_s``.
    """
    from agas_interfaces.msg import ActuatorCommand, Touchdown
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.serialization import deserialize_message

    from agas_common.qos import COMMAND, LATCHED, SIM_STREAM
    from agas_guidance.nodes.guidance_node import GuidanceNode

    from .bag_player import BagPlayer

    bag = Path(bag)
    recorded = recorded_messages(bag, '/pma/command')
    executor = SingleThreadedExecutor(context=context)
    nodes = []
    replayed, truth, touchdown = [], [], []
    deadline = time.monotonic() + timeout_s

    def spin_until(predicate, what):
        while not predicate():
            if time.monotonic() > deadline:
                raise DropFailed(f'guidance replay of {bag}: timed out after {timeout_s:g} s '
                                 f'waiting for {what}')
            executor.spin_once(timeout_sec=0.01)

    def progress() -> bool:
        """Spin until a command or truth message arrives (True) or STALL_S pass (False)."""
        before, stall = (len(replayed), len(truth)), time.monotonic() + STALL_S
        spin_until(lambda: (len(replayed), len(truth)) != before or time.monotonic() > stall,
                   'guidance commands')
        return (len(replayed), len(truth)) != before

    def play(player):
        horizon = player.start_ns + LOOKAHEAD_NS
        while not player.done:
            player.play_until(horizon)
            if progress() and replayed:
                stamp = deserialize_message(replayed[-1], ActuatorCommand).header.stamp
                horizon = max(horizon, stamp.sec * 10**9 + stamp.nanosec + LOOKAHEAD_NS)
            else:
                horizon += LOOKAHEAD_NS
        while progress():           # the last epochs and truth
            pass

    with tempfile.TemporaryDirectory(prefix='agas-replay-') as tmp:
        params = node_parameters(scenario, plan_scenarios([scenario]).carp_enu_m[0],
                                 Path(tmp))[('agas_guidance', 'guidance_node')]
        try:
            player = BagPlayer(context=context, parameter_overrides=[
                Parameter('bag', value=str(bag)),
                Parameter('topics', value=' '.join(SENSOR_TOPICS + TRUTH_TOPICS)),
                Parameter('start_paused', value=True), Parameter('exit_at_end', value=False),
                Parameter('publish_clock', value=False)])
            nodes.append(player)
            nodes.append(GuidanceNode(context=context, parameter_overrides=[
                Parameter(k, value=v) for k, v in params.items()]))
            probe = Node('agas_replay_probe', context=context)
            nodes.append(probe)
            probe.create_subscription(ActuatorCommand, '/pma/command', replayed.append,
                                      COMMAND, raw=True)
            probe.create_subscription(Odometry, '/sim/truth', truth.append, SIM_STREAM)
            probe.create_subscription(Touchdown, '/sim/touchdown', touchdown.append, LATCHED)
            for node in nodes:
                executor.add_node(node)
            spin_until(player.matched, 'the replay publishers to be matched')
            play(player)
        finally:
            executor.shutdown(timeout_sec=1.0)
            for node in nodes:
                node.destroy_node()
    if not truth or not touchdown:
        raise bagfile.BagError(f"bag '{bag}' has no /sim/truth or no /sim/touchdown")
    last = max(truth, key=lambda m: (m.header.stamp.sec, m.header.stamp.nanosec))
    p, td = last.pose.pose.position, touchdown[-1].position
    return GuidanceReplay(recorded, replayed, np.array([p.x, p.y, p.z]),
                          np.array([td.x, td.y, td.z]), np.asarray(scenario.target_en, float),
                          player.played)
