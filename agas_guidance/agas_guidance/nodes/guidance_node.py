"""guidance_node: planned trajectory, navigation estimate and the guidance law.

Thin shell over :func:`agas_guidance.tracking.make_guidance` (n = 1): parameter ``law``
``bang_bang`` (the paper's tracking, default) or ``pip`` (predicted-impact guidance,
:mod:`agas_guidance.pip`). At start it plans
the drop from the forecast wind (:func:`agas_guidance.planner.plan_drops`, the plant's own
equations) and publishes the plan on ``/guidance/plan`` (nav_msgs/Path, latched). Then, at
every navigation epoch, it takes

* ``/gps/fix`` (NavSatFix; STATUS_NO_FIX during an outage) and ``/gps/vel``,
* ``/compass/heading`` (Imu orientation, REP-103 yaw) stamped with the same epoch,
* the ``/pma/state`` answering its previous command (inputs left, valves),

and publishes one ``/pma/command`` stamped with the epoch (every epoch, also when holding) and
a ``/guidance/status``; with ``law: pip`` also the wind estimate on ``/guidance/wind``
(TwistWithCovarianceStamped in the world frame: the air's velocity, REP-103 "blowing
toward", covariance of the estimate) and the predicted impact point of the neutral action on
``/guidance/predicted_impact`` (PointStamped, z = 0). An epoch is processed only when all
its inputs are in, so the node takes the same decisions as the batch engine whatever the
message timing; inputs re-sent for the last epoch are answered with the same command.

A lifecycle node (:class:`agas_common.lifecycle.ManagedNode`): configure reads and checks the
parameters and plans, activate starts publishing. **Restart** (docs/faults.md): the node keeps
nothing on disk. A node that has processed no epoch yet and gets the inputs of a later epoch
than the release is a restarted one: it rebuilds the plan from its parameters (the same plan),
the gas left and the valve states from the actuator state the plant flies with (the latched
``/sim/actuators``: the answer to the last command before it died; control is on if a riser
is vented), and its navigation from the next fixes. Faults: ``message_loss`` on
``/pma/command``.
"""
from __future__ import annotations

import math

import numpy as np
from agas_interfaces.msg import ActuatorCommand, ActuatorState, GuidanceStatus
from geometry_msgs.msg import PointStamped, PoseStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from agas_common.faults import parse_message_loss, publisher
from agas_common.lifecycle import ManagedNode
from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import COMMAND, LATCHED, SIM_STREAM
from agas_common.recovery import LatchedWait
from agas_guidance.control import BangBangParams
from agas_guidance.navigation import Navigator
from agas_guidance.planner import PlanRequest, plan_drops
from agas_guidance.schemas import GuidanceSettings, ReleaseSettings, ScenarioFields
from agas_guidance.pip import PipParams
from agas_guidance.tracking import make_guidance
from agas_sim.core.pma import PmaSettings
from agas_sim.core.frames import GeodeticOrigin, quaternion_to_yaw
from agas_sim.core.message_roundtrip import fix_to_enu
from agas_sim.core.plant import ns_to_s, period_ns
from agas_sim.core.schema_tools import param_spec
from agas_sim.core.settings import DropZone, GpsSettings, PlantSettings, SimSettings
from agas_sim.nodes.message_arrays import ns_to_stamp, stamp_to_ns

PARAMS = (
    Param('enabled', 'bool', **param_spec(GuidanceSettings, 'enabled')),
    Param('navigation', 'string', **param_spec(GuidanceSettings, 'navigation')),
    Param('canopy', 'string', **param_spec(PlantSettings, 'canopy', 'canopy type (for the '
                                           'planned trajectory)')),
    Param('payload_kg', 'double', **param_spec(PlantSettings, 'payload_kg',
                                               'suspended payload mass [kg]')),
    Param('forecast_wind', 'string', "forecast wind to plan on: a profile file, a shipped "
          "profile name, or 'calm'"),
    Param('release_altitude_m', 'double', **param_spec(ReleaseSettings, 'altitude_m')),
    Param('target_enu_m', 'double_array', **param_spec(ScenarioFields, 'target_enu_m')),
    Param('origin_latitude_deg', 'double', **param_spec(DropZone, 'latitude_deg')),
    Param('origin_longitude_deg', 'double', **param_spec(DropZone, 'longitude_deg')),
    Param('origin_altitude_m', 'double', **param_spec(DropZone, 'altitude_m')),
    Param('nav_rate_hz', 'double', **param_spec(GpsSettings, 'rate_hz', 'navigation (GPS) '
                                                'rate: the epoch grid [Hz]')),
    Param('step_s', 'double', **param_spec(SimSettings, 'step_s', "integration step of the "
                                           "planning propagation (= the dynamics node's) [s]")),
    Param('cone_top_m', 'double', **param_spec(GuidanceSettings, 'cone_top_m')),
    Param('cone_ground_m', 'double', **param_spec(GuidanceSettings, 'cone_ground_m')),
    Param('deadband_m', 'double', **param_spec(GuidanceSettings, 'deadband_m')),
    Param('axis_threshold', 'double', **param_spec(GuidanceSettings, 'axis_threshold')),
    Param('command_timeout_s', 'double', **param_spec(GuidanceSettings, 'command_timeout_s')),
    Param('law', 'string', **param_spec(GuidanceSettings, 'law')),
    Param('input_price_m', 'double', **param_spec(GuidanceSettings, 'input_price_m')),
    Param('wind_correlation_length_m', 'double',
          **param_spec(GuidanceSettings, 'wind_correlation_length_m')),
    Param('gas_budget_inputs', 'integer', **param_spec(PmaSettings, 'gas_budget_inputs',
                                                       "inputs law 'pip' may spend")),
    Param('world_frame', 'string', 'ENU world frame id of the plan and status'),
    Param('recover_timeout_s', 'double', 'wall time a restarted node waits for the plant\'s '
          'latched /sim/actuators before steering as at the release, s', 0.0, 600.0),
    Param('message_loss', 'string', "lost /pma/command messages: '/pma/command=p' or '' (a "
          'fault, docs/faults.md)'),
)


def _validate(p: dict) -> None:
    if len(p['target_enu_m']) != 2:
        raise ValueError("parameter 'target_enu_m' needs 2 values [east, north] m")
    BangBangParams.from_parameters(p)
    PipParams.from_parameters(p)


class GuidanceNode(ManagedNode):
    """Guidance computer; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('guidance_node', **kwargs)

    def configure(self) -> None:
        p = declare_parameters(self, 'agas_guidance', PARAMS, validate=_validate)
        self._p = p
        self._origin = GeodeticOrigin(p['origin_latitude_deg'], p['origin_longitude_deg'],
                                      p['origin_altitude_m'])
        plan = plan_drops([PlanRequest.from_parameters(p)], round(p['step_s'] * 1e9))
        self._period_ns = period_ns(p['nav_rate_hz'], "parameter 'nav_rate_hz'")
        self._guidance = make_guidance([p], plan.trajectory, plan.carp_enu_m[:, 2],
                                       Navigator(p['navigation'], 1, ns_to_s(self._period_ns)))

        self._fixes: dict[int, NavSatFix] = {}
        self._vels: dict[int, TwistWithCovarianceStamped] = {}
        self._headings: dict[int, Imu] = {}
        self._answers: dict[int, ActuatorState] = {}
        self._last_ns: int | None = None         # last epoch processed
        self._last_command: ActuatorCommand | None = None
        self._resume: ActuatorState | None = None  # a restart: the plant's actuator state
        self._wait = LatchedWait(self, '/sim/actuators', p['recover_timeout_s'])
        self._waiting = False                      # holding a restart's first epoch

        self._cmd_pub = publisher(self, ActuatorCommand, '/pma/command', COMMAND,
                                  parse_message_loss(p['message_loss'], ('/pma/command',)))
        self._status_pub = self.create_lifecycle_publisher(GuidanceStatus, '/guidance/status',
                                                           SIM_STREAM)
        self._plan_pub = self.create_lifecycle_publisher(Path, '/guidance/plan', LATCHED)
        self._pip = p['law'] == 'pip'
        if self._pip:
            self._wind_pub = self.create_lifecycle_publisher(
                TwistWithCovarianceStamped, '/guidance/wind', SIM_STREAM)
            self._impact_pub = self.create_lifecycle_publisher(
                PointStamped, '/guidance/predicted_impact', SIM_STREAM)
        self.create_subscription(NavSatFix, '/gps/fix', self._on_fix, SIM_STREAM)
        self.create_subscription(TwistWithCovarianceStamped, '/gps/vel', self._on_vel,
                                 SIM_STREAM)
        self.create_subscription(Imu, '/compass/heading', self._on_heading, SIM_STREAM)
        self.create_subscription(ActuatorState, '/pma/state', self._on_actuators, SIM_STREAM)
        self.create_subscription(ActuatorState, '/sim/actuators', self._on_plant_state, LATCHED)
        self._plan = plan
        self.create_timer(0.2, self._retry_held, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _retry_held(self) -> None:
        if self._waiting:
            self._try_epochs()

    def activated(self) -> None:
        plan = self._plan
        self._plan_pub.publish(self._plan_message(plan))
        carp = plan.carp_enu_m[0]
        self.get_logger().info(f'plan: CARP ({carp[0]:.1f}, {carp[1]:.1f}) m at {carp[2]:.0f} m, '
                               f'{plan.flight_time_s[0]:.0f} s to the target')

    # -- inputs ----------------------------------------------------------------------------
    def _on_fix(self, msg: NavSatFix) -> None:
        self._store(self._fixes, msg)

    def _on_vel(self, msg: TwistWithCovarianceStamped) -> None:
        self._store(self._vels, msg)

    def _on_heading(self, msg: Imu) -> None:
        o = msg.orientation
        if not all(math.isfinite(v) for v in (o.x, o.y, o.z, o.w)) or \
                not math.isfinite(msg.orientation_covariance[8]):
            self.get_logger().error('/compass/heading rejected: field orientation not finite',
                                    throttle_duration_sec=5.0)
            return
        self._store(self._headings, msg)

    def _on_actuators(self, msg: ActuatorState) -> None:
        if msg.command_count and stamp_to_ns(msg.command_stamp) == stamp_to_ns(msg.header.stamp):
            self._answers[stamp_to_ns(msg.command_stamp)] = msg
            self._try_epochs()

    def _on_plant_state(self, msg: ActuatorState) -> None:
        if self._last_ns is None and msg.command_count:
            self._resume = msg
            self._try_epochs()

    def _store(self, table: dict, msg) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        if ns % self._period_ns:
            return                                  # not on the navigation grid
        if self._last_ns is not None and ns <= self._last_ns:
            if ns == self._last_ns and self._last_command is not None:
                self._cmd_pub.publish(self._last_command)   # a re-sent epoch: same answer
            return
        table[ns] = msg
        self._try_epochs()

    # -- epochs ----------------------------------------------------------------------------
    def _try_epochs(self) -> None:
        while True:
            ready = sorted(t for t in self._fixes if t in self._headings and self._inputs_in(t)
                           and (self._last_ns is None or t > self._last_ns))
            if not ready:
                return
            self._epoch(ready[0])

    def _inputs_in(self, ns: int) -> bool:
        fix = self._fixes[ns]
        if fix.status.status >= NavSatStatus.STATUS_FIX and ns not in self._vels:
            return False
        if self._last_ns is None:
            return ns == 0 or self._resume is not None or self._gave_up_waiting()
        return self._last_ns in self._answers

    def waiting_for(self) -> str | None:
        """What the next epoch waits for (None if no epoch's fix is held): a diagnosis for
        a guidance that stopped answering, e.g. in an open-loop replay."""
        pending = sorted(t for t in self._fixes if self._last_ns is None or t > self._last_ns)
        if not pending:
            return None
        ns = pending[0]
        missing = [name for name, table in (('/gps/vel', self._vels),
                                            ('/compass/heading', self._headings))
                   if ns not in table]
        if self._last_ns is not None and self._last_ns not in self._answers:
            missing.append(f'/pma/state answering the command of t={self._last_ns * 1e-9:.3f} s')
        last = 'none' if self._last_ns is None else f't={self._last_ns * 1e-9:.3f} s'
        return (f'epoch t={ns * 1e-9:.3f} s (last processed: {last}; {len(pending)} fixes '
                f'held) waits for {", ".join(missing) or "nothing"}')

    def _gave_up_waiting(self) -> bool:
        """A restart without the plant's state: steer as at the release after the wait."""
        self._waiting = self._wait.holding()
        if not self._waiting:
            self.get_logger().warning('started after the release, without a latched '
                                      '/sim/actuators from the plant: steering as at the '
                                      'release')
        return not self._waiting

    def _epoch(self, ns: int) -> None:
        fix, heading = self._fixes[ns], self._headings[ns]
        ok = fix.status.status >= NavSatStatus.STATUS_FIX and all(
            math.isfinite(v) for v in (fix.latitude, fix.longitude, fix.altitude))
        if ok:
            pos = fix_to_enu(np.array([fix.latitude]), np.array([fix.longitude]),
                                  np.array([fix.altitude]), self._origin)
            v = self._vels[ns].twist
            vel = np.array([[v.twist.linear.x, v.twist.linear.y, v.twist.linear.z]])
            fix_sigma = np.sqrt(np.array([fix.position_covariance[i] for i in (0, 4, 8)]))[None]
            vel_sigma = np.sqrt(np.array([v.covariance[i] for i in (0, 7, 14)]))[None]
        else:
            pos, vel = np.full((1, 3), np.nan), np.zeros((1, 3))
            fix_sigma = vel_sigma = np.ones((1, 3))
        o = heading.orientation
        yaw = np.array([quaternion_to_yaw((o.x, o.y, o.z, o.w))])
        yaw_sigma = np.sqrt(np.array([heading.orientation_covariance[8]]))
        answer = self._answers.get(self._last_ns) if self._last_ns is not None else None
        self._waiting = False
        if self._last_ns is None and self._resume is not None and ns > 0:
            answer = self._resume
            self._guidance.resume(np.array([answer.vented], dtype=bool))
            self.get_logger().info(
                f'restarted at t={ns * 1e-9:.3f} s: {answer.inputs_used} inputs used, risers '
                f'vented {list(answer.vented)}, from the plant\'s actuator state')
        vented = np.array([answer.vented if answer else [False] * 4], dtype=bool)
        remaining = np.array([answer.inputs_remaining if answer else -1])
        vent = self._guidance.epoch(pos, np.array([ok]), vel, yaw, (fix_sigma, vel_sigma,
                                                                    yaw_sigma), vented, remaining)
        cmd = ActuatorCommand(vent=[bool(x) for x in vent[0]],
                              timeout_s=float(self._p['command_timeout_s']))
        cmd.header.stamp = ns_to_stamp(ns)
        self._last_ns, self._last_command = ns, cmd
        self._cmd_pub.publish(cmd)
        self._status_pub.publish(self._status(ns, answer))
        if self._pip:
            self._publish_estimates(ns)
        for table in (self._fixes, self._vels, self._headings):
            for done in [t for t in table if t <= ns]:
                del table[done]
        for done in [t for t in self._answers if t < ns]:
            del self._answers[done]

    # -- outputs ---------------------------------------------------------------------------
    def _status(self, ns: int, answer: ActuatorState | None) -> GuidanceStatus:
        g = self._guidance
        msg = GuidanceStatus(nav_mode=self._p['navigation'], gps_valid=bool(g.gps_valid[0]),
                             error_m=float(g.error_m[0]), cone_radius_m=float(g.cone_m[0]),
                             control_active=bool(g.active[0]),
                             risers=list(self._last_command.vent),
                             inputs_used=int(answer.inputs_used) if answer else 0)
        msg.header.stamp = ns_to_stamp(ns)
        msg.header.frame_id = self._p['world_frame']
        est = g.nav.position[0]
        msg.altitude_m = float(est[2]) if math.isfinite(est[2]) else math.nan
        msg.planned.x, msg.planned.y = (float(v) for v in g.planned_en[0])
        msg.estimate.x, msg.estimate.y, msg.estimate.z = (float(v) for v in est)
        return msg

    def _publish_estimates(self, ns: int) -> None:
        est = self._guidance.wind
        wind = TwistWithCovarianceStamped()
        wind.header.stamp = ns_to_stamp(ns)
        wind.header.frame_id = self._p['world_frame']
        w = est.wind_en[0]
        wind.twist.twist.linear.x, wind.twist.twist.linear.y = float(w[0]), float(w[1])
        cov = np.full(36, 0.0)
        cov[[0, 1, 6, 7]] = est.covariance[0].ravel()
        cov[[14, 21, 28, 35]] = -1.0                # vertical and angular: not estimated
        wind.twist.covariance = [float(v) for v in cov]
        self._wind_pub.publish(wind)
        impact = PointStamped()
        impact.header = wind.header
        impact.point.x, impact.point.y = (float(v) for v in self._guidance.predicted_impact_en[0])
        self._impact_pub.publish(impact)

    def _plan_message(self, plan) -> Path:
        path = Path()
        path.header.frame_id = self._p['world_frame']
        alt = plan.trajectory.altitude[0]
        xy = plan.trajectory.values[0]
        keep = alt <= plan.carp_enu_m[0, 2] + 1e-6
        for z, (x, y) in zip(alt[keep][::-1], xy[keep][::-1], strict=True):
            pose = PoseStamped()
            pose.header.frame_id = path.header.frame_id
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (
                float(x), float(y), float(z))
            pose.pose.orientation.w = 1.0
            path.poses.append(pose)
        return path


def main(args=None) -> int:
    return spin_node(GuidanceNode, args)
