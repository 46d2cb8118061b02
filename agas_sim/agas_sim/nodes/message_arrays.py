"""ROS message <-> array conversions shared by the AGAS nodes (no physics here): time stamps,
ground truth (nav_msgs/Odometry), actuator state (agas_interfaces/ActuatorState).

Time stamps are integer nanoseconds of sim time; :func:`agas_sim.core.plant.ns_to_s` turns
them into the seconds the core uses, identically in every shell.
"""
from __future__ import annotations

import math

import numpy as np
from agas_interfaces.msg import ActuatorState
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry

from agas_sim.core import pma
from agas_sim.core.frames import body_to_enu, enu_to_body, quaternion_to_yaw, yaw_to_quaternion
from agas_sim.core.plant import ns_to_s

def stamp_to_ns(stamp: Time) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> Time:
    return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


def odometry(ns: int, frame_id: str, child_frame_id: str, pos: np.ndarray, vel_enu: np.ndarray,
             yaw: float, yaw_rate: float) -> Odometry:
    """Ground truth as nav_msgs/Odometry: pose in the ENU world frame, twist in the body frame
    (the message definition expresses the twist in ``child_frame_id``)."""
    msg = Odometry()
    msg.header.stamp = ns_to_stamp(ns)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    p = msg.pose.pose.position
    p.x, p.y, p.z = (float(v) for v in pos)
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = (float(v) for v in yaw_to_quaternion(yaw))
    v = enu_to_body(np.asarray(vel_enu, dtype=float).reshape(1, 3), np.array([yaw]))[0]
    t = msg.twist.twist
    t.linear.x, t.linear.y, t.linear.z = (float(c) for c in v)
    t.angular.z = float(yaw_rate)
    return msg


def odometry_to_arrays(msg: Odometry) -> tuple[int, np.ndarray, np.ndarray, float]:
    """(stamp ns, ENU position, ENU ground velocity, yaw) of a truth message."""
    p = msg.pose.pose.position
    o = msg.pose.pose.orientation
    yaw = float(quaternion_to_yaw((o.x, o.y, o.z, o.w)))
    v = msg.twist.twist.linear
    vel = body_to_enu(np.array([[v.x, v.y, v.z]]), np.array([yaw]))[0]
    return stamp_to_ns(msg.header.stamp), np.array([p.x, p.y, p.z]), vel, yaw


def actuator_state_msg(state: pma.PmaState, params: pma.PmaParams, ns: int, command_ns: int,
                       command_count: int, status: int, message: str) -> ActuatorState:
    """ActuatorState of drop 0 of ``state`` at sim time ``ns``."""
    vented, contraction = pma.at_time(state, params, ns_to_s(ns))
    msg = ActuatorState()
    msg.header.stamp = ns_to_stamp(ns)
    msg.command_count = int(command_count)
    msg.command_stamp = ns_to_stamp(command_ns)
    deadline = float(state.deadline[0])
    msg.watchdog_deadline = (ns_to_stamp(round(deadline * 1e9)) if math.isfinite(deadline)
                             else Time())
    msg.vented = [bool(v) for v in vented[0]]
    msg.contraction = [float(c) for c in contraction[0]]
    msg.inputs_used = int(state.inputs_used[0])
    msg.inputs_remaining = int(pma.inputs_remaining(state, params)[0])
    msg.status = int(status)
    msg.message = message
    msg.vent_time_constant_s = float(params.vent_time_constant_s)
    msg.pressurise_time_constant_s = float(params.pressurise_time_constant_s)
    return msg


def actuator_state_from_msg(msg: ActuatorState,
                            faults: pma.PmaFaults | None = None) -> pma.PmaState:
    """The actuator state right after the command answered by ``msg`` (see pma.from_message),
    with the actuators' ``faults`` (which the message does not carry)."""
    deadline_ns = stamp_to_ns(msg.watchdog_deadline)
    return pma.from_message(np.array(msg.vented, bool), np.array(msg.contraction, float),
                            ns_to_s(stamp_to_ns(msg.header.stamp)), msg.inputs_used,
                            ns_to_s(deadline_ns) if deadline_ns else math.inf, faults)


#: The fields of pma.PmaParams an ActuatorState carries: what extrapolating the contraction
#: needs (the gas budget is the PMA node's business alone).
ACTUATOR_MODEL_FIELDS = ('vent_time_constant_s', 'pressurise_time_constant_s')


def actuator_params_from_msg(msg: ActuatorState) -> pma.PmaParams:
    """The actuator model of the node that published ``msg`` (its time constants); raises
    ValueError naming the field and its allowed range if a constant is out of range (e.g. 0
    from a publisher that does not fill it)."""
    return pma.PmaParams(**{name: float(getattr(msg, name)) for name in ACTUATOR_MODEL_FIELDS})
