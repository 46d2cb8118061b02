"""Sweeps: the config's drops flown over a grid of one or two factors, on common random numbers.

A config's ``sweep`` block (:class:`agas_guidance.schemas.Sweep`) names one or two factors and
their grids. Each cell of the grid is the config with the swept factors set to the cell's
values (a factor's distribution becomes that constant; a scenario field that value) and flies
the same drops: the same root seed, so drop i of every cell has the same seed and the same
draws of every other factor (common random numbers). Differences between cells are then the
swept factors' effects, not sampling noise.
"""
from __future__ import annotations

import copy
import csv
import itertools
import time
from collections.abc import Callable
from contextlib import nullcontext
from pathlib import Path

from .config import MonteCarloConfig, MonteCarloError, config_from_dict
from .runner import run_montecarlo
from .statistics import miss_statistics
from .store import StudyStore, check_store


def _set(doc: dict, factor: str, value) -> None:
    """Set a swept factor in a config mapping (a factor, ``wind.<sub>``, ``scenario.<f>``)."""
    if factor.startswith('scenario.'):
        path = ['scenario', *factor.split('.')[1:]]
    elif factor.startswith('wind.'):
        path = ['factors', 'wind', factor[len('wind.'):]]
    else:
        path = ['factors', factor]
    node = doc
    for key in path[:-1]:
        node = node.setdefault(key, {})
    node[path[-1]] = value


def sweep_cells(config: MonteCarloConfig) -> list[tuple[dict, MonteCarloConfig]]:
    """``(values, config)`` of every cell, the first factor varying slowest; each cell's
    config validated (a value outside its factor's range: :class:`MonteCarloError` naming
    the cell and the field)."""
    if not config.sweep:
        raise MonteCarloError('sweep: the config has no sweep block (sweep.factors)')
    base = config.to_doc()
    del base['sweep']
    names = [name for name, _ in config.sweep]
    cells = []
    for combo in itertools.product(*(values for _, values in config.sweep)):
        doc = copy.deepcopy(base)
        for name, value in zip(names, combo, strict=True):
            _set(doc, name, value)
        label = ', '.join(f'{n} = {v!r}' for n, v in zip(names, combo, strict=True))
        try:
            cells.append((dict(zip(names, combo, strict=True)), config_from_dict(doc)))
        except MonteCarloError as exc:
            raise MonteCarloError(f'sweep cell {label}: {exc}') from None
    return cells


def cell_directory(out: str | Path, k: int) -> Path:
    return Path(out) / f'cell_{k:03d}'


def run_sweep(config: MonteCarloConfig, workers: int = 1, chunk_size: int | None = None,
              progress: Callable[[int], None] | None = None, scheduler: str | None = None,
              out: str | Path | None = None, resume: bool = False) -> dict:
    """Fly every cell (:func:`sweep_cells`) with :func:`run_montecarlo` and return the table:
    ``{'name', 'runs', 'seed', 'factors', 'grid', 'cells': [{'values', 'runs', 'cep_m',
    'mean_miss_m', ..., 'mean_inputs', 'max_inputs', 'frac_over_budget'}], 'wall_s'}``.
    ``out``: each cell's rows streamed into ``out/cell_<k>/`` (:class:`StudyStore`; with
    ``resume`` the written cells and drops are kept). ``progress``: drops landed over all
    cells. A Dask ``scheduler`` is opened once for every cell."""
    t0 = time.perf_counter()
    cells = sweep_cells(config)
    if out is not None:
        for k, (_, cell) in enumerate(cells):                # refuse before writing anything
            directory = cell_directory(out, k)
            check_store(directory, cell, resume and (directory / 'study.json').exists())
    rows = []
    backend = None
    if isinstance(scheduler, str):
        from .dask_backend import DaskBackend
        backend = DaskBackend(scheduler)
    with backend or nullcontext():
        for k, (values, cell) in enumerate(cells):
            store = None
            if out is not None:
                directory = cell_directory(out, k)
                store = StudyStore(directory, cell, resume and (directory / 'study.json').exists())
            offset = k * config.runs
            r = run_montecarlo(cell, workers, chunk_size,
                               None if progress is None else (lambda n, o=offset: progress(o + n)),
                               scheduler=backend or scheduler,
                               store=store)
            rows.append({'values': values, **miss_statistics(
                r.miss_m, r.control_inputs, cell.base.gas_budget_inputs),
                'mean_flight_time_s': float(r.flight_time_s.mean())})
    return {'name': config.name, 'runs': config.runs, 'seed': config.seed,
            'factors': [name for name, _ in config.sweep],
            'grid': [list(values) for _, values in config.sweep], 'cells': rows,
            'wall_s': round(time.perf_counter() - t0, 3)}


SWEEP_COLUMNS = ('runs', 'cep_m', 'mean_miss_m', 'p90_miss_m', 'p95_miss_m', 'max_miss_m',
                 'mean_inputs', 'max_inputs', 'frac_over_budget', 'mean_flight_time_s')


def write_sweep_csv(table: dict, path: str | Path) -> Path:
    """One row per cell: the swept factors' values, then :data:`SWEEP_COLUMNS`."""
    path = Path(path)
    with path.open('w', newline='', encoding='utf-8') as fh:
        w = csv.writer(fh)
        w.writerow([*table['factors'], *SWEEP_COLUMNS])
        for row in table['cells']:
            w.writerow([*(row['values'][f] for f in table['factors']),
                        *(row[c] for c in SWEEP_COLUMNS)])
    return path
