"""Fuzzing ``agas`` command lines: random argv built from the parser's own subcommands and
options, with nasty values (NaN, inf, huge, negative, empty, non-UTF-8 files, directories).

Property: a clear error (argparse usage, exit 2; or one ``agas <cmd>: error: ...`` line, exit
2), or a valid result (exit 0 or 1), never a traceback. What would run for minutes (a drop, a
Monte Carlo, a node, a bag replay, a design) is replaced by a stub that checks the arguments
it is handed are sane (e.g. a finite, positive timeout) and ends the case as 'reached': the
arguments passed every check before the run. ``agas schema``, ``bag info`` / ``recover`` and
``sas evaluate`` run for real."""
from __future__ import annotations

import math
import os
import shutil
import sys
from pathlib import Path

import pytest
from fuzz_inputs import fuzz_settings
from hypothesis import event, given
from hypothesis import strategies as st

pytestmark = pytest.mark.ros     # the bag replay stub builds a real bag_player node

ROOT = Path(__file__).resolve().parents[2]


class Reached(Exception):
    """A stubbed long run was reached with sane arguments."""


def _sane_number(name, value, positive=True):
    assert isinstance(value, (int, float)) and math.isfinite(value), (name, value)
    assert value > 0 or not positive, (name, value)


def _stubs(monkeypatch):
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    import agas_common.node_main
    import agas_guidance.montecarlo
    import agas_tools.commands.sas
    import agas_tools.drop_launcher
    import agas_tools.graph
    import agas_tools.replay

    def fly_graph(scenario, run_dir=None, timeout_s=600.0, **kwargs):
        _sane_number('timeout_s', timeout_s)
        raise Reached('fly_graph')

    def fly_core(scenario, **kwargs):
        raise Reached('fly_core')

    def run_montecarlo(config, workers=1, **kwargs):
        _sane_number('workers', workers)
        raise Reached('run_montecarlo')

    def run_sas(requests, workers):
        assert requests and workers >= 1
        raise Reached('sas design')

    def spin_node(factory, args=None):      # builds the node (its parameter checks), no spin
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        try:
            factory().destroy_node()
        except ValueError as exc:          # what spin_node does with a configuration error
            sys.stderr.write(f'error: {exc}\n')
            return 2
        finally:
            rclpy.try_shutdown()
        raise Reached('spin_node')

    def replay_guidance(bag, scenario, context):
        raise Reached('replay_guidance')

    def launch(graph, action):               # a launch file that parsed: no node is started
        raise Reached('launch')

    def execv(path, argv):
        assert os.path.isfile(path)
        raise Reached('execv')

    monkeypatch.setattr(agas_tools.drop_launcher, 'fly_graph', fly_graph)
    monkeypatch.setattr(agas_tools.drop_launcher, 'fly_core', fly_core)
    monkeypatch.setattr(agas_guidance.montecarlo, 'run_montecarlo', run_montecarlo)
    monkeypatch.setattr(agas_tools.commands.sas, '_run', run_sas)
    for verb in ('run_calibrate', 'run_report', 'run_studies', 'run_reconstruction'):
        monkeypatch.setattr(agas_tools.commands.sas, verb,
                            lambda args, verb=verb: (_ for _ in ()).throw(Reached(verb)))
    monkeypatch.setattr(agas_common.node_main, 'spin_node', spin_node)
    monkeypatch.setattr(agas_tools.replay, 'replay_guidance', replay_guidance)
    monkeypatch.setattr(agas_tools.graph.NodeGraph, 'launch', launch)
    monkeypatch.setattr(os, 'execv', execv)


def _leaves(parser, prefix=()):
    """(argv prefix, sub-parser) of every subcommand and verb."""
    import argparse
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield prefix, parser
        return
    for name, sub in subs[0].choices.items():
        yield from _leaves(sub, prefix + (name,))


def _grammar():
    """Per subcommand: its argv prefix, positionals and options as (option strings, whether
    it takes a value, its choices)."""
    from agas_tools.cli import build_parser
    out = []
    for prefix, parser in _leaves(build_parser()):
        positionals, options = [], []
        for a in parser._actions:
            entry = (tuple(a.option_strings), a.nargs != 0, tuple(map(str, a.choices or ())))
            if a.option_strings and 'help' not in a.dest:
                options.append(entry)
            elif not a.option_strings:
                positionals.append(entry)
        out.append((prefix, positionals, options))
    return out


GRAMMAR = _grammar()
NAMES = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='/\\~\x00'),
                max_size=10).filter(lambda s: s not in ('.', '..'))
NUMBERS = st.sampled_from(['nan', 'inf', '-inf', '1e309', '-1', '0', '-0', '1e-320', '3',
                           '2.5', '99999999999999999999', '0x1f', '1,2', '-6.4e-06', ''])


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """A working directory holding the files the argv may name (relative paths only)."""
    monkeypatch.chdir(tmp_path)
    scenario = (ROOT / 'agas_guidance/agas_guidance/data/scenarios/default.yaml').read_text()
    Path('scenario.yaml').write_text(scenario)
    Path('latin1.yaml').write_bytes(scenario.replace('name: default', 'name: caf\u00e9')
                                    .encode('latin-1'))
    Path('empty.yaml').write_text('')
    Path('list.yaml').write_text('[1, 2]\n')
    Path('adir').mkdir()
    shutil.copytree(ROOT / 'bags' / 'sa_off', 'bag')
    Path('bag.yaml').write_text((ROOT / 'bags' / 'sa_off.yaml').read_text())
    _stubs(monkeypatch)
    return tmp_path


FILES = st.sampled_from(['scenario.yaml', 'latin1.yaml', 'empty.yaml', 'list.yaml', 'adir',
                         'missing.yaml', 'bag', 'bag.yaml', 'out', 'bag/metadata.yaml'])


@st.composite
def command_lines(draw):
    """Mostly well formed (the subcommand, its positionals, options with a value each), with
    nasty values; sometimes a token dropped, repeated or replaced by garbage."""
    prefix, positionals, options = draw(st.sampled_from(GRAMMAR))

    def value(choices):
        if choices and draw(st.integers(0, 3)):
            return draw(st.sampled_from(choices))
        return draw(st.one_of(NUMBERS, FILES, NAMES, st.just('1 2 3'), st.just('-0.1,0,1')))

    argv = list(prefix)
    for _, _, choices in positionals:
        argv.append(value(choices))
    for _ in range(draw(st.integers(0, 4))):
        if not options:
            break
        strings, takes_value, choices = draw(st.sampled_from(options))
        argv.append(draw(st.sampled_from(strings)))
        for _ in range(draw(st.sampled_from([1, 1, 1, 3])) if takes_value else 0):
            argv.append(value(choices))
    if argv and not draw(st.integers(0, 4)):       # damage one token
        i = draw(st.integers(0, len(argv) - 1))
        argv[i:i + 1] = draw(st.sampled_from([[], [argv[i]] * 2, [draw(NAMES)]]))
    return argv


@fuzz_settings(400)
@given(argv=command_lines())
def test_random_command_lines_give_a_clear_error_or_a_result(sandbox, capsys, argv):
    from agas_tools.cli import main
    if '--help' in argv or '-h' in argv:
        argv = [a for a in argv if a not in ('--help', '-h')]
    parsed = True
    try:
        code = main(argv)
        outcome = f'exit {code}'
    except SystemExit as exc:            # argparse: --help (0) or usage errors (2)
        code, parsed = exc.code, False
        outcome = f'argparse exit {code}'
    except Reached as exc:
        code, outcome = 0, f'reached {exc}'
    finally:
        import rclpy
        rclpy.try_shutdown()
    out, err = capsys.readouterr()
    assert code in (0, 1, 2), (argv, code, err)
    assert 'Traceback' not in err and 'Traceback' not in out, (argv, err)
    if code == 2 and parsed:             # ours: exactly one line
        assert err.count('\n') == 1 and ('error: ' in err), (argv, err)
    elif code == 2:                      # argparse's usage and error lines (argv as given)
        assert err.startswith('usage: ') and ': error: ' in err, (argv, err)
    event(f'{" ".join(argv[:2])[:20]}: {outcome}')
