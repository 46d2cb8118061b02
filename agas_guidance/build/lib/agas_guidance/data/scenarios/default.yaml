# yaml-language-server: $schema=../../../../docs/schemas/scenario.schema.json
# The default AGAS drop (`agas drop`, `make demo`): the C-9 test article with the 300 lb payload
# released at 1500 m over Yuma, planned on a 3 h old forecast, raw SA GPS as in the paper.
# Fields, ranges and defaults: docs/schemas/scenario.schema.json (agas schema scenario).
schema: agas.scenario/1
name: default
seed: 1
canopy: C-9
drop_zone: {latitude_deg: 33.0178, longitude_deg: -114.2530, altitude_m: 100.0}
target_enu_m: [0.0, 0.0]
release:
  altitude_m: 1500.0
  offset_enu_m: [60.0, -40.0, 0.0]
wind:
  forecast: yuma_shear_forecast
  actual: yuma_shear_actual
sensors:
  gps: {model: sa, rate_hz: 1.0}
  compass: {mode: paper, rate_hz: 1.0}
guidance: {enabled: true, navigation: raw}
