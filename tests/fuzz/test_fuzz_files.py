"""Fuzzing the input files through their loaders (the pydantic schemas behind them).

Scenario files, Monte Carlo configs, wind profiles (YAML and CSV) and aircraft files, each
started from a committed, valid file and mutated (tests/fuzz_inputs.py), or damaged as bytes.
Property: the loader returns a valid object or raises its one-line input error (exit 2 in
the CLI); never another exception. A few CLI runs check the same end to end."""
from __future__ import annotations

import tempfile
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import yaml
from fuzz_inputs import as_yaml, damaged_text, fuzz_settings, mutated, one_line
from hypothesis import event, given
from hypothesis import strategies as st

from agas_guidance.montecarlo import MonteCarloError, load_config
from agas_guidance.scenario import ScenarioError, load_scenario
from agas_sim.core.schema_tools import InputError
from agas_sim.core.wind import load_wind_profile
from sas_optimizer.aircraft import AircraftFileError, load_aircraft

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / 'agas_guidance/agas_guidance/data/scenarios').glob('*.yaml'))
MONTECARLO = ROOT / 'agas_guidance/config/montecarlo_paper.yaml'
WINDS = sorted((ROOT / 'agas_sim/agas_sim/data/winds').glob('*.yaml'))
AIRCRAFT = [Path(str(resources.files('sas_optimizer') / 'data' / f))
            for f in ('jacc.yaml', 'f8_powered_approach.yaml')]

#: (loader, its error type, the committed files) per surface
SURFACES = {
    'scenario': (load_scenario, ScenarioError, SCENARIOS),
    'montecarlo': (load_config, MonteCarloError, [MONTECARLO]),
    'wind': (load_wind_profile, InputError, WINDS),
    'aircraft': (load_aircraft, AircraftFileError, AIRCRAFT),
}
DOCS = {name: [yaml.safe_load(f.read_text(encoding='utf-8')) for f in files]
        for name, (_, _, files) in SURFACES.items()}
TEXTS = {name: [f.read_text(encoding='utf-8') for f in files]
         for name, (_, _, files) in SURFACES.items()}


def _load(surface: str, data: bytes, suffix: str = '.yaml'):
    """Write ``data`` as a file next to copies of the wind files (scenarios name them) and
    load it; returns 'valid' or 'error' (asserting the error is the surface's, one line)."""
    loader, error, _ = SURFACES[surface]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f'fuzzed{suffix}'
        path.write_bytes(data)
        try:
            loader(path)
        except error as exc:
            one_line(str(exc))
            assert str(path) in str(exc) or path.name in str(exc), str(exc)
            return 'error'
    return 'valid'


@pytest.mark.parametrize('surface', list(SURFACES))
def test_the_committed_files_load(surface):
    loader, _, files = SURFACES[surface]
    for f in files:
        loader(f)


def _structural(surface: str):
    @fuzz_settings(150 if surface != 'montecarlo' else 100)
    @given(data=st.data())
    def test(data):
        doc = data.draw(st.sampled_from(DOCS[surface]))
        fuzzed, done = data.draw(mutated(doc))
        outcome = _load(surface, as_yaml(fuzzed))
        event(f'{surface} mutated: {outcome}')
    return test


def _bytes(surface: str):
    @fuzz_settings(60)
    @given(data=st.data())
    def test(data):
        text = data.draw(st.sampled_from(TEXTS[surface]))
        outcome = _load(surface, data.draw(damaged_text(text)))
        event(f'{surface} damaged bytes: {outcome}')
    return test


test_scenario_files_mutated = _structural('scenario')
test_montecarlo_configs_mutated = _structural('montecarlo')
test_wind_files_mutated = _structural('wind')
test_aircraft_files_mutated = _structural('aircraft')
test_scenario_files_damaged = _bytes('scenario')
test_montecarlo_configs_damaged = _bytes('montecarlo')
test_wind_files_damaged = _bytes('wind')
test_aircraft_files_damaged = _bytes('aircraft')

CSV_CELLS = st.sampled_from(['0', '1.5', '-3', 'nan', 'inf', '-inf', '1e308', '', 'x', '1e-320',
                             '2000', '  7 ', '"4"', '1,2'])


@fuzz_settings(150)
@given(header=st.lists(st.sampled_from(['altitude_m', 'east_mps', 'north_mps', 'speed', '']),
                       min_size=0, max_size=4),
       rows=st.lists(st.lists(CSV_CELLS, min_size=0, max_size=4), max_size=6),
       separator=st.sampled_from([',', ';', '\t']))
def test_wind_csv_files_fuzzed(header, rows, separator):
    text = '\n'.join([separator.join(header)] + [separator.join(r) for r in rows]) + '\n'
    event(f'wind csv: {_load("wind", text.encode(), suffix=".csv")}')


@pytest.mark.parametrize('surface', list(SURFACES))
def test_a_file_that_is_not_utf8_is_one_line(surface):
    """The issue's case: a scenario (or any input) saved as Latin-1 or binary."""
    data = TEXTS[surface][0].replace('name:', 'name: caf\u00e9 #', 1).encode('latin-1')
    assert _load(surface, data) == 'error'
    loader, error, _ = SURFACES[surface]
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / 'f.yaml').write_bytes(b'\xff\xfe\x00x')
        with pytest.raises(error, match='not UTF-8 text'):
            loader(Path(tmp) / 'f.yaml')
        with pytest.raises(error, match='cannot read'):   # a directory
            loader(tmp)


def test_cli_reads_a_non_utf8_scenario_as_a_one_line_error_with_exit_2(tmp_path, capsys):
    from agas_tools.cli import main
    bad = tmp_path / 'latin1.yaml'
    bad.write_bytes(TEXTS['scenario'][0].replace('name: default', 'name: caf\u00e9')
                    .encode('latin-1'))
    assert main(['drop', '--engine', 'core', '--scenario', str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith(f'agas drop: error: scenario {bad}: not '
                                                   'UTF-8 text (byte ')
    assert main(['montecarlo', '--config', str(bad)]) == 2
    assert 'not UTF-8 text' in capsys.readouterr().err


def test_a_valid_mutation_still_gives_a_physical_scenario():
    """A sanity check of the property's 'valid' branch: the loaded scenario is usable."""
    doc = dict(DOCS['scenario'][0], seed=7)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 's.yaml'
        path.write_bytes(as_yaml(doc))
        scenario = load_scenario(path)
    assert scenario.seed == 7 and np.isfinite(scenario.release_altitude_m)
