"""Regression on the committed reference drops (bags/README.md): replaying only their sensor
topics into a fresh guidance_node reproduces every recorded actuator command, and the
replayed truth lands where the drop's summary says."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('rclpy')
from agas_guidance.scenario import load_scenario  # noqa: E402
from agas_tools import bagfile  # noqa: E402
from agas_tools.drop_launcher import DROP_TOPICS  # noqa: E402
from agas_tools.replay import replay_guidance  # noqa: E402

pytestmark = pytest.mark.ros
BAGS = Path(__file__).resolve().parents[2] / 'bags'
REFERENCE = {'sa_on': 'sa', 'sa_off': 'no_sa', 'pip': 'sa'}   # bag: GPS model of its drop


def summary(name: str) -> dict:
    return json.loads((BAGS / f'{name}.json').read_text())


@pytest.mark.parametrize('name', sorted(REFERENCE))
def test_open_loop_replay_reproduces_the_recorded_commands_and_miss(ros_context, name):
    recorded = summary(name)
    result = replay_guidance(BAGS / name, load_scenario(BAGS / f'{name}.yaml'), ros_context)
    assert len(result.recorded) > 200
    assert result.identical, (f'{name}: command {result.first_difference} differs '
                              f'({len(result.replayed)} replayed, {len(result.recorded)} '
                              f'recorded; guidance: {result.guidance_waiting}); if guidance '
                              'changed on purpose, regenerate the bag (bags/README.md)')
    assert round(result.miss_m, 3) == recorded['miss_m']
    np.testing.assert_allclose(result.impact_enu_m, result.touchdown_enu_m, atol=1e-9)
    np.testing.assert_allclose(result.impact_enu_m, recorded['impact_enu_m'], atol=1e-3)


def test_the_replay_does_not_depend_on_how_long_guidance_takes(ros_context, monkeypatch):
    """Guidance's first epochs made slow (0.6 s each, as on a loaded machine or while a kernel
    compiles): the player publishes the next step of the bag only once guidance has taken
    every message, so no input queue overflows and every command is still reproduced. (Paced
    by the commands received instead, the replay ran ahead during such epochs, guidance's
    queues overflowed and it stopped after 1-2 commands: a CI failure of the pip bag.)"""
    from agas_guidance.nodes.guidance_node import GuidanceNode
    epoch, slow = GuidanceNode._epoch, []

    def slow_epoch(node, ns):
        if len(slow) < 5:
            slow.append(ns)
            time.sleep(0.6)
        epoch(node, ns)

    monkeypatch.setattr(GuidanceNode, '_epoch', slow_epoch)
    result = replay_guidance(BAGS / 'sa_off', load_scenario(BAGS / 'sa_off.yaml'), ros_context)
    assert len(slow) == 5 and result.identical and result.guidance_waiting is None


def test_a_replay_that_loses_an_input_says_what_guidance_waited_for(ros_context, monkeypatch):
    """The answer to the first command lost: guidance sends that command only, and the result
    names the input its next epoch waited for."""
    from agas_guidance.nodes.guidance_node import GuidanceNode
    take = GuidanceNode._on_actuators

    def lose_first_answer(node, msg):
        if msg.command_stamp.sec or msg.command_stamp.nanosec:
            take(node, msg)

    monkeypatch.setattr(GuidanceNode, '_on_actuators', lose_first_answer)
    result = replay_guidance(BAGS / 'sa_off', load_scenario(BAGS / 'sa_off.yaml'), ros_context)
    assert len(result.replayed) == 1 and result.first_difference == 1
    assert result.guidance_waiting.startswith('epoch t=1.000 s (last processed: t=0.000 s;')
    assert result.guidance_waiting.endswith('waits for /pma/state answering the command of '
                                            't=0.000 s')


@pytest.mark.parametrize('name', sorted(REFERENCE))
def test_reference_bags_are_small_complete_and_self_describing(name):
    info = bagfile.read_info(BAGS / name)
    assert info.size_bytes < 2 * 1024**2 and info.storage == 'mcap' and info.version == 9
    topics = {t.name: t for t in info.topics}
    assert set(DROP_TOPICS) <= set(topics)
    assert summary(name)['gps_model'] == REFERENCE[name]
    assert topics['/sim/touchdown'].count == topics['/guidance/plan'].count == 1
    assert topics['/gps/fix'].count == topics['/pma/command'].count == \
        topics['/guidance/status'].count
    reader = bagfile.open_reader(BAGS / name)
    try:
        for conn in reader.connections:
            assert conn.msgdef.data and conn.digest.startswith('RIHS01_'), conn.topic
    finally:
        reader.close()


def test_the_pip_bag_shows_the_predicted_impact_in_the_live_scene():
    """viz_node draws /guidance/predicted_impact (law pip) into /viz/scene: every drawn point
    is one guidance published, and the newest is drawn by the end of the drop. (Guidance
    predicts from its navigation estimate: with SA on that is some 40 m off the truth here.)"""
    from geometry_msgs.msg import PointStamped
    from rclpy.serialization import deserialize_message
    from visualization_msgs.msg import MarkerArray
    reader = bagfile.open_reader(BAGS / 'pip')
    drawn, predicted = [], []
    try:
        conns = [c for c in reader.connections
                 if c.topic in ('/viz/scene', '/guidance/predicted_impact')]
        for conn, _, raw in bagfile.messages(reader, conns):
            if conn.topic == '/viz/scene':
                drawn += [(m.pose.position.x, m.pose.position.y)
                          for m in deserialize_message(raw, MarkerArray).markers
                          if m.ns == 'impact']
            else:
                p = deserialize_message(raw, PointStamped).point
                predicted.append((p.x, p.y))
    finally:
        reader.close()
    assert len(drawn) > 100 and set(drawn) <= set(predicted)
    assert drawn[-1] in predicted[-3:]
