"""Streamed results: per-drop rows in Parquet, the study's identity in the metadata, resuming
flies only the missing drops and ends with the uninterrupted file."""
from __future__ import annotations

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from agas_guidance import montecarlo as mc
from mc_helpers import short


@pytest.fixture(scope='module')
def reference():
    return mc.run_montecarlo(short(16))


def test_a_stored_study_reads_back_as_flown(reference, tmp_path):
    cfg = reference.config
    r = mc.run_montecarlo(cfg, chunk_size=5, store=mc.StudyStore(tmp_path / 's', cfg))
    for name in ('seeds', 'impact_enu_m', 'miss_m', 'control_inputs', 'flight_time_s',
                 'forecast_error_mps'):
        assert np.array_equal(getattr(r, name), getattr(reference, name)), name
    assert all(np.array_equal(r.values[c], reference.values[c]) for c in mc.VALUE_COLUMNS)
    path = tmp_path / 's' / mc.DROPS_FILE
    table = pq.read_table(path)
    assert tuple(table.column_names) == mc.PARQUET_COLUMNS
    assert table['index'].to_pylist() == list(range(16))
    assert pq.ParquetFile(path).num_row_groups == 4                 # one per chunk
    ident = mc.study_identity(path)
    assert ident['config']['seed'] == 5 and ident['config']['runs'] == 16
    assert ident == json.loads((tmp_path / 's' / 'study.json').read_text())
    again = mc.read_result(path)                                   # config from the metadata
    assert again.config.to_doc() == cfg.to_doc() and np.array_equal(again.miss_m, r.miss_m)
    assert mc.summarize(again)['cep_m'] == mc.summarize(reference)['cep_m']


@pytest.mark.parametrize('backend', [{'workers': 2}, {'scheduler': 'local:2'}],
                         ids=['pool', 'dask'])
def test_resuming_flies_only_the_missing_drops(reference, tmp_path, backend):
    cfg = reference.config
    store = mc.StudyStore(tmp_path / 's', cfg)
    for part in (range(0, 5), range(9, 12)):                       # an interrupted run
        store.write(mc.run_chunk(cfg, part))
    resumed = mc.StudyStore(tmp_path / 's', cfg, resume=True)
    assert resumed.resumed == 8
    landed = []
    r = mc.run_montecarlo(cfg, chunk_size=3, store=resumed, progress=landed.append, **backend)
    assert landed[0] > 8 and landed[-1] == 16                      # counted from 8 on
    assert np.array_equal(r.miss_m, reference.miss_m)
    whole = tmp_path / 'w'
    mc.run_montecarlo(cfg, store=mc.StudyStore(whole, cfg))
    assert pq.read_table(whole / mc.DROPS_FILE).equals(pq.read_table(resumed.path))
    # a finished study resumes to itself, flying nothing
    assert np.array_equal(mc.run_montecarlo(cfg, store=mc.StudyStore(
        whole, cfg, resume=True)).miss_m, reference.miss_m)


def test_a_store_refuses_another_study(reference, tmp_path):
    cfg = reference.config
    mc.StudyStore(tmp_path, cfg)
    with pytest.raises(mc.MonteCarloError, match='holds a study already'):
        mc.StudyStore(tmp_path, cfg)
    other = mc.config_from_dict(cfg.to_doc(), seed=6)
    with pytest.raises(mc.MonteCarloError, match='a study of seed 5, not 6'):
        mc.StudyStore(tmp_path, other, resume=True)
    doc = cfg.to_doc()
    doc['factors']['sa'] = {'dist': 'bernoulli', 'p': 0.5}
    with pytest.raises(mc.MonteCarloError, match=r'another config \(differs at factors.sa.p\)'):
        mc.StudyStore(tmp_path, mc.config_from_dict(doc), resume=True)
    with pytest.raises(mc.MonteCarloError, match='no study to resume'):
        mc.StudyStore(tmp_path / 'empty', cfg, resume=True)
