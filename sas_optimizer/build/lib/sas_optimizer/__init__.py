"""Paper Pilot engine: pilot model, closed-loop models of the JACC aircraft, rating,
pilot and SAS optimisation (Denaro & Greenleaf, AFIT GGC/EE/73-3, 1972).

Pure numpy/scipy/pydantic, no ROS.  Inputs are declared once (:mod:`~sas_optimizer.
quantities`: unit and range of every field; :mod:`~sas_optimizer.schemas`: the aircraft
file).  Models are data (:mod:`~sas_optimizer.aircraft`, :mod:`~sas_optimizer.models`),
analysis functions are pure (:mod:`~sas_optimizer.analysis`, :mod:`~sas_optimizer.rating`),
optimisers return result objects: the problem (:mod:`~sas_optimizer.problem`), the rating
as a function of the pilot (:mod:`~sas_optimizer.objective`), the pilot-optimal rating
(:mod:`~sas_optimizer.optimal_pilot`), the SAS gain search (:mod:`~sas_optimizer.
sas_search`) and the designs of many conditions (:mod:`~sas_optimizer.schedule`).  Around
the engine: the n_z step and gust responses (:mod:`~sas_optimizer.responses`), the thesis's
future-work studies (:mod:`~sas_optimizer.studies`), figures (:mod:`~sas_optimizer.plots`)
and the requests of the design service and CLI (:mod:`~sas_optimizer.service`).  See
``docs/paper_pilot.md`` and ``docs/sas_service.md``.
"""

from .aircraft import (Actuator, Aircraft, AircraftFileError, AircraftSystems, Bending,
                       BendingMode, FlightCondition, Provenance, Sensors,
                       flight_condition_from_short_period, load_aircraft, load_f8, load_jacc)
from .analysis import CovarianceResult, LyapunovSolver, covariance, frequency_response
from .models import (DEFAULT_COMMAND, GRAVITY, PREFILTER_BREAK_FREQUENCY, ClosedLoopModel,
                     CommandModel, SASGains, closed_loop, closed_loop_9, closed_loop_13,
                     closed_loop_14, original_loop)
from .optimal_pilot import PilotOptions, PilotResult, evaluate_pilot, optimize_pilot
from .problem import PaperPilotProblem, jacc_problem, with_lag
from .quantities import SchemaError
from .sas_search import (BOUND_REASONS, DESIGN_BOUNDS, GainBounds, SASResult, SearchOptions,
                         design_sas, evaluate_sas)
from .schedule import TABLE_VI_FLIGHT_CONDITIONS, design_all
from .schemas import AircraftFile
from .pilot import (NEW_PILOT, ORIGINAL_PILOT, TI_BOUNDS, PilotModel, pade_delay,
                    pilot_frequency_response, remnant_variance)
from .rating import DEFAULT_WEIGHTS, RatingWeights, pilot_rating

__all__ = [
    'SchemaError', 'AircraftFile', 'AircraftFileError', 'Actuator', 'Aircraft',
    'AircraftSystems', 'Bending', 'BendingMode', 'FlightCondition',
    'Provenance', 'Sensors', 'flight_condition_from_short_period', 'load_aircraft', 'load_f8',
    'load_jacc', 'CovarianceResult', 'LyapunovSolver', 'covariance', 'frequency_response',
    'GRAVITY', 'PREFILTER_BREAK_FREQUENCY', 'ClosedLoopModel', 'CommandModel', 'SASGains',
    'closed_loop', 'closed_loop_9', 'closed_loop_13', 'closed_loop_14', 'original_loop',
    'DEFAULT_COMMAND', 'TABLE_VI_FLIGHT_CONDITIONS', 'PaperPilotProblem',
    'BOUND_REASONS', 'DESIGN_BOUNDS', 'GainBounds', 'SearchOptions', 'PilotOptions',
    'PilotResult', 'SASResult', 'design_all',
    'design_sas', 'evaluate_pilot', 'evaluate_sas', 'jacc_problem', 'optimize_pilot',
    'with_lag', 'NEW_PILOT', 'ORIGINAL_PILOT', 'TI_BOUNDS', 'PilotModel', 'pade_delay',
    'pilot_frequency_response', 'remnant_variance', 'DEFAULT_WEIGHTS', 'RatingWeights',
    'pilot_rating',
]
