"""bag_recorder and bag_player in one process: configs, every drop type with rclpy's type hash,
QoS, sim-time stamps, the readiness announcement, overwrite rules; playback with allow-list,
remap, recorded QoS, pause/resume, /clock and exit at end."""
from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

pytest.importorskip('rclpy')
from ament_index_python.packages import get_package_share_directory  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402

from agas_common.qos import CLOCK, COMMAND, LATCHED, SIM_STREAM  # noqa: E402
from agas_tools.bag_player import BagPlayer  # noqa: E402
from agas_tools.bag_recorder import BagRecorder  # noqa: E402
from agas_tools.bagfile import message_class  # noqa: E402
from agas_tools.drop_launcher import DROP_TOPICS  # noqa: E402

pytestmark = pytest.mark.ros
BAGS = Path(__file__).resolve().parents[2] / 'bags'
#: The drop's topics: type and the QoS its publisher offers.
GRAPH = {'/clock': ('rosgraph_msgs/msg/Clock', CLOCK),
         '/sim/truth': ('nav_msgs/msg/Odometry', SIM_STREAM),
         '/sim/wind': ('geometry_msgs/msg/Vector3Stamped', SIM_STREAM),
         '/sim/touchdown': ('agas_interfaces/msg/Touchdown', LATCHED),
         '/pma/command': ('agas_interfaces/msg/ActuatorCommand', COMMAND),
         '/pma/state': ('agas_interfaces/msg/ActuatorState', SIM_STREAM),
         '/gps/fix': ('sensor_msgs/msg/NavSatFix', SIM_STREAM),
         '/gps/vel': ('geometry_msgs/msg/TwistWithCovarianceStamped', SIM_STREAM),
         '/compass/heading': ('sensor_msgs/msg/Imu', SIM_STREAM),
         '/guidance/status': ('agas_interfaces/msg/GuidanceStatus', SIM_STREAM),
         '/guidance/plan': ('nav_msgs/msg/Path', LATCHED),
         '/viz/scene': ('visualization_msgs/msg/MarkerArray', SIM_STREAM)}
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
#: A probe that holds a whole bag's fixes: a stall of the (loaded) test process between two
#: player ticks must not overflow its queue (SIM_STREAM's 50 did, at 500x).
DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def overrides(**values):
    return [Parameter(k, value=v) for k, v in values.items()]


def config(name):
    return Path(get_package_share_directory('agas_tools')) / 'config' / f'{name}.yaml'


@pytest.mark.parametrize('name, cls', [('bag_recorder', BagRecorder), ('bag_player', BagPlayer)])
def test_config_loads_and_sets_every_parameter(ros_context, tmp_path, name, cls):
    expected = yaml.safe_load(config(name).read_text())[name]['ros__parameters']
    extra = {'bag_recorder': ['-p', f'output:={tmp_path / "bag"}'],
             'bag_player': ['-p', f'bag:={BAGS / "sa_off"}']}[name]
    node = cls(context=ros_context, cli_args=['--ros-args', '--params-file', str(config(name)),
                                              *extra])
    try:
        for pname, value in expected.items():
            if pname not in ('output', 'bag'):
                assert node.get_parameter(pname).value == value, pname
        declared = set(node._parameters) - {'use_sim_time', 'start_type_description_service'}
        assert declared == set(expected) - {'use_sim_time'}
        assert all(d.description for d in node.describe_parameters(sorted(declared)))
    finally:
        node.destroy_node()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_recorder_stores_types_hashes_qos_and_sim_time(ros_context, executor, spin_until,
                                                       tmp_path, storage):
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Int64, String

    source = Node('bag_test_source', context=ros_context)
    pubs = {t: source.create_publisher(message_class(m), t, q) for t, (m, q) in GRAPH.items()}
    lossy = source.create_publisher(Int64, '/test/lossy', BEST_EFFORT)
    touchdown = message_class(GRAPH['/sim/touchdown'][0])(flight_time_s=42.0)
    pubs['/sim/touchdown'].publish(touchdown)          # before the recorder exists: latched
    bag = tmp_path / 'bag'
    recorder = BagRecorder(context=ros_context, parameter_overrides=overrides(
        output=str(bag), storage=storage))
    announced = []
    source.create_subscription(String, '/bag_recorder/topics', announced.append, LATCHED)
    for n in (source, recorder):
        executor.add_node(n)
    everything = set(GRAPH) | {'/test/lossy'}
    assert spin_until(lambda: everything <= set(recorder.topics)
                      and all(p.get_subscription_count() for p in pubs.values())
                      and lossy.get_subscription_count(), 10.0)
    assert spin_until(lambda: announced and set(DROP_TOPICS) <= set(announced[-1].data.split()),
                      5.0)
    assert '/bag_recorder/topics' not in recorder.topics      # not its own announcement
    gps = message_class(GRAPH['/gps/fix'][0])(latitude=33.0)
    pubs['/gps/fix'].publish(gps)                        # before any /clock: stamped 0
    assert spin_until(lambda: recorder.counts()['/gps/fix'] == 1, 5.0)
    pubs['/clock'].publish(Clock(clock=_time(5, 0)))
    assert spin_until(lambda: recorder.get_clock().now().nanoseconds == 5 * 10**9, 5.0)
    pubs['/gps/fix'].publish(gps)                        # stamped 5 s (sim time)
    lossy.publish(Int64(data=7))
    assert spin_until(lambda: recorder.counts()['/gps/fix'] == 2
                      and recorder.counts()['/test/lossy'] == 1
                      and recorder.counts()['/sim/touchdown'] == 1, 5.0)
    hashes = {t: str(source.get_publishers_info_by_topic(t)[0].topic_type_hash)
              for t in everything}
    recorder.close()

    with Reader(bag) as reader:
        conns = {c.topic: c for c in reader.connections}
        got = {}
        for c, t, raw in reader.messages():
            got.setdefault(c.topic, []).append((t, raw))
    for topic in everything:
        assert conns[topic].digest == hashes[topic], topic      # = rclpy's topic_type_hash
        assert conns[topic].msgdef.data, topic                   # self-describing
    assert 'MSG: std_msgs/Header' in conns['/pma/state'].msgdef.data
    # compared as messages: the serialiser leaves CDR padding bytes uninitialised
    assert [(t, deserialize_message(raw, type(gps))) for t, raw in got['/gps/fix']] == \
        [(0, gps), (5 * 10**9, gps)]
    assert deserialize_message(got['/sim/touchdown'][0][1], type(touchdown)) == touchdown
    qos = {t: conns[t].ext.offered_qos_profiles[0] for t in everything}
    assert qos['/sim/touchdown'].durability.name == 'TRANSIENT_LOCAL'
    assert qos['/guidance/plan'].durability.name == 'TRANSIENT_LOCAL'
    assert qos['/test/lossy'].reliability.name == 'BEST_EFFORT'
    assert qos['/sim/truth'].reliability.name == 'RELIABLE'
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['message_count'] == sum(map(len, got.values()))


def _time(sec, nanosec):
    from builtin_interfaces.msg import Time
    return Time(sec=sec, nanosec=nanosec)


def test_recorder_refuses_an_existing_bag_unless_told(ros_context, tmp_path):
    bag = tmp_path / 'bag'
    first = BagRecorder(context=ros_context, parameter_overrides=overrides(output=str(bag)))
    first.destroy_node()
    assert (bag / 'metadata.yaml').is_file()
    with pytest.raises(ValueError, match="output '.*bag' exists; refusing to overwrite"):
        BagRecorder(context=ros_context, parameter_overrides=overrides(output=str(bag)))
    again = BagRecorder(context=ros_context, parameter_overrides=overrides(
        output=str(bag), overwrite=True, storage='sqlite3'))
    again.destroy_node()
    assert sorted(p.name for p in bag.iterdir()) == ['bag.db3', 'metadata.yaml']
    with pytest.raises(ValueError, match="parameter 'regex' = '\\[' is not a valid"):
        BagRecorder(context=ros_context, parameter_overrides=overrides(
            output=str(tmp_path / 'other'), regex='['))


def test_player_allow_list_remap_qos_pause_and_clock(ros_context, executor, spin_until):
    from rosgraph_msgs.msg import Clock
    from std_srvs.srv import Trigger

    player = BagPlayer(context=ros_context, parameter_overrides=overrides(
        bag=str(BAGS / 'sa_off'), topics='/gps/fix /sim/touchdown',
        remap='/gps/fix:=/replayed/fix', rate=500.0, start_paused=True, exit_at_end=False))
    probe = Node('bag_test_probe', context=ros_context)
    fixes, clocks = [], []
    probe.create_subscription(message_class(GRAPH['/gps/fix'][0]), '/replayed/fix',
                              fixes.append, DEEP, raw=True)
    probe.create_subscription(Clock, '/clock', clocks.append, CLOCK)
    resume = probe.create_client(Trigger, '/bag_player/resume')
    for n in (player, probe):
        executor.add_node(n)
    assert spin_until(lambda: resume.service_is_ready(), 10.0)
    assert not spin_until(lambda: fixes, 0.3) and player.paused      # held while paused
    assert probe.get_publishers_info_by_topic('/gps/fix') == []      # remapped away
    touchdown_qos = probe.get_publishers_info_by_topic('/sim/touchdown')[0].qos_profile
    fix_qos = probe.get_publishers_info_by_topic('/replayed/fix')[0].qos_profile
    assert touchdown_qos.durability == DurabilityPolicy.TRANSIENT_LOCAL      # as recorded
    assert fix_qos.durability == DurabilityPolicy.VOLATILE
    assert fix_qos.reliability == ReliabilityPolicy.RELIABLE
    future = resume.call_async(Trigger.Request())
    assert spin_until(lambda: future.done() and player.done, 20.0)
    assert future.result().success
    with Reader(BAGS / 'sa_off') as reader:
        recorded = [raw for c, _, raw in reader.messages() if c.topic == '/gps/fix']
    assert spin_until(lambda: len(fixes) == len(recorded), 5.0)
    assert fixes == recorded
    late = []                                             # a late joiner gets the latched one
    probe.create_subscription(message_class(GRAPH['/sim/touchdown'][0]), '/sim/touchdown',
                              late.append, LATCHED)
    assert spin_until(lambda: late, 5.0) and late[0].flight_time_s > 200.0
    stamps = [c.clock.sec + c.clock.nanosec * 1e-9 for c in clocks]
    assert stamps == sorted(stamps) and stamps[-1] >= 209.0    # /clock ran with the bag time


def test_player_exits_at_the_end_and_refuses_bad_input(tmp_path):
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    executor = SingleThreadedExecutor(context=ctx)
    try:
        with pytest.raises(ValueError, match="parameter 'bag' is empty"):
            BagPlayer(context=ctx)
        with pytest.raises(ValueError, match="parameter 'topics': /nope not in bag"):
            BagPlayer(context=ctx, parameter_overrides=overrides(bag=str(BAGS / 'sa_off'),
                                                                 topics='/nope'))
        with pytest.raises(ValueError, match='does not exist'):
            BagPlayer(context=ctx, parameter_overrides=overrides(bag=str(tmp_path / 'x')))
        player = BagPlayer(context=ctx, parameter_overrides=overrides(
            bag=str(BAGS / 'sa_off'), topics='/sim/touchdown', rate=1000.0,
            start_delay_s=0.0, ack_timeout_s=0.0))
        executor.add_node(player)
        deadline = time.monotonic() + 20.0
        while ctx.ok() and time.monotonic() < deadline:   # the player shuts its context down
            try:
                executor.spin_once(timeout_sec=0.05)
            except ExternalShutdownException:
                break
        assert player.done and player.played == 1 and not ctx.ok()
        player.destroy_node()
    finally:
        executor.shutdown(timeout_sec=1.0)
        ctx.try_shutdown()
