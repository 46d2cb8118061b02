"""``agas run PKG EXE [args]``: start a node like ``ros2 run``."""
from __future__ import annotations

import argparse

from ..cli import EXIT_OK, CliError


def add_parser(sub) -> None:
    p = sub.add_parser('run', help='run a node executable of a package (like ros2 run)',
                       description='Resolve PKG EXE through the ament index exactly as '
                                   '`ros2 run` does and exec it; arguments after EXE (e.g. '
                                   '--ros-args -p name:=value) go to the node.')
    p.add_argument('package', metavar='PKG')
    p.add_argument('executable', metavar='EXE')
    p.add_argument('args', nargs=argparse.REMAINDER, help='arguments for the node')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..runner import RunError, exec_node
    try:
        exec_node(args.package, args.executable, args.args)
    except RunError as exc:
        raise CliError(str(exc)) from None
    return EXIT_OK  # not reached: exec replaced the process
