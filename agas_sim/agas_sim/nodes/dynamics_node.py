"""dynamics_node: integrates the parachute plant, owns /clock, publishes ground truth.

Thin shell over :class:`agas_sim.core.plant.Plant`. Sim time is the step count times the fixed
step; ``/clock`` advances with every truth publication (so sim time moves in steps of the truth
period, ``1/truth_rate_hz``). Ground truth (``/sim/truth``, nav_msgs/Odometry, ENU)
and the true wind (``/sim/wind``) go out at ``truth_rate_hz``; ``/sim/touchdown`` (latched)
when the canopy reaches the ground, after which the plant stops.

Lock-step (``lockstep: true``, used by ``agas drop``): at every navigation epoch (multiple of
``1/sync_rate_hz``) the node publishes the truth and waits until the actuator state that
answers that epoch arrives (``ActuatorState`` with ``command_stamp == header.stamp == epoch``),
re-publishing the truth every ``resend_period_s`` (wall) in case a late joiner missed it, and
going on without an answer after ``sync_timeout_s``. The graph then computes exactly what the
batch engine computes, whatever the machine load (docs/architecture.md).

A lifecycle node (:class:`agas_common.lifecycle.ManagedNode`): configure reads the parameters
and builds the plant, activate starts publishing (and, with ``autostart``, releases). The
plant keeps the last actuator answer it flew with on the latched ``/sim/actuators``: the gas
already spent, for a restarted pma_node or guidance_node. Faults: ``stuck_riser`` /
``stuck_from_s`` (the stuck valve, also pma_node's), ``message_loss`` on ``/sim/truth``.
"""
from __future__ import annotations

import math
import time

import numpy as np
from agas_interfaces.msg import ActuatorState, Touchdown
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from agas_common.faults import parse_message_loss, publisher
from agas_common.lifecycle import ManagedNode
from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import CLOCK, LATCHED, SIM_STREAM
from agas_sim.core import pma
from agas_sim.core.plant import PlantConfig, make_plant
from agas_sim.core.schema_tools import param_spec
from agas_sim.core.settings import MAX_SEED, DropZone, GpsSettings, PlantSettings, SimSettings

from .message_arrays import (ACTUATOR_MODEL_FIELDS, actuator_params_from_msg,
                             actuator_state_from_msg, ns_to_stamp, odometry, stamp_to_ns)
from .pma_node import STUCK_PARAMS

PARAMS = (
    Param('canopy', 'string', **param_spec(PlantSettings, 'canopy')),
    Param('payload_kg', 'double', **param_spec(PlantSettings, 'payload_kg',
                                               'suspended payload mass [kg]')),
    Param('wind_profile', 'string', "actual wind: a profile file (YAML/CSV), a shipped profile "
          "name, or 'calm'"),
    Param('release_position_m', 'double_array', 'release point [east, north, up] in the world '
          'frame, m (up: height above the drop-zone ground)'),
    Param('initial_yaw_rad', 'double', 'heading of the body x axis at release, rad CCW from '
          'east (REP-103)', -math.pi, math.pi),
    Param('turn_rate_deg_s', 'double', **param_spec(
        PlantSettings, 'turn_rate_deg_s', 'constant canopy turn rate, CCW positive (paper: '
        'N(1.8, 1.0) deg/s over drops) [deg/s]')),
    Param('ground_altitude_m', 'double', **param_spec(
        DropZone, 'altitude_m', 'height of the drop-zone ground, the altitude of the air '
        'density (the scenario: the drop-zone origin height) [m]')),
    Param('step_s', 'double', **param_spec(SimSettings, 'step_s')),
    Param('turbulence_w20_mps', 'double', **param_spec(PlantSettings, 'turbulence_w20_mps')),
    Param('seed', 'integer', "scenario seed (selects the 'turbulence' random stream)", 0,
          MAX_SEED),
    Param('truth_rate_hz', 'double', 'rate of /sim/truth and /sim/wind, Hz (a divisor of '
          '1/step_s)', 0.1, 1000.0),
    Param('lockstep', 'bool', 'wait at every sync epoch for the actuator state answering it'),
    Param('sync_rate_hz', 'double', **param_spec(
        GpsSettings, 'rate_hz', 'lock-step epoch rate: the navigation (GPS) rate [Hz]')),
    Param('sync_timeout_s', 'double', 'wall time to wait for an epoch answer before going on, s',
          0.01, 600.0),
    Param('resend_period_s', 'double', 'wall time between re-publications of an unanswered '
          'epoch, s', 0.01, 60.0),
    Param('real_time_factor', 'double', 'sim seconds per wall second; 0 = as fast as possible',
          0.0, 1000.0, read_only=False),
    Param('autostart', 'bool', 'start at once; otherwise wait for the ~/start service'),
    Param('start_when_subscribed', 'bool', 'start (without the ~/start service) once the drop '
          'graph is connected: /sim/truth has its two sensor subscribers and /pma/state and '
          '/pma/command have publishers (a launch file; agas drop uses the service)'),
    Param('exit_at_touchdown', 'bool', 'end the node (exit code 0) once the touchdown is '
          'published and acknowledged (a launch file marks the node on_exit: shutdown)'),
    Param('world_frame', 'string', 'ENU world frame id (REP-105 map)'),
    Param('body_frame', 'string', 'body frame id (REP-105 base_link)'),
    *STUCK_PARAMS,
    Param('message_loss', 'string', "lost /sim/truth messages: '/sim/truth=p' or '' (a "
          'fault, docs/faults.md)'),
)


#: What ``start_when_subscribed`` waits for: the truth's subscribers (gps_node, compass_node)
#: and the publishers of the actuator loop (pma_node's state, guidance_node's commands: the
#: guidance node creates its publishers after planning). A message lost to a discovery still
#: under way is recovered by the lock-step re-sends.
START_TRUTH_SUBSCRIBERS = 2
START_PUBLISHERS = ('/pma/state', '/pma/command')
#: Wall time ``exit_at_touchdown`` waits for the touchdown to be acknowledged, s.
EXIT_ACK_TIMEOUT_S = 2.0


def _steps_per(period_s: float, step_s: float, what: str) -> int:
    n = round(period_s / step_s)
    if n < 1 or abs(n * step_s - period_s) > 1e-9 * max(1.0, period_s):
        raise ValueError(f'{what}: period {period_s:g} s is not a whole number of steps of '
                         f'{step_s:g} s')
    return n


def _validate(p: dict) -> None:
    if len(p['release_position_m']) != 3:
        raise ValueError("parameter 'release_position_m' needs 3 values [east, north, up] m")
    truth = _steps_per(1.0 / p['truth_rate_hz'], p['step_s'], "parameter 'truth_rate_hz'")
    sync = _steps_per(1.0 / p['sync_rate_hz'], p['step_s'], "parameter 'sync_rate_hz'")
    if sync % truth:
        raise ValueError("parameter 'sync_rate_hz': sync period must be a multiple of the truth "
                         'period (1/truth_rate_hz)')


class DynamicsNode(ManagedNode):
    """Owns the plant and /clock; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('dynamics_node', **kwargs)

    def configure(self) -> None:
        p = declare_parameters(self, 'agas_sim', PARAMS, validate=_validate)
        self._p = p
        self._faults = pma.PmaFaults.from_parameters([p])
        # Until the first actuator answer the risers are pressurised and the time constants
        # unused; from then on the plant takes them from each ActuatorState (pma_node's).
        self._plant = make_plant([PlantConfig.from_parameters(p)], pma.PmaParams(),
                                 round(p['step_s'] * 1e9))
        self._truth_every = _steps_per(1.0 / p['truth_rate_hz'], p['step_s'], 'truth')
        self._sync_every = _steps_per(1.0 / p['sync_rate_hz'], p['step_s'], 'sync')

        self._clock_pub = self.create_lifecycle_publisher(ClockMsg, '/clock', CLOCK)
        self._truth_pub = publisher(self, Odometry, '/sim/truth', SIM_STREAM,
                                    parse_message_loss(p['message_loss'], ('/sim/truth',)))
        self._wind_pub = self.create_lifecycle_publisher(Vector3Stamped, '/sim/wind', SIM_STREAM)
        self._touchdown_pub = self.create_lifecycle_publisher(Touchdown, '/sim/touchdown',
                                                              LATCHED)
        self._actuators_pub = self.create_lifecycle_publisher(ActuatorState, '/sim/actuators',
                                                              LATCHED)
        self.create_subscription(ActuatorState, '/pma/state', self._on_actuators, SIM_STREAM)
        self.create_service(Trigger, '~/start', self._on_start)

        self._started = False
        self._done = False
        self._awaiting_ns: int | None = None   # epoch waiting for its actuator answer
        self._settled_ns: int | None = None    # last epoch answered (or given up on)
        self._await_wall = 0.0
        self._last_send_wall = 0.0
        self._last_command_ns: int | None = None
        self._wall_origin = 0.0
        self._sim_origin_ns = 0
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        # The integration runs in slices: a slice ends after each truth publication (so that
        # subscribers, also in this process, take it) and re-triggers itself through a guard
        # condition, which the executor serves after the callbacks already waiting. The timer
        # only resumes after a pause (pacing, waiting for an answer: resends and timeouts).
        self._kick = self.create_guard_condition(self._advance)
        self._tick_timer = self.create_timer(0.01, self._advance, clock=steady)
        self._idle_timer = self.create_timer(0.5, self._publish_clock, clock=steady)
        #: Set after the touchdown with ``exit_at_touchdown``: agas_common.node_main ends.
        self.exit_requested = False

    def activated(self) -> None:
        if self._p['autostart']:
            self.start()
        elif self._p['start_when_subscribed']:
            self._wait_timer = self.create_timer(0.1, self._start_when_connected,
                                                 clock=Clock(clock_type=ClockType.STEADY_TIME))

    # -- control ---------------------------------------------------------------------------
    def _on_start(self, _request, response):
        response.success = not self._started
        response.message = 'started' if response.success else 'already started'
        self.start()
        return response

    def _start_when_connected(self) -> None:
        connected = (self.count_subscribers('/sim/truth') >= START_TRUTH_SUBSCRIBERS
                     and all(self.count_publishers(t) for t in START_PUBLISHERS))
        if connected and not self._started:
            self._wait_timer.cancel()
            self.get_logger().info('drop graph connected: starting')
            self.start()

    def start(self) -> None:
        """Release the canopy: publish the first epoch and start integrating."""
        if self._started:
            return
        self._started = True
        self._idle_timer.cancel()
        self._wall_origin = time.monotonic()
        self._sim_origin_ns = self._plant.now_ns
        self.get_logger().info(
            f'release at {self._plant.state.pos[0].round(1).tolist()} m, '
            f"{'lock-step' if self._p['lockstep'] else 'free-running'}")
        self._publish_clock()
        self._publish_truth()
        self._advance()

    def _on_actuators(self, msg: ActuatorState) -> None:
        problem = _check_actuator_msg(msg)
        if problem:
            self.get_logger().error(f'/pma/state rejected: {problem}', throttle_duration_sec=5.0)
            return
        if msg.command_count == 0:
            return
        cmd_ns = stamp_to_ns(msg.command_stamp)
        if cmd_ns != stamp_to_ns(msg.header.stamp) or cmd_ns == self._last_command_ns:
            return                      # periodic report, or an answer already applied
        if self._p['lockstep']:
            if cmd_ns != self._awaiting_ns:
                return                  # lock-step answers only count at their epoch
            self._awaiting_ns = None
            self._settled_ns = cmd_ns
        elif cmd_ns > self._plant.now_ns:
            return
        self._last_command_ns = cmd_ns
        self._plant.set_actuators(actuator_state_from_msg(msg, self._faults),
                                  actuator_params_from_msg(msg))
        self._actuators_pub.publish(msg)
        self._advance()

    # -- integration -----------------------------------------------------------------------
    def _advance(self) -> None:
        if not self._started or self._done:
            return
        plant = self._plant
        if self._awaiting_ns is not None and not self._waited_out():
            return
        rtf = self._p['real_time_factor']
        while True:
            if (self._p['lockstep'] and plant.steps % self._sync_every == 0
                    and self._settled_ns != plant.now_ns):
                self._awaiting_ns = plant.now_ns
                self._await_wall = self._last_send_wall = time.monotonic()
                return
            if rtf > 0.0:
                sim_elapsed = (plant.now_ns - self._sim_origin_ns) * 1e-9
                if sim_elapsed > (time.monotonic() - self._wall_origin) * rtf:
                    return
            touched = plant.step()
            if touched[0]:
                self._publish_clock()
                self._touchdown()
                return
            if plant.steps % self._truth_every == 0:
                self._publish_clock()
                self._publish_truth()
                self._kick.trigger()
                return

    def _waited_out(self) -> bool:
        """While awaiting an answer: re-send the epoch, give up after the timeout."""
        now = time.monotonic()
        if now - self._await_wall > self._p['sync_timeout_s']:
            self.get_logger().warning(
                f'no actuator answer for epoch t={self._awaiting_ns * 1e-9:.3f} s within '
                f"{self._p['sync_timeout_s']:g} s; going on with the current actuator state",
                throttle_duration_sec=5.0)
            self._settled_ns = self._awaiting_ns
            self._awaiting_ns = None
            return True
        if now - self._last_send_wall > self._p['resend_period_s']:
            self._last_send_wall = now
            self._publish_truth()
        return False

    def _touchdown(self) -> None:
        plant = self._plant
        self._done = True
        t_ns = plant.start_ns + round(float(plant.impact_time_s[0]) * 1e9)
        msg = Touchdown()
        msg.header.stamp = ns_to_stamp(t_ns)
        msg.header.frame_id = self._p['world_frame']
        msg.position.x, msg.position.y, msg.position.z = (float(v) for v in plant.impact_pos[0])
        msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(v) for v in plant.impact_vel[0])
        msg.flight_time_s = float(plant.impact_time_s[0])
        self._touchdown_pub.publish(msg)
        self._truth_pub.publish(odometry(t_ns, self._p['world_frame'], self._p['body_frame'],
                                         plant.impact_pos[0], plant.impact_vel[0],
                                         float(plant.state.yaw[0]),
                                         float(plant.params.turn_rate_rad_s[0])))
        self.get_logger().info(
            f'touchdown at ({msg.position.x:.1f}, {msg.position.y:.1f}) m after '
            f'{msg.flight_time_s:.1f} s')
        if self._p['exit_at_touchdown']:
            # the latched touchdown dies with the process: let the subscribers have it first
            self._touchdown_pub.wait_for_all_acked(Duration(seconds=EXIT_ACK_TIMEOUT_S))
            self.exit_requested = True

    # -- publishing ------------------------------------------------------------------------
    def _publish_clock(self) -> None:
        self._clock_pub.publish(ClockMsg(clock=ns_to_stamp(self._plant.now_ns)))

    def _publish_truth(self) -> None:
        plant = self._plant
        ns = plant.now_ns
        s = plant.state
        self._truth_pub.publish(odometry(ns, self._p['world_frame'], self._p['body_frame'],
                                         s.pos[0], s.vel[0], float(s.yaw[0]),
                                         float(plant.params.turn_rate_rad_s[0])))
        wind = plant.wind.at(s.pos[:, 2])[0]
        w = Vector3Stamped()
        w.header.stamp = ns_to_stamp(ns)
        w.header.frame_id = self._p['world_frame']
        w.vector.x, w.vector.y = float(wind[0]), float(wind[1])
        self._wind_pub.publish(w)


def _check_actuator_msg(msg: ActuatorState) -> str | None:
    c = np.asarray(msg.contraction, dtype=float)
    if not np.all(np.isfinite(c)):
        return 'field contraction has a non-finite value; allowed: [0, 1]'
    if np.any((c < 0.0) | (c > 1.0)):
        return f'field contraction = {c.tolist()} outside the allowed range [0, 1]'
    for name in ACTUATOR_MODEL_FIELDS:
        spec = param_spec(pma.PmaParams, name)
        value = float(getattr(msg, name))
        if not spec['min'] <= value <= spec['max']:     # also NaN
            return (f"field {name} = {value!r} outside the allowed range "
                    f"[{spec['min']:g}, {spec['max']:g}] s")
    return None


def main(args=None) -> int:
    return spin_node(DynamicsNode, args)
