"""Pneumatic muscle actuators (PMAs) on the four risers, and the gas budget.

AGAS paper (and Brown et al., AIAA-99-1719): a PMA is a braided-fibre tube that shortens when
pressurised. All four are pressurised after canopy inflation; venting one (or two) lengthens
its riser and deforms the canopy into a drive; re-pressurising costs gas from the payload's
nitrogen reservoir. The prototype's reservoir allowed about 25 control inputs.

Model (reconstructed, see docs/plant.md):

* each riser has a valve (vented or pressurised) and a contraction c in [0, 1]
  (1 = pressurised, short; 0 = vented, long) that follows the valve with a first-order lag,
  ``c(t) = c_target + (c(t0) - c_target) exp(-(t - t0)/tau)``, tau = VENT_TIME_CONSTANT_S
  when venting, PRESSURISE_TIME_CONSTANT_S when re-pressurising (calibrated with the canopy's
  apparent mass so the drive builds up with the paper's ~3 s time constant and decays to trim
  ~5 s after re-pressurising);
* one control **input** = one riser vent accepted; its re-pressurisation gas is reserved when
  the vent is accepted, so with the budget enforced a vent is refused when no gas would be left
  to undo it, and a riser can never be stuck vented;
* an optional command watchdog re-pressurises every riser at ``deadline`` if no newer command
  arrived (pre-paid gas, so always possible).

Faults (:class:`PmaFaults`, the scenario's ``faults`` block; none by default): a **stuck**
riser keeps, from its time on, the valve state it has then (it neither vents nor
re-pressurises, the watchdog included); a **leak** drains the gas not yet reserved at a
constant rate, so fewer vents can be accepted (the gas reserved for undoing the vents already
accepted is kept: a reconstruction, the paper has no leak).

The state at any time is a closed-form function of the state at the last command
(:func:`at_time`), so the dynamics node and the batch engine evaluate the very same numbers at
every integration sub-step without exchanging messages in between. Arrays are ``(n, 4)`` over
n drops and risers A, B, C, D.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .schema_tools import ParamsModel, StrictModel, quantity

#: Valve-to-contraction time constant when venting, s [reconstructed, calibrated: with the
#: C-9's apparent mass the horizontal air speed reaches 63 % of its final value ~3 s after the
#: vent (paper: "time constant of about 3 s"); tests/sim/test_plant.py checks it].
VENT_TIME_CONSTANT_S = 1.5
#: ... when re-pressurising, s [reconstructed, calibrated: back to trim (5 % of the drive)
#: ~5 s after re-pressurising, as in the paper's flight test].
PRESSURISE_TIME_CONSTANT_S = 0.8
#: Control inputs the gas reservoir allows [paper: "the prototype could provide about 25"].
GAS_BUDGET_INPUTS = 25

STATUS_OK = 0
STATUS_REFUSED_NO_GAS = 1
STATUS_REFUSED_INVALID = 2
STATUS_WATCHDOG = 3

RISERS = ('A', 'B', 'C', 'D')


class PmaSettings(StrictModel):
    """The gas budget (the scenario's ``pma`` block)."""

    gas_budget_inputs: int = quantity(GAS_BUDGET_INPUTS, 'control inputs (vents) the gas '
                                      'reservoir can undo (paper: about 25)', 'inputs',
                                      ge=0, le=10000)
    enforce_budget: bool = quantity(True, 'refuse vents beyond the gas budget (false: count '
                                    'them only)')


class PmaParams(ParamsModel, PmaSettings):
    """Actuator parameters shared by all drops of a batch: the gas budget and the riser
    time constants."""

    vent_time_constant_s: float = quantity(VENT_TIME_CONSTANT_S, 'riser contraction time '
                                           'constant when venting', 's', ge=0.01, le=60.0)
    pressurise_time_constant_s: float = quantity(PRESSURISE_TIME_CONSTANT_S, 'riser '
                                                 'contraction time constant when '
                                                 're-pressurising', 's', ge=0.01, le=60.0)

    @classmethod
    def from_parameters(cls, p: dict) -> 'PmaParams':
        """The actuator parameters of pma_node's parameters ``p`` (other keys ignored)."""
        return cls(**{name: p[name] for name in cls.model_fields})


@dataclass(frozen=True)
class PmaFaults:
    """Actuator faults of n drops: stuck valves and gas leaks (module docstring)."""

    stuck_from: np.ndarray   #: (n, 4) s, time from which each riser's valve is stuck (inf: never)
    leak_rate: np.ndarray    #: (n,) inputs/s of gas lost
    leak_from: np.ndarray    #: (n,) s, start of the leak

    @classmethod
    def from_parameters(cls, ps) -> 'PmaFaults | None':
        """The faults of the nodes' parameters ``ps`` (one mapping per drop; keys
        ``stuck_riser`` (-1: none), ``stuck_from_s``, ``leak_rate_inputs_per_s``,
        ``leak_from_s``); None if no drop has one."""
        ps = list(ps)
        stuck = np.full((len(ps), 4), np.inf)
        for i, p in enumerate(ps):
            if p.get('stuck_riser', -1) >= 0:
                stuck[i, p['stuck_riser']] = p['stuck_from_s']
        rate = np.array([float(p.get('leak_rate_inputs_per_s', 0.0)) for p in ps])
        if np.isinf(stuck).all() and not rate.any():
            return None
        return cls(stuck, rate, np.array([float(p.get('leak_from_s', 0.0)) for p in ps]))

    def stuck(self, t) -> np.ndarray:
        """(n, 4) bool: the valves stuck at time(s) ``t`` (scalar or (n, 1))."""
        return self.stuck_from <= t

    def leaked(self, t: float) -> np.ndarray:
        """(n,) inputs of gas lost by time ``t``, s."""
        return self.leak_rate * np.maximum(t - self.leak_from, 0.0)


@dataclass(frozen=True)
class PmaState:
    """Actuator state of n drops at the last valve change (arrays, see module docstring)."""

    vented: np.ndarray       #: (n, 4) bool, valve state since ``t0``
    c0: np.ndarray           #: (n, 4) contraction at ``t0``
    t0: np.ndarray           #: (n, 4) s, time of each riser's last valve change
    inputs_used: np.ndarray  #: (n,) int, vents accepted so far
    deadline: np.ndarray     #: (n,) s, watchdog deadline (inf: none)
    faults: PmaFaults | None = None   #: None: healthy actuators
    leaked: np.ndarray | None = None  #: (n,) inputs of gas leaked by the last command

    @property
    def n(self) -> int:
        return self.vented.shape[0]


def initial_state(n: int, t: float = 0.0, faults: PmaFaults | None = None) -> PmaState:
    """All four risers pressurised (after canopy inflation), no input used."""
    return PmaState(vented=np.zeros((n, 4), bool), c0=np.ones((n, 4)),
                    t0=np.full((n, 4), float(t)), inputs_used=np.zeros(n, np.int64),
                    deadline=np.full(n, np.inf), faults=faults,
                    leaked=None if faults is None else faults.leaked(float(t)))


def inputs_remaining(state: PmaState, params: PmaParams) -> np.ndarray:
    """Vents the gas left can still undo, (n,); -1 where the budget is not enforced."""
    if not params.enforce_budget:
        return np.full(state.n, -1, np.int64)
    if state.leaked is None:
        return np.maximum(params.gas_budget_inputs - state.inputs_used, 0)
    budget = np.floor(params.gas_budget_inputs - state.leaked).astype(np.int64)
    return np.maximum(budget - state.inputs_used, 0)


def _contraction(vented, c0, t0, t, params: PmaParams) -> np.ndarray:
    tau = np.where(vented, params.vent_time_constant_s, params.pressurise_time_constant_s)
    target = np.where(vented, 0.0, 1.0)
    return target + (c0 - target) * np.exp(-np.maximum(t - t0, 0.0) / tau)


def _expire_watchdog(state: PmaState, t, params: PmaParams) -> tuple[PmaState, np.ndarray]:
    """Re-pressurise, at their deadline, the drops whose watchdog expired before ``t``."""
    expired = (state.deadline < t) & state.vented.any(axis=1)
    if not expired.any():
        return state, expired
    dl = np.where(np.isfinite(state.deadline), state.deadline, 0.0)[:, None]
    c_dl = _contraction(state.vented, state.c0, state.t0, dl, params)
    changed = expired[:, None] & state.vented
    if state.faults is not None:
        changed &= ~state.faults.stuck(dl)
    return replace(state, vented=state.vented & ~changed,
                   c0=np.where(changed, c_dl, state.c0),
                   t0=np.where(changed, dl, state.t0),
                   deadline=np.where(expired, np.inf, state.deadline)), expired


def at_time(state: PmaState, params: PmaParams, t) -> tuple[np.ndarray, np.ndarray]:
    """Valve states (n, 4) and contractions (n, 4) at time ``t`` (s), watchdog included."""
    s, _ = _expire_watchdog(state, t, params)
    return s.vented, _contraction(s.vented, s.c0, s.t0, t, params)


@dataclass(frozen=True)
class Response:
    """The closed form of a :class:`PmaState` until its next valve change, arrays (4, n)
    (risers by row): ``c(t) = target + delta exp(-max(t - t0, 0) / tau)``, term by term
    :func:`at_time`'s numbers, valid up to ``first_deadline``, s, the earliest watchdog
    deadline of a drop with a vented riser (inf: none)."""

    target: np.ndarray
    delta: np.ndarray
    tau: np.ndarray
    t0: np.ndarray
    first_deadline: float

    def contraction(self, t) -> np.ndarray:
        """Contractions (..., 4, n) at times ``t`` (scalar, or an array (..., 1, 1))."""
        return self.target + self.delta * np.exp(-np.maximum(t - self.t0, 0.0) / self.tau)


def response(state: PmaState, params: PmaParams) -> Response:
    """The :class:`Response` of ``state``."""
    vented = state.vented.T
    tau = np.where(vented, params.vent_time_constant_s, params.pressurise_time_constant_s)
    target = np.where(vented, 0.0, 1.0)
    armed = state.deadline[state.vented.any(axis=1)]
    return Response(target, state.c0.T - target, tau, np.ascontiguousarray(state.t0.T),
                    float(armed.min()) if armed.size else math.inf)


def at_times(state: PmaState, params: PmaParams, times) -> tuple[np.ndarray, np.ndarray]:
    """:func:`at_time` at increasing times ``times`` (k,) at once, element for element the
    same numbers: valve states (n, 4) -- (k, n, 4) if a watchdog fires by the last time --
    and contractions (k, n, 4)."""
    times = np.asarray(times, dtype=float)
    if _expire_watchdog(state, times[-1], params)[1].any():      # a watchdog fires: one by one
        vented, contraction = zip(*(at_time(state, params, t) for t in times), strict=True)
        return np.stack(vented), np.stack(contraction)
    return state.vented, _contraction(state.vented, state.c0, state.t0, times[:, None, None],
                                      params)


def apply_command(state: PmaState, params: PmaParams, t: float, vent: np.ndarray,
                  timeout_s: np.ndarray | float = 0.0) -> tuple[PmaState, np.ndarray, np.ndarray]:
    """Apply valve commands at time ``t``.

    Parameters
    ----------
    state : PmaState
        State before the command.
    params : PmaParams
        Actuator parameters.
    t : float
        Command time, s (sim time).
    vent : ndarray of bool, (n, 4)
        Desired valve state per riser (True = vented).
    timeout_s : float or ndarray (n,)
        Watchdog: re-pressurise all risers at ``t + timeout_s`` unless a newer command comes;
        0 disables it. Must be finite and >= 0.

    Returns
    -------
    state : PmaState
        New state.
    status : ndarray of int, (n,)
        STATUS_OK, STATUS_REFUSED_NO_GAS (some vent refused: no gas to undo it) or
        STATUS_WATCHDOG (the previous command's watchdog had fired before this one).
    refused : ndarray of bool, (n, 4)
        Vents refused for lack of gas.
    """
    vent = np.asarray(vent, dtype=bool)
    if vent.shape != state.vented.shape:
        raise ValueError(f'vent command shape {vent.shape}; expected {state.vented.shape} '
                         '(drops x risers A-D)')
    timeout = np.broadcast_to(np.asarray(timeout_s, dtype=float), (state.n,))
    if not np.all(np.isfinite(timeout) & (timeout >= 0.0)):
        raise ValueError(f'timeout_s = {timeout_s!r}; allowed: finite, >= 0 s')
    state, fired = _expire_watchdog(state, t, params)
    faults = state.faults
    if faults is not None:                      # stuck valves keep their state; gas leaks
        vent = np.where(faults.stuck(t), state.vented, vent)
        state = replace(state, leaked=faults.leaked(t))
    new = vent & ~state.vented
    refused = np.zeros_like(new)
    if params.enforce_budget:
        room = inputs_remaining(state, params)
        rank = np.cumsum(new, axis=1)             # 1-based order of the new vents, riser order
        refused = new & (rank > room[:, None])
        new &= ~refused
    status = np.where(refused.any(axis=1), STATUS_REFUSED_NO_GAS,
                      np.where(fired, STATUS_WATCHDOG, STATUS_OK))
    # Every riser is re-referenced to t (c0 = c(t), t0 = t): physically neutral, and it makes
    # the state after a command exactly what an ActuatorState message carries, so the node
    # graph and the batch engine continue from bit-identical numbers.
    return PmaState(vented=vent & ~refused,
                    c0=_contraction(state.vented, state.c0, state.t0, t, params),
                    t0=np.full_like(state.t0, t),
                    inputs_used=state.inputs_used + new.sum(axis=1),
                    deadline=np.where(timeout > 0.0, quantise_time(t + timeout), np.inf),
                    faults=faults, leaked=state.leaked), status, refused


def quantise_time(t_s):
    """Round times (s) to whole nanoseconds, the resolution of a ROS time stamp."""
    return np.round(np.asarray(t_s, dtype=float) * 1e9) * 1e-9


def from_message(vented, contraction, t: float, inputs_used, deadline,
                 faults: PmaFaults | None = None) -> PmaState:
    """Rebuild the state right after a command at ``t`` from what ActuatorState carries (and
    the actuators' ``faults``, which the message does not carry)."""
    vented = np.asarray(vented, dtype=bool).reshape(-1, 4)
    return PmaState(vented=vented, c0=np.asarray(contraction, dtype=float).reshape(-1, 4),
                    t0=np.full(vented.shape, float(t)),
                    inputs_used=np.asarray(inputs_used, dtype=np.int64).reshape(-1),
                    deadline=np.asarray(deadline, dtype=float).reshape(-1), faults=faults,
                    leaked=None if faults is None else faults.leaked(float(t)))
