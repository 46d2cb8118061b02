"""Streamed, resumable results: the per-drop rows of a study in Parquet files under a directory.

Layout of a study directory::

    study.json              the study's identity: results schema, config (with runs and
                            seed), written first
    parts/part-0000000.parquet   one file per finished chunk (a contiguous range of drops),
                            each written to a temporary name and renamed, so a file is
                            either complete or absent whatever interrupts the run
    drops.parquet           when every drop is in: all rows in drop order (one row group per
                            part), the parts removed

Every Parquet file carries the same identity in its schema metadata (key
``agas.montecarlo``), so ``drops.parquet`` alone says which study made it. A resumed study
flies only the drops no part holds yet; since a drop depends on its seed alone, the final file
equals the uninterrupted run's, row for row. Memory: one chunk at a time while writing and
consolidating; reading back loads the columns (a few dozen bytes per drop).
"""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

from .config import MonteCarloConfig, MonteCarloError, config_from_dict
from .drops import VALUE_COLUMNS
from .runner import MonteCarloResult

RESULTS_SCHEMA = 'agas.montecarlo-results/1'
DROPS_FILE = 'drops.parquet'
STUDY_FILE = 'study.json'
PARTS_DIR = 'parts'
METADATA_KEY = b'agas.montecarlo'

#: Columns of a Parquet row, in order (``index``: the drop index; ``seed``: its scenario seed).
PARQUET_COLUMNS = ('index', 'seed', 'gps_model', *VALUE_COLUMNS, 'forecast_error_mps',
                   'impact_east_m', 'impact_north_m', 'impact_up_m', 'miss_m',
                   'control_inputs', 'flight_time_s', 'fault_kind')


def _schema():
    import pyarrow as pa
    types = {'index': pa.int64(), 'seed': pa.uint64(), 'gps_model': pa.string(),
             'control_inputs': pa.int64(), 'fault_kind': pa.int64()}
    return pa.schema([(c, types.get(c, pa.float64())) for c in PARQUET_COLUMNS])


def identity(config: MonteCarloConfig) -> dict:
    """What makes a study: the results schema and the config (runs and seed included)."""
    return json.loads(json.dumps({'schema': RESULTS_SCHEMA, 'config': config.to_doc()}))


def _first_difference(a, b, where: str = '') -> str:
    """Dotted path of the first place two JSON values differ ('' if equal)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in [*a, *(k for k in b if k not in a)]:
            if key not in a or key not in b:
                return f'{where}{key}'
            found = _first_difference(a[key], b[key], f'{where}{key}.')
            if found:
                return found
        return ''
    return '' if a == b else where.rstrip('.') or '(the document)'


class StudyStore:
    """The Parquet files of one study in ``directory`` (module docstring).

    ``resume=False``: the directory must not hold a study yet (nothing is overwritten).
    ``resume=True``: it must hold this very study (same config, runs and seed); its written
    drops are kept and :func:`~agas_guidance.montecarlo.run_montecarlo` flies the others.
    Either way a refusal is a :class:`MonteCarloError` raised before anything is written.
    """

    def __init__(self, directory: str | Path, config: MonteCarloConfig, resume: bool = False):
        self.directory = Path(directory)
        self.config = config
        self.identity = identity(config)
        check_store(self.directory, config, resume)
        (self.directory / PARTS_DIR).mkdir(parents=True, exist_ok=True)
        study = self.directory / STUDY_FILE
        if not study.exists():
            _write_atomic(study, json.dumps(self.identity, indent=2) + '\n')
        self.resumed = int(self.written_indices().size) if resume else 0

    @property
    def path(self) -> Path:
        """The final file, ``DIR/drops.parquet``."""
        return self.directory / DROPS_FILE

    def _parts(self) -> list[Path]:
        return sorted((self.directory / PARTS_DIR).glob('part-*.parquet'))

    def written_indices(self) -> np.ndarray:
        """Indices of the drops already written, sorted."""
        import pyarrow.parquet as pq
        if self.path.is_file():
            return np.arange(self.config.runs, dtype=np.int64)
        found = [pq.read_table(p, columns=['index'])['index'].to_numpy() for p in self._parts()]
        return np.sort(np.concatenate(found)) if found else np.zeros(0, dtype=np.int64)

    def _metadata(self) -> dict:
        return {METADATA_KEY: json.dumps(self.identity).encode()}

    def write(self, out: dict) -> Path:
        """Write one finished chunk (:func:`~agas_guidance.montecarlo.run_chunk`'s output,
        a contiguous range of drops) as a part file."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        idx = out['indices']
        columns = {'index': idx, 'seed': out['seeds'],
                   'gps_model': np.where(out['values']['sa'] >= 0.5, 'sa', 'no_sa'),
                   **out['values'], 'forecast_error_mps': out['forecast_error_mps'],
                   'impact_east_m': out['impact_enu_m'][:, 0],
                   'impact_north_m': out['impact_enu_m'][:, 1],
                   'impact_up_m': out['impact_enu_m'][:, 2], 'miss_m': out['miss_m'],
                   'control_inputs': out['control_inputs'], 'flight_time_s': out['flight_time_s'],
                   'fault_kind': out['fault_kind']}
        table = pa.Table.from_pydict({c: columns[c] for c in PARQUET_COLUMNS},
                                     schema=_schema().with_metadata(self._metadata()))
        path = self.directory / PARTS_DIR / f'part-{int(idx[0]):07d}.parquet'
        tmp = path.with_suffix('.tmp')
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        return path

    def finish(self) -> MonteCarloResult:
        """Consolidate the parts into ``drops.parquet`` (every drop exactly once, in order)
        and read the result back from it."""
        import pyarrow.parquet as pq
        if not self.path.is_file():
            written = self.written_indices()
            if not np.array_equal(written, np.arange(self.config.runs)):
                raise RuntimeError(f'{self.directory}: {written.size} rows for '
                                   f'{self.config.runs} drops')
            tmp = self.path.with_suffix('.tmp')
            with pq.ParquetWriter(tmp, _schema().with_metadata(self._metadata())) as writer:
                for part in self._parts():
                    writer.write_table(pq.read_table(part))
            os.replace(tmp, self.path)
            shutil.rmtree(self.directory / PARTS_DIR)
        return read_result(self.path, self.config)


def check_store(directory: str | Path, config: MonteCarloConfig, resume: bool) -> None:
    """The checks of :class:`StudyStore` without creating anything: a new study needs a
    directory without one, a resumed one the very same study there; else
    :class:`MonteCarloError`."""
    directory = Path(directory)
    study = directory / STUDY_FILE
    if not resume:
        if study.exists() or (directory / DROPS_FILE).exists():
            raise MonteCarloError(f'{directory}: holds a study already (resume it or choose '
                                  'another directory); nothing was changed')
        return
    if not study.is_file():
        raise MonteCarloError(f'{directory}: no study to resume (no {STUDY_FILE})')
    stored, mine = json.loads(study.read_text(encoding='utf-8')), identity(config)
    for key in ('seed', 'runs'):
        if mine['config'].get(key) != stored.get('config', {}).get(key):
            raise MonteCarloError(f"{directory}: a study of {key} {stored['config'].get(key)}, "
                                  f"not {mine['config'].get(key)}; nothing was changed")
    where = _first_difference(stored, mine)
    if where:
        raise MonteCarloError(f'{directory}: a study of another config (differs at '
                              f'{where.removeprefix("config.")}); nothing was changed')


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix('.tmp')
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, path)


def study_identity(path: str | Path) -> dict:
    """The identity (results schema, config) a Parquet file of a study carries."""
    import pyarrow.parquet as pq
    return json.loads(pq.read_schema(path).metadata[METADATA_KEY])


def read_result(path: str | Path, config: MonteCarloConfig | None = None) -> MonteCarloResult:
    """A study's :class:`MonteCarloResult` from its ``drops.parquet`` (the config from the
    file's metadata unless given)."""
    import pyarrow.parquet as pq
    if config is None:
        config = config_from_dict(study_identity(path)['config'])
    t = pq.read_table(path, columns=[c for c in PARQUET_COLUMNS if c != 'gps_model'])
    col = {c: t[c].to_numpy() for c in t.column_names}
    impact = np.column_stack([col['impact_east_m'], col['impact_north_m'], col['impact_up_m']])
    return MonteCarloResult(config, col['seed'], {c: col[c] for c in VALUE_COLUMNS},
                            col['forecast_error_mps'], impact, col['miss_m'],
                            col['control_inputs'], col['flight_time_s'],
                            fault_kind=col['fault_kind'])
