"""The bugs the fuzzing found, kept as plain cases (docs/fuzzing.md): each was a traceback, a
two-line error or an unchecked value before its fix (at its source: schema, loader, CLI)."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
MONTECARLO = ROOT / 'agas_guidance/config/montecarlo_paper.yaml'


def _agas(argv, capsys):
    from agas_tools.cli import main
    code = main(argv)
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'Traceback' not in err, err
    return code, err.strip()


def test_a_null_wind_sub_factor_is_refused_not_a_crash(tmp_path, capsys):
    """Was: AttributeError in distribution_of (null accepted by the schema)."""
    doc = yaml.safe_load(MONTECARLO.read_text())
    doc['factors']['wind']['surface_speed_mps'] = None
    (tmp_path / 'mc.yaml').write_text(yaml.safe_dump(doc))
    code, err = _agas(['montecarlo', '--config', str(tmp_path / 'mc.yaml')], capsys)
    assert code == 2 and err.endswith(
        'factors.wind.surface_speed_mps: null; must be a number in [0, 40] m/s or a '
        'distribution {dist: constant, value}, {dist: uniform, low, high}, {dist: normal, '
        'mean, sigma} or {dist: bernoulli, p}')


def test_a_malformed_package_name_for_agas_run_is_one_line(capsys):
    """Was: ValueError traceback from ament_index."""
    code, err = _agas(['run', 'x', 'x'], capsys)
    assert code == 2 and err == "agas run: error: package 'x': 'x' is not a valid package name"


def test_a_malformed_package_name_for_agas_launch_is_one_line(capsys):
    """Was: ValueError traceback from ament_index (found by the command-line fuzz)."""
    code, err = _agas(['launch', '1 2 3', 'drop.launch.yaml'], capsys)
    assert code == 2 and err == ("agas launch: error: package '1 2 3': '1 2 3' is not a valid "
                                 "package name")


def test_a_launch_file_name_is_a_name_not_a_pattern(capsys):
    """A glob in FILE is not expanded (ros2 launch looks the file up by name)."""
    code, err = _agas(['launch', 'agas_bringup', '*.yaml'], capsys)
    assert code == 2 and "no file '*.yaml' in package 'agas_bringup'" in err


def test_a_line_break_in_a_key_or_a_path_stays_one_line(tmp_path, capsys):
    """Was: an unknown YAML key or a bag path holding a newline split the error in two."""
    (tmp_path / 's.yaml').write_text('schema: agas.scenario/1\nname: x\n"a\\nb": 1\n')
    code, err = _agas(['drop', '--engine', 'core', '--scenario', str(tmp_path / 's.yaml')],
                      capsys)
    assert code == 2 and "unknown field 'a\\nb'; allowed: " in err
    code, err = _agas(['bag', 'info', 'no\nbag'], capsys)
    assert code == 2 and err == "agas bag: error: bag 'no\\nbag' does not exist"
    code, err = _agas(['run', 'a\nb', 'x'], capsys)             # any CliError
    assert code == 2 and err.startswith("agas run: error: package 'a\\nb'")
    from sas_optimizer.aircraft import AircraftFileError, load_aircraft
    (tmp_path / 'a.yaml').write_text('schema: sas_optimizer/aircraft/1\n"x\\ny": 1\n')
    with pytest.raises(AircraftFileError) as exc:
        load_aircraft(tmp_path / 'a.yaml')
    assert '\n' not in str(exc.value) and 'x\\ny' in str(exc.value)


@pytest.mark.parametrize('timeout', ['nan', '-1', '0', 'inf'])
def test_a_drop_timeout_must_be_a_positive_number(timeout, capsys):
    """Was: NaN passed to the launcher, a flight that could never time out."""
    code, err = _agas(['drop', '--timeout', timeout], capsys)
    assert code == 2 and err.endswith(': must be a number of seconds > 0')
