"""Named, seeded random streams: one independent generator per (scenario seed, purpose).

Every random draw in AGAS comes from a generator made here, so a scenario seed fixes a drop
completely whichever shell runs it (node graph or batch engine) and however many drops are
batched together. Streams are derived with :class:`numpy.random.SeedSequence` spawn keys
(the NumPy-recommended way to get independent streams from one seed).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: Purpose of each stream -> spawn key. Append new purposes; never renumber (that would
#: change every recorded drop).
STREAMS = {
    'scenario': 0,   # per-drop draws of the scenario itself (turn rate, compass bias)
    'gps': 1,        # GPS error model innovations
    'compass': 2,    # compass dynamic error
    'montecarlo': 3,  # Monte Carlo factor draws of a drop (agas_guidance.montecarlo)
    'wind': 4,       # Monte Carlo synthetic wind-pair noise
    'turbulence': 5,  # Dryden turbulence innovations (agas_sim.core.turbulence)
    'faults': 6,     # Monte Carlo fault draws of a drop (kind, riser, values)
}


def stream(seed: int, purpose: str) -> np.random.Generator:
    """Return the generator for ``purpose`` of the drop seeded with ``seed``.

    Parameters
    ----------
    seed : int
        Scenario seed, a non-negative integer.
    purpose : str
        One of :data:`STREAMS`.
    """
    if purpose not in STREAMS:
        raise ValueError(f"random stream '{purpose}' unknown; allowed: {sorted(STREAMS)}")
    if int(seed) < 0:
        raise ValueError(f'seed must be a non-negative integer, got {seed}')
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(STREAMS[purpose],)))


def streams(seeds: Sequence[int], purpose: str) -> list[np.random.Generator]:
    """Return one generator per drop seed for ``purpose`` (see :func:`stream`)."""
    return [stream(s, purpose) for s in seeds]


def as_generators(rngs) -> list[np.random.Generator]:
    """The per-drop generators of a model: one generator, or a sequence of distinct ones
    (one per drop); ``ValueError`` otherwise."""
    if isinstance(rngs, np.random.Generator):
        return [rngs]
    if isinstance(rngs, (str, bytes)) or not isinstance(rngs, Sequence):
        raise ValueError('rngs must be a numpy.random.Generator or a sequence of them '
                         f'(one per drop), got {type(rngs).__name__}')
    gens = list(rngs)
    if not gens or not all(isinstance(g, np.random.Generator) for g in gens):
        raise ValueError('rngs must be a non-empty sequence of numpy.random.Generator '
                         '(one per drop)')
    if len({id(g) for g in gens}) != len(gens):
        raise ValueError('rngs must hold distinct generators, one per drop')
    return gens
