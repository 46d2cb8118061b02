"""The live view: ``agas drop --foxglove PORT`` serves the drop over the Foxglove WebSocket
protocol (foxglove.websocket.v1, which foxglove-sdk >= 0.x and foxglove_bridge >= 3 negotiate
under its new subprotocol name foxglove.sdk.v1: the same messages, docs/visualisation.md);
a plain WebSocket client connects, subscribes to the scene
and the fix channels, decodes them (CDR, the advertised ros2msg schemas), and, because the
release waits for a subscribed client, sees the drop from its first epoch."""
from __future__ import annotations

import json
import os
import shutil
import socket
import struct
import subprocess
import time

import pytest

pytest.importorskip('rclpy')
websockets_client = pytest.importorskip('websockets.sync.client')
from rclpy.serialization import deserialize_message  # noqa: E402
from sensor_msgs.msg import NavSatFix  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402
from websockets.exceptions import ConnectionClosed  # noqa: E402

pytestmark = pytest.mark.ros
SUBPROTOCOL = 'foxglove.sdk.v1'        # the pinned foxglove-sdk's name of the protocol
MESSAGE_DATA = 0x01                     # binary opcode of a server message


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def connect(port: int, deadline: float):
    while True:
        try:
            return websockets_client.connect(f'ws://127.0.0.1:{port}',
                                             subprotocols=[SUBPROTOCOL], open_timeout=5)
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)


def test_a_foxglove_client_sees_the_whole_drop(tmp_path):
    exe = shutil.which('agas')
    if exe is None:
        pytest.skip('agas is not on PATH (run inside ros_ws/scripts/env.sh)')
    port = free_port()
    proc = subprocess.Popen([exe, 'drop', '--foxglove', str(port), '--foxglove-timeout', '60',
                             '--json', '--out', str(tmp_path)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    scenes, fixes, channels = [], [], {}
    try:
        deadline = time.monotonic() + 90.0
        with connect(port, deadline) as ws:
            assert ws.subprotocol == SUBPROTOCOL
            wanted = {'/viz/scene': 1, '/gps/fix': 2}
            subscribed = False
            while time.monotonic() < deadline and (len(scenes) < 20 or len(fixes) < 10):
                try:
                    frame = ws.recv(timeout=1.0)
                except TimeoutError:
                    continue
                except (ConnectionClosed, ConnectionResetError):
                    break           # the drop is down and the bridge gone: judge what came
                if isinstance(frame, str):
                    op = json.loads(frame)
                    if op['op'] == 'advertise':
                        channels.update({c['topic']: c for c in op['channels']})
                    again = op['op'] == 'status' and 'Unknown channel' in op['message']
                    if (again or not subscribed) and set(wanted) <= set(channels):
                        # foxglove-sdk 0.30.3 can answer "Unknown channel ID" to a subscription
                        # sent within milliseconds of the channel's advertisement (seen about
                        # 1 run in 6): subscribe as a viewer would, a moment later, and again
                        # if it says so
                        time.sleep(0.5)
                        ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                            {'id': sid, 'channelId': channels[t]['id']}
                            for t, sid in wanted.items()]}))
                        subscribed = True
                    continue
                assert frame[0] == MESSAGE_DATA
                sid, log_ns = struct.unpack_from('<IQ', frame, 1)
                payload = bytes(frame[13:])
                if sid == 1:
                    scenes.append(deserialize_message(payload, MarkerArray))
                else:
                    fixes.append(deserialize_message(payload, NavSatFix))
        out, err = proc.communicate(timeout=240.0)
    finally:
        if proc.poll() is None:
            proc.send_signal(2)
            proc.communicate(timeout=30.0)
    assert proc.returncode == 0, err
    assert json.loads(out)['engine'] == 'graph'
    for topic in ('/viz/scene', '/gps/fix'):
        c = channels[topic]
        assert c['encoding'] == 'cdr' and c['schemaEncoding'] == 'ros2msg'
    assert 'MSG: visualization_msgs/Marker' in channels['/viz/scene']['schema']
    assert len(scenes) >= 20 and len(fixes) >= 10
    assert fixes[0].header.stamp.sec == 0 and fixes[0].header.stamp.nanosec == 0, \
        'the client missed the first epoch: the release did not wait for it'
    assert fixes[1].header.stamp.sec == 1
    assert abs(fixes[0].latitude - 33.0178) < 0.05                 # over the Yuma drop zone
    last = scenes[-1]
    assert {'canopy', 'load', 'wind', 'cone'} <= {m.ns for m in last.markers}
    assert {'plan', 'target', 'carp'} <= {m.ns for m in scenes[0].markers}    # sent at first
    assert {m.header.frame_id for s in scenes for m in s.markers} == {'map'}   # REP-105
    canopy = next(m for m in last.markers if m.ns == 'canopy')
    load = next(m for m in last.markers if m.ns == 'load')
    assert canopy.pose.position.z > load.pose.position.z > 0.0


def _panels(node):
    if isinstance(node, str):
        yield node
    else:
        yield from _panels(node['first'])
        yield from _panels(node['second'])


def test_the_committed_layout_names_fields_that_exist():
    """docs/foxglove_layout.json: every panel of the layout tree is configured, and every
    plotted path is a field of its topic's message type (a renamed field fails here)."""
    from pathlib import Path

    from agas_tools.bagfile import message_class
    from agas_tools.drop_launcher import DROP_TOPIC_TYPES
    doc = json.loads((Path(__file__).resolve().parents[2] / 'docs' /
                      'foxglove_layout.json').read_text())
    assert set(_panels(doc['layout'])) == set(doc['configById'])
    paths = [p['value'] for c in doc['configById'].values() for p in c.get('paths', [])]
    paths += [c['topicPath'] for c in doc['configById'].values() if 'topicPath' in c]
    assert len(paths) >= 8
    for path in paths:
        topic, _, fields = path.partition('.')
        msg = message_class(DROP_TOPIC_TYPES[topic])()
        for name in filter(None, fields.split('.')):
            name, _, index = name.partition('[')
            msg = getattr(msg, name)
            if index:
                msg = msg[int(index.rstrip(']'))]
    scene_topics = doc['configById']['3D!agasscene']['topics']
    assert '/viz/scene' in scene_topics and set(scene_topics) <= set(DROP_TOPIC_TYPES)


def test_the_bridge_declares_its_parameters_and_serves_on_a_free_port(ros_context):
    from rclpy.parameter import Parameter

    from agas_tools.foxglove_bridge import PARAMS, FoxgloveBridge
    node = FoxgloveBridge(context=ros_context, parameter_overrides=[
        Parameter('port', value=0)])
    try:
        assert node.port > 0
        assert all(d.description for d in node.describe_parameters([p.name for p in PARAMS]))
        with websockets_client.connect(f'ws://127.0.0.1:{node.port}',
                                       subprotocols=[SUBPROTOCOL], open_timeout=5) as ws:
            info = json.loads(ws.recv(timeout=5.0))
        assert info['op'] == 'serverInfo' and info['name'] == 'agas'
    finally:
        node.destroy_node()
