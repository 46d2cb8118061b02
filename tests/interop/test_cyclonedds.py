"""A third-party DDS tool that shares no code with ROS (a plain Cyclone DDS participant) and
our graph's Fast DDS nodes, on one machine (docs/dds_interop.md):

* under our default ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, Cyclone with its own defaults
  discovers nothing (the ROS side only announces itself on loopback, unicast);
* with loopback-only unicast (interface 127.0.0.1, multicast off, peer 127.0.0.1) it sees and
  decodes /gps/fix;
* with SUBNET on the ROS side, Cyclone's defaults (multicast on the network interface) do;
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
