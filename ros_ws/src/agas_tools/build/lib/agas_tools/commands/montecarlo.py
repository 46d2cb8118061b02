"""``agas montecarlo``: the batch Monte Carlo of guided drops (the AGAS paper's study)."""
from __future__ import annotations

import argparse
import json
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
    p.add_argument('--workers', type=int, default=1, metavar='N',
                   help='processes flying drops at once (default 1)')
    p.add_argument('--navigation', choices=('raw', 'kalman'),
                   help="override the config's navigation mode")
    p.add_argument('--freeze', action='store_true',
                   help='also fly the drops again with each random factor frozen at its '
                        'nominal value (one-at-a-time sensitivity)')
    p.add_argument('--export', metavar='I', type=int, nargs='+', default=[],
                   help='with --out: write drops I ... as scenario files for agas drop')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--plot', metavar='PNG', help='write the four-panel figure')
    p.add_argument('--out', metavar='DIR', help='write summary.json, drops.csv, config.yaml '
                   'and montecarlo.png (and exported drops) into DIR')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from agas_guidance import montecarlo as mc

    if args.workers < 1:
        raise CliError(f'--workers = {args.workers}; allowed: an integer >= 1')
    if args.export and not args.out:
        raise CliError('--export needs --out DIR (where to write the scenario files)')
    try:
        config = mc.load_config(args.config or mc.default_config_path())
        if args.runs is not None or args.seed is not None or args.navigation is not None:
            config = mc.config_from_dict(config.to_doc(), runs=args.runs, seed=args.seed,
                                         navigation=args.navigation)
    except mc.MonteCarloError as exc:
        raise CliError(str(exc)) from None
    bad = [i for i in args.export if not 0 <= i < config.runs]
    if bad:
        raise CliError(f'--export {bad[0]}: no such drop; allowed: 0 ... {config.runs - 1}')

    bar = _progress_bar(config.runs, quiet=args.json)
    try:
        result = mc.run_montecarlo(config, workers=args.workers,
                                   progress=None if bar is None else _updater(bar))
        oat = mc.one_at_a_time(config, args.workers, result) if args.freeze else None
    finally:
        if bar is not None:
            bar.close()
    summary = mc.summarize(result)
    if oat is not None:
        summary['one_at_a_time'] = oat
    outputs = {}
    if args.out:
        outputs = _write_outputs(Path(args.out), config, result, summary, args.export)
    if args.plot:
        outputs['plot'] = str(_plot(result, config, args.plot))
    if outputs:
        summary['outputs'] = outputs
        if args.out:
            (Path(args.out) / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n',
                                                         encoding='utf-8')
    if args.json:
        print_json(summary)
    else:
        sys.stdout.write(_report(summary))
    return EXIT_OK


def _progress_bar(total: int, quiet: bool):
    """A tqdm bar on stderr when it is a terminal and --json is not given, else None."""
    if quiet or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(total=total, unit='drop', desc='drops landed', file=sys.stderr,
                dynamic_ncols=True)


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
             'csv': str(mc.write_csv(result, out / 'drops.csv')),
             'plot': str(_plot(result, config, out / 'montecarlo.png'))}
    if export:
        files['scenarios'] = [str(mc.write_drop(d, config, out / 'drops' / f'drop_{d.index:05d}'))
                              for d in mc.sample_drops(config, export)]
    return files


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
