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
that collects the output. The player is paced by the replay itself, not by the wall clock: it
publishes :data:`STEP_NS` of bag time, then the executor runs until no message has arrived for
:data:`IDLE_S` (every message published has been taken and answered), and so on. Each step
holds ~10 messages a topic, so no input queue (SIM_STREAM's KEEP_LAST 50, the probe's
KEEP_LAST 10 of commands) can overflow, however slow guidance's epochs are on a loaded
machine: the result does not depend on timing.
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
#: Bag time published at a time, ns: 5 navigation epochs, ~10 /pma/state messages.
STEP_NS = 5 * 10**9
#: Wall time without a message after which the executor has taken every one published, s.
IDLE_S = 0.1


@dataclass
class GuidanceReplay:
    """Result of :func:`replay_guidance`. Positions ENU, m."""

    recorded: list[bytes]           # /pma/command as recorded, in bag order
    replayed: list[bytes]           # /pma/command of the fresh guidance_node, in order
    impact_enu_m: np.ndarray        # last replayed /sim/truth position (the touchdown state)
    touchdown_enu_m: np.ndarray     # replayed /sim/touchdown position
    target_enu_m: np.ndarray
    played: int                     # messages the player published
    guidance_waiting: str | None = None   # what guidance's next epoch waited for at the end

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
                'messages_played': self.played, 'guidance_waiting': self.guidance_waiting}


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
    from rclpy.executors import SingleThreadedExecutor, TimeoutException
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.subscription import Subscription

    from agas_common.qos import COMMAND, LATCHED, SIM_STREAM
    from agas_guidance.nodes.guidance_node import GuidanceNode

    from .bag_player import BagPlayer

    bag = Path(bag)
    recorded = recorded_messages(bag, '/pma/command')
    executor = SingleThreadedExecutor(context=context)
    nodes = []
    replayed, truth, touchdown = [], [], []
    deadline = time.monotonic() + timeout_s

    def check_deadline(what):
        if time.monotonic() > deadline:
            raise DropFailed(f'guidance replay of {bag}: timed out after {timeout_s:g} s '
                             f'waiting for {what}')

    def spin_until(predicate, what):
        while not predicate():
            check_deadline(what)
            executor.spin_once(timeout_sec=0.01)

    def drain():
        """Run callbacks until no message has arrived for IDLE_S (timers do not count)."""
        quiet_until = time.monotonic() + IDLE_S
        while time.monotonic() < quiet_until:
            check_deadline('guidance to take the replayed messages')
            try:
                handler, entity, _ = executor.wait_for_ready_callbacks(timeout_sec=IDLE_S)
            except TimeoutException:
                continue
            handler()
            if handler.exception() is not None:
                raise handler.exception()
            if isinstance(entity, Subscription):
                quiet_until = time.monotonic() + IDLE_S

    def play(player):
        horizon = player.start_ns
        while not player.done:
            horizon += STEP_NS
            player.play_until(horizon)
            drain()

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
            guidance = GuidanceNode(context=context, parameter_overrides=[
                Parameter(k, value=v) for k, v in params.items()])
            nodes.append(guidance)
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
            waiting = guidance.waiting_for()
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
                          player.played, waiting)
