"""The Monte Carlo studies of docs/montecarlo.md: paper reproduction, raw vs Kalman navigation,
one-at-a-time sensitivity, robustness of the calibration, the turn-rate limit, figures.

    ros_ws/scripts/with_env.sh python bench/montecarlo_studies.py [--workers 2]
        [--figures docs/figures] [--json out/montecarlo_studies.json] [--quick]

Every study flies the 600 drops of montecarlo_paper.yaml (seed 2001) or a variant of it in
which one choice is changed; the drops are paired (common random numbers), so differences
between rows are the effect of the change. Prints markdown tables; --figures writes
montecarlo_raw.png, montecarlo_kalman.png, montecarlo_factors.png and
montecarlo_sweep_forecast_age.png. About 5 minutes on two
cores (--quick: 200 drops and fewer variants).
"""
from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path

import numpy as np

from agas_guidance import montecarlo as mc
from agas_guidance.montecarlo.plots import plot_montecarlo, plot_sweep

COLUMNS = ('cep_m', 'mean_miss_m', 'p95_miss_m', 'mean_inputs', 'max_inputs',
           'frac_over_budget')

#: One change at a time to each calibrated choice of the paper config.
VARIANTS = [
    ('layer sigma 1.8 m/s (2.2)', 'factors.wind.layer_sigma_mps', 1.8),
    ('layer sigma 2.6 m/s', 'factors.wind.layer_sigma_mps', 2.6),
    ('layer length 100 m (200)', 'factors.wind.layer_length_m', 100.0),
    ('layer length 400 m', 'factors.wind.layer_length_m', 400.0),
    ('error growth 0.15 m/s/h (0.22)', 'factors.wind.error_growth_mps_per_h', 0.15),
    ('error growth 0.30 m/s/h', 'factors.wind.error_growth_mps_per_h', 0.30),
    ('error at 0 h 0.4 m/s (0.8)', 'factors.wind.error_sigma_mps', 0.4),
    ('error length 1200 m (600)', 'factors.wind.error_length_m', 1200.0),
    ('forecast age 0-3 h (0-6)', 'factors.wind.forecast_age_h',
     {'dist': 'uniform', 'low': 0.0, 'high': 3.0}),
    ('P(SA on) 0.5 (0.35)', 'factors.sa', {'dist': 'bernoulli', 'p': 0.5}),
    ('P(SA on) 0.2', 'factors.sa', {'dist': 'bernoulli', 'p': 0.2}),
    ('release offset sigma 100 m (50)', 'factors.release_offset_m',
     {'dist': 'normal', 'mean': 0.0, 'sigma': 100.0}),
    ('release 1400-2200 m (1800-2600)', 'factors.release_altitude_m',
     {'dist': 'uniform', 'low': 1400.0, 'high': 2200.0}),
    ('release 2200-3000 m', 'factors.release_altitude_m',
     {'dist': 'uniform', 'low': 2200.0, 'high': 3000.0}),
    ('surface wind 1-12 m/s (1-6)', 'factors.wind.surface_speed_mps',
     {'dist': 'uniform', 'low': 1.0, 'high': 12.0}),
]
TURN_MEANS = (1.8, 4.0, 8.0, 12.0, 16.0)


def variant(doc: dict, dotted: str, value) -> dict:
    d = copy.deepcopy(doc)
    node = d
    *path, last = dotted.split('.')
    for part in path:
        node = node[part]
    node[last] = value
    return d


def row(label: str, s: dict) -> dict:
    return {'label': label, **{k: s[k] for k in COLUMNS}}


def table(rows: list[dict], title: str) -> None:
    print(f'\n### {title}\n')
    print('| | CEP m | mean miss m | p95 m | inputs mean | max | over 25 |')
    print('|---|---|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['label']} | {r['cep_m']:.1f} | {r['mean_miss_m']:.1f} | "
              f"{r['p95_miss_m']:.0f} | {r['mean_inputs']:.1f} | {r['max_inputs']} | "
              f"{r['frac_over_budget']:.1%} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--figures', metavar='DIR')
    ap.add_argument('--json', metavar='FILE')
    ap.add_argument('--quick', action='store_true')
    args = ap.parse_args()
    base = mc.load_config(mc.default_config_path())
    runs = 200 if args.quick else base.runs
    doc = mc.config_from_dict(base.to_doc(), runs=runs).to_doc()
    out: dict = {}

    def fly(d: dict, navigation: str | None = None):
        cfg = mc.config_from_dict(d, navigation=navigation)
        r = mc.run_montecarlo(cfg, workers=args.workers)
        return cfg, r, mc.summarize(r)

    paper = {'label': 'paper', 'cep_m': 210 * mc.FT_M, 'mean_miss_m': 309 * mc.FT_M,
             'p95_miss_m': float('nan'), 'mean_inputs': 15, 'max_inputs': 33,
             'frac_over_budget': float('nan')}
    main_rows, results = [paper], {}
    for nav in ('raw', 'kalman'):
        cfg, r, s = fly(doc, nav)
        results[nav] = (cfg, r, s)
        main_rows.append(row(f'{nav} navigation', s))
        out[nav] = s
        if args.figures:
            plot_montecarlo(r, mc.sample_tracks(cfg, r),
                            Path(args.figures) / f'montecarlo_{nav}.png')
    off = variant(doc, 'scenario.guidance', {'enabled': False, 'navigation': 'raw'})
    _, _, s = fly(off)
    main_rows.append(row('uncontrolled (guidance off)', s))
    out['uncontrolled'] = s
    table(main_rows, f'{runs} drops, seed {base.seed}: the paper, raw and Kalman navigation')

    raw_cfg, raw, raw_s = results['raw']
    kal = results['kalman'][1]
    better = float((kal.miss_m < raw.miss_m).mean())
    print(f'\nKalman vs raw, drop by drop: Kalman nearer the target in {better:.0%} of the '
          f'drops; median change {np.median(kal.miss_m - raw.miss_m):+.1f} m; inputs '
          f'{np.mean(kal.control_inputs - raw.control_inputs):+.1f} on average')
    out['kalman_vs_raw'] = {'kalman_better_frac': better}

    for nav in ('raw', 'kalman'):
        cfg, r, _ = results[nav]
        oat = mc.one_at_a_time(cfg, args.workers, r)
        out[f'one_at_a_time_{nav}'] = oat
        table([{'label': 'all six random' if o['frozen'] == 'none' else
                f"{o['frozen']} frozen", **o} for o in oat],
              f'one factor frozen at a time ({nav} navigation; wind: forecast age 0 h)')

    seeds = [row(f'seed {sd}', fly(mc.config_from_dict(doc, seed=sd).to_doc())[2])
             for sd in ((2001, 1, 2) if args.quick else (2001, 1, 2, 3, 4))]
    out['seeds'] = seeds
    cep = [r['cep_m'] for r in seeds]
    table(seeds, f'other root seeds (CEP {np.mean(cep):.1f} +/- {np.std(cep, ddof=1):.1f} m)')

    variants = [row('paper config', raw_s)]
    for label, dotted, value in (VARIANTS[::3] if args.quick else VARIANTS):
        variants.append(row(label, fly(variant(doc, dotted, value))[2]))
    out['variants'] = variants
    table(variants, 'one calibrated choice changed at a time (raw navigation)')

    sweep, enforced = [], []
    for m in TURN_MEANS:
        d = variant(doc, 'factors.turn_rate_deg_s', {'dist': 'normal', 'mean': m,
                                                      'sigma': 1.0})
        sweep.append(row(f'turn rate N({m:g}, 1) deg/s', fly(d)[2]))
        d = variant(d, 'scenario.pma', {'gas_budget_inputs': 25, 'enforce_budget': True})
        enforced.append(row(f'turn rate N({m:g}, 1) deg/s, 25 inputs enforced', fly(d)[2]))
    out['turn_rate'], out['turn_rate_enforced'] = sweep, enforced
    table(sweep + enforced,
          'faster rotating canopies (paper: "sufficient control may not be possible")')

    ages = variant(doc, 'sweep', {'factors': [{'factor': 'wind.forecast_age_h', 'low': 0.0,
                                                'high': 6.0, 'count': 7}]})
    ages = mc.run_sweep(mc.config_from_dict(ages), workers=args.workers)
    out['sweep_forecast_age'] = ages
    table([{'label': f"forecast age {c['values']['wind.forecast_age_h']:g} h", **c}
           for c in ages['cells']], 'sweep: forecast age fixed per cell (common random numbers)')

    if args.figures:
        factors_figure(raw_s, sweep, enforced, Path(args.figures) / 'montecarlo_factors.png')
        plot_sweep(ages, Path(args.figures) / 'montecarlo_sweep_forecast_age.png')
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(out, indent=2, default=float) + '\n')


def factors_figure(s: dict, sweep: list[dict], enforced: list[dict], path: Path) -> None:
    """CEP and mean miss by forecast age (the dominant factor) and against the turn rate."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    ages = [sum(x['age_h']) / 2 for x in s['by_forecast_age']]
    for key, label in (('cep_m', 'CEP'), ('mean_miss_m', 'mean miss'), ('p95_miss_m', '95 %')):
        a.plot(ages, [x[key] for x in s['by_forecast_age']], 'o-', label=label)
    a.axhline(210 * mc.FT_M, color='tab:red', ls='--', lw=1, label='paper CEP (all drops)')
    a.set_xlabel('forecast age (h), 1-h bins')
    a.set_ylabel('miss (m)')
    a.set_title('the age of the forecast')
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)
    means = list(TURN_MEANS)
    for key, label in (('cep_m', 'CEP'), ('mean_miss_m', 'mean miss')):
        line, = b.plot(means, [x[key] for x in sweep], 'o-', label=f'{label}, budget counted')
        b.plot(means, [x[key] for x in enforced], 'o:', color=line.get_color(),
               label=f'{label}, 25 inputs enforced')
    b2 = b.twinx()
    b2.plot(means, [x['mean_inputs'] for x in sweep], 's--', color='tab:green',
            label='mean inputs (budget counted)')
    b2.set_ylabel('control inputs per drop')
    b.axvline(1.8, color='0.5', ls=':', lw=1)
    b.set_xlabel('mean turn rate (deg/s), sigma 1 deg/s')
    b.set_ylabel('miss (m)')
    b.set_title('faster rotating canopies')
    b.grid(True, alpha=0.3)
    b.legend(fontsize=8, loc='upper left')
    b2.legend(fontsize=8, loc='lower right')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == '__main__':
    main()
