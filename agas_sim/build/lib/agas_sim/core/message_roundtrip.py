"""Message round trips: the numbers a message carries, as pure functions of what was sent.

The node graph passes measurements through ROS messages (Odometry twist in the body frame,
NavSatFix in latitude/longitude, the compass heading as a quaternion); the batch engine
passes arrays. To make both compute bit-identical drops, the batch engine applies the same
round trips with these functions, and the node shells build and read their messages with them.
All functions take arrays over drops: positions/velocities (n, 3), angles (n,).
"""
from __future__ import annotations

import numpy as np

from .frames import (GeodeticOrigin, bearing_deg_to_enu_yaw, body_to_enu, enu_to_body,
                     enu_to_geodetic, geodetic_to_enu, quaternion_to_yaw, yaw_to_quaternion)


def truth_received(pos: np.ndarray, vel: np.ndarray, yaw: np.ndarray):
    """Ground truth as a subscriber of nav_msgs/Odometry reads it back.

    Odometry carries the orientation as a quaternion and the twist in the body frame
    (``child_frame_id``); returns (position, ENU ground velocity, yaw) after that round trip.
    """
    yaw_rx = quaternion_to_yaw(yaw_to_quaternion(yaw))
    return pos, body_to_enu(enu_to_body(vel, yaw), yaw_rx), np.asarray(yaw_rx, dtype=float)


def fix_to_geodetic(pos_enu: np.ndarray, origin: GeodeticOrigin):
    """Latitude, longitude (deg) and ellipsoidal height (m) of ENU fixes (n, 3)."""
    return enu_to_geodetic(pos_enu[:, 0], pos_enu[:, 1], pos_enu[:, 2], origin)


def fix_to_enu(lat, lon, h, origin: GeodeticOrigin) -> np.ndarray:
    """ENU position (n, 3) of geodetic fixes (inverse of :func:`fix_to_geodetic`)."""
    e, n, u = geodetic_to_enu(lat, lon, h, origin)
    return np.stack([np.asarray(e, dtype=float), np.asarray(n, dtype=float),
                     np.asarray(u, dtype=float)], axis=-1).reshape(-1, 3)


def fix_received(pos_enu: np.ndarray, origin: GeodeticOrigin) -> np.ndarray:
    """An ENU fix after the NavSatFix round trip (ENU -> geodetic -> ENU)."""
    lat, lon, h = fix_to_geodetic(pos_enu, origin)
    return fix_to_enu(lat, lon, h, origin)


def compass_quaternion(bearing_deg: np.ndarray) -> np.ndarray:
    """Orientation quaternions (n, 4), ROS order, of measured compass bearings (deg)."""
    return yaw_to_quaternion(bearing_deg_to_enu_yaw(bearing_deg))


def compass_yaw_received(bearing_deg: np.ndarray) -> np.ndarray:
    """Yaw (n,) a subscriber reads from the compass orientation of ``bearing_deg``."""
    return np.asarray(quaternion_to_yaw(compass_quaternion(bearing_deg)), dtype=float)


def sigma_received(sigma):
    """A standard deviation after travelling as a variance (covariance fields carry sigma^2)."""
    return np.sqrt(np.square(np.asarray(sigma, dtype=float)))
