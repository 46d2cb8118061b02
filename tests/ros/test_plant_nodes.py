"""dynamics_node + pma_node in one process: an uncontrolled drop equals the pure core."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip('rclpy')
from agas_interfaces.msg import ActuatorCommand, ActuatorState, Touchdown  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from agas_common.qos import COMMAND, LATCHED, SIM_STREAM  # noqa: E402
from agas_sim.core import pma  # noqa: E402
from agas_sim.core.canopy import get_canopy  # noqa: E402
from agas_sim.core.plant import PlantConfig, make_plant  # noqa: E402
from agas_sim.core.wind import resolve_wind_profile  # noqa: E402
from agas_sim.nodes.dynamics_node import DynamicsNode  # noqa: E402
from agas_sim.nodes.pma_node import PmaNode  # noqa: E402

pytestmark = pytest.mark.ros

RELEASE = (120.0, -80.0, 1500.0)


def overrides(**values):
    return [Parameter(k, value=v) for k, v in values.items()]


def test_uncontrolled_drop_matches_the_pure_core(ros_context, executor, spin_until):
    dyn = DynamicsNode(context=ros_context, parameter_overrides=overrides(
        wind_profile='yuma_shear_actual', release_position_m=list(RELEASE),
        turn_rate_deg_s=2.5, initial_yaw_rad=0.4))
    act = PmaNode(context=ros_context)
    probe = Node('probe', context=ros_context)
    touchdowns = []
    probe.create_subscription(Touchdown, '/sim/touchdown', touchdowns.append, LATCHED)
    for n in (dyn, act, probe):
        executor.add_node(n)
    assert spin_until(lambda: touchdowns, timeout_s=60.0), 'no touchdown within 60 s'

    core = make_plant([PlantConfig(get_canopy('C-9'), 136.078,
                                   resolve_wind_profile('yuma_shear_actual'), RELEASE, 0.4,
                                   math.radians(2.5))], pma.PmaParams(), 50_000_000)
    core.run_to_ground()
    td = touchdowns[0]
    impact = np.array([td.position.x, td.position.y])
    assert np.linalg.norm(impact - core.impact_pos[0, :2]) < 0.5
    assert td.flight_time_s == pytest.approx(core.impact_time_s[0], abs=1e-6)
    assert np.linalg.norm(impact - RELEASE[:2]) > 500.0        # the shear wind carried it


def test_pma_node_answers_refuses_and_reports(ros_context, executor, spin_until):
    act = PmaNode(context=ros_context, parameter_overrides=overrides(gas_budget_inputs=1))
    probe = Node('probe', context=ros_context)
    states = []
    probe.create_subscription(ActuatorState, '/pma/state', states.append, SIM_STREAM)
    pub = probe.create_publisher(ActuatorCommand, '/pma/command', COMMAND)
    for n in (act, probe):
        executor.add_node(n)
    assert spin_until(lambda: pub.get_subscription_count() > 0, timeout_s=10.0)

    def send(sec, vent, timeout=0.0):
        cmd = ActuatorCommand(vent=vent, timeout_s=timeout)
        cmd.header.stamp.sec = sec
        pub.publish(cmd)
        assert spin_until(lambda: any(s.command_stamp.sec == sec and s.header.stamp.sec == sec
                                      for s in states), timeout_s=10.0)
        return [s for s in states if s.command_stamp.sec == sec][-1]

    first = send(1, [True, False, False, False])
    assert first.status == ActuatorState.STATUS_OK and first.vented[0]
    assert first.inputs_used == 1 and first.inputs_remaining == 0
    second = send(2, [False, True, False, False])
    assert second.status == ActuatorState.STATUS_REFUSED_NO_GAS
    assert 'riser(s) B refused' in second.message and not any(second.vented)
    bad = send(3, [True, False, False, False], timeout=float('nan'))
    assert bad.status == ActuatorState.STATUS_REFUSED_INVALID
    assert 'timeout_s' in bad.message and 'allowed' in bad.message


def test_dynamics_node_rejects_bad_input_and_keeps_running(ros_context, executor, spin_until):
    dyn = DynamicsNode(context=ros_context, parameter_overrides=overrides(
        autostart=False))
    executor.add_node(dyn)
    result = dyn.set_parameters([Parameter('real_time_factor', value=-2.0)])[0]
    assert not result.successful and 'real_time_factor' in result.reason
    result = dyn.set_parameters([Parameter('payload_kg', value=200.0)])[0]
    assert not result.successful and 'read-only' in result.reason
    assert dyn.set_parameters([Parameter('real_time_factor', value=2.0)])[0].successful

    probe = Node('probe', context=ros_context)
    executor.add_node(probe)
    pub = probe.create_publisher(ActuatorState, '/pma/state', SIM_STREAM)
    assert spin_until(lambda: pub.get_subscription_count() > 0, timeout_s=10.0)
    bad = ActuatorState(command_count=1, contraction=[float('nan'), 1.0, 1.0, 1.0])
    pub.publish(bad)
    spin_until(lambda: False, timeout_s=0.3)
    assert dyn.context.ok()                              # still alive, nothing applied
    assert not dyn._plant.actuators.vented.any()


def _lockstep_drop_with_commands(ros_context, executor, spin_until, pma_overrides):
    """dynamics_node + pma_node lock-stepped at 1 Hz, a probe as guidance: vent riser A for
    the first 8 epochs, then none. Returns the touchdown."""
    dyn = DynamicsNode(context=ros_context, parameter_overrides=overrides(
        wind_profile='calm', release_position_m=[0.0, 0.0, 400.0], turn_rate_deg_s=0.0,
        initial_yaw_rad=0.0, lockstep=True, sync_rate_hz=1.0, truth_rate_hz=2.0,
        autostart=False))
    act = PmaNode(context=ros_context, parameter_overrides=overrides(**pma_overrides))
    probe = Node('probe', context=ros_context)
    touchdowns, answered = [], []
    pub = probe.create_publisher(ActuatorCommand, '/pma/command', COMMAND)

    def on_truth(msg):
        if msg.header.stamp.nanosec == 0:                   # a sync epoch (whole second)
            cmd = ActuatorCommand(vent=[msg.header.stamp.sec < 8, False, False, False])
            cmd.header.stamp = msg.header.stamp
            pub.publish(cmd)

    def on_state(msg):
        if msg.command_count and msg.command_stamp == msg.header.stamp:
            answered.append(msg)

    probe.create_subscription(Odometry, '/sim/truth', on_truth, SIM_STREAM)
    probe.create_subscription(ActuatorState, '/pma/state', on_state, SIM_STREAM)
    probe.create_subscription(Touchdown, '/sim/touchdown', touchdowns.append, LATCHED)
    for n in (dyn, act, probe):
        executor.add_node(n)
    assert spin_until(lambda: pub.get_subscription_count() and dyn.count_subscribers(
        '/sim/truth') and act.count_subscribers('/pma/command'), timeout_s=10.0)
    dyn.start()
    assert spin_until(lambda: touchdowns, timeout_s=120.0), 'no touchdown within 120 s'
    return touchdowns[0], answered, dyn


def _core_drop(params: pma.PmaParams) -> np.ndarray:
    """The same drop in the core: the plant applies the commands itself."""
    plant = make_plant([PlantConfig(get_canopy('C-9'), 136.078, resolve_wind_profile('calm'),
                                    (0.0, 0.0, 400.0), 0.0, 0.0)], params, 50_000_000)
    while not plant.landed.all():
        if plant.steps % 20 == 0:                           # 1 s epochs of 0.05 s steps
            plant.command(np.array([[plant.t < 8.0, False, False, False]]))
        plant.step()
    return plant.impact_pos[0, :2]


def test_the_plant_flies_the_actuator_time_constants_of_pma_node(ros_context, executor,
                                                                 spin_until):
    slow = {'vent_time_constant_s': 4.0, 'pressurise_time_constant_s': 6.0}
    td, answered, dyn = _lockstep_drop_with_commands(ros_context, executor, spin_until, slow)
    assert answered and all(m.vent_time_constant_s == 4.0 and
                            m.pressurise_time_constant_s == 6.0 for m in answered)
    assert dyn._plant.pma_params.vent_time_constant_s == 4.0
    impact = np.array([td.position.x, td.position.y])
    same = _core_drop(pma.PmaParams(**slow))
    default = _core_drop(pma.PmaParams())
    assert np.linalg.norm(default - same) > 1.0          # the constants matter here ...
    assert np.linalg.norm(impact - same) < 1e-6          # ... and the plant flew pma_node's


def test_dynamics_node_rejects_an_actuator_state_without_time_constants(
        ros_context, executor, spin_until):
    dyn = DynamicsNode(context=ros_context, parameter_overrides=overrides(autostart=False))
    probe = Node('probe', context=ros_context)
    for n in (dyn, probe):
        executor.add_node(n)
    pub = probe.create_publisher(ActuatorState, '/pma/state', SIM_STREAM)
    assert spin_until(lambda: pub.get_subscription_count() > 0, timeout_s=10.0)
    pub.publish(ActuatorState(command_count=1, vented=[True, False, False, False],
                              contraction=[0.5, 1.0, 1.0, 1.0]))      # constants left at 0
    spin_until(lambda: False, timeout_s=0.3)
    assert not dyn._plant.actuators.vented.any()
