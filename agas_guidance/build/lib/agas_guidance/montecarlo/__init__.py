"""Batch Monte Carlo of guided drops: the AGAS paper's 600-run study (pure core, no rclpy).

Modules: :mod:`.config` (the validated config, its distributions, freezing a factor),
:mod:`.wind_pairs` (the synthetic forecast / actual winds), :mod:`.drops` (seeds, sampling,
drops as scenario files), :mod:`.runner` (chunks of the batch engine, the process pool),
:mod:`.statistics` (statistics, sensitivity, summary, CSV, sample tracks), :mod:`.plots`.
The names below are the public API.

The paper (Dellicker, Benney & Brown, J. Aircraft 38(5), 2001, "Monte Carlo"; ``agas.md`` §3)
randomised six factors per run: (1) the planned ("forecast") wind file against the "actual"
one, (2) SA on or off, (3) the offset from the planned release point, (4) the turn rate,
N(1.8, 1.0) deg/s, (5) the release altitude, (6) the compass bias; and found CEP 210 ft
(64 m), mean miss 309 ft (94 m), 15 control inputs on average and 33 at most, with the age of
the forecast the dominant error and the turn rate second. Only the turn-rate distribution is
printed; everything else here is a named reconstruction (``docs/montecarlo.md``), set in a
config file (``agas_guidance/config/montecarlo_paper.yaml`` is the paper study).

Config (``schema: agas.montecarlo/1``)::

    schema: agas.montecarlo/1
    name: paper
    runs: 600
    seed: 2001                      # root seed: fixes every drop
    scenario: {...}                 # agas.scenario/1 fields shared by every drop (no schema,
                                    # seed, wind or the fields the factors set)
    factors:                        # the six factors (an omitted one: its default, see
                                    # docs/schemas/montecarlo.schema.json)
      wind: {surface_speed_mps: DIST, direction_deg: DIST, shear_mps_per_km: DIST,
             veer_deg_per_km: DIST, layer_sigma_mps: DIST, layer_length_m: DIST,
             forecast_age_h: DIST, error_sigma_mps: DIST, error_growth_mps_per_h: DIST,
             error_length_m: DIST, top_m: NUMBER, step_m: NUMBER}
      sa: DIST                      # 1 = SA on (GPS model 'sa'), 0 = off ('no_sa')
      release_offset_m: DIST        # each horizontal component (east, north) of the offset
      turn_rate_deg_s: DIST
      release_altitude_m: DIST      # planned release height (the CARP is planned for it)
      compass_bias_deg: DIST

``DIST`` is a number (constant) or one of ``{dist: constant, value}``, ``{dist: uniform, low,
high}``, ``{dist: normal, mean, sigma}``, ``{dist: bernoulli, p}``. Draws outside a factor's
allowed range (:data:`agas_guidance.schemas.FACTOR_BOUNDS`) are clipped to it.

Seeding: drop i of root seed s has the scenario seed :func:`drop_seed` (from
``np.random.SeedSequence(s, spawn_key=(i,))``, the i-th child a spawn gives), which fixes the
drop entirely: its factor draws (stream ``'montecarlo'``: every scalar factor is one uniform
variate in a fixed order, mapped through the distribution's inverse CDF), its wind noise
(stream ``'wind'``, a fixed number of normals) and, as for any scenario, its GPS and compass
errors. A drop is therefore the same whatever the run count, the chunking or the workers, any
drop can be re-flown alone (:func:`write_drop` writes it as a scenario file for ``agas drop``),
and freezing one factor leaves every other factor's draws unchanged (common random numbers, so
:func:`one_at_a_time` compares paired drops).
"""
from .config import (DRAWS, FACTORS, FROZEN, SCHEMA, WIND_FIELDS, Distribution,
                     MonteCarloConfig, MonteCarloError, config_from_dict, constant,
                     default_config_path, distribution_of, freeze, load_config)
from .drops import VALUE_COLUMNS, McDrop, drop_seed, sample_drops, scenario_document, write_drop
from .runner import MAX_CHUNK, MonteCarloResult, chunks_of, run_montecarlo
from .statistics import (CSV_COLUMNS, FT_M, miss_statistics, one_at_a_time, sample_tracks,
                         sensitivity, summarize, write_csv)
from .wind_pairs import wind_pair

__all__ = ['CSV_COLUMNS', 'DRAWS', 'FACTORS', 'FROZEN', 'FT_M', 'MAX_CHUNK', 'SCHEMA',
           'VALUE_COLUMNS', 'WIND_FIELDS', 'Distribution', 'McDrop', 'MonteCarloConfig',
           'MonteCarloError', 'MonteCarloResult', 'chunks_of', 'config_from_dict', 'constant',
           'default_config_path', 'distribution_of', 'drop_seed', 'freeze', 'load_config',
           'miss_statistics', 'one_at_a_time', 'run_montecarlo', 'sample_drops',
           'sample_tracks', 'scenario_document', 'sensitivity', 'summarize', 'wind_pair',
           'write_csv', 'write_drop']
