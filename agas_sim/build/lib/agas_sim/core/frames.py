"""Frame and geodesy conversions for the AGAS sensor models and node shells.

Conventions (REP-103, project ``style.md`` §5):

* World frame ENU: x east, y north, z up, metres.
* Heading as *yaw*: radians, counter-clockwise from east, wrapped to ``(-pi, pi]``.
* A compass reports a *bearing*: degrees, clockwise from north, in ``[0, 360)``.
  ``yaw = pi/2 - radians(bearing)`` (declination is treated elsewhere; see
  :mod:`agas_sim.core.compass`).
* Quaternions in ROS order ``(x, y, z, w)`` (``geometry_msgs/Quaternion``), never
  w-first.
* Geodetic coordinates on WGS-84: latitude/longitude in degrees, height in metres
  above the *ellipsoid* (what ``sensor_msgs/NavSatFix.altitude`` carries).

ENU <-> geodetic conversions delegate to the maintained ``pymap3d`` library (pure
Python, vectorised) instead of hand-written formulas.

References
----------
.. [1] REP-103, *Standard Units of Measure and Coordinate Conventions*.
.. [2] M. Hirsch, "pymap3d: Python 3-D coordinate conversions for geospace
   ecosystem", J. Open Source Software 3(23), 580, 2018.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d

__all__ = [
    'GeodeticOrigin',
    'YPG_DROP_ZONE',
    'bearing_deg_to_enu_yaw',
    'body_to_enu',
    'enu_to_body',
    'enu_to_geodetic',
    'enu_yaw_to_bearing_deg',
    'geodetic_to_enu',
    'quaternion_to_yaw',
    'wrap_angle',
    'wrap_bearing_deg',
    'yaw_to_quaternion',
]

_TWO_PI = 2.0 * math.pi


def wrap_angle(a):
    """Wrap an angle to ``(-pi, pi]``.

    Parameters
    ----------
    a : float or array_like
        Angle(s), rad.

    Returns
    -------
    float or numpy.ndarray
        Equivalent angle(s) in ``(-pi, pi]``, rad (``-pi`` maps to ``+pi``). A Python
        float for scalar input, an array otherwise.
    """
    arr = np.asarray(a, dtype=float)
    r = np.mod(arr + math.pi, _TWO_PI) - math.pi      # [-pi, pi) up to rounding
    r = np.where(r <= -math.pi, r + _TWO_PI, r)
    r = np.where(r > math.pi, r - _TWO_PI, r)
    return float(r) if r.ndim == 0 else r


def enu_to_body(vec_enu: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Rotate ENU vectors (n, 3) into the body frame of heading ``yaw`` (n,) (about z)."""
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.empty_like(vec_enu)
    out[:, 0] = c * vec_enu[:, 0] + s * vec_enu[:, 1]
    out[:, 1] = -s * vec_enu[:, 0] + c * vec_enu[:, 1]
    out[:, 2] = vec_enu[:, 2]
    return out


def body_to_enu(vec_body: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Rotate body-frame vectors (n, 3) of heading ``yaw`` (n,) into ENU."""
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.empty_like(vec_body)
    out[:, 0] = c * vec_body[:, 0] - s * vec_body[:, 1]
    out[:, 1] = s * vec_body[:, 0] + c * vec_body[:, 1]
    out[:, 2] = vec_body[:, 2]
    return out


def wrap_bearing_deg(b):
    """Wrap a bearing to ``[0, 360)`` degrees.

    ``np.mod`` of a tiny negative number returns ``360.0`` in floating point; this
    function maps that case to ``0.0`` so the result is always strictly below 360.

    Parameters
    ----------
    b : float or array_like
        Bearing(s), deg.

    Returns
    -------
    float or numpy.ndarray
        Bearing(s) in ``[0, 360)``, deg.
    """
    arr = np.asarray(b, dtype=float)
    r = np.mod(arr, 360.0)
    r = np.where(r >= 360.0, r - 360.0, r)
    return float(r) if r.ndim == 0 else r


def bearing_deg_to_enu_yaw(b):
    """Convert a compass bearing to REP-103 ENU yaw.

    ``yaw = pi/2 - radians(b)``, wrapped to ``(-pi, pi]``: north (0 deg) -> pi/2,
    east (90) -> 0, south (180) -> -pi/2, west (270) -> pi.

    Parameters
    ----------
    b : float or array_like
        Bearing(s), deg, clockwise from north.

    Returns
    -------
    float or numpy.ndarray
        Yaw(s), rad, counter-clockwise from east, in ``(-pi, pi]``.
    """
    return wrap_angle(0.5 * math.pi - np.radians(np.asarray(b, dtype=float)))


def enu_yaw_to_bearing_deg(yaw):
    """Convert REP-103 ENU yaw to a compass bearing (inverse of :func:`bearing_deg_to_enu_yaw`).

    Parameters
    ----------
    yaw : float or array_like
        Yaw(s), rad, counter-clockwise from east (any range).

    Returns
    -------
    float or numpy.ndarray
        Bearing(s), deg, clockwise from north, in ``[0, 360)``.
    """
    return wrap_bearing_deg(90.0 - np.degrees(np.asarray(yaw, dtype=float)))


def yaw_to_quaternion(yaw):
    """Quaternion of a pure rotation by ``yaw`` about the ENU z axis.

    Parameters
    ----------
    yaw : float or array_like
        Yaw(s), rad, counter-clockwise from east; shape ``(...)``.

    Returns
    -------
    numpy.ndarray
        Quaternion(s) in ROS order ``(x, y, z, w)``, shape ``(..., 4)``; unit norm,
        ``w >= 0`` for yaw in ``(-pi, pi]``.
    """
    half = 0.5 * wrap_angle(yaw)
    half = np.asarray(half, dtype=float)
    q = np.zeros(half.shape + (4,))
    q[..., 2] = np.sin(half)
    q[..., 3] = np.cos(half)
    return q


def quaternion_to_yaw(q):
    """Yaw (rotation about ENU z) of a quaternion in ROS order ``(x, y, z, w)``.

    Uses the z-y-x (yaw-pitch-roll) Euler decomposition,
    ``yaw = atan2(2(w z + x y), 1 - 2(y^2 + z^2))``, so it is also correct for
    quaternions with roll and pitch. The quaternion need not be normalised.

    Parameters
    ----------
    q : array_like
        Quaternion(s) ``(x, y, z, w)``, shape ``(4,)`` or ``(..., 4)``.

    Returns
    -------
    float or numpy.ndarray
        Yaw(s), rad, in ``(-pi, pi]``.
    """
    arr = np.asarray(q, dtype=float)
    if arr.shape[-1:] != (4,):
        raise ValueError(f'q must have shape (..., 4) in (x, y, z, w) order, got {arr.shape}')
    x, y, z, w = arr[..., 0], arr[..., 1], arr[..., 2], arr[..., 3]
    n2 = x * x + y * y + z * z + w * w
    yaw = np.arctan2(2.0 * (w * z + x * y), n2 - 2.0 * (y * y + z * z))
    return wrap_angle(yaw)


@dataclass(frozen=True)
class GeodeticOrigin:
    """Origin of the local ENU frame (drop-zone reference point) on WGS-84.

    Parameters
    ----------
    lat_deg : float
        Geodetic latitude, deg, within ``[-90, 90]``.
    lon_deg : float
        Longitude, deg east, within ``[-180, 180]``.
    h_m : float
        Height above the WGS-84 ellipsoid, m (not above mean sea level), within
        ``[-1e4, 1e5]``.
    name : str
        Free-text label, for logs.

    Raises
    ------
    ValueError
        Naming the field and the allowed range if a value is out of range or not finite.
    """

    lat_deg: float
    lon_deg: float
    h_m: float = 0.0
    name: str = ''

    def __post_init__(self):
        checks = (('lat_deg', -90.0, 90.0), ('lon_deg', -180.0, 180.0),
                  ('h_m', -1.0e4, 1.0e5))
        for field, lo, hi in checks:
            value = getattr(self, field)
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise ValueError(f'GeodeticOrigin.{field} must be a number in [{lo}, {hi}], '
                                 f'got {value!r}') from None
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f'GeodeticOrigin.{field} must be within [{lo}, {hi}], '
                                 f'got {value!r}')
            object.__setattr__(self, field, v)


#: Default drop-zone origin on US Army Yuma Proving Ground (YPG), Arizona, where the
#: AGAS SA data were recorded and the C-9 flight tests flown. APPROXIMATE: the
#: published installation reference coordinates of YPG (33.0178 N, 114.2530 W, as
#: given in public encyclopaedia entries), not a surveyed drop-zone point; no named
#: drop-zone coordinates were available to us. Height: terrain ~130 m above mean sea
#: level (the area lies near sea level; Laguna Army Airfield field elevation
#: ~430 ft) plus a geoid undulation of about -33 m (EGM96, SW Arizona) gives ~100 m
#: above the WGS-84 ellipsoid (uncertain by tens of metres). Good enough for the
#: local-tangent-plane mapping, whose distortion over a 10 km drop zone is far below
#: the GPS errors.
YPG_DROP_ZONE = GeodeticOrigin(lat_deg=33.0178, lon_deg=-114.2530, h_m=100.0,
                               name='Yuma Proving Ground (approximate)')


def _check_origin(origin):
    if not isinstance(origin, GeodeticOrigin):
        raise ValueError(f'origin must be a GeodeticOrigin, got {type(origin).__name__}')
    return origin


def enu_to_geodetic(e, n, u, origin: GeodeticOrigin = YPG_DROP_ZONE):
    """Convert local ENU coordinates to WGS-84 geodetic coordinates.

    Exact (ellipsoidal) conversion through ECEF, by ``pymap3d.enu2geodetic``.

    Parameters
    ----------
    e, n, u : float or array_like
        East, north, up of the point(s) relative to ``origin``, m (broadcastable).
    origin : GeodeticOrigin
        Origin of the ENU frame; default :data:`YPG_DROP_ZONE`.

    Returns
    -------
    tuple of (float or numpy.ndarray)
        ``(lat_deg, lon_deg, h_m)``: latitude and longitude in degrees, height above
        the WGS-84 ellipsoid in metres.
    """
    o = _check_origin(origin)
    return pymap3d.enu2geodetic(np.asarray(e, dtype=float), np.asarray(n, dtype=float),
                                np.asarray(u, dtype=float), o.lat_deg, o.lon_deg, o.h_m,
                                deg=True)


def geodetic_to_enu(lat, lon, h, origin: GeodeticOrigin = YPG_DROP_ZONE):
    """Convert WGS-84 geodetic coordinates to local ENU (inverse of :func:`enu_to_geodetic`).

    Parameters
    ----------
    lat, lon : float or array_like
        Geodetic latitude and longitude, deg.
    h : float or array_like
        Height above the WGS-84 ellipsoid, m.
    origin : GeodeticOrigin
        Origin of the ENU frame; default :data:`YPG_DROP_ZONE`.

    Returns
    -------
    tuple of (float or numpy.ndarray)
        ``(e, n, u)`` relative to ``origin``, m.
    """
    o = _check_origin(origin)
    return pymap3d.geodetic2enu(np.asarray(lat, dtype=float), np.asarray(lon, dtype=float),
                                np.asarray(h, dtype=float), o.lat_deg, o.lon_deg, o.h_m,
                                deg=True)
