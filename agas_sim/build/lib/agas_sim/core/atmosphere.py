"""International Standard Atmosphere (ISO 2533:1975 / US Standard Atmosphere 1976), 0-20 km.

Used for the air density in the drag and apparent-mass terms (AGAS paper eq. 10, where rho is
taken "from a standard atmosphere by altitude"). Geometric altitude is used as geopotential
altitude: below 5 km the two differ by less than 0.08 %, far below the accuracy of the drag
coefficient.
"""
from __future__ import annotations

import numpy as np

G0 = 9.80665            #: standard gravity, m/s^2
R_AIR = 287.05287       #: specific gas constant of dry air, J/(kg K)
T0 = 288.15             #: sea-level temperature, K
P0 = 101325.0           #: sea-level pressure, Pa
LAPSE = 0.0065          #: tropospheric lapse rate, K/m
H_TROPOPAUSE = 11000.0  #: m
H_MAX = 20000.0         #: top of the isothermal layer covered here, m
RHO0 = P0 / (R_AIR * T0)  #: sea-level density, 1.2250 kg/m^3

_T11 = T0 - LAPSE * H_TROPOPAUSE
_P11 = P0 * (_T11 / T0) ** (G0 / (R_AIR * LAPSE))


def density(altitude_m):
    """Air density of the ISA at an altitude.

    Parameters
    ----------
    altitude_m : float or ndarray
        Altitude above mean sea level, m, within [-500, 20000].

    Returns
    -------
    float or ndarray
        Density, kg/m^3 (1.2250 at sea level). Troposphere: rho = p/(R T) with
        T = T0 - L h and p = p0 (T/T0)^(g0/(R L)); above 11 km isothermal,
        p = p11 exp(-g0 (h - 11 km)/(R T11)).

    Raises
    ------
    ValueError
        If any altitude is outside [-500, 20000] m or not finite.
    """
    h = np.asarray(altitude_m, dtype=float)
    if not np.all(np.isfinite(h)) or np.any(h < -500.0) or np.any(h > H_MAX):
        raise ValueError(f'altitude {h} m outside the standard atmosphere table '
                         f'[-500, {H_MAX:g}] m')
    t = np.where(h <= H_TROPOPAUSE, T0 - LAPSE * h, _T11)
    p = np.where(h <= H_TROPOPAUSE,
                 P0 * (t / T0) ** (G0 / (R_AIR * LAPSE)),
                 _P11 * np.exp(-G0 * (h - H_TROPOPAUSE) / (R_AIR * _T11)))
    rho = p / (R_AIR * t)
    return float(rho) if np.ndim(rho) == 0 else rho


def density_unchecked(altitude_m: np.ndarray) -> np.ndarray:
    """:func:`density` without the range check, for the integrator's inner loop.

    The plant checks its altitudes once (release within the table, ground above -400 m); a
    canopy only descends, so every later altitude is inside the table too. When every altitude
    is in the troposphere (every drop below 11 km) only the troposphere branch is evaluated,
    as rho = rho0 (1 - L h / T0)^(g0/(R L) - 1), which is p/(R T) in fewer operations.
    """
    h = altitude_m
    if h.max() <= H_TROPOPAUSE:
        return RHO0 * (1.0 - (LAPSE / T0) * h) ** (G0 / (R_AIR * LAPSE) - 1.0)
    t = T0 - LAPSE * np.minimum(h, H_TROPOPAUSE)
    p = np.where(h <= H_TROPOPAUSE, P0 * (t / T0) ** (G0 / (R_AIR * LAPSE)),
                 _P11 * np.exp(-G0 * (h - H_TROPOPAUSE) / (R_AIR * _T11)))
    return p / (R_AIR * t)
