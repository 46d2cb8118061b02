"""The Paper Pilot problem: a flight condition, its systems, the model order, the pilot model,
the command and the rating weights, i.e. everything that fixes the rating PR except the pilot
(Kp, TL) and the SAS gains (Kq, Kn, Kδ).  The optimisers (:mod:`~sas_optimizer.optimal_pilot`,
:mod:`~sas_optimizer.sas_search`) take a :class:`PaperPilotProblem`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .aircraft import Aircraft, AircraftSystems, FlightCondition, load_jacc
from .models import (DEFAULT_COMMAND, ORDERS, PREFILTER_BREAK_FREQUENCY, ClosedLoopModel,
                     CommandModel, SASGains, closed_loop, original_loop)
from .pilot import NEW_PILOT, ORIGINAL_PILOT, PilotModel
from .quantities import PREFILTER_OMEGA, RATE_LIMIT, Quantity, SchemaError
from .rating import DEFAULT_WEIGHTS, RatingWeights

__all__ = ['PaperPilotProblem', 'jacc_problem', 'lookup', 'with_lag']

_ORDER = Quantity('Order', 'model order', choices=ORDERS)
_RATE_BOUND = replace(RATE_LIMIT, allow_inf=True)


@dataclass(frozen=True)
class PaperPilotProblem:
    """Everything that defines a Paper Pilot evaluation except Kp, TL and the SAS gains.

    Parameters
    ----------
    fc : FlightCondition
    systems : AircraftSystems
        Actuator, sensors (orders 9-14) and bending (13, 14).
    order : {5, 9, 13, 14}
        5 is the original Paper Pilot loop (:func:`~sas_optimizer.models.original_loop`).
    omega_p : float
        Pre-filter break frequency, rad/s (order 14).
    pilot : PilotModel or None
        Default: the thesis model for orders 9-14, the original one for order 5.
    command : CommandModel
    weights : RatingWeights
    rate_limit : float or None
        Bound on 3σ(δ̇e), rad/s, > 0 (inf: none); default ``systems.actuator.rate_limit``
        (0.5), or inf without an actuator.
    """

    fc: FlightCondition
    systems: AircraftSystems = AircraftSystems()
    order: int = 9
    omega_p: float = PREFILTER_BREAK_FREQUENCY
    pilot: PilotModel | None = None
    command: CommandModel = DEFAULT_COMMAND
    weights: RatingWeights = DEFAULT_WEIGHTS
    rate_limit: float | None = None

    def __post_init__(self):
        if not isinstance(self.fc, FlightCondition):
            raise SchemaError('fc', f'must be a FlightCondition, got {type(self.fc).__name__}')
        _ORDER.check(self.order, 'order')
        pilot = self.pilot
        if pilot is None:
            pilot = ORIGINAL_PILOT if self.order == 5 else NEW_PILOT
            object.__setattr__(self, 'pilot', pilot)
        if (pilot.structure == 'original') != (self.order == 5):
            raise SchemaError('pilot', "structure 'original' goes with order 5, 'new' with "
                                       "orders 9, 13, 14")
        PREFILTER_OMEGA.check(self.omega_p, 'omega_p')
        if self.order > 5:
            if self.systems.actuator is None or self.systems.sensors is None:
                raise SchemaError('systems', f'actuator and sensors are required for order '
                                             f'{self.order}')
            if self.order >= 13 and self.systems.bending is None:
                raise SchemaError('systems.bending', f'required for order {self.order}')
        if self.rate_limit is None:
            limit = self.systems.actuator.rate_limit if self.systems.actuator else math.inf
            object.__setattr__(self, 'rate_limit', limit)
        else:
            _RATE_BOUND.check(self.rate_limit, 'rate_limit')
        if self.order == 5 and self.weights.W_nz > 0.0:
            raise SchemaError('weights.W_nz', 'the original (order 5) loop has no n_z output',
                              value=self.weights.W_nz)

    def model(self, Kp: float, TL: float, gains: SASGains | None = None) -> ClosedLoopModel:
        """The closed-loop model at pilot (Kp, TL) and SAS ``gains`` (default: SAS off)."""
        gains = SASGains() if gains is None else gains
        if self.order == 5:
            if gains != SASGains():
                raise SchemaError('gains', 'the original (order 5) loop has no SAS')
            return original_loop(self.fc, Kp, TL, command=self.command, pilot=self.pilot)
        return closed_loop(self.fc, self.systems, Kp, TL, gains, order=self.order,
                           pilot=self.pilot, command=self.command, omega_p=self.omega_p)


def jacc_problem(fc: int | FlightCondition, *, aircraft: Aircraft | None = None,
                 **kwargs) -> PaperPilotProblem:
    """Problem for a JACC flight condition (by id, or a custom FlightCondition).

    Parameters
    ----------
    fc : int or FlightCondition
        Table IV flight-condition number, or a full set of derivatives and speed.
    aircraft : Aircraft, optional
        Source of the systems and flight conditions (default: the packaged JACC file).
    **kwargs
        :class:`PaperPilotProblem` fields (``order``, ``omega_p``, ...).
    """
    ac = load_jacc() if aircraft is None else aircraft
    return PaperPilotProblem(fc if isinstance(fc, FlightCondition) else lookup(ac, fc),
                             ac.systems, **kwargs)


def lookup(aircraft: Aircraft, fc_id) -> FlightCondition:
    """``aircraft[fc_id]``; a :class:`~sas_optimizer.quantities.SchemaError` (field ``fc``)
    listing the ids if there is no such condition."""
    try:
        return aircraft[fc_id]
    except KeyError:
        raise SchemaError('fc', f'unknown flight condition of {aircraft.name}; allowed: '
                                f'{", ".join(map(str, aircraft.ids))}', value=fc_id) from None


def with_lag(problem: PaperPilotProblem, TI: float) -> PaperPilotProblem:
    """The problem with the pilot lag TI (s) replaced."""
    return replace(problem, pilot=replace(problem.pilot, TI=float(TI)))

