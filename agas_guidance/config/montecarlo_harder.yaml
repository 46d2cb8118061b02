# yaml-language-server: $schema=../../docs/schemas/montecarlo.schema.json
# A harder study than the paper's (issue 12): the paper's config with stronger winds, SA on
# more often, faster turn rates and larger release offsets at once. Not calibrated to
# anything: `agas montecarlo --config montecarlo_harder.yaml --compare bang_bang,pip` checks
# that a guidance law is not tuned to the paper's config (docs/montecarlo.md, section 11).
schema: agas.montecarlo/1
name: harder
runs: 600
seed: 2001
scenario:
  canopy: C-9
  drop_zone: {latitude_deg: 33.0178, longitude_deg: -114.2530, altitude_m: 100.0}
  target_enu_m: [0.0, 0.0]
  sensors:
    gps: {rate_hz: 1.0}
    compass: {mode: paper, rate_hz: 1.0}
  guidance: {enabled: true, navigation: raw}
  pma: {gas_budget_inputs: 25, enforce_budget: false}
  sim: {step_s: 0.05}
factors:
  wind:
    surface_speed_mps: {dist: uniform, low: 3.0, high: 12.0}    # paper config: 1-6
    direction_deg: {dist: uniform, low: 0.0, high: 360.0}
    shear_mps_per_km: {dist: normal, mean: 2.5, sigma: 1.0}     # 1.5
    veer_deg_per_km: {dist: normal, mean: 10.0, sigma: 10.0}
    layer_sigma_mps: 2.2
    layer_length_m: 200.0
    forecast_age_h: {dist: uniform, low: 0.0, high: 6.0}
    error_sigma_mps: 0.8
    error_growth_mps_per_h: 0.22
    error_length_m: 600.0
    top_m: 3000.0
    step_m: 100.0
  sa: {dist: bernoulli, p: 0.7}                                 # 0.35
  release_offset_m: {dist: normal, mean: 0.0, sigma: 150.0}     # 50 m
  turn_rate_deg_s: {dist: normal, mean: 5.0, sigma: 2.0}        # N(1.8, 1.0)
  release_altitude_m: {dist: uniform, low: 1800.0, high: 2600.0}
  compass_bias_deg: {dist: uniform, low: -2.0, high: 2.0}
