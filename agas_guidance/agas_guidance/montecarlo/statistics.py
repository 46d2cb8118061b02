"""What a study found: miss statistics, sensitivity to each factor, the JSON summary, the
one-at-a-time freezes, the per-drop CSV and the sample tracks of the figure."""
from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import scipy.stats

from ..batch_engine import run_drops
from .config import FACTORS, MonteCarloConfig, freeze
from .drops import FAULT_KINDS, VALUE_COLUMNS, sample_drops
from .runner import MonteCarloResult, run_montecarlo

FT_M = 0.3048


def miss_statistics(miss: np.ndarray, inputs: np.ndarray, budget: int) -> dict:
    """CEP (median radial miss), mean, percentiles, control inputs of a set of drops."""
    if miss.size == 0:
        return {'runs': 0}
    return {'runs': int(miss.size), 'cep_m': float(np.median(miss)),
            'mean_miss_m': float(miss.mean()), 'p90_miss_m': float(np.percentile(miss, 90)),
            'p95_miss_m': float(np.percentile(miss, 95)), 'max_miss_m': float(miss.max()),
            'mean_inputs': float(inputs.mean()), 'max_inputs': int(inputs.max()),
            'frac_over_budget': float((inputs > budget).mean())}


def _sensitivity_variables(r: MonteCarloResult) -> list[tuple[str, str, np.ndarray]]:
    v = r.values
    return [
        ('wind', 'forecast_age_h', v['forecast_age_h']),
        ('wind', 'forecast_error_mps (realised)', r.forecast_error_mps),
        ('sa', 'sa_on', v['sa']),
        ('release_offset_m', '|offset| m', np.hypot(v['release_offset_east_m'],
                                                    v['release_offset_north_m'])),
        ('turn_rate_deg_s', '|turn rate| deg/s', np.abs(v['turn_rate_deg_s'])),
        ('release_altitude_m', 'release_altitude_m', v['release_altitude_m']),
        ('compass_bias_deg', '|compass bias| deg', np.abs(v['compass_bias_deg'])),
    ]


def _epsilon_squared(x: np.ndarray, y: np.ndarray, bins: int) -> tuple[float, list[float]]:
    """First-order sensitivity of y to x from the given data: the ANOVA effect size
    epsilon^2 = (SS_between - (B - 1) MS_within) / SS_total over B quantile bins of x (0: no
    effect beyond chance), and the mean of y per bin."""
    levels = np.unique(x)
    if levels.size <= bins:
        groups = [y[x == a] for a in levels]
    else:
        edges = np.quantile(x, np.linspace(0.0, 1.0, bins + 1))
        which = np.clip(np.searchsorted(edges, x, side='right') - 1, 0, bins - 1)
        groups = [y[which == b] for b in range(bins) if (which == b).any()]
    total = ((y - y.mean()) ** 2).sum()
    between = sum(g.size * (g.mean() - y.mean()) ** 2 for g in groups)
    within_df = y.size - len(groups)
    if total == 0.0 or within_df <= 0 or len(groups) < 2:
        return 0.0, [float(g.mean()) for g in groups]
    ms_within = (total - between) / within_df
    return float(max(0.0, (between - (len(groups) - 1) * ms_within) / total)), \
        [float(g.mean()) for g in groups]


def sensitivity(r: MonteCarloResult, bins: int = 10) -> list[dict]:
    """Per-factor sensitivity of the miss from the runs themselves: Spearman rank correlation
    of the miss with the factor's variable, the first-order effect size epsilon^2 (share of the
    miss variance the factor explains alone), and the mean miss of the drops in the lowest and
    highest third of the variable (SA: off and on)."""
    rows = []
    # Spearman's rho as the Pearson correlation of scipy's average ranks (ties: a binary factor
    # is all ties). scipy.stats.spearmanr gives the same rho, but sums in another order: for
    # the paper study's SA factor it differs in the last bit, and summaries are reproduced bit
    # for bit.
    rank_miss = scipy.stats.rankdata(r.miss_m)
    for factor, variable, x in _sensitivity_variables(r):
        row = {'factor': factor, 'variable': variable, 'spearman_rho': None,
               'effect_size': None, 'low_mean_miss_m': None, 'high_mean_miss_m': None}
        if np.ptp(x) > 0.0:
            row['spearman_rho'] = float(np.corrcoef(scipy.stats.rankdata(x), rank_miss)[0, 1])
            row['effect_size'], _ = _epsilon_squared(x, r.miss_m, bins)
            if np.unique(x).size == 2:
                low, high = x == x.min(), x == x.max()
            else:
                low, high = x <= np.quantile(x, 1 / 3), x >= np.quantile(x, 2 / 3)
            row['low_mean_miss_m'] = float(r.miss_m[low].mean())
            row['high_mean_miss_m'] = float(r.miss_m[high].mean())
        rows.append(row)
    return rows


def summarize(r: MonteCarloResult) -> dict:
    """The JSON summary: statistics, breakdowns by SA and forecast age, sensitivity."""
    budget = r.config.base.gas_budget_inputs
    out = {'name': r.config.name, 'runs': r.n, 'seed': r.config.seed,
           'navigation': r.config.base.navigation, 'law': r.config.base.law,
           **miss_statistics(r.miss_m, r.control_inputs, budget),
           'gas_budget_inputs': budget, 'budget_enforced': r.config.base.enforce_budget,
           'mean_impact_enu_m': [float(v) for v in r.impact_enu_m[:, :2].mean(axis=0)],
           'mean_flight_time_s': float(r.flight_time_s.mean())}
    sa = r.values['sa'] >= 0.5
    out['by_sa'] = {'on': miss_statistics(r.miss_m[sa], r.control_inputs[sa], budget),
                    'off': miss_statistics(r.miss_m[~sa], r.control_inputs[~sa], budget)}
    age = r.values['forecast_age_h']
    edges = np.arange(0.0, max(1.0, math.ceil(age.max())) + 1.0)
    out['by_forecast_age'] = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        inside = (age >= lo) & ((age < hi) | ((hi == edges[-1]) & (age <= hi)))
        out['by_forecast_age'].append({'age_h': [float(lo), float(hi)], **miss_statistics(
            r.miss_m[inside], r.control_inputs[inside], budget)})
    out['sensitivity'] = sensitivity(r)
    if r.config.faults:
        out['by_fault'] = {kind: miss_statistics(r.miss_m[r.fault_kind == code],
                                                 r.control_inputs[r.fault_kind == code], budget)
                           for code, kind in enumerate(FAULT_KINDS)
                           if kind == 'none' or kind in r.config.faults}
    out['paper'] = {'cep_m': 210 * FT_M, 'mean_miss_m': 309 * FT_M, 'mean_inputs': 15,
                    'max_inputs': 33}
    out['wall_s'] = round(r.wall_s, 3)
    out['workers'] = r.workers
    out['drops_per_s'] = round(r.n / r.wall_s, 1) if r.wall_s > 0 else None
    return out


def one_at_a_time(config: MonteCarloConfig, workers: int = 1,
                  full: MonteCarloResult | None = None) -> list[dict]:
    """Freeze each random factor in turn (:func:`freeze`) and fly the same drops again:
    the CEP, mean miss and inputs without that factor's variation, after the row of the full
    run (``full`` if already flown). Paired with the full run (common random numbers), so
    differences are the factor's effect, not sampling noise."""
    budget = config.base.gas_budget_inputs
    candidates = [f for f in FACTORS if (config.wind['forecast_age_h'].random if f == 'wind'
                                         else config.factors[f].random)]
    rows = []
    for factor in [None, *candidates]:
        if factor is None:
            r = full if full is not None else run_montecarlo(config, workers)
        else:
            r = run_montecarlo(freeze(config, factor), workers)
        rows.append({'frozen': factor or 'none', **miss_statistics(r.miss_m, r.control_inputs,
                                                                  budget)})
    return rows


CSV_COLUMNS = ('index', 'seed', 'gps_model', *VALUE_COLUMNS, 'forecast_error_mps',
               'impact_east_m', 'impact_north_m', 'miss_m', 'control_inputs', 'flight_time_s')


def write_csv(r: MonteCarloResult, path: str | Path) -> Path:
    """One row per drop (:data:`CSV_COLUMNS`): what made it and how it landed."""
    path = Path(path)
    with path.open('w', newline='', encoding='utf-8') as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for i in range(r.n):
            w.writerow([i, int(r.seeds[i]), 'sa' if r.values['sa'][i] >= 0.5 else 'no_sa',
                        *(repr(float(r.values[c][i])) for c in VALUE_COLUMNS),
                        repr(float(r.forecast_error_mps[i])),
                        repr(float(r.impact_enu_m[i, 0])), repr(float(r.impact_enu_m[i, 1])),
                        repr(float(r.miss_m[i])), int(r.control_inputs[i]),
                        repr(float(r.flight_time_s[i]))])
    return path


def sample_tracks(config: MonteCarloConfig, r: MonteCarloResult,
                  quantiles: Sequence[float] = (0.05, 0.5, 0.9, 0.99)) -> list[dict]:
    """Truth tracks of a few drops (those nearest the miss quantiles), re-flown with the
    epoch log: ``{'index', 'miss_m', 'inputs', 'track' (k, 3) ENU m, 'carp' (3,)}``."""
    targets = np.quantile(r.miss_m, quantiles)
    picks = list(dict.fromkeys(int(np.argmin(np.abs(r.miss_m - q))) for q in targets))
    drops = sample_drops(config, picks)
    flown = run_drops([d.scenario for d in drops], record=True)
    log = flown.log.arrays()
    tracks = []
    for j, d in enumerate(drops):
        flying = log['flying'][j]
        track = np.vstack([log['truth_enu'][j][flying], flown.impact_enu_m[j]])
        tracks.append({'index': d.index, 'miss_m': float(flown.miss_m[j]),
                       'inputs': int(flown.control_inputs[j]), 'track': track,
                       'carp': flown.carp_enu_m[j]})
    return tracks
