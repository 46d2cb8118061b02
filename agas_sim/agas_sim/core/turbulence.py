"""Dryden turbulence on the horizontal wind, vectorised over drops (off by default).

MIL-F-8785C (and MIL-HDBK-1797) low-altitude Dryden model, h in ft, W20 the mean wind speed
at 20 ft (6.1 m):

* sigma_w = 0.1 W20; sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4;
* L_u = L_v = h / (0.177 + 0.000823 h)^1.2 ft (= h = 1000 ft at 1000 ft);
* valid for 10 ft <= h <= 1000 ft; above 2000 ft the medium/high-altitude form has
  L = 1750 ft, linear in between. **[Reconstruction]** Above 1000 ft the intensity is kept at
  its 1000 ft value (sigma_u = sigma_w = 0.1 W20) instead of the medium/high-altitude
  exceedance-probability chart (light turbulence: W20 = 15 kt = 7.7 m/s, moderate 30 kt,
  severe 45 kt).

Frozen turbulence crossed at the canopy's airspeed V (its descent rate, the air-relative
speed) gives the longitudinal Dryden spectrum Phi(Omega) = sigma^2 (2 L / pi) /
(1 + (L Omega)^2), i.e. a first-order Gauss-Markov process in time with correlation time
L / V. Each horizontal component is such a process **[simplification: the lateral Dryden form
is second-order; the 3-DOF plant takes no vertical gust]**, discretised exactly per
integration step: x_{k+1} = phi x_k + sqrt(1 - phi^2) n_k, phi = exp(-V dt / L), gust =
sigma(h) x, so its variance is sigma(h)^2 at every altitude. The normals n_k come from the
drop's stream ``'turbulence'`` (:mod:`agas_sim.core.streams`) in blocks, so a drop is the same
alone and in a batch. The gust is held over each RK4 step (zero-order hold).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .streams import streams

FT = 0.3048                     #: m per ft
LOW_TOP_FT = 1000.0             #: top of the low-altitude form, ft
MEDIUM_FT = 2000.0              #: bottom of the medium/high-altitude form, ft
MEDIUM_SCALE_FT = 1750.0        #: medium/high-altitude scale length, ft
MIN_HEIGHT_FT = 10.0            #: the low-altitude form's lowest height, ft
BLOCK = 1024                    #: normals drawn per drop at once


def dryden_low_altitude(height_m, w20_mps) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal gust sigma (m/s) and scale length L (m) at heights ``height_m`` (module
    docstring; MIL-F-8785C low-altitude form)."""
    h = np.clip(np.asarray(height_m, dtype=float) / FT, MIN_HEIGHT_FT, None)
    low = np.minimum(h, LOW_TOP_FT)
    base = 0.177 + 0.000823 * low
    sigma = 0.1 * np.asarray(w20_mps, dtype=float) / base ** 0.4
    scale_low = low / base ** 1.2
    frac = np.clip((h - LOW_TOP_FT) / (MEDIUM_FT - LOW_TOP_FT), 0.0, 1.0)
    scale = scale_low + frac * (MEDIUM_SCALE_FT - LOW_TOP_FT)
    return sigma, scale * FT


class Turbulence:
    """Horizontal Dryden gusts of n drops (module docstring).

    Parameters
    ----------
    w20_mps : ndarray (n,)
        Wind speed at 20 ft setting the intensity; 0: no turbulence for that drop.
    seeds : sequence of int
        The drops' seeds (stream ``'turbulence'``).
    """

    def __init__(self, w20_mps: np.ndarray, seeds: Sequence[int]):
        self.w20_mps = np.asarray(w20_mps, dtype=float)
        self._rngs = streams(seeds, 'turbulence')
        self._block = np.empty((len(self._rngs), 0, 2))
        self._k = 0
        self.state = self._normals()                 # unit-variance GM state (n, 2)
        self.gust_en = np.zeros_like(self.state)     #: current gust (n, 2), m/s

    def _normals(self) -> np.ndarray:
        if self._k >= self._block.shape[1]:
            self._block = np.stack([r.standard_normal((BLOCK, 2)) for r in self._rngs])
            self._k = 0
        out = self._block[:, self._k]
        self._k += 1
        return out

    def update(self, height_m: np.ndarray, airspeed_mps: np.ndarray, dt: float) -> np.ndarray:
        """Gust (n, 2), m/s, for the next step at heights (n,) m crossed at ``airspeed_mps``."""
        sigma, scale = dryden_low_altitude(height_m, self.w20_mps)
        phi = np.exp(-np.abs(airspeed_mps) * dt / scale)[:, None]
        self.gust_en = sigma[:, None] * self.state
        self.state = phi * self.state + np.sqrt(1.0 - phi * phi) * self._normals()
        return self.gust_en


class GustyWind:
    """A wind table plus the current gust: the ``at_columns`` interface
    :func:`agas_sim.core.dynamics.rk4_step` asks of a wind table."""

    def __init__(self, table, gust_en: np.ndarray):
        self.table = table
        self.gust_columns = gust_en.T

    def at_columns(self, z: np.ndarray) -> np.ndarray:
        return self.table.at_columns(z) + self.gust_columns

    def kernel_wind(self) -> tuple:
        """The table and the gust (2, n) :func:`agas_sim.core.dynamics.rk4_step` adds to it
        inside its compiled stages."""
        return self.table, self.gust_columns
