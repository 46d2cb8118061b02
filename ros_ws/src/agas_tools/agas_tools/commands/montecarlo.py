"""``agas montecarlo``: the batch Monte Carlo of guided drops (the AGAS paper's study)."""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from ..cli import EXIT_OK, CliError, print_json


def add_parser(sub) -> None:
    p = sub.add_parser('montecarlo', help='batch Monte Carlo of guided drops (the paper study)',
                       description='Fly the config\'s drops in the batch engine (no ROS), '
                                   'vectorised over drops, and report CEP, miss percentiles, '
                                   'control inputs, breakdowns by SA and forecast age and the '
                                   'sensitivity to each factor. Same seed, same results, '
                                   'whatever --workers.')
    p.add_argument('--config', metavar='FILE', help='Monte Carlo config (default: the paper '
                   'study, agas_guidance/config/montecarlo_paper.yaml)')
    p.add_argument('--runs', type=int, metavar='N', help="number of drops (default: the "
                   "config's)")
    p.add_argument('--seed', type=int, metavar='N', help="root seed (default: the config's)")
    p.add_argument('--workers', type=int, default=len(os.sched_getaffinity(0)), metavar='N',
                   help="processes flying drops at once with the local pool (default: this "
                        "machine's cores, %(default)s); the results do not depend on it")
    p.add_argument('--scheduler', metavar='SPEC',
                   help='fly the chunks on Dask instead of the local process pool: local[:N] '
                        '(a LocalCluster of N worker processes, N default: the cores) or '
                        'tcp://HOST:PORT (a running dask scheduler)')
    p.add_argument('--chunk-size', type=int, metavar='N',
                   help='drops per chunk of the batch engine (default: split the runs evenly '
                        'over the workers, at most 600 a chunk); the results do not depend '
                        'on it')
    p.add_argument('--navigation', choices=('raw', 'kalman'),
                   help="override the config's navigation mode")
    p.add_argument('--law', help="override the config's guidance law (bang_bang, pip)")
    p.add_argument('--compare', metavar='LAWS',
                   help='comma-separated guidance laws (e.g. bang_bang,pip) flown on the same '
                        'drops: one table side by side, --json one object per law, --plot one '
                        'impact scatter with every CEP circle')
    p.add_argument('--freeze', action='store_true',
                   help='also fly the drops again with each random factor frozen at its '
                        'nominal value (one-at-a-time sensitivity)')
    p.add_argument('--export', metavar='I', type=int, nargs='+', default=[],
                   help='with --out: write drops I ... as scenario files for agas drop')
    p.add_argument('--sweep', nargs='*', metavar='FACTOR=GRID',
                   help="fly the drops over a grid of one or two factors (common random "
                        "numbers) and report CEP, mean miss and inputs per cell: the config's "
                        'sweep block, or FACTOR=V1,V2,... / FACTOR=LOW:HIGH:COUNT, e.g. '
                        'wind.forecast_age_h=0:6:7')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--plot', metavar='PNG', help='write the four-panel figure (with --sweep: '
                   'a line plot over one factor, a heat map over two)')
    p.add_argument('--out', metavar='DIR', help='stream the per-drop rows into '
                   'DIR/drops.parquet as chunks finish, then write summary.json, drops.csv, '
                   'config.yaml and montecarlo.png (and exported drops) into DIR; DIR must '
                   'not hold a study yet')
    p.add_argument('--resume', action='store_true',
                   help='with --out: complete the interrupted study in DIR (same config, '
                        'runs and seed), flying only the drops not written yet')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.workers > 1 and args.scheduler is None:     # the pool's server imports meanwhile
        from agas_guidance.montecarlo_pool import start_pool_server
        start_pool_server()
    from agas_guidance import montecarlo as mc

    if args.workers < 1:
        raise CliError(f'--workers = {args.workers}; allowed: an integer >= 1')
    if args.chunk_size is not None and args.chunk_size < 1:
        raise CliError(f'--chunk-size = {args.chunk_size}; allowed: an integer >= 1')
    if args.export and not args.out:
        raise CliError('--export needs --out DIR (where to write the scenario files)')
    if args.resume and not args.out:
        raise CliError('--resume needs --out DIR (the study to complete)')
    if args.sweep is not None and (args.freeze or args.export):
        raise CliError(f"--sweep: not with {'--freeze' if args.freeze else '--export'}")
    try:
        if args.scheduler is not None:
            mc.parse_scheduler(args.scheduler)
        config = mc.load_config(args.config or mc.default_config_path())
        if any(v is not None for v in (args.runs, args.seed, args.navigation, args.law)) \
                or args.sweep:
            doc = config.to_doc()
            if args.sweep:
                doc['sweep'] = {'factors': [_sweep_axis(item) for item in args.sweep]}
            config = mc.config_from_dict(doc, runs=args.runs, seed=args.seed,
                                         navigation=args.navigation, law=args.law)
        if args.sweep == [] and not config.sweep:
            raise CliError('--sweep: the config has no sweep block; name the factors, e.g. '
                           '--sweep wind.forecast_age_h=0:6:7')
        if args.sweep is not None:
            mc.sweep_cells(config)                      # every cell valid before flying
    except mc.MonteCarloError as exc:
        raise CliError(str(exc)) from None
    if args.compare is not None:
        if args.sweep is not None:
            raise CliError('--compare cannot be combined with --sweep (sweep scenario.law '
                           'instead)')
        return _compare(args, config)
    if args.sweep is not None:
        return _run_sweep(args, config)
    bad = [i for i in args.export if not 0 <= i < config.runs]
    if bad:
        raise CliError(f'--export {bad[0]}: no such drop; allowed: 0 ... {config.runs - 1}')

    store = None
    try:
        if args.out:
            store = mc.StudyStore(args.out, config, resume=args.resume)
        bar = _progress_bar(config.runs, quiet=args.json,
                            initial=0 if store is None else store.resumed)
        try:
            result = mc.run_montecarlo(config, workers=args.workers, chunk_size=args.chunk_size,
                                       progress=None if bar is None else _updater(bar),
                                       scheduler=args.scheduler, store=store)
            oat = mc.one_at_a_time(config, args.workers, result) if args.freeze else None
        finally:
            if bar is not None:
                bar.close()
    except mc.MonteCarloError as exc:
        raise CliError(str(exc)) from None
    except KeyboardInterrupt:
        if store is not None:
            sys.stderr.write(f'agas montecarlo: interrupted; {store.written_indices().size} of '
                             f'{config.runs} drops are in {args.out}: complete them with '
                             '--resume\n')
        raise
    summary = mc.summarize(result)
    if store is not None and args.resume:
        summary['resumed_drops'] = store.resumed
    if oat is not None:
        summary['one_at_a_time'] = oat
    outputs = {}
    if args.out:
        outputs = _write_outputs(Path(args.out), config, result, summary, args.export)
    if args.plot:
        outputs['plot'] = str(_plot(result, config, args.plot))
    return _finish(args, summary, outputs, 'summary.json', _report)


def _finish(args: argparse.Namespace, document: dict, outputs: dict, name: str,
            report) -> int:
    """Add the outputs to the document, write it as ``--out``/``name``, print it."""
    if outputs:
        document['outputs'] = outputs
    if args.out:
        (Path(args.out) / name).write_text(json.dumps(document, indent=2) + '\n',
                                           encoding='utf-8')
    if args.json:
        print_json(document)
    else:
        sys.stdout.write(report(document))
    return EXIT_OK


def _grid_value(text: str):
    """A grid value typed on the command line: a number, true/false, else a name."""
    if text in ('true', 'false'):
        return text == 'true'
    try:
        return float(text)
    except ValueError:
        return text


def _sweep_axis(item: str) -> dict:
    """``FACTOR=V1,V2,...`` or ``FACTOR=LOW:HIGH:COUNT`` -> a sweep.factors entry (validated
    with the config)."""
    factor, sep, grid = item.partition('=')
    if not sep or not factor or not grid:
        raise CliError(f'--sweep {item!r}: must be FACTOR=V1,V2,... or FACTOR=LOW:HIGH:COUNT')
    parts = grid.split(':')
    if len(parts) == 3:
        try:
            low, high, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise CliError(f'--sweep {item!r}: LOW:HIGH:COUNT must be two numbers and an '
                           'integer') from None
        return {'factor': factor, 'low': low, 'high': high, 'count': count}
    return {'factor': factor, 'values': [_grid_value(v) for v in grid.split(',')]}


def _run_sweep(args: argparse.Namespace, config) -> int:
    from agas_guidance import montecarlo as mc

    cells = len(mc.sweep_cells(config))
    bar = _progress_bar(cells * config.runs, quiet=args.json)
    try:
        table = mc.run_sweep(config, workers=args.workers, chunk_size=args.chunk_size,
                             progress=None if bar is None else _updater(bar),
                             scheduler=args.scheduler, out=args.out, resume=args.resume)
    except mc.MonteCarloError as exc:
        raise CliError(str(exc)) from None
    finally:
        if bar is not None:
            bar.close()
    outputs = {}
    if args.out:
        out = Path(args.out)
        outputs['csv'] = str(mc.write_sweep_csv(table, out / 'sweep.csv'))
        outputs['json'] = str(out / 'sweep.json')
    if args.plot:
        from agas_guidance.montecarlo.plots import plot_sweep
        outputs['plot'] = str(plot_sweep(table, args.plot))
    return _finish(args, table, outputs, 'sweep.json', _sweep_report)


def _sweep_report(t: dict) -> str:
    names = t['factors']
    lines = [f"sweep of {t['name']}: {len(t['cells'])} cells x {t['runs']} drops, seed "
             f"{t['seed']} (common random numbers), {t['wall_s']:.1f} s",
             ''.join(f'{n:>24s}' for n in names)
             + f"{'CEP m':>8s}{'mean m':>8s}{'p95 m':>8s}{'inputs':>8s}{'max':>5s}{'>budget':>9s}"]
    for c in t['cells']:
        lines.append(''.join(f"{(f'{v:g}' if isinstance(v, float) else str(v)):>24s}"
                             for v in c['values'].values())
                     + f"{c['cep_m']:>8.1f}{c['mean_miss_m']:>8.1f}{c['p95_miss_m']:>8.0f}"
                       f"{c['mean_inputs']:>8.1f}{c['max_inputs']:>5d}"
                       f"{c['frac_over_budget']:>9.1%}")
    for key, value in t.get('outputs', {}).items():
        lines.append(f'{key}: {value}')
    return '\n'.join(lines) + '\n'


def _compare(args: argparse.Namespace, config) -> int:
    """``--compare LAWS``: every law on the same drops (common random numbers)."""
    from agas_guidance import montecarlo as mc
    from agas_guidance.schemas import LAWS

    laws = [law.strip() for law in args.compare.split(',')]
    for law in laws:
        if law not in LAWS:
            raise CliError(f"--compare: law '{law}' unknown; allowed: {', '.join(LAWS)}")
    if len(set(laws)) != len(laws) or not laws:
        raise CliError('--compare: name each law once, e.g. --compare bang_bang,pip')
    if args.freeze or args.out or args.export:
        raise CliError('--compare cannot be combined with --freeze, --out or --export')
    results, summaries = {}, []
    for law in laws:
        cfg = mc.config_from_dict(config.to_doc(), law=law)
        bar = _progress_bar(cfg.runs, quiet=args.json)
        try:
            results[law] = mc.run_montecarlo(cfg, workers=args.workers,
                                             progress=None if bar is None else _updater(bar))
        finally:
            if bar is not None:
                bar.close()
        summaries.append(mc.summarize(results[law]))
    if args.plot:
        from agas_guidance.montecarlo.plots import plot_compare
        path = str(plot_compare(results, args.plot))
        for s in summaries:
            s['outputs'] = {'plot': path}
    if args.json:
        print_json(summaries)
    else:
        sys.stdout.write(_compare_report(summaries))
    return EXIT_OK


def _compare_report(summaries: list[dict]) -> str:
    s0 = summaries[0]
    rows = [('CEP (median miss), m', 'cep_m', '.1f'), ('mean miss, m', 'mean_miss_m', '.1f'),
            ('95 % miss, m', 'p95_miss_m', '.0f'), ('inputs mean', 'mean_inputs', '.1f'),
            ('inputs max', 'max_inputs', 'd'), ('over the gas budget', 'frac_over_budget', '.1%'),
            ('wall time, s', 'wall_s', '.1f')]
    lines = [f"{s0['name']}: {s0['runs']} drops, seed {s0['seed']}, {s0['navigation']} "
             f"navigation, the same drops for every law",
             f"{'':24s}" + ''.join(f"{s['law']:>12s}" for s in summaries)]
    for label, key, fmt in rows:
        lines.append(f'{label:24s}' + ''.join(f'{s[key]:>12{fmt}}' for s in summaries))
    if 'outputs' in s0:
        lines.append(f"plot: {s0['outputs']['plot']}")
    return '\n'.join(lines) + '\n'


def _progress_bar(total: int, quiet: bool, initial: int = 0):
    """A tqdm bar on stderr (drops landed, drops/s, ETA) when it is a terminal and --json is
    not given, else None; ``initial``: drops already written (a resumed study)."""
    if quiet or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit='drop', desc='drops landed',
                file=sys.stderr, dynamic_ncols=True)


def _updater(bar):
    def update(landed: int) -> None:
        bar.update(landed - bar.n)
    return update


def _plot(result, config, path) -> Path:
    from agas_guidance import montecarlo as mc
    from agas_guidance.montecarlo.plots import plot_montecarlo
    return plot_montecarlo(result, mc.sample_tracks(config, result), path)


def _write_outputs(out: Path, config, result, summary: dict, export: list[int]) -> dict:
    import yaml

    from agas_guidance import montecarlo as mc

    out.mkdir(parents=True, exist_ok=True)
    (out / 'config.yaml').write_text(yaml.safe_dump(config.to_doc(), sort_keys=False),
                                     encoding='utf-8')
    files = {'summary': str(out / 'summary.json'), 'config': str(out / 'config.yaml'),
             'parquet': str(out / mc.DROPS_FILE),
             'csv': str(mc.write_csv(result, out / 'drops.csv')),
             'plot': str(_plot(result, config, out / 'montecarlo.png'))}
    if export:
        files['scenarios'] = [str(mc.write_drop(d, config, out / 'drops' / f'drop_{d.index:05d}'))
                              for d in mc.sample_drops(config, export)]
    return files


#: Row labels of the faults drawn per drop (summary 'by_fault').
FAULT_LABELS = {'none': 'no fault', 'stuck_riser': 'stuck riser', 'gas_leak': 'gas leak',
                'compass_bias_jump': 'bias jump', 'gps_outage': 'GPS outage'}


def _report(s: dict) -> str:
    """The human-readable summary."""
    p = s['paper']
    lines = [
        f"{s['name']}: {s['runs']} drops, seed {s['seed']}, {s['navigation']} navigation, "
        f"{s['workers']} worker(s), {s['wall_s']:.1f} s ({s['drops_per_s']} drops/s)",
        f"{'':22s}{'this run':>12s}{'paper':>12s}",
        f"{'CEP (median miss)':22s}{s['cep_m']:>10.1f} m{p['cep_m']:>10.1f} m",
        f"{'mean miss':22s}{s['mean_miss_m']:>10.1f} m{p['mean_miss_m']:>10.1f} m",
        f"{'90 / 95 % miss':22s}{s['p90_miss_m']:>6.0f} /{s['p95_miss_m']:>4.0f} m",
        f"{'inputs mean / max':22s}{s['mean_inputs']:>7.1f} /{s['max_inputs']:>3d}"
        f"{p['mean_inputs']:>8d} /{p['max_inputs']:>3d}",
        f"{'over the gas budget':22s}{s['frac_over_budget']:>11.1%} (> {s['gas_budget_inputs']} "
        f"inputs, {'enforced' if s['budget_enforced'] else 'counted, not enforced'})",
        '',
        f"{'':14s}{'drops':>6s}{'CEP m':>8s}{'mean m':>8s}{'p95 m':>8s}{'inputs':>8s}",
    ]
    rows = [(f'SA {k}', v) for k, v in s['by_sa'].items()]
    rows += [(f"age {a['age_h'][0]:g}-{a['age_h'][1]:g} h", a) for a in s['by_forecast_age']]
    rows += [(FAULT_LABELS[k], v) for k, v in s.get('by_fault', {}).items()]
    for label, v in rows:
        if v['runs']:
            lines.append(f"{label:14s}{v['runs']:>6d}{v['cep_m']:>8.1f}{v['mean_miss_m']:>8.1f}"
                         f"{v['p95_miss_m']:>8.0f}{v['mean_inputs']:>8.1f}")
    lines += ['', 'sensitivity of the miss (from these drops)',
              f"{'factor':20s}{'variable':32s}{'rho':>7s}{'eps^2':>7s}{'low':>7s}{'high':>7s}"]
    for row in s['sensitivity']:
        if row['spearman_rho'] is None:
            lines.append(f"{row['factor']:20s}{row['variable']:32s}{'(not varied)':>14s}")
            continue
        lines.append(f"{row['factor']:20s}{row['variable']:32s}{row['spearman_rho']:>7.2f}"
                     f"{row['effect_size']:>7.3f}{row['low_mean_miss_m']:>7.0f}"
                     f"{row['high_mean_miss_m']:>7.0f}")
    lines.append('(rho: Spearman rank correlation; eps^2: share of the miss variance the factor '
                 'explains alone; low/high: mean miss, m, of the lowest/highest third)')
    if 'one_at_a_time' in s:
        lines += ['', 'one at a time: the same drops with one factor frozen',
                  f"{'frozen':20s}{'CEP m':>8s}{'mean m':>8s}{'p95 m':>8s}{'inputs':>8s}"]
        for row in s['one_at_a_time']:
            lines.append(f"{row['frozen']:20s}{row['cep_m']:>8.1f}{row['mean_miss_m']:>8.1f}"
                         f"{row['p95_miss_m']:>8.0f}{row['mean_inputs']:>8.1f}")
    for key, value in s.get('outputs', {}).items():
        lines.append(f'{key}: {value}')
    return '\n'.join(lines) + '\n'
