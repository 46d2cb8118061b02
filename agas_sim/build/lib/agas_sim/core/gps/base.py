"""What every GPS error model shares: units, the paper's axis convention, the error record,
the per-axis parameter type, block-buffered generation (``step``/``run``) and the zero-error
model. See :mod:`agas_sim.core.gps` for the models and their determinism."""
from __future__ import annotations

from typing import Annotated, NamedTuple

import numpy as np
from pydantic import BeforeValidator, Field

from ..schema_tools import check_value
from ..streams import as_generators

#: One international foot, m (the paper states its statistics in feet).
FT_M = 0.3048

#: Default output sample interval of every model, s: the 1 Hz fix rate of commercial
#: receivers of the paper's time (and of the project's ``gps_node``).
DEFAULT_DT_S = 1.0


#: The paper states its GPS statistics per x, y, z axis of its simulation frame: flat
#: Earth, z down (paper Fig. 8), compass zero along +x (paper Fig. 7, ``agas.md`` §1.3
#: "Mapping"), i.e. x north, y east, z down (NED). RECONSTRUCTION (the paper does not
#: name the directions). ENU component i is paper axis ``PAPER_AXIS_OF_ENU[i]``
#: (E <- y, N <- x, U <- z); signs do not matter for these zero-mean models.
PAPER_AXIS_OF_ENU = (1, 0, 2)


_PER_AXIS = 'a number >= 0 for every axis, or 3 numbers (E, N, U) >= 0'


def _per_axis(value):
    """A number for every axis, or the 3 numbers (E, N, U), as a tuple of 3."""
    value = np.asarray(value).tolist() if isinstance(value, np.ndarray) else value
    if isinstance(value, (list, tuple)):
        if len(value) != 3:
            raise ValueError(f'must be {_PER_AXIS}')
        return tuple(value)
    return (value, value, value)


#: Per-axis value: a number for every axis or 3 numbers (E, N, U), each >= 0.
PerAxis = Annotated[tuple[Annotated[float, Field(ge=0.0)], Annotated[float, Field(ge=0.0)],
                          Annotated[float, Field(ge=0.0)]], BeforeValidator(_per_axis)]


def per_axis_field(default, description: str, unit: str):
    """A model field of per-axis values, described and ranged for the messages."""
    return Field(default, description=f'{description} [{unit}]',
                 json_schema_extra={'unit': unit, 'allowed': f'{_PER_AXIS} {unit}'})


class GpsError(NamedTuple):
    """GPS errors of one epoch (``(n, 3)``) or of a run (``(n_steps, n, 3)``).

    Attributes
    ----------
    position : numpy.ndarray
        Position error (measured - true), ENU, m.
    velocity : numpy.ndarray
        Ground-velocity error (measured - true), ENU, m/s.
    """

    position: np.ndarray
    velocity: np.ndarray


def check_dt(dt):
    """The output interval ``dt`` of a model, s (> 0)."""
    return check_value('dt', dt, Annotated[float, Field(gt=0.0)], ValueError)


class BufferedGpsModel:
    """Common machinery: per-drop normal draws, output buffer, ``step``/``run``."""

    kind = ''
    #: Target number of random numbers drawn per block and model (memory bound). The block
    #: length never changes the values produced (see :mod:`agas_sim.core.gps`).
    block_elements = 1 << 21

    def __init__(self, gens, dt):
        self._gens = gens
        self.n = len(gens)
        self.dt = dt
        self.steps_taken = 0
        self._buf_pos = np.zeros((0, self.n, 3))
        self._buf_vel = np.zeros((0, self.n, 3))
        self._i = 0

    def _normals(self, rows, width, gens=None):
        """``(n, rows, width)`` standard normals, drop i from its own generator."""
        gens = self._gens if gens is None else gens
        return np.stack([g.standard_normal((rows, width)) for g in gens])

    def _velocity_generators(self):
        """One child generator per drop for the velocity noise (``Generator.spawn``).

        Keeps the position stream independent of the velocity noise and, for the SA
        model, of the output interval. Spawning advances the parent's
        ``SeedSequence`` spawn counter, not its random stream.
        """
        try:
            return [g.spawn(1)[0] for g in self._gens]
        except (TypeError, AttributeError):
            raise ValueError('rngs must be generators created from a SeedSequence '
                             '(e.g. agas_sim.core.streams.stream or '
                             'numpy.random.default_rng), so that a velocity child '
                             'stream can be spawned') from None

    def _generate(self):
        """Return ``(position, velocity)`` of the next block of epochs, ``(s, n, 3)``, s >= 1."""
        raise NotImplementedError

    def _refill(self):
        pos, vel = self._generate()
        self._buf_pos, self._buf_vel, self._i = pos, vel, 0

    def step(self) -> GpsError:
        """Errors of the next epoch.

        The k-th call (k = 0, 1, ...) returns the errors at time ``k * dt``.

        Returns
        -------
        GpsError
            ``position`` (n, 3) m and ``velocity`` (n, 3) m/s, ENU.
        """
        if self._i >= self._buf_pos.shape[0]:
            self._refill()
        i = self._i
        self._i += 1
        self.steps_taken += 1
        return GpsError(self._buf_pos[i].copy(), self._buf_vel[i].copy())

    def run(self, n_steps) -> GpsError:
        """Errors of the next ``n_steps`` epochs at once (same stream as repeated ``step``).

        Parameters
        ----------
        n_steps : int
            Number of epochs (>= 0).

        Returns
        -------
        GpsError
            ``position`` (n_steps, n, 3) m and ``velocity`` (n_steps, n, 3) m/s, ENU.
        """
        n_steps = int(n_steps)
        if n_steps < 0:
            raise ValueError(f'n_steps must be >= 0, got {n_steps}')
        pos_parts, vel_parts, need = [], [], n_steps
        while need > 0:
            if self._i >= self._buf_pos.shape[0]:
                self._refill()
            take = min(need, self._buf_pos.shape[0] - self._i)
            pos_parts.append(self._buf_pos[self._i:self._i + take])
            vel_parts.append(self._buf_vel[self._i:self._i + take])
            self._i += take
            need -= take
        self.steps_taken += n_steps
        if not pos_parts:
            empty = np.zeros((0, self.n, 3))
            return GpsError(empty, empty.copy())
        return GpsError(np.concatenate(pos_parts), np.concatenate(vel_parts))

    def __repr__(self):
        return f'{type(self).__name__}(n={self.n}, dt={self.dt})'


class PerfectGpsModel(BufferedGpsModel):
    """Zero-error GPS model (for tests); draws no random numbers.

    Parameters
    ----------
    rngs : numpy.random.Generator, sequence of them, or None
        Only the count is used (``n``); ``None`` with ``n``.
    dt : float
        Output interval, s.
    n : int, optional
        Number of drops when ``rngs`` is None (default 1).
    """

    kind = 'perfect'

    def __init__(self, rngs=None, dt=DEFAULT_DT_S, n=None):
        if rngs is None:
            count = 1 if n is None else int(n)
            if count < 1:
                raise ValueError(f'n must be >= 1, got {n}')
            gens = [None] * count
        else:
            gens = as_generators(rngs)
            if n is not None and int(n) != len(gens):
                raise ValueError(f'n={n} does not match len(rngs)={len(gens)}')
        super().__init__(gens, check_dt(dt))
        self.correlation_time_s = np.zeros(3)

    position_sigma_m = property(lambda self: np.zeros(3),
                                doc='Nominal position-error sigma per ENU axis, m: zeros.')
    velocity_sigma_mps = property(lambda self: np.zeros(3),
                                  doc='Nominal velocity-error sigma per ENU axis, m/s: zeros.')

    def _generate(self):
        steps = 1024
        z = np.zeros((steps, self.n, 3))
        return z, z.copy()
