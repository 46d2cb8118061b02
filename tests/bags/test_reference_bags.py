"""Regression on the committed reference drops (bags/README.md): replaying only their sensor
topics into a fresh guidance_node reproduces every recorded actuator command, and the
replayed truth lands where the drop's summary says."""
from __future__ import annotations

import json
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
                              'recorded); if guidance changed on purpose, regenerate the bag '
                              '(bags/README.md)')
    assert round(result.miss_m, 3) == recorded['miss_m']
    np.testing.assert_allclose(result.impact_enu_m, result.touchdown_enu_m, atol=1e-9)
    np.testing.assert_allclose(result.impact_enu_m, recorded['impact_enu_m'], atol=1e-3)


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
