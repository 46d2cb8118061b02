"""``agas``: the AGAS command-line tool.

Subcommands: ``run`` (start a node, like ``ros2 run``), ``launch`` (run a YAML launch file,
like ``ros2 launch``), ``drop`` (one drop through the node
graph), ``montecarlo`` (the batch engine), ``bag`` (rosbag2 info / replay), ``sas`` (Paper
Pilot SAS design), ``schema`` (the JSON Schema of an input file); one module each in
:mod:`agas_tools.commands`. Every subcommand that
reports results has ``--json``. Exit codes: 0 success, 1 a run that failed, 2 bad input
(usage, files, parameters).
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2

#: Subcommand modules of agas_tools.commands, in help order.
COMMANDS = ('run', 'launch', 'drop', 'bag', 'sas', 'montecarlo', 'schema')


class CliError(Exception):
    """Bad input: printed as one line, exit code 2."""


def print_json(obj) -> None:
    """Print one JSON document on stdout (the ``--json`` output of every subcommand)."""
    sys.stdout.write(json.dumps(obj, indent=2) + '\n')


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='agas', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')
    for name in COMMANDS:
        importlib.import_module(f'agas_tools.commands.{name}').add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except CliError as exc:
        sys.stderr.write(f'agas {args.command}: error: {exc}\n')
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
