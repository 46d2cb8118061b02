"""``agas bag``: rosbag2 bags (``info``, ``replay``, ``recover``, ``guidance``, ``scene``);
see docs/bags.md and docs/visualisation.md."""
from __future__ import annotations

import argparse
import sys

from ..cli import EXIT_FAILED, EXIT_OK, CliError, print_json


def add_parser(sub) -> None:
    p = sub.add_parser('bag', help='rosbag2 bags: info, replay, recover, open-loop guidance '
                       'check',
                       description='Inspect and replay rosbag2 bags (format 9, mcap or '
                                   'sqlite3), ours or recorded by ROS 2.')
    verbs = p.add_subparsers(dest='verb', required=True, metavar='VERB')

    info = verbs.add_parser('info', help='topics, types, counts, duration, storage',
                            description='What `ros2 bag info` shows, for PATH: a bag '
                                        'directory, or a .mcap or .db3 file.')
    info.add_argument('path', metavar='PATH')
    info.add_argument('--json', action='store_true', help='print one JSON object')
    info.set_defaults(func=run_info)

    play = verbs.add_parser('replay', help='publish a bag on its topics (bag_player)',
                            description='Run bag_player in this process: every message on '
                                        'its recorded topic with the recorded QoS, /clock '
                                        'from the bag time; ends after the last message '
                                        '(or on Ctrl-C).')
    play.add_argument('path', metavar='PATH')
    play.add_argument('--rate', type=float, default=1.0, help='bag seconds per wall second '
                      '(default 1)')
    play.add_argument('--topics', nargs='+', metavar='TOPIC', default=[],
                      help='play only these topics')
    play.add_argument('--remap', nargs='+', metavar='OLD:=NEW', default=[],
                      help='publish topic OLD on NEW')
    play.add_argument('--start-paused', action='store_true',
                      help='wait for /bag_player/resume (std_srvs/Trigger)')
    play.add_argument('--no-clock', action='store_true', help='do not publish /clock (a '
                      'recorded /clock topic is then played as it is)')
    play.add_argument('--delay', type=float, metavar='S', help='wall time before the first '
                      'message, s (default 0.5: lets subscribers be discovered)')
    play.add_argument('--keep-alive', action='store_true',
                      help='keep running after the last message (latched topics stay up)')
    play.set_defaults(func=run_replay)

    recover = verbs.add_parser(
        'recover', help='rebuild a bag its recorder did not close, or a damaged one',
        description='Read every record of the bag at PATH (a directory, or a .mcap or .db3 '
                    'file), keep every intact message, and write a readable bag with its '
                    'metadata computed from the data (as `ros2 bag reindex` and `mcap '
                    'recover`). In place unless --out: the original is kept as PATH.orig. '
                    'An intact bag is left as it is.')
    recover.add_argument('path', metavar='PATH')
    recover.add_argument('--out', metavar='OUT', help='write the recovered bag to this new '
                         'directory instead (PATH is not touched)')
    recover.add_argument('--json', action='store_true', help='print one JSON object')
    recover.set_defaults(func=run_recover)

    guide = verbs.add_parser('guidance', help='open-loop replay into a fresh guidance_node',
                             description="Replay a recorded drop's sensor topics (/gps/fix, "
                                         '/gps/vel, /compass/heading, /pma/state) into a new '
                                         'guidance_node configured from the scenario, and '
                                         'compare its /pma/command with the recorded ones. '
                                         'Exit code 1 if they differ.')
    guide.add_argument('path', metavar='PATH')
    guide.add_argument('--scenario', metavar='FILE', help='scenario YAML the drop flew '
                       '(default: the shipped default scenario)')
    guide.add_argument('--seed', type=int, help='override the scenario seed')
    guide.add_argument('--json', action='store_true', help='print one JSON object')
    guide.set_defaults(func=run_guidance)

    scene = verbs.add_parser('scene', help="render a recorded drop's /viz/scene to a PNG",
                             description='Top and side views of the markers viz_node '
                                         'published during a recorded drop (what RViz and '
                                         "Foxglove's 3D panel show live).")
    scene.add_argument('path', metavar='PATH')
    scene.add_argument('--plot', metavar='PNG', required=True, help='the figure to write')
    scene.set_defaults(func=run_scene)


def _read_info(path: str):
    from ..bagfile import BagError, read_info
    try:
        return read_info(path)
    except BagError as exc:
        raise CliError(str(exc)) from None


def run_info(args: argparse.Namespace) -> int:
    from ..bagfile import format_info
    info = _read_info(args.path)
    if args.json:
        print_json(info.to_dict())
    else:
        sys.stdout.write(format_info(info))
    return EXIT_OK


def run_recover(args: argparse.Namespace) -> int:
    from ..bagfile import BagError
    from ..bagrecover import recover_bag
    try:
        result = recover_bag(args.path, args.out)
    except BagError as exc:
        raise CliError(str(exc)) from None
    if args.json:
        print_json(result.to_dict())
        return EXIT_OK
    if result.output is None:
        sys.stdout.write(f'{args.path}: intact, {result.messages} messages; nothing to '
                         'recover\n')
        return EXIT_OK
    lost = ('unknown (the bag kept no count of what it had; a killed bag_recorder loses at '
            'most its last flush_period_s)' if result.lost is None else str(result.lost))
    kept = f" (original kept in '{result.backup}')" if result.backup else ''
    lines = [f"{args.path}: recovered {result.messages} messages on {len(result.topics)} "
             f"topics into '{result.output}'{kept}", f'  lost: {lost}']
    lines += [f'  {p}' for p in result.problems]
    sys.stdout.write('\n'.join(lines) + '\n')
    return EXIT_OK


def run_replay(args: argparse.Namespace) -> int:
    from rclpy.parameter import Parameter

    from agas_common.node_main import spin_node

    from ..bag_player import BagPlayer
    from ..bagfile import BagError, message_class, parse_remaps, parse_topics

    info = _read_info(args.path)
    try:
        topics = parse_topics(' '.join(args.topics), '--topics')
        parse_remaps(' '.join(args.remap), '--remap')
        types = {t.name: t.type for t in info.topics}
        missing = [t for t in topics if t not in types]
        if missing:
            raise BagError(f"--topics: {', '.join(missing)} not in bag '{args.path}'")
        for name in topics or types:
            message_class(types[name])
    except BagError as exc:
        raise CliError(str(exc)) from None
    if not args.rate > 0.0:
        raise CliError(f'--rate {args.rate:g}: must be > 0')
    overrides = {'bag': args.path, 'rate': float(args.rate), 'topics': ' '.join(topics),
                 'remap': ' '.join(args.remap), 'start_paused': args.start_paused,
                 'publish_clock': not args.no_clock, 'exit_at_end': not args.keep_alive}
    if args.delay is not None:
        overrides['start_delay_s'] = float(args.delay)
    return spin_node(lambda: BagPlayer(parameter_overrides=[
        Parameter(k, value=v) for k, v in overrides.items()]), ['agas'])


def run_guidance(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from agas_guidance.scenario import ScenarioError, load_scenario

    from ..bagfile import BagError
    from ..drop_launcher import DropFailed
    from ..replay import replay_guidance
    from .drop import default_scenario

    _read_info(args.path)
    try:
        scenario = load_scenario(args.scenario or default_scenario(), seed=args.seed)
    except ScenarioError as exc:
        raise CliError(str(exc)) from None
    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    try:
        result = replay_guidance(args.path, scenario, ctx)
    except BagError as exc:
        raise CliError(str(exc)) from None
    except DropFailed as exc:
        sys.stderr.write(f'agas bag guidance: error: {exc}\n')
        return EXIT_FAILED
    finally:
        ctx.try_shutdown()
    summary = result.summary()
    if args.json:
        print_json(summary)
    else:
        verdict = 'identical' if result.identical else \
            f'DIFFERENT from command {result.first_difference} on'
        sys.stdout.write(f"{args.path}: {summary['commands_replayed']} commands replayed, "
                         f"{verdict} the {summary['commands_recorded']} recorded; replayed "
                         f"truth: miss {summary['miss_m']:.3f} m\n")
        if not result.identical and result.guidance_waiting:
            sys.stdout.write(f'guidance: {result.guidance_waiting}\n')
    return EXIT_OK if result.identical else EXIT_FAILED


def run_scene(args: argparse.Namespace) -> int:
    from ..bagfile import BagError
    from ..plots import plot_scene
    try:
        sys.stdout.write(f'{plot_scene(args.path, args.plot)}\n')
    except BagError as exc:
        raise CliError(str(exc)) from None
    return EXIT_OK
