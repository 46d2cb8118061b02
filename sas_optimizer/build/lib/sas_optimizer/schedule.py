"""SAS designs of many flight conditions (the gain schedule), optionally in worker processes.

* :func:`design_all`: :func:`~sas_optimizer.sas_search.design_sas` for flight conditions of
  an aircraft (default the 15 of thesis Table VI) along the trajectory: each condition's
  local start is its predecessor's optimum (in the search variables, which transfer between
  conditions), with the global confirmation starts unless ``confirm=False``;
* :func:`design_conditions`: independent designs of given problems with the default seed of
  the service and of ``agas sas design`` (the studies use it);
* :func:`parallel_map`: the process pool both use (and the CLI).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .aircraft import Aircraft, load_jacc
from .problem import PaperPilotProblem, lookup
from .quantities import SchemaError
from .sas_search import SASResult, design_sas, gains_from_search_variables, search_variables

__all__ = ['TABLE_VI_FLIGHT_CONDITIONS', 'parallel_map', 'design_all', 'design_conditions']

#: Flight conditions of thesis Table VI (FC 14 is absent from every result table).
TABLE_VI_FLIGHT_CONDITIONS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 15, 16)


def parallel_map(fn: Callable, items: Iterable, workers: int = 1) -> list:
    """``[fn(x) for x in items]``, in ``workers`` processes when more than one (and more than
    one item); ``fn`` and the items must pickle."""
    items = list(items)
    if int(workers) <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    with ProcessPoolExecutor(max_workers=min(int(workers), len(items))) as pool:
        return list(pool.map(fn, items))


def _design(job) -> SASResult:
    problem, kwargs = job
    return design_sas(problem, **kwargs)


def _chain(jobs) -> list[SASResult]:
    """Designs along a stretch of the trajectory, each started from its predecessor's
    optimum."""
    out, prev = [], None
    for problem, kwargs in jobs:
        x0 = None
        if prev is not None and prev[1].success:
            x0 = gains_from_search_variables(problem.fc, search_variables(prev[0].fc,
                                                                          prev[1].gains))
        result = design_sas(problem, x0=x0, **kwargs)
        out.append(result)
        prev = (problem, result)
    return out


def design_all(aircraft: Aircraft | None = None, fcs=TABLE_VI_FLIGHT_CONDITIONS, *,
               workers: int = 1, confirm: bool = True, problem_kwargs: dict | None = None,
               **design_kwargs) -> list[SASResult]:
    """:func:`~sas_optimizer.sas_search.design_sas` for several flight conditions, along the
    trajectory.

    The conditions are cut into ``workers`` consecutive stretches (FC 1-8 and 9-16 with two
    workers), each designed in order with its predecessor's optimum as the local start.

    Parameters
    ----------
    aircraft : Aircraft, optional
        Default: the JACC aircraft.
    fcs : iterable of int or str
        Flight-condition ids in trajectory order (default: the 15 of Table VI).
    workers : int
        Worker processes (1 = in this process).
    confirm : bool
        Run the global confirmation starts (``n_starts`` 3 by default); False: the local
        start only (``n_starts`` 1), the fast design.
    problem_kwargs : dict, optional
        :class:`~sas_optimizer.problem.PaperPilotProblem` fields (``order``, ``omega_p``...).
    **design_kwargs
        Passed to ``design_sas`` (``n_starts``, ``fixed``, ``options``); ``rng`` may be an
        int seed (each condition gets ``default_rng([seed, index])``).

    Returns
    -------
    list of SASResult
        In the order of ``fcs``.

    Raises
    ------
    SchemaError
        (a ``ValueError``) On malformed arguments (unknown flight condition, bad options).
    """
    ac = load_jacc() if aircraft is None else aircraft
    pk = problem_kwargs or {}
    seed = design_kwargs.pop('rng', None)
    if isinstance(seed, np.random.Generator):
        raise SchemaError('rng', 'pass an int seed to design_all (one generator per '
                                 'condition)')
    design_kwargs.setdefault('n_starts', 3 if confirm else 1)
    jobs = []
    for k, fc_id in enumerate(fcs):
        kw = dict(design_kwargs)
        kw['rng'] = np.random.default_rng([0 if seed is None else int(seed), k])
        jobs.append((PaperPilotProblem(lookup(ac, fc_id), ac.systems, **pk), kw))
    n = max(1, min(int(workers), len(jobs)))
    cuts = np.linspace(0, len(jobs), n + 1).round().astype(int)
    stretches = [jobs[a:b] for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    return [r for part in parallel_map(_chain, stretches, n) for r in part]


def design_conditions(problems: list[PaperPilotProblem], workers: int = 1,
                      **kwargs) -> list[SASResult]:
    """``design_sas`` of each problem with ``default_rng(0)`` (as the service and ``agas sas
    design`` with the default seed), in ``workers`` processes."""
    return parallel_map(_design, [(p, dict(kwargs, rng=np.random.default_rng(0)))
                                  for p in problems], workers)
