"""``agas drop``: one guided drop through the node graph (or the batch engine)."""
from __future__ import annotations

import argparse
import math
import sys

from ..cli import EXIT_OK, CliError, print_json


def add_parser(sub) -> None:
    p = sub.add_parser('drop', help='fly one guided drop through the node graph',
                       description='Start dynamics, pma, gps, compass and guidance nodes as '
                                   'separate processes, fly the scenario in sim time to '
                                   'touchdown, stop every process, print the summary.')
    p.add_argument('--scenario', metavar='FILE', help='scenario YAML (default: the shipped '
                   'default scenario)')
    p.add_argument('--seed', type=int, help='override the scenario seed')
    p.add_argument('--law', help="override the scenario's guidance law: bang_bang (the "
                   "paper's tracking) or pip (predicted-impact guidance)")
    p.add_argument('--engine', choices=('graph', 'core'), default='graph',
                   help='graph: ROS 2 nodes (default); core: the batch engine, no ROS')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--plot', metavar='PNG', help='write the trajectory plot')
    p.add_argument('--out', metavar='DIR', help='keep node parameters and logs in DIR')
    p.add_argument('--timeout', type=float, default=600.0, metavar='S',
                   help='wall-time limit of the flight (default 600 s)')
    p.add_argument('--bag', metavar='PATH', help='record every topic of the drop to the '
                   'rosbag2 bag PATH (a new directory) with bag_recorder')
    p.add_argument('--bag-storage', choices=('mcap', 'sqlite3'), default='mcap',
                   help='storage of --bag (default mcap)')
    p.add_argument('--bag-overwrite', action='store_true',
                   help='replace an existing bag at --bag PATH')
    p.add_argument('--rate', type=float, default=0.0, metavar='R',
                   help='pace sim time at R times real time so that a person can watch '
                        '(default 0: as fast as it goes)')
    p.add_argument('--respawn', action='store_true',
                   help='restart a node that dies with the same parameters (like a launch '
                        "file's respawn; not the dynamics node); the drop goes on")
    p.add_argument('--kill', action='append', default=[], metavar='NODE@T',
                   help='fault injection: SIGKILL node NODE (a drop node or bag_recorder) when '
                        'sim time reaches T s after the release; repeatable')
    p.add_argument('--foxglove', nargs='?', type=int, const=FOXGLOVE_PORT, metavar='PORT',
                   help='serve the drop live to Foxglove (WebSocket, foxglove.websocket.v1) on '
                        f'ws://127.0.0.1:PORT (default {FOXGLOVE_PORT}); the release waits for '
                        'a client to subscribe (--foxglove-timeout)')
    p.add_argument('--foxglove-timeout', type=float, default=120.0, metavar='S',
                   help='with --foxglove: release anyway after S s without a client '
                        '(default 120)')
    p.add_argument('--write-params', metavar='FILE',
                   help="write the drop's node parameters (the drop_params argument of "
                        'agas_bringup drop.launch.yaml; wind files next to it) and exit')
    p.add_argument('--wait-for', action='append', default=[], metavar='NODE',
                   help='hold the release until node NODE (a recorder or logger of your own) '
                        'announces on the latched std_msgs/String topic /NODE/topics (one '
                        'topic per line) that it subscribes to every topic of the drop; '
                        'repeatable')
    p.set_defaults(func=run)


#: Default port of --foxglove (Foxglove's own default for a WebSocket connection).
FOXGLOVE_PORT = 8765


def default_scenario() -> str:
    from importlib import resources
    return str(resources.files('agas_guidance') / 'data' / 'scenarios' / 'default.yaml')


def bag_recorder(path: str, storage: str, overwrite: bool) -> dict[tuple[str, str], dict]:
    """The bag_recorder entry of ``extra_nodes`` for ``--bag``. The output is checked (and an
    old bag removed with ``overwrite``) here, before any node starts, so that an existing bag
    or an unwritable directory is a usage error, not a failed drop."""
    from pathlib import Path

    from ..bagfile import BagError, check_output
    try:
        check_output(Path(path), overwrite)
    except BagError as exc:
        raise CliError(str(exc)) from None
    return {('agas_tools', 'bag_recorder'): {'output': str(Path(path).absolute()),
                                              'storage': storage, 'overwrite': False}}


def write_params(scenario, file: str) -> int:
    """``--write-params``: the parameters ``agas drop`` would give the launch file."""
    from pathlib import Path

    from agas_guidance.batch_engine import plan_scenarios

    from ..drop_launcher import node_parameters, write_drop_params
    path = Path(file)
    if not path.parent.is_dir():
        raise CliError(f'--write-params {file}: no such directory {path.parent}')
    carp = plan_scenarios([scenario]).carp_enu_m[0]
    write_drop_params(node_parameters(scenario, carp, path.parent), path)
    sys.stdout.write(f'{path}\n')
    return EXIT_OK


def parse_kills(items: list[str], bag: bool) -> tuple[tuple[str, float], ...]:
    """``['guidance_node@60', ...]`` -> ((node, t), ...); CliError naming the bad entry."""
    from ..drop_launcher import KILLABLE
    out = []
    for item in items:
        name, _, t = item.partition('@')
        try:
            when = float(t)
        except ValueError:
            when = float('nan')
        if name not in KILLABLE or not 0.0 <= when <= 1.0e5:
            raise CliError(f"--kill {item}: must be NODE@T with NODE one of "
                           f"{', '.join(KILLABLE)} and T in [0, 100000] s")
        if name == 'bag_recorder' and not bag:
            raise CliError(f'--kill {item}: there is no bag_recorder without --bag')
        out.append((name, when))
    return tuple(out)


def run(args: argparse.Namespace) -> int:
    from agas_guidance.scenario import ScenarioError, load_scenario

    from ..drop_launcher import CONNECT_TIMEOUT_S, DropFailed, fly_core, fly_graph
    if not 0.0 < args.timeout < math.inf:       # NaN too: a flight that could never time out
        raise CliError(f'--timeout {args.timeout:g}: must be a number of seconds > 0')
    try:
        scenario = load_scenario(args.scenario or default_scenario(), seed=args.seed)
    except ScenarioError as exc:
        raise CliError(str(exc)) from None
    if args.law is not None:
        from dataclasses import replace

        from agas_guidance.schemas import LAWS
        if args.law not in LAWS:
            raise CliError(f"--law = '{args.law}': must be one of {', '.join(LAWS)}")
        scenario = replace(scenario, law=args.law)
    if not 0.0 <= args.rate <= 1000.0:
        raise CliError(f'--rate = {args.rate:g}: must be in [0, 1000] (0: as fast as it goes)')
    if args.write_params:
        return write_params(scenario, args.write_params)
    extra, wait_for = {}, tuple(args.wait_for)
    if args.engine == 'core' and (args.bag or wait_for or args.kill or args.respawn):
        raise CliError('--bag, --wait-for, --kill and --respawn need the node graph '
                       '(--engine graph)')
    kills = parse_kills(args.kill, bool(args.bag))
    if args.engine == 'core' and args.foxglove is not None:
        raise CliError('--foxglove needs the node graph (--engine graph)')
    if args.bag:
        extra = bag_recorder(args.bag, args.bag_storage, args.bag_overwrite)
        wait_for += ('bag_recorder',)
    connect_timeout = CONNECT_TIMEOUT_S
    if args.foxglove is not None:
        if not 0 <= args.foxglove <= 65535:
            raise CliError(f'--foxglove {args.foxglove}: the port must be in [0, 65535]')
        if not 0.0 <= args.foxglove_timeout <= 3600.0:
            raise CliError(f'--foxglove-timeout = {args.foxglove_timeout:g}: must be in '
                           '[0, 3600] s')
        extra[('agas_tools', 'foxglove_bridge')] = {
            'host': '127.0.0.1', 'port': args.foxglove,
            'client_timeout_s': args.foxglove_timeout}
        wait_for += ('foxglove_bridge',)
        connect_timeout += args.foxglove_timeout
        sys.stderr.write(f'agas drop: Foxglove: open a connection to ws://127.0.0.1:'
                         f'{args.foxglove} (layout: docs/foxglove_layout.json); the release '
                         f'waits up to {args.foxglove_timeout:g} s for it\n')
    try:
        if args.engine == 'core':
            record = fly_core(scenario)
        else:
            record = fly_graph(scenario, run_dir=args.out, timeout_s=args.timeout,
                               traces=bool(args.plot), extra_nodes=extra, wait_for=wait_for,
                               rate=args.rate, respawn=args.respawn, kills=kills,
                               connect_timeout_s=connect_timeout)
    except DropFailed as exc:
        sys.stderr.write(f'agas drop: error: {exc}\n')
        return exc.exit_code
    summary = record.summary()
    if args.bag:
        summary['bag'] = str(args.bag)
    if args.plot:
        from ..plots import plot_drop
        summary['plot'] = str(plot_drop(record, args.plot))
    if args.json:
        print_json(summary)
        return EXIT_OK
    sys.stdout.write(
        f"{scenario.name} (seed {scenario.seed}, {record.engine}): "
        f"miss {summary['miss_m']:.1f} m, impact ({summary['impact_enu_m'][0]:.1f}, "
        f"{summary['impact_enu_m'][1]:.1f}) m, {summary['control_inputs']} control inputs, "
        f"flight {summary['flight_time_s']:.1f} s, {summary['sim_speedup']}x real time\n")
    for k in record.killed:
        sys.stdout.write(f"fault: {k['node']} killed at t = {k['t_s']:.1f} s, respawned "
                         f"{record.respawns.get(k['node'], 0)} time(s)\n")
    if args.plot:
        sys.stdout.write(f"plot: {summary['plot']}\n")
    return EXIT_OK
