"""gps_node: GPS receiver simulator, event-driven by ground truth.

Thin shell over :func:`agas_sim.core.gps.make_gps_model` (one drop, the scenario seed's
``'gps'`` stream). The node has no timer: it measures at every ``/sim/truth`` message whose
stamp (integer ns of sim time) is a multiple of its period ``round(1e9 / rate_hz)`` ns, and
stamps its outputs with that truth stamp (measurement time). The error model steps exactly
once per epoch, in order, from the release (sim time 0), so the k-th epoch carries the k-th
error of the pure model (what the batch engine computes), also for a node restarted in flight,
which steps through the epochs it missed (a lifecycle node: configure reads the parameters,
activate starts publishing):

* a re-sent truth (stamp equal to the last epoch measured) re-publishes the outputs of that
  epoch without stepping; an older stamp or one off the period grid (e.g. touchdown) is
  ignored;
* epochs without a usable truth (missing, or rejected as bad input) are stepped through
  before the next measurement (at most :data:`~agas_sim.nodes.truth_sensor.MAX_EPOCH_GAP`);
* inside the outage window ``[outage_start_s, outage_start_s + outage_duration_s)`` the
  receiver's error process runs on: the model steps, but ``outage_mode`` decides the output.

Outputs (RELIABLE ``SIM_STREAM``; conventions REP-103, ``sensor_msgs/NavSatFix``):

``/gps/fix`` (sensor_msgs/NavSatFix)
    Fix = truth position + model position error (ENU, m), converted to WGS-84 latitude and
    longitude (deg) and ellipsoidal height (m) about the configured origin with
    :func:`agas_sim.core.message_roundtrip.fix_to_geodetic`. ``STATUS_FIX``, ``SERVICE_GPS``;
    ``position_covariance`` = diag(``position_sigma_m**2``), ENU m², row-major,
    ``COVARIANCE_TYPE_DIAGONAL_KNOWN``; ``header.frame_id`` = ``frame_id`` (the antenna).
    In an outage with ``outage_mode: no_fix``: ``STATUS_NO_FIX``, NaN latitude, longitude
    and altitude, zero covariance, ``COVARIANCE_TYPE_UNKNOWN``.
``/gps/vel`` (geometry_msgs/TwistWithCovarianceStamped)
    ENU ground velocity = truth + model velocity error, m/s, ``header.frame_id`` =
    ``world_frame``. Covariance (6x6 row-major, x y z, rotation about x y z): linear diagonal
    ``velocity_sigma_mps**2`` (m²/s²); the receiver measures no angular velocity, marked as in
    the u-blox ROS driver (the Imu.msg "not provided" convention applied to the angular block):
    element [3, 3] = -1, the rest of the angular block 0, angular twist 0. Not published in an
    outage.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import NavSatFix, NavSatStatus

from agas_common.faults import parse_message_loss, publisher
from agas_common.node_main import spin_node
from agas_common.params import ConfigError, Param, declare_parameters
from agas_common.qos import SIM_STREAM
from agas_sim.core.frames import GeodeticOrigin
from agas_sim.core.gps import gps_model, outage_window_ns
from agas_sim.core.message_roundtrip import fix_to_geodetic
from agas_sim.core.plant import ns_to_s, period_ns
from agas_sim.core.schema_tools import param_spec
from agas_sim.core.settings import MAX_SEED, DropZone, GpsOutageSettings, GpsSettings

from .message_arrays import ns_to_stamp, odometry_to_arrays
from .truth_sensor import TruthDrivenSensor

RATE = "parameter 'rate_hz'"
#: ``outage_start_s`` value meaning "no outage".
NO_OUTAGE = -1.0
#: Latest start of an outage window, s (the scenario's limit).
MAX_OUTAGE_START_S = param_spec(GpsOutageSettings, 'start_s')['max']

PARAMS = (
    Param('model', 'string', **param_spec(GpsSettings, 'model')),
    Param('rate_hz', 'double', **param_spec(GpsSettings, 'rate_hz')),
    Param('seed', 'integer', "scenario seed (selects the 'gps' random stream)", 0, MAX_SEED),
    Param('origin_latitude_deg', 'double', **param_spec(DropZone, 'latitude_deg')),
    Param('origin_longitude_deg', 'double', **param_spec(DropZone, 'longitude_deg')),
    Param('origin_altitude_m', 'double', **param_spec(DropZone, 'altitude_m')),
    Param('frame_id', 'string', 'frame of the antenna (header.frame_id of /gps/fix)'),
    Param('world_frame', 'string', 'ENU world frame id (header.frame_id of /gps/vel; REP-105 '
          'map)'),
    Param('outage_start_s', 'double', 'start of the outage window, s of sim time; -1 = no '
          'outage', NO_OUTAGE, MAX_OUTAGE_START_S),
    Param('outage_duration_s', 'double', **param_spec(GpsOutageSettings, 'duration_s')),
    Param('outage_mode', 'string', **param_spec(GpsOutageSettings, 'mode')),
    Param('message_loss', 'string', "lost messages: '/gps/fix=p,/gps/vel=p' or '' (a fault, "
          'docs/faults.md)'),
)


def _validate(p: dict) -> None:
    period_ns(p['rate_hz'], RATE)
    start = p['outage_start_s']
    if start != NO_OUTAGE and start < 0.0:
        raise ConfigError(f"parameter 'outage_start_s' = {start!r} not allowed; allowed: "
                          f'{NO_OUTAGE:g} (no outage) or [0, {MAX_OUTAGE_START_S:g}] s')


class GpsNode(TruthDrivenSensor):
    """GPS receiver simulator; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('gps_node', **kwargs)

    def configure(self) -> None:
        p = declare_parameters(self, 'agas_sim', PARAMS, validate=_validate)
        self._p = p
        self._period_ns = period_ns(p['rate_hz'], RATE)
        self._origin = GeodeticOrigin(p['origin_latitude_deg'], p['origin_longitude_deg'],
                                      p['origin_altitude_m'], name='gps_node origin')
        try:
            self._model = gps_model([p], ns_to_s(self._period_ns))
        except ValueError as exc:
            raise ConfigError(f"parameter 'rate_hz' = {p['rate_hz']:g} Hz not allowed with "
                              f"model {p['model']!r}: {exc}") from None
        self._fix_cov = np.diag(self._model.position_sigma_m ** 2).ravel()
        vel_cov = np.zeros((6, 6))
        vel_cov[:3, :3] = np.diag(self._model.velocity_sigma_mps ** 2)
        vel_cov[3, 3] = -1.0                        # angular velocity not measured
        self._vel_cov = vel_cov.ravel()
        self._outage = outage_window_ns(p)

        losses = parse_message_loss(p['message_loss'], ('/gps/fix', '/gps/vel'))
        self._fix_pub = publisher(self, NavSatFix, '/gps/fix', SIM_STREAM, losses)
        self._vel_pub = publisher(self, TwistWithCovarianceStamped, '/gps/vel', SIM_STREAM,
                                  losses)
        outage = ('no outage' if self._outage is None else
                  f"outage [{p['outage_start_s']:g}, "
                  f"{p['outage_start_s'] + p['outage_duration_s']:g}) s ({p['outage_mode']})")
        self.get_logger().info(
            f"model '{p['model']}' at {p['rate_hz']:g} Hz, seed {p['seed']}, origin "
            f'({self._origin.lat_deg:.6f}, {self._origin.lon_deg:.6f}, '
            f'{self._origin.h_m:g} m), {outage}')
        self.start_measuring(self._period_ns)

    def skip_epochs(self, count: int, truth: Odometry) -> None:
        self._model.run(count)

    def measure(self, ns: int, truth: Odometry) -> list:
        _, pos, vel, _ = odometry_to_arrays(truth)
        err = self._model.step()
        return self._measurement(ns, pos.reshape(1, 3) + err.position,
                                 vel.reshape(1, 3) + err.velocity)

    def _measurement(self, ns: int, fix_enu: np.ndarray, vel_enu: np.ndarray) -> list:
        """Messages of epoch ``ns`` for the measured ENU fix (1, 3) m and velocity (1, 3) m/s."""
        fix = NavSatFix()
        fix.header.stamp = ns_to_stamp(ns)
        fix.header.frame_id = self._p['frame_id']
        fix.status.service = NavSatStatus.SERVICE_GPS
        if self._outage is not None and self._outage[0] <= ns < self._outage[1]:
            if self._p['outage_mode'] == 'silent':
                return []
            fix.status.status = NavSatStatus.STATUS_NO_FIX
            fix.latitude = fix.longitude = fix.altitude = float('nan')
            fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
            return [(self._fix_pub, fix)]
        lat, lon, h = fix_to_geodetic(fix_enu, self._origin)
        fix.status.status = NavSatStatus.STATUS_FIX
        fix.latitude, fix.longitude, fix.altitude = float(lat[0]), float(lon[0]), float(h[0])
        fix.position_covariance = self._fix_cov
        fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        vel = TwistWithCovarianceStamped()
        vel.header.stamp = ns_to_stamp(ns)
        vel.header.frame_id = self._p['world_frame']
        lin = vel.twist.twist.linear
        lin.x, lin.y, lin.z = (float(c) for c in vel_enu[0])
        vel.twist.covariance = self._vel_cov
        return [(self._fix_pub, fix), (self._vel_pub, vel)]


def main(args=None) -> int:
    return spin_node(GpsNode, args)
