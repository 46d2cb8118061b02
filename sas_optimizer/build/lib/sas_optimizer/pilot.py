"""Pilot models of Pitch Paper Pilot: structure, time-delay approximation, remnant level.

Two structures (thesis ch. II and App. B):

``'new'`` (the thesis model, Fig. 2)
    δp'(s)/ε(s) = Kp (TL s + 1)/(TI s + 1) · e^{−τs}, plus remnant δr added at the
    output: white noise through ωr/(s + ωr).  TI = 0.1 s, τ = 0.32 s, ωr = 20 rad/s,
    remnant-to-stick variance ratio 0.6 (thesis pp. 10-11, 18-19).
``'original'`` (Anderson, Connors & Dillow 1970, as described on p. 8)
    δp(s)/ε(s) = Kp (TL s + 1) · e^{−τs}; no lag, no remnant.

The delay is the first-order Padé approximant (−s + 2/τ)/(s + 2/τ) (thesis eq. 46).
Only Kp and TL are free ("The program still optimizes with respect to Kp and TL only").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from .quantities import PILOT_LAG, Quantity, SchemaError, check_fields

__all__ = [
    'LAG_TIME_CONSTANT', 'TIME_DELAY', 'REMNANT_BREAK_FREQUENCY', 'REMNANT_RATIO',
    'ORIGINAL_TIME_DELAY', 'TI_BOUNDS', 'PilotModel', 'NEW_PILOT', 'ORIGINAL_PILOT',
    'pade_delay', 'pilot_frequency_response', 'remnant_variance',
]

#: TI, s: neuro-muscular lag of the new pilot model [seed, thesis p. 10].
LAG_TIME_CONSTANT = 0.1
#: τ, s: "higher order neuro-motor delay and the pure time delay" [seed, p. 11].
TIME_DELAY = 0.32
#: ωr, rad/s: remnant filter cut-off [seed, p. 10].
REMNANT_BREAK_FREQUENCY = 20.0
#: k3 = σr²/σs², remnant-to-stick variance ratio [seed, pp. 15-18, Fig. 5].
REMNANT_RATIO = 0.6
#: τ of the original model, s [reconstructed]: the thesis "reduced" the delay to 0.32 s
#: when it added the 0.1 s lag, the original delay having "accounted for both
#: neuro-muscular lag and reaction time delay" (p. 8); 0.42 = 0.32 + TI keeps the total.
ORIGINAL_TIME_DELAY = 0.42
#: Bounds on TI, s, when the lag is optimised (thesis ch. VI, recommendation 2)
#: [reconstructed]: the lower bound is the thesis's neuro-muscular lag (the pilot may add
#: lag equalisation, not remove his neuro-muscular lag); the upper bound is wide enough for
#: every interior optimum found on the JACC conditions (largest ≈ 3 s, FC 13 with the SAS
#: off; docs/sas_service.md).
TI_BOUNDS = (0.1, 5.0)

_DELAY = Quantity('PilotDelay', 'pilot time delay tau', 's', gt=0.0)


@dataclass(frozen=True)
class PilotModel:
    """Fixed part of a pilot model (the free Kp, TL are passed separately).

    Parameters
    ----------
    structure : {'new', 'original'}
        See the module docstring.
    TI : float
        Lag time constant, s (0 for the original model).
    tau : float
        Time delay, s, > 0.
    remnant_omega : float
        Remnant filter break frequency ωr, rad/s.
    remnant_ratio : float
        σr²/σs² in [0, 1); 0 means no remnant.
    """

    structure: str = 'new'
    TI: float = LAG_TIME_CONSTANT
    tau: Annotated[float, _DELAY] = TIME_DELAY
    remnant_omega: Annotated[float, Quantity(
        'RemnantFrequency', 'remnant filter break frequency', 'rad/s', gt=0.0)] = \
        REMNANT_BREAK_FREQUENCY
    remnant_ratio: Annotated[float, Quantity(
        'RemnantRatio', 'remnant-to-stick variance ratio', ge=0.0, lt=1.0)] = REMNANT_RATIO

    def __post_init__(self):
        if self.structure not in ('new', 'original'):
            raise SchemaError('pilot.structure', "must be 'new' or 'original'",
                              value=self.structure)
        check_fields(self, 'pilot')
        if self.structure == 'new':
            PILOT_LAG.check(self.TI, 'pilot.TI')
        elif self.TI != 0.0 or self.remnant_ratio != 0.0:
            raise SchemaError('pilot', 'the original structure has no lag and no remnant '
                                       '(TI and remnant_ratio must be 0)')


#: The thesis pilot model (lag, delay 0.32 s, remnant ratio 0.6).
NEW_PILOT = PilotModel()
#: The original Pitch Paper Pilot model (gain, lead, delay 0.42 s [reconstructed]).
ORIGINAL_PILOT = PilotModel('original', TI=0.0, tau=ORIGINAL_TIME_DELAY, remnant_ratio=0.0)


def pade_delay(tau: float) -> tuple[np.ndarray, np.ndarray]:
    """First-order Padé approximant of e^{−τs} (thesis eq. 46).

    e^{−τs} ≈ (1 − τs/2)/(1 + τs/2) = (−s + 2/τ)/(s + 2/τ).

    Parameters
    ----------
    tau : float
        Delay, s, > 0.

    Returns
    -------
    num, den : ndarray
        Polynomial coefficients in s, highest power first: ``[-1, 2/τ]``, ``[1, 2/τ]``.
    """
    a = 2.0 / _DELAY.check(tau, 'tau')
    return np.array([-1.0, a]), np.array([1.0, a])


def pilot_frequency_response(pilot: PilotModel, Kp: float, TL: float,
                             omega: float | np.ndarray) -> np.ndarray:
    """Pilot describing function δp'/ε at s = jω (thesis Fig. 2, eqs. 46-50).

    Kp (TL s + 1)/(TI s + 1) · (−s + 2/τ)/(s + 2/τ), remnant excluded.

    Parameters
    ----------
    pilot : PilotModel
    Kp : float
        Pilot gain, rad of elevator command per rad of pitch error.
    TL : float
        Lead time constant, s.
    omega : float or array
        Frequency, rad/s.

    Returns
    -------
    ndarray of complex
    """
    s = 1j * np.asarray(omega, dtype=float)
    num, den = pade_delay(pilot.tau)
    delay = np.polyval(num, s) / np.polyval(den, s)
    return Kp * (TL * s + 1.0) / (pilot.TI * s + 1.0) * delay


def remnant_variance(stick_variance: float, stick_per_remnant: float, ratio: float) -> float:
    """Remnant variance that gives a stick variance ratio σr²/σs² = k3 (thesis eqs. 4-8).

    Superposition (eq. 4): σs² = k1 σi² + k2 σr², with k1 σi² the stick variance
    without remnant (eq. 5) and k2 the stick variance per unit remnant variance with
    no input (eq. 6).  Imposing σr² = k3 σs² (eq. 7) gives (eq. 8)::

        σr² = k1 σi² / (1/k3 − k2)

    Parameters
    ----------
    stick_variance : float
        k1 σi², rad², stick variance with the remnant off.
    stick_per_remnant : float
        k2, dimensionless.
    ratio : float
        k3 in [0, 1).  0 gives 0.

    Returns
    -------
    float
        σr², rad²; ``inf`` if no finite remnant reaches the ratio (k2 ≥ 1/k3: the
        loop amplifies remnant at the stick).
    """
    if ratio == 0.0:
        return 0.0
    denom = 1.0 / ratio - stick_per_remnant
    if not (denom > 0.0 and math.isfinite(stick_variance)):
        return math.inf
    return stick_variance / denom
