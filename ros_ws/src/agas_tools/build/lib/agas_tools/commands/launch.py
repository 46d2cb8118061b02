"""``agas launch PKG FILE [name:=value ...]``: run a YAML launch file like ``ros2 launch``."""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from ..cli import EXIT_FAILED, EXIT_OK, CliError


def add_parser(sub) -> None:
    p = sub.add_parser('launch', help='run a YAML launch file (like ros2 launch)',
                       description='Start the nodes of a ROS 2 YAML launch file (the subset of '
                                   'agas_tools.launch_file), each its own process, until a node '
                                   'marked on_exit: shutdown exits; then stop the others '
                                   '(SIGINT). Exit code 0 if every node exited cleanly.')
    p.add_argument('package', metavar='PKG', help='package whose share/ holds FILE, or the '
                   'path of a launch file (then no FILE)')
    p.add_argument('arguments', nargs='*', metavar='FILE | name:=value',
                   help='the launch file, then its arguments')
    p.add_argument('--show-args', '-s', action='store_true',
                   help="list the launch file's arguments and exit")
    p.add_argument('--log-dir', metavar='DIR', help='node logs and parameter files '
                   '(default: a new temporary directory, printed)')
    p.set_defaults(func=run)


def launch_path(package: str, rest: list[str]) -> tuple[Path, list[str]]:
    """The launch file and the remaining arguments: ``PKG FILE ...`` (FILE found under the
    package's share directory, as ros2 launch does) or ``PATH ...``."""
    if Path(package).is_file():
        return Path(package), rest
    if not rest or ':=' in rest[0]:
        raise CliError(f"'{package}' is not a launch file; give PKG FILE or a path")
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        share = Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise CliError(f"package '{package}' not found in the ament index "
                       '(AMENT_PREFIX_PATH); is the workspace built?') from None
    found = sorted(share.rglob(rest[0]))
    if len(found) != 1:
        have = sorted(f.name for f in share.rglob('*.launch.*'))
        raise CliError(f"{'no' if not found else 'more than one'} file '{rest[0]}' in package "
                       f"'{package}'; launch files: {', '.join(have) or 'none'}")
    return found[0], rest[1:]


def run(args: argparse.Namespace) -> int:
    from ..graph import NodeGraph
    from ..launch_file import LaunchFileError, declared_arguments, load_launch, \
        parse_assignments
    from ..runner import RunError
    path, rest = launch_path(args.package, args.arguments)
    try:
        if args.show_args:
            for name, (default, text) in declared_arguments(path).items():
                sys.stdout.write(f"'{name}': {text}\n    (default: "
                                 f"{'none, required' if default is None else repr(default)})\n")
            return EXIT_OK
        launch = load_launch(path, parse_assignments(rest))
    except LaunchFileError as exc:
        raise CliError(str(exc)) from None
    run_dir = Path(args.log_dir or tempfile.mkdtemp(prefix='agas-launch-'))
    graph = NodeGraph(run_dir)
    say = lambda text: sys.stderr.write(f'[agas launch] {text}\n')  # noqa: E731
    say(f'{path.name}: {len(launch.nodes)} node(s); logs in {run_dir}')

    def report(node) -> None:
        say(f'{node.name} exited with code {node.returncode}'
            + (f': {node.first_error()}' if node.returncode and not node.screen else ''))

    ender = None
    try:
        for action in launch.nodes:
            node = graph.launch(action)
            say(f'started {node.name} (pid {node.proc.pid})')
        ender = graph.supervise(report)
    except RunError as exc:
        raise CliError(str(exc)) from None
    finally:
        codes = graph.stop()
    if ender is not None:
        say(f'{ender.name} ended the launch (on_exit: shutdown)')
    bad = {name: code for name, code in codes.items() if code != 0}
    if bad:
        say(f'node(s) did not exit cleanly: {bad}')
        return EXIT_FAILED
    return EXIT_OK
