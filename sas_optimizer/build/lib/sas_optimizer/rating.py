"""Pitch Paper Pilot rating expression (thesis eq. 1) and its calibration constants.

The OCR keeps only the shape of eq. 1, ``PR = W1 + W2 + 1.0``; the definitions of
the two terms (thesis p. 9) are lost.  The best-supported reading (reference §1.3) is

    PR = W1 · σe²/σc² + W2 · TL + 1.0

a tracking term (pitch-error variance normalised by the command variance) plus a
pilot-lead penalty.  W1, W2, the command-filter break frequency b and the F-8
1/Tθ2 are not recoverable: they are **calibrated** so that the original pilot model
reproduces thesis Table II column b (original Pitch Paper Pilot) for the 11 F-8
powered-approach cases; see :mod:`sas_optimizer.calibration` and
``docs/paper_pilot.md`` for the fit.  All calibrated/reconstructed task constants
live here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from .quantities import W_NZ, W_Q, Quantity, check_fields

__all__ = ['W1', 'W2', 'RATING_CONSTANT', 'COMMAND_BREAK_FREQUENCY', 'COMMAND_RMS',
           'F8_INV_T_THETA2', 'RatingWeights', 'DEFAULT_WEIGHTS', 'pilot_rating']

#: Weight of σe²/σc² [reconstructed: calibrated on Table II column b].
W1 = 7.522
#: Weight of the pilot lead TL, 1/s [reconstructed: calibrated on Table II column b].
W2 = 1.112
#: The "+ 1.0" of eq. 1 [seed]: the best Cooper rating.
RATING_CONSTANT = 1.0
#: b, rad/s: break frequency of the pitch-command filter θ̇c = −b θc + b η (eq. 56;
#: value illegible) [reconstructed: Table II admits b <= 0.35 (RMS <= 0.3) and fixes only
#: W1·b below that; 0.2 is a documented choice, see calibration.py and the docs].
COMMAND_BREAK_FREQUENCY = 0.2
#: rms of θc, rad [reconstructed].  The ratings do not depend on it (σe²/σc² is
#: amplitude-free); the actuator-rate constraint 3σ(δ̇e) <= 0.5 rad/s does.  Set so the
#: thesis Table VI gains put the five Table XII anchor conditions on the rate limit
#: (geometric mean; calibration.calibrate_command_rms gives 0.03157).
COMMAND_RMS = 0.0316
#: 1/Tθ2 of the F-8 powered-approach cases, 1/s, one value for all 11 cases
#: [reconstructed: calibrated with W1, W2 on Table II column b].
F8_INV_T_THETA2 = 1.977


@dataclass(frozen=True)
class RatingWeights:
    """Weights of the rating expression

    PR = W1 σe²/σc² + W2 TL + constant + W_q σq²/σc² + W_nz σnz²/σc²

    The last two terms are the thesis's first recommendation for future work (ch. VI:
    "Incorporate a pitch rate or normal acceleration term into the pilot rating
    expression"); they are zero in eq. 1 and in every thesis result.

    Parameters
    ----------
    W1 : float
        Weight of the normalised pitch-error variance, > 0.
    W2 : float
        Weight of the lead time constant, 1/s, >= 0.
    constant : float
        Best rating (1.0 in eq. 1).
    W_q : float
        Weight of the pitch-rate variance over the command variance, s², >= 0 (future work).
    W_nz : float
        Weight of the c.g. normal-acceleration variance over the command variance,
        rad²/g², >= 0 (future work).
    """

    W1: Annotated[float, Quantity('W1', 'weight of sigma_e^2/sigma_c^2', gt=0.0)] = W1
    W2: Annotated[float, Quantity('W2', 'weight of the pilot lead TL', '1/s', ge=0.0)] = W2
    constant: Annotated[float, Quantity('RatingConstant', 'best rating')] = RATING_CONSTANT
    W_q: Annotated[float, W_Q] = 0.0
    W_nz: Annotated[float, W_NZ] = 0.0

    def __post_init__(self):
        check_fields(self, 'weights')


#: The calibrated weights.
DEFAULT_WEIGHTS = RatingWeights()


def pilot_rating(error_ratio: float, TL: float,
                 weights: RatingWeights = DEFAULT_WEIGHTS, q_ratio: float = 0.0,
                 nz_ratio: float = 0.0) -> float:
    """Predicted pilot rating, thesis eq. 1 (reading A of the reference, §1.3).

    PR = W1 · σe²/σc² + W2 · TL + 1.0 (+ W_q σq²/σc² + W_nz σnz²/σc², future work)

    Parameters
    ----------
    error_ratio : float
        σe²/σc², steady-state pitch-error variance over command variance.
    TL : float
        Pilot lead time constant, s.
    weights : RatingWeights
    q_ratio : float
        σq²/σc², 1/s² (used only if ``weights.W_q`` > 0).
    nz_ratio : float
        σnz²/σc², g²/rad² (used only if ``weights.W_nz`` > 0).

    Returns
    -------
    float
        Cooper-scale rating (1 best).
    """
    pr = weights.W1 * error_ratio + weights.W2 * TL + weights.constant
    if weights.W_q > 0.0:
        pr += weights.W_q * q_ratio
    if weights.W_nz > 0.0:
        pr += weights.W_nz * nz_ratio
    return pr
