# yaml-language-server: $schema=../../../../docs/schemas/scenario.schema.json
# A 6 h old forecast: flown uncontrolled this drop misses by far more than 150 m.
schema: agas.scenario/1
name: stale_forecast
seed: 5
release: {altitude_m: 1500.0}
wind: {forecast: yuma_stale_forecast, actual: yuma_stale_actual}
sensors:
  gps: {model: no_sa}
  compass: {mode: paper}
