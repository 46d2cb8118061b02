"""Closed-loop pilot-vehicle models of Pitch Paper Pilot (thesis ch. IV, App. A, B, D).

Each builder returns a :class:`ClosedLoopModel`: ż = A z + B v, with v zero-mean
white noise of (two-sided) intensities ``noise_intensity``, and linear output maps
y = c z for the signals the analysis needs (no noise feeds through to an output).

========  ===================================================================  =========
order     states                                                               thesis
========  ===================================================================  =========
5         θ, q, w, x_d, θc  (original pilot: gain, lead, delay; airframe only) p. 8
9         θ, q, β, w, δe, y1, y2, θc, δr                                       eq. 21
13        9th + ξ1, ξ2, r = ξ̇1, s = ξ̇2 (two bending modes)                     eq. 21
14        13th + δpf (first-order pre-filter on the pilot output, ωp)          App. D
========  ===================================================================  =========

Noise inputs: ``command`` η (θ̇c = −b θc + b η, eq. 56), ``remnant`` ν
(δ̇r = −ωr δr + ωr ν, eq. 62; intensity 2/ωr gives unit remnant variance, the
analysis rescales it by eqs. 4-8), ``q_noise`` and ``nz_noise`` (sensor noises,
eqs. 15-16).  All quantities in rad, rad/s, ft, ft/s, g.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Mapping

import numpy as np

from .quantities import (KDELTA, KN, KQ, PILOT_GAIN, PILOT_LEAD, PREFILTER_OMEGA, Quantity,
                         SchemaError, check_fields)
from .aircraft import AircraftSystems, FlightCondition
from .pilot import NEW_PILOT, ORIGINAL_PILOT, PilotModel
from .rating import COMMAND_BREAK_FREQUENCY, COMMAND_RMS

__all__ = [
    'GRAVITY', 'PREFILTER_BREAK_FREQUENCY', 'ORDERS', 'SASGains', 'GAIN_NAMES', 'CommandModel',
    'DEFAULT_COMMAND',
    'ClosedLoopModel', 'closed_loop', 'closed_loop_9', 'closed_loop_13', 'closed_loop_14',
    'original_loop', 'STATES_9', 'STATES_13', 'STATES_14', 'STATES_ORIGINAL',
]

#: g, ft/s^2 (standard gravity); n_z is in g.
GRAVITY = 32.174
#: ωp, rad/s: pre-filter break frequency of the 14th-order model [seed, ch. IV, App. D].
PREFILTER_BREAK_FREQUENCY = 5.0
#: Model orders (state dimensions) the builders know.
ORDERS = (5, 9, 13, 14)

STATES_9 = ('theta', 'q', 'beta', 'w', 'delta_e', 'y1', 'y2', 'theta_c', 'delta_r')
STATES_13 = STATES_9 + ('xi1', 'xi2', 'r', 's')
STATES_14 = STATES_13 + ('delta_pf',)
STATES_ORIGINAL = ('theta', 'q', 'w', 'x_d', 'theta_c')
NOISES = ('command', 'remnant', 'q_noise', 'nz_noise')
_NEW_PILOT_ORDER = Quantity('Order', 'model order of the thesis pilot model',
                            choices=(9, 13, 14))


@dataclass(frozen=True)
class SASGains:
    """Stability-augmentation feedback gains (thesis eqs. 40-45).

    δs = Kδ δe + Kq qf + Kn nzf, subtracted from the pilot command at the servo.

    Parameters
    ----------
    Kq : float
        Pitch-rate gain, s (rad per rad/s).
    Kn : float
        Normal-acceleration gain, rad/g.
    Kdelta : float
        Elevator-position gain, dimensionless.
    """

    Kq: Annotated[float, KQ] = 0.0
    Kn: Annotated[float, KN] = 0.0
    Kdelta: Annotated[float, KDELTA] = 0.0

    def __post_init__(self):
        check_fields(self, 'gains')

    def to_dict(self) -> dict[str, float]:
        """Gains as a plain dict (``Kq``, ``Kn``, ``Kdelta``)."""
        return {'Kq': float(self.Kq), 'Kn': float(self.Kn), 'Kdelta': float(self.Kdelta)}


#: Names of the SAS gains (the :class:`SASGains` fields).
GAIN_NAMES = ('Kq', 'Kn', 'Kdelta')


@dataclass(frozen=True)
class CommandModel:
    """Pitch command: first-order filtered white noise, θ̇c = −b θc + b η (eqs. 55-56).

    Parameters
    ----------
    break_frequency : float
        b, rad/s.
    rms : float
        Standard deviation of θc, rad (sets the intensity of η: 2 rms²/b).
    """

    break_frequency: Annotated[float, Quantity(
        'CommandFrequency', 'pitch-command filter break frequency b', 'rad/s', gt=0.0)]
    rms: Annotated[float, Quantity('CommandRms', 'rms of the pitch command', 'rad', gt=0.0)]

    def __post_init__(self):
        check_fields(self, 'command')

    @property
    def intensity(self) -> float:
        """Intensity of η, rad² s, giving Var(θc) = rms²."""
        return 2.0 * self.rms ** 2 / self.break_frequency


#: The pitch command of the tracking task (b and rms are reconstructed, see rating.py).
DEFAULT_COMMAND = CommandModel(COMMAND_BREAK_FREQUENCY, COMMAND_RMS)


@dataclass(frozen=True, eq=False)
class ClosedLoopModel:
    """A closed pilot-vehicle loop: ż = A z + B v, outputs y = c z.

    Attributes
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    noise_intensity : ndarray, shape (m,)
        Two-sided intensity of each white input (the ``remnant`` entry gives unit
        remnant variance; see :func:`sas_optimizer.analysis.covariance`).
    state_names, noise_names : tuple of str
    outputs : mapping of str to ndarray, shape (n,)
        ``theta``, ``q``, ``theta_c``, ``error`` (θc − θ) always; for orders 9-14 also
        ``stick`` (δp = δp' + δr), ``pilot_output`` (δp'), ``delta_e``, ``delta_e_rate``,
        ``nz`` (c.g., g), ``alpha``, ``beta``, ``q_indicated``, ``nz_indicated``
        (noise-free sensor signals), ``remnant``.
    order : int
    remnant_ratio : float
        σr²/σs² to impose (0: the remnant input is off).
    Kp, TL : float
        Pilot gain and lead the model was built with.
    gains : SASGains
    """

    A: np.ndarray
    B: np.ndarray
    noise_intensity: np.ndarray
    state_names: tuple[str, ...]
    noise_names: tuple[str, ...]
    outputs: Mapping[str, np.ndarray]
    order: int
    remnant_ratio: float
    Kp: float
    TL: float
    gains: SASGains = field(default_factory=SASGains)

    def state_index(self, name: str) -> int:
        """Index of a state by name."""
        return self.state_names.index(name)

    def output(self, name: str) -> np.ndarray:
        """Output row vector by name (KeyError lists the available outputs)."""
        try:
            return self.outputs[name]
        except KeyError:
            raise KeyError(f'no output {name!r}; available {sorted(self.outputs)}') from None


def _unit(n: int, i: int) -> np.ndarray:
    e = np.zeros(n)
    e[i] = 1.0
    return e


def _check_pilot_gains(Kp: float, TL: float) -> None:
    PILOT_GAIN.check(Kp, 'Kp')
    PILOT_LEAD.check(TL, 'TL')


def closed_loop(fc: FlightCondition, systems: AircraftSystems, Kp: float, TL: float,
                gains: SASGains | None = None, *, order: int = 9,
                pilot: PilotModel = NEW_PILOT, command: CommandModel = DEFAULT_COMMAND,
                omega_p: float = PREFILTER_BREAK_FREQUENCY) -> ClosedLoopModel:
    """Closed loop of the thesis pilot model, airframe, servo and SAS (orders 9, 13, 14).

    Equations (thesis App. A, B, D; states as in eq. 21)::

        θ̇ = q;  q̇ = Mw w + Mq q + Mδ δe;  ẇ = Zw w + U0 q + Zδ' δe          (22, 27, 28)
        n_z = −(Zw w + Zδ' δe)/g                                                (29)
        ξ̈j + 2ζj ωj ξ̇j + ωj² ξj = Ψ δe,  Ψ = −4 U0 Zδ                     (35-39, 13th)
        qi = q − λ1 ξ̇1 − λ2 ξ̇2 + qn;  nzi = n_z + (Lz q̇ + φ1 ξ̈1 + φ2 ξ̈2)/g + nzn  (31-32)
        β̇ = −ωf β + ωf (Kq qi + Kn nzi)                                        (43-45)
        σ = (y2 + Kp TL θc)/TI;  ẏ2 = −Kp TL q + Kp (θc − θ) − σ              (52-54)
        ẏ1 = −(2/τ) y1 + (4/τ) σ;  δp' = y1 − σ;  δp = δp' + δr             (47-49, 58)
        δ̇pf = −ωp δpf + ωp δp                                             (66-71, 14th)
        δ̇e = ωa (−(1 + Kδ) δe − β + u),  u = δp (9th, 13th) or δpf (14th)   (57-65, 74)
        δ̇r = −ωr δr + ωr ν;  θ̇c = −b θc + b η                              (61-62, 55-56)

    The pilot block reproduces Kp (TL s + 1)/(TI s + 1) · (−s + 2/τ)/(s + 2/τ) from
    ε = θc − θ to δp'.

    Parameters
    ----------
    fc : FlightCondition
    systems : AircraftSystems
        Needs ``actuator`` and ``sensors``; ``bending`` for orders 13 and 14.
    Kp : float
        Pilot gain, rad/rad (its sign must match Mδ's for a stabilising pilot).
    TL : float
        Pilot lead, s, >= 0.
    gains : SASGains, optional
        Default: SAS off.
    order : {9, 13, 14}
    pilot : PilotModel
        Structure ``'new'``.
    command : CommandModel
        Default :data:`DEFAULT_COMMAND` (b = 0.2 rad/s, rms 0.0316 rad, reconstructed).
    omega_p : float
        Pre-filter break frequency ωp, rad/s (order 14 only).

    Returns
    -------
    ClosedLoopModel

    Raises
    ------
    ValueError
        On a malformed argument (the message names it).
    """
    gains = SASGains() if gains is None else gains
    _NEW_PILOT_ORDER.check(order, 'order')
    if pilot.structure != 'new':
        raise SchemaError('pilot', "closed_loop needs structure 'new'; use original_loop")
    _check_pilot_gains(Kp, TL)
    if systems.actuator is None or systems.sensors is None:
        raise SchemaError('systems', 'the actuator and sensors sections are required')
    if order >= 13 and systems.bending is None:
        raise SchemaError('systems.bending', f'required for order {order}')
    wp = PREFILTER_OMEGA.check(omega_p, 'omega_p')
    names = {9: STATES_9, 13: STATES_13, 14: STATES_14}[order]
    n = len(names)
    ix = {name: i for i, name in enumerate(names)}
    e = {name: _unit(n, i) for name, i in ix.items()}
    A = np.zeros((n, n))
    B = np.zeros((n, len(NOISES)))
    act, sen = systems.actuator, systems.sensors
    U0, g = fc.U0, GRAVITY

    # airframe (eqs. 22, 27, 28)
    A[ix['theta'], ix['q']] = 1.0
    A[ix['q']] = fc.M_w * e['w'] + fc.M_q * e['q'] + fc.M_delta * e['delta_e']
    A[ix['w']] = fc.Z_w * e['w'] + U0 * e['q'] + fc.Z_delta_prime * e['delta_e']
    nz = -(fc.Z_w * e['w'] + fc.Z_delta_prime * e['delta_e']) / g
    q_ind = e['q'].copy()
    nz_ind = nz + sen.L_z * A[ix['q']] / g

    # bending modes (eqs. 35-39) and their pick-up by the sensors (eqs. 31-32)
    if order >= 13:
        psi = systems.bending.psi_coefficient * U0 * fc.Z_delta
        for mode, xi, rate in zip(systems.bending.modes[:2], ('xi1', 'xi2'), ('r', 's'),
                                  strict=False):
            A[ix[xi], ix[rate]] = 1.0
            A[ix[rate]] = (-2.0 * mode.zeta * mode.omega * e[rate]
                           - mode.omega ** 2 * e[xi] + psi * e['delta_e'])
            q_ind = q_ind - mode.q_slope * e[rate]
            nz_ind = nz_ind + mode.nz_displacement * A[ix[rate]] / g

    # SAS filter state β = Kq qf + Kn nzf (eqs. 33-34, 42-45)
    wf = sen.filter_omega
    A[ix['beta']] = -wf * e['beta'] + wf * (gains.Kq * q_ind + gains.Kn * nz_ind)
    B[ix['beta'], NOISES.index('q_noise')] = wf * gains.Kq
    B[ix['beta'], NOISES.index('nz_noise')] = wf * gains.Kn

    # pilot: lag-lead (eqs. 50-54) and Padé delay (eqs. 46-49, 63)
    sigma = (e['y2'] + Kp * TL * e['theta_c']) / pilot.TI
    A[ix['y2']] = -Kp * TL * e['q'] + Kp * (e['theta_c'] - e['theta']) - sigma
    A[ix['y1']] = -(2.0 / pilot.tau) * e['y1'] + (4.0 / pilot.tau) * sigma
    pilot_output = e['y1'] - sigma
    stick = pilot_output + e['delta_r']

    # remnant (eqs. 61-62) and command (eqs. 55-56)
    A[ix['delta_r'], ix['delta_r']] = -pilot.remnant_omega
    B[ix['delta_r'], NOISES.index('remnant')] = pilot.remnant_omega
    A[ix['theta_c'], ix['theta_c']] = -command.break_frequency
    B[ix['theta_c'], NOISES.index('command')] = command.break_frequency

    # pre-filter (App. D) and servo (eqs. 57-60, 65, 74)
    servo_in = stick
    if order == 14:
        A[ix['delta_pf']] = -wp * e['delta_pf'] + wp * stick
        servo_in = e['delta_pf']
    A[ix['delta_e']] = act.omega * (-(1.0 + gains.Kdelta) * e['delta_e'] - e['beta'] + servo_in)

    outputs = {
        'theta': e['theta'], 'q': e['q'], 'theta_c': e['theta_c'],
        'error': e['theta_c'] - e['theta'], 'stick': stick, 'pilot_output': pilot_output,
        'delta_e': e['delta_e'], 'delta_e_rate': A[ix['delta_e']].copy(), 'nz': nz,
        'alpha': e['w'] / U0, 'beta': e['beta'], 'q_indicated': q_ind,
        'nz_indicated': nz_ind, 'remnant': e['delta_r'],
    }
    if order == 14:
        outputs['prefilter'] = e['delta_pf']
    intensity = np.array([command.intensity, 2.0 / pilot.remnant_omega, sen.q_noise,
                          sen.nz_noise])
    return ClosedLoopModel(A=A, B=B, noise_intensity=intensity, state_names=names,
                           noise_names=NOISES, outputs=outputs, order=order,
                           remnant_ratio=pilot.remnant_ratio, Kp=float(Kp), TL=float(TL),
                           gains=gains)


def closed_loop_9(fc: FlightCondition, systems: AircraftSystems, Kp: float, TL: float,
                  gains: SASGains | None = None, **kwargs) -> ClosedLoopModel:
    """9th-order rigid closed loop (thesis eq. 21, Fig. 8); see :func:`closed_loop`."""
    return closed_loop(fc, systems, Kp, TL, gains, order=9, **kwargs)


def closed_loop_13(fc: FlightCondition, systems: AircraftSystems, Kp: float, TL: float,
                   gains: SASGains | None = None, **kwargs) -> ClosedLoopModel:
    """13th-order closed loop with two bending modes (eq. 21, Fig. 9); see :func:`closed_loop`."""
    return closed_loop(fc, systems, Kp, TL, gains, order=13, **kwargs)


def closed_loop_14(fc: FlightCondition, systems: AircraftSystems, Kp: float, TL: float,
                   gains: SASGains | None = None, *,
                   omega_p: float = PREFILTER_BREAK_FREQUENCY, **kwargs) -> ClosedLoopModel:
    """14th-order closed loop with the pilot pre-filter (App. D); see :func:`closed_loop`."""
    return closed_loop(fc, systems, Kp, TL, gains, order=14, omega_p=omega_p, **kwargs)


def original_loop(fc: FlightCondition, Kp: float, TL: float, *,
                  command: CommandModel = DEFAULT_COMMAND,
                  pilot: PilotModel = ORIGINAL_PILOT) -> ClosedLoopModel:
    """Original Pitch Paper Pilot loop: pilot Kp (TL s + 1) e^{−τs} on the bare airframe.

    Used for the F-8 cases of thesis Table II (column b).  No servo, no SAS, no lag,
    no remnant (thesis p. 8; Anderson, Connors & Dillow 1970)::

        u = Kp (ε + TL ε̇),  ε = θc − θ,  ε̇ = θ̇c − q = −b θc + b η − q
        ẋ_d = −(2/τ) x_d + (4/τ) u,  δe = x_d − u          (δe/u = (−s + 2/τ)/(s + 2/τ))
        θ̇ = q;  q̇ = Mw w + Mq q + Mδ δe;  ẇ = Zw w + U0 q + Zδ' δe;  θ̇c = −b θc + b η

    The lead acts on θ̇c, so η enters every state (B depends on Kp TL); θ and θc,
    the signals of the rating, stay finite-variance.

    Parameters
    ----------
    fc : FlightCondition
    Kp : float
        Pilot gain, rad/rad.
    TL : float
        Lead, s, >= 0.
    command : CommandModel
        Default :data:`DEFAULT_COMMAND`.
    pilot : PilotModel
        Structure ``'original'`` (default delay 0.42 s, reconstructed).

    Returns
    -------
    ClosedLoopModel
        order 5, states ``STATES_ORIGINAL``, single noise ``command``; outputs ``theta``,
        ``q``, ``theta_c``, ``error``, ``alpha``.
    """
    if pilot.structure != 'original':
        raise SchemaError('pilot', "original_loop needs structure 'original'")
    _check_pilot_gains(Kp, TL)
    n = len(STATES_ORIGINAL)
    th, q, w, xd, tc = range(n)
    e = np.eye(n)
    b = command.break_frequency
    a = 2.0 / pilot.tau
    u = Kp * (e[tc] - e[th]) + Kp * TL * (-b * e[tc] - e[q])
    u_noise = Kp * TL * b
    de, de_noise = e[xd] - u, -u_noise
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    A[th, q] = 1.0
    A[q] = fc.M_w * e[w] + fc.M_q * e[q] + fc.M_delta * de
    B[q, 0] = fc.M_delta * de_noise
    A[w] = fc.Z_w * e[w] + fc.U0 * e[q] + fc.Z_delta_prime * de
    B[w, 0] = fc.Z_delta_prime * de_noise
    A[xd] = -a * e[xd] + 2.0 * a * u
    B[xd, 0] = 2.0 * a * u_noise
    A[tc, tc] = -b
    B[tc, 0] = b
    outputs = {'theta': e[th], 'q': e[q], 'theta_c': e[tc], 'error': e[tc] - e[th],
               'alpha': e[w] / fc.U0}
    return ClosedLoopModel(A=A, B=B, noise_intensity=np.array([command.intensity]),
                           state_names=STATES_ORIGINAL, noise_names=('command',),
                           outputs=outputs, order=5, remnant_ratio=0.0, Kp=float(Kp),
                           TL=float(TL))
