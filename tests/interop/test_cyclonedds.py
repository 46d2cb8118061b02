"""A third-party DDS tool that shares no code with ROS (a plain Cyclone DDS participant) and
our graph's Fast DDS nodes, on one machine (docs/dds_interop.md):

* under our default ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, Cyclone with its own defaults
  discovers nothing (the ROS side only announces itself on loopback, unicast);
* with loopback-only unicast (interface 127.0.0.1, multicast off, peer 127.0.0.1) it sees and
  decodes /gps/fix;
* with SUBNET on the ROS side, Cyclone's defaults (multicast on the network interface) do, and
  a whole drop's every topic arrives and decodes (IDL types built from the .msg files);
* LOCALHOST is no firewall: a participant that reaches the machine's network address (here
  the interface's own address, as a remote host would, multicast off) discovers and reads the
  LOCALHOST node too.
"""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip('rclpy')
pytest.importorskip('cyclonedds')

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parent


def cyclone_config(address: str) -> str:
    """Cyclone XML: one interface, no multicast, the peer at ``address``."""
    return (f'<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface '
            f'address="{address}"/></Interfaces><AllowMulticast>false</AllowMulticast>'
            f'</General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer '
            f'address="{address}"/></Peers></Discovery></Domain></CycloneDDS>')


def network_address() -> str | None:
    """This machine's address on its default route (None without one)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(('192.0.2.1', 9))          # no packet is sent (UDP connect)
            address = s.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith('127.') else address


def listen(ros_range: str, cyclone_xml: str | None, seconds: float = 4.0) -> dict:
    domain = os.environ['ROS_DOMAIN_ID']
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE=ros_range)
    talker = subprocess.Popen([sys.executable, str(HERE / 'ros_talker.py')], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert talker.stdout.readline().strip() == 'ready', talker.stderr.read()
        cenv = {k: v for k, v in os.environ.items() if k != 'CYCLONEDDS_URI'}
        if cyclone_xml is not None:
            cenv['CYCLONEDDS_URI'] = cyclone_xml
        proc = subprocess.run([sys.executable, str(HERE / 'cyclone_listener.py'), domain,
                               str(seconds)], env=cenv, capture_output=True, text=True,
                              timeout=60)
        assert proc.returncode == 0, proc.stderr
        return json.loads(proc.stdout)
    finally:
        talker.send_signal(2)
        try:
            talker.wait(timeout=10)
        except subprocess.TimeoutExpired:
            talker.kill()
            talker.wait()


def test_localhost_hides_the_graph_from_cyclone_defaults():
    assert listen('LOCALHOST', None)['received'] == 0


@pytest.mark.parametrize('ros_range, xml', [('LOCALHOST', cyclone_config('127.0.0.1')),
                                            ('SUBNET', None)], ids=['loopback', 'subnet'])
def test_cyclone_sees_and_decodes_the_fix(ros_range, xml):
    out = listen(ros_range, xml)
    assert out['received'] >= 5
    assert out['first'] == {'latitude': 33.0178, 'longitude': -114.253, 'frame_id': 'gps',
                            'covariance0': 9.0}


def test_localhost_does_not_stop_a_participant_on_the_network_address():
    address = network_address()
    if address is None:
        pytest.skip('no network interface besides loopback')
    assert listen('LOCALHOST', cyclone_config(address))['received'] >= 5


def _spec(desc) -> list:
    """rosbags' field description as the listener's JSON spec."""
    kind, detail = desc
    name = kind.name.lower()
    if name == 'base':
        return ['base', detail[0]]
    if name == 'name':
        return ['name', detail]
    if name == 'array':
        return ['array', _spec(detail[0]), detail[1]]
    return ['sequence', _spec(detail[0])]


def drop_types(path: Path) -> Path:
    """The listener's TYPES.json for every topic of a drop: the field specs of each message
    type and those it contains, read from the .msg definitions (rosbags' parser: no ROS
    code goes to the Cyclone side)."""
    from agas_tools.bagfile import TypeRegistry
    from agas_tools.drop_launcher import DROP_TOPIC_TYPES
    registry = TypeRegistry()
    specs, todo = {}, list(DROP_TOPIC_TYPES.values())
    while todo:
        name = todo.pop()
        if name in specs:
            continue
        registry.ensure(name)
        specs[name] = [[f, _spec(d)] for f, d in registry.store.fielddefs[name][1]]
        todo += [s[1] for _, s in _walk(specs[name])]
    latched = {'/sim/touchdown', '/guidance/plan'}
    path.write_text(json.dumps({'topics': {t: [m, t in latched]
                                           for t, m in DROP_TOPIC_TYPES.items()},
                                'types': specs}))
    return path


def _walk(fields):
    for name, spec in fields:
        while spec[0] in ('array', 'sequence'):
            spec = spec[1]
        if spec[0] == 'name':
            yield name, spec


def test_with_subnet_cyclone_sees_and_decodes_every_topic_of_a_drop(tmp_path):
    """A whole drop (``agas launch agas_bringup drop.launch.yaml``) under SUBNET: a Cyclone
    participant with its defaults receives and decodes every topic of it (IDL types built
    from the .msg definitions alone)."""
    import shutil
    exe = shutil.which('agas')
    if exe is None:
        pytest.skip('agas is not on PATH (run inside ros_ws/scripts/env.sh)')
    import yaml
    domain = os.environ['ROS_DOMAIN_ID']
    cenv = {k: v for k, v in os.environ.items() if k != 'CYCLONEDDS_URI'}
    # The drop paced at 20x real time (about 11 s): unpaced it is down in ~3 s, and under
    # load Cyclone's discovery of a ROS writer can take longer than that (seen once: a topic
    # with no message at all).
    from ament_index_python.packages import get_package_share_directory
    shipped = Path(get_package_share_directory('agas_bringup')) / 'config'
    params = yaml.safe_load((shipped / 'default_drop.params.yaml').read_text())
    params['dynamics_node']['ros__parameters']['real_time_factor'] = 20.0
    paced = tmp_path / 'paced.params.yaml'
    paced.write_text(yaml.safe_dump(params))
    listener = subprocess.Popen([sys.executable, str(HERE / 'cyclone_listener.py'), domain,
                                 '120', str(drop_types(tmp_path / 'types.json'))], env=cenv,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    launch = None
    try:
        assert listener.stdout.readline().strip() == 'listening', listener.stderr.read()
        launch = subprocess.Popen([exe, 'launch', 'agas_bringup', 'drop.launch.yaml',
                                   f'drop_params:={paced}', '--log-dir', str(tmp_path / 'logs')],
                                  env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET'),
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = listener.communicate(timeout=150)
        assert listener.returncode == 0, err
        assert launch.wait(timeout=120) == 0
    finally:
        for proc in (listener, launch):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()
    seen = json.loads(out)
    from agas_tools.drop_launcher import DROP_TOPIC_TYPES
    assert set(seen['counts']) == set(DROP_TOPIC_TYPES)
    assert all(seen['counts'].values()), seen['counts']
    first = seen['first']
    assert first['/sim/touchdown']['flight_time_s'] > 100.0
    assert abs(first['/gps/fix']['latitude'] - 33.0178) < 0.05
    assert first['/guidance/plan']['header']['frame_id'] == 'map'
    assert first['/viz/scene']['markers'][0]['ns'] in {'canopy', 'load', 'risers', 'plan'}
