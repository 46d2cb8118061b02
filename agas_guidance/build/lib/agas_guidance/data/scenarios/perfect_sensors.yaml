# yaml-language-server: $schema=../../../../docs/schemas/scenario.schema.json
# Perfect sensors and a perfect forecast (forecast = actual): guidance should land on target.
schema: agas.scenario/1
name: perfect_sensors
seed: 3
release: {altitude_m: 1500.0, offset_enu_m: [80.0, 50.0, 0.0]}
wind: {forecast: yuma_shear_actual, actual: yuma_shear_actual}
sensors:
  gps: {model: perfect}
  compass: {mode: perfect}
