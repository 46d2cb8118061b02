"""compass_node: heading sensor (compass / AHRS) simulator, event-driven by ground truth.

Thin shell over :class:`agas_sim.core.compass.CompassModel` (one drop, the scenario seed's
``'compass'`` stream). Epochs follow the same rules as gps_node: a measurement at every
``/sim/truth`` stamp that is a multiple of ``round(1e9 / rate_hz)`` ns, stamped with it; the
model steps once per epoch from the release (sim time 0) (epochs without a usable truth are
stepped through with the current true bearing); a re-sent epoch re-publishes its output
without stepping; older or off-grid stamps are ignored.

True bearing (deg clockwise from north) = ``enu_yaw_to_bearing_deg`` of the truth yaw; the
model returns the measured bearing, published as a REP-103 ENU orientation (yaw zero at east,
counter-clockwise) with :func:`agas_sim.core.message_roundtrip.compass_quaternion`.

``mode``: ``'paper'`` and ``'gaussian'`` are the core model's modes, with ``bias_deg`` and
``dynamic_fraction``. ``'perfect'`` (:func:`agas_sim.core.compass.compass_model`, as the batch
engine builds it): zero bias, zero dynamic error, nominal sigma 0, no random draws;
``bias_deg``, ``bias_limit_deg`` and ``dynamic_fraction`` are then ignored.

Output ``/compass/heading`` (sensor_msgs/Imu, RELIABLE ``SIM_STREAM``), only the orientation
filled; ``header.frame_id`` = ``frame_id``. ``orientation_covariance`` (3x3 row-major, rad²,
rotation about x, y, z): [2, 2] = ``heading_sigma_rad**2`` (the model's nominal yaw variance);
roll and pitch are not measured: [0, 0] = [1, 1] = :data:`UNMEASURED_ANGLE_VARIANCE_RAD2`
(element 0 = -1 would declare the whole orientation missing); off-diagonal 0.
``angular_velocity_covariance[0]`` = ``linear_acceleration_covariance[0]`` = -1 (Imu.msg:
not provided), those vectors 0.
"""
from __future__ import annotations

import numpy as np
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu

from agas_common.faults import parse_message_loss, publisher
from agas_common.node_main import spin_node
from agas_common.params import ConfigError, Param, declare_parameters
from agas_common.qos import SIM_STREAM
from agas_sim.core.compass import CompassParams, bias_jump, compass_model, with_bias_jump
from agas_sim.core.frames import enu_yaw_to_bearing_deg
from agas_sim.core.message_roundtrip import compass_quaternion
from agas_sim.core.plant import ns_to_s, period_ns
from agas_sim.core.schema_tools import param_spec
from agas_sim.core.settings import MAX_SEED, CompassBiasJump, CompassSettings

from .message_arrays import ns_to_stamp, odometry_to_arrays
from .truth_sensor import TruthDrivenSensor

#: Variance marking an unmeasured orientation axis (roll, pitch), rad²: uninformative
#: (a 1000-rad sigma) while the yaw entry stays usable.
UNMEASURED_ANGLE_VARIANCE_RAD2 = 1.0e6

PARAMS = (
    Param('mode', 'string', **param_spec(CompassSettings, 'mode')),
    Param('rate_hz', 'double', **param_spec(CompassSettings, 'rate_hz')),
    Param('seed', 'integer', "scenario seed (selects the 'compass' random stream)", 0,
          MAX_SEED),
    Param('bias_deg', 'double', 'static bias added to the bearing, deg, within '
          '+/- bias_limit_deg (drawn per drop by the scenario)', -180.0, 180.0),
    Param('bias_limit_deg', 'double', **param_spec(CompassParams, 'bias_limit_deg')),
    Param('dynamic_fraction', 'double', **param_spec(CompassParams, 'dynamic_fraction')),
    Param('frame_id', 'string', 'frame of the compass (header.frame_id of /compass/heading)'),
    Param('bias_jump_start_s', 'double', 'time of a compass-bias jump (a fault, '
          'docs/faults.md), s of sim time; -1 = none', -1.0,
          param_spec(CompassBiasJump, 'start_s')['max']),
    Param('bias_jump_deg', 'double', **param_spec(CompassBiasJump, 'size_deg')),
    Param('message_loss', 'string', "lost messages: '/compass/heading=p' or '' (a fault, "
          'docs/faults.md)'),
)


def _validate(p: dict) -> None:
    period_ns(p['rate_hz'], "parameter 'rate_hz'")
    if p['mode'] != 'perfect' and abs(p['bias_deg']) > p['bias_limit_deg']:
        raise ConfigError(f"parameter 'bias_deg' = {p['bias_deg']!r} out of range; allowed: "
                          f"[{-p['bias_limit_deg']:g}, {p['bias_limit_deg']:g}] "
                          '(+/- bias_limit_deg)')


class CompassNode(TruthDrivenSensor):
    """Heading sensor simulator; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('compass_node', **kwargs)

    def configure(self) -> None:
        p = declare_parameters(self, 'agas_sim', PARAMS, validate=_validate)
        self._p = p
        self._period_ns = period_ns(p['rate_hz'], "parameter 'rate_hz'")
        self._model = compass_model([p], ns_to_s(self._period_ns))
        cov = np.zeros((3, 3))
        cov[0, 0] = cov[1, 1] = UNMEASURED_ANGLE_VARIANCE_RAD2
        cov[2, 2] = self._model.heading_sigma_rad ** 2
        self._orientation_cov = cov.ravel()
        self._not_provided = np.array([-1.0] + [0.0] * 8)
        self._jump = bias_jump([p])
        self._pub = publisher(self, Imu, '/compass/heading', SIM_STREAM,
                              parse_message_loss(p['message_loss'], ('/compass/heading',)))
        if p['mode'] == 'perfect' and p['bias_deg'] != 0.0:
            self.get_logger().warning(f"mode 'perfect' ignores bias_deg = {p['bias_deg']:g}")
        self.get_logger().info(
            f"mode '{p['mode']}' at {p['rate_hz']:g} Hz, seed {p['seed']}, bias "
            f'{float(self._model.bias_deg[0]):g} deg, nominal sigma '
            f'{self._model.heading_sigma_deg:.2f} deg')
        self.start_measuring(self._period_ns)

    def skip_epochs(self, count: int, truth: Odometry) -> None:
        true_bearing = self._true_bearing(truth)
        for _ in range(count):
            self._model.measure(true_bearing)

    def measure(self, ns: int, truth: Odometry) -> list:
        bearing = self._model.measure(self._true_bearing(truth))
        return [(self._pub, self._heading(ns, with_bias_jump(bearing, self._jump, ns_to_s(ns))))]

    @staticmethod
    def _true_bearing(truth: Odometry) -> np.ndarray:
        _, _, _, yaw = odometry_to_arrays(truth)
        return enu_yaw_to_bearing_deg(np.array([yaw]))

    def _heading(self, ns: int, bearing_deg: np.ndarray) -> Imu:
        """Imu message of epoch ``ns`` for the measured bearing (1,), deg clockwise from north."""
        msg = Imu()
        msg.header.stamp = ns_to_stamp(ns)
        msg.header.frame_id = self._p['frame_id']
        q = msg.orientation
        q.x, q.y, q.z, q.w = (float(c) for c in compass_quaternion(bearing_deg)[0])
        msg.orientation_covariance = self._orientation_cov
        msg.angular_velocity_covariance = self._not_provided
        msg.linear_acceleration_covariance = self._not_provided
        return msg


def main(args=None) -> int:
    return spin_node(CompassNode, args)
