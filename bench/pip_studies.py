"""The guidance-law study of docs/montecarlo.md section 11: every table and figure.

    ros_ws/scripts/with_env.sh python bench/pip_studies.py [--runs 600] [--figures docs/figures]

Flies `bang_bang` and `pip` on the same drops (common random numbers) of the paper study and
of harder variants (Dryden turbulence on, a 6 h old forecast, fast turns, the harder config),
then the error budget (perfect wind knowledge: the forecast is the actual wind; perfect
navigation: perfect GPS and compass; both), and prints Markdown tables. With --figures it
writes montecarlo_compare.png (impact scatter, both CEP circles) and wind_estimate.png
(estimated vs true wind over one drop). About 10 minutes on two cores.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from agas_guidance import montecarlo as mc
from agas_guidance.batch_engine import run_drops
from agas_guidance.montecarlo import runner
from agas_guidance.montecarlo.plots import plot_compare

LAWS = ('bang_bang', 'pip')
ENFORCED = 'bang_bang, 25 enforced'


def variants(base: dict, runs: int) -> list[tuple[str, dict]]:
    def with_(**changes):
        doc = {**base, 'runs': runs, 'scenario': dict(base['scenario']),
               'factors': {**base['factors'], 'wind': dict(base['factors']['wind'])}}
        for key, value in changes.items():
            where, name = key.split('__')
            (doc['scenario'] if where == 'scenario' else
             doc['factors']['wind'] if where == 'wind' else doc['factors'])[name] = value
        return doc
    harder = mc.load_config(mc.default_config_path().with_name('montecarlo_harder.yaml'))
    hard = harder.to_doc()
    hard['runs'] = runs
    return [('paper study', with_()),
            ('+ Dryden turbulence, light (W20 7.7 m/s)', with_(scenario__turbulence_w20_mps=7.7)),
            ('+ forecast 6 h old (every drop)', with_(wind__forecast_age_h=6.0)),
            ('+ fast turns, N(8, 1) deg/s', with_(factors__turn_rate_deg_s={
                'dist': 'normal', 'mean': 8.0, 'sigma': 1.0})),
            ('harder config (winds 3-12 m/s, P(SA) 0.7, N(5, 2) deg/s, offsets 150 m)', hard),
            ('harder config + turbulence', {**hard, 'scenario': {**hard['scenario'],
                                                                 'turbulence_w20_mps': 7.7}})]


def fly(doc: dict, law: str, perfect: str = ''):
    if law == ENFORCED:            # the actuators refuse vents beyond the budget
        doc = {**doc, 'scenario': {**doc['scenario'], 'pma': {
            **doc['scenario'].get('pma', {}), 'enforce_budget': True}}}
        law = 'bang_bang'
    config = mc.config_from_dict(doc, law=law)
    sample = runner.sample_drops

    def perfected(cfg, indices):
        out = []
        for d in sample(cfg, indices):
            s = d.scenario
            if 'wind' in perfect:
                s = replace(s, forecast=s.actual)
            if 'nav' in perfect:
                s = replace(s, gps_model='perfect', compass_mode='perfect', compass_bias_deg=0.0)
            out.append(replace(d, scenario=s))
        return out

    runner.sample_drops = perfected if perfect else sample
    try:
        return mc.run_montecarlo(config)
    finally:
        runner.sample_drops = sample


def row(label: str, results: dict) -> str:
    cells = []
    for law in results:
        s = mc.summarize(results[law])
        cells.append(f"{s['cep_m']:.1f} m / {s['mean_miss_m']:.0f} m / {s['mean_inputs']:.1f}"
                     f" / {s['max_inputs']} / {100 * s['frac_over_budget']:.1f} %")
    ratio = results['pip'].wall_s / results['bang_bang'].wall_s
    return f'| {label} | ' + ' | '.join(cells) + f' | {ratio:.1f}x |'


def wind_figure(doc: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    config = mc.config_from_dict({**doc, 'runs': 8}, law='pip')
    drop = mc.sample_drops(config, [3])[0]
    r = run_drops([drop.scenario], record=True)
    log = r.log.arrays()
    fly_ = log['flying'][0]
    z = log['truth_enu'][0][fly_, 2]
    est = log['wind_en'][0][fly_]
    s = drop.scenario
    fig, axes = plt.subplots(1, 2, figsize=(11, 6), sharey=True)
    for c, (ax, name) in enumerate(zip(axes, ('east', 'north'), strict=True)):
        grid = np.linspace(0.0, s.release_altitude_m, 300)
        ax.plot(s.actual.at(grid)[:, c], grid, 'k', lw=1.5, label='true (actual) wind')
        ax.plot(s.forecast.at(grid)[:, c], grid, '--', color='0.5',
                label=f'forecast ({drop.values["forecast_age_h"]:.1f} h old)')
        ax.plot(est[:, c], z, '.', ms=3, color='tab:blue', label='online estimate (pip)')
        ax.set(xlabel=f'wind {name}, m/s (blowing toward)', title=f'{name} component')
        ax.grid(alpha=0.3)
    axes[0].set_ylabel('height above the drop zone, m')
    axes[0].legend(fontsize=8)
    fig.suptitle(f'{s.name}: GPS {s.gps_model}, miss {r.miss_m[0]:.0f} m, '
                 f'{r.control_inputs[0]} inputs')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=600)
    parser.add_argument('--figures', metavar='DIR')
    args = parser.parse_args()
    base = mc.load_config(mc.default_config_path()).to_doc()
    print('| config | bang_bang: CEP / mean / inputs mean / max / over 25 | bang_bang, 25 '
          'enforced: same | pip: same | pip / bang_bang wall |')
    print('|---|---|---|---|---|')
    paper = None
    for label, doc in variants(base, args.runs):
        results = {law: fly(doc, law) for law in (LAWS[0], ENFORCED, LAWS[1])}
        paper = paper or {law: results[law] for law in LAWS}
        print(row(label, results), flush=True)
    print('\nerror budget (paper study)\n')
    print('| knowledge | bang_bang: CEP / mean / inputs mean / max / over 25 | pip: same | '
          'pip / bang_bang wall |')
    print('|---|---|---|---|')
    print(row('as flown (forecast wind, raw GPS)', paper))
    doc = {**base, 'runs': args.runs}
    for perfect, label in (('wind', 'perfect wind (forecast = actual)'),
                           ('nav', 'perfect navigation (GPS, compass)'),
                           ('wind+nav', 'both')):
        print(row(label, {law: fly(doc, law, perfect) for law in LAWS}), flush=True)
    if args.figures:
        out = Path(args.figures)
        plot_compare(paper, out / 'montecarlo_compare.png')
        wind_figure(doc, out / 'wind_estimate.png')
        print(f'figures: {out}/montecarlo_compare.png, {out}/wind_estimate.png')


if __name__ == '__main__':
    main()
