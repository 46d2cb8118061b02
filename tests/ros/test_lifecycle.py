"""The drop's nodes as lifecycle nodes (agas_common.lifecycle.ManagedNode), and a restarted
pma_node taking the gas already spent over from the plant's latched /sim/actuators."""
from __future__ import annotations

import pytest

pytest.importorskip('rclpy')
from agas_interfaces.msg import ActuatorCommand, ActuatorState  # noqa: E402
from lifecycle_msgs.msg import State  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from agas_common.qos import COMMAND, LATCHED, SIM_STREAM  # noqa: E402
from agas_guidance.nodes.guidance_node import GuidanceNode  # noqa: E402
from agas_sim.nodes.compass_node import CompassNode  # noqa: E402
from agas_sim.nodes.dynamics_node import DynamicsNode  # noqa: E402
from agas_sim.nodes.gps_node import GpsNode  # noqa: E402
from agas_sim.nodes.pma_node import PmaNode  # noqa: E402

NODES = (DynamicsNode, PmaNode, GpsNode, CompassNode, GuidanceNode)


def state(node) -> int:
    return node._state_machine.current_state[0]


@pytest.mark.parametrize('cls', NODES)
def test_a_managed_node_waits_unconfigured_and_publishes_only_when_active(ros_context, cls):
    node = cls(context=ros_context, autostart=False)
    try:
        assert state(node) == State.PRIMARY_STATE_UNCONFIGURED
        assert not node.has_parameter('message_loss')          # configure declares them
        node.trigger_configure()
        assert state(node) == State.PRIMARY_STATE_INACTIVE and node.has_parameter('message_loss')
        pubs = [p for p in node.publishers if hasattr(p, 'is_activated')]
        assert pubs and not any(p.is_activated for p in pubs)
        node.trigger_activate()
        assert state(node) == State.PRIMARY_STATE_ACTIVE
        assert all(p.is_activated for p in pubs)
    finally:
        node.destroy_node()


def test_configure_refuses_a_bad_parameter_and_stays_unconfigured(ros_context):
    node = PmaNode(context=ros_context, autostart=False,
                   parameter_overrides=[Parameter('stuck_riser', value=9)])
    try:
        node.trigger_configure()
        assert state(node) == State.PRIMARY_STATE_UNCONFIGURED
        assert "'stuck_riser' = 9" in node.config_error and 'allowed' in node.config_error
    finally:
        node.destroy_node()
    with pytest.raises(ValueError, match='stuck_riser'):       # autostart: raised as before
        PmaNode(context=ros_context, parameter_overrides=[Parameter('stuck_riser', value=9)])


def test_a_restarted_pma_node_takes_the_spent_gas_over_from_the_plant(ros_context, executor,
                                                                       spin_until):
    """A pma_node whose first command is for a later epoch than the release holds it until the
    plant's latched actuator state is in, then answers it from there."""
    probe = Node('plant_probe', context=ros_context)
    latched = probe.create_publisher(ActuatorState, '/sim/actuators', LATCHED)
    plant = ActuatorState(command_count=12, inputs_used=6, inputs_remaining=19,
                          vented=[False, True, False, False], contraction=[1.0, 0.2, 1.0, 1.0],
                          vent_time_constant_s=1.5, pressurise_time_constant_s=0.8)
    plant.header.stamp.sec = plant.command_stamp.sec = 11
    latched.publish(plant)
    answers = []
    probe.create_subscription(ActuatorState, '/pma/state', answers.append, SIM_STREAM)
    commands = probe.create_publisher(ActuatorCommand, '/pma/command', COMMAND)
    act = PmaNode(context=ros_context)
    for n in (probe, act):
        executor.add_node(n)
    assert spin_until(lambda: commands.get_subscription_count() > 0, timeout_s=10.0)
    cmd = ActuatorCommand(vent=[True, True, False, False])
    cmd.header.stamp.sec = 12
    commands.publish(cmd)
    assert spin_until(lambda: any(a.command_stamp.sec == 12 for a in answers), timeout_s=20.0)
    answer = [a for a in answers if a.command_stamp.sec == 12][-1]
    assert answer.command_count == 13
    assert answer.inputs_used == 7 and answer.inputs_remaining == 18   # 6 spent + A
    assert list(answer.vented) == [True, True, False, False]
