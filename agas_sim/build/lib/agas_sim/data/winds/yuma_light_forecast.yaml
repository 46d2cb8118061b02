# yaml-language-server: $schema=../../../../docs/schemas/wind.schema.json
# AGAS wind profile (fields: docs/schemas/wind.schema.json).
# altitude_m above the drop-zone ground; east/north: velocity of the air, m/s.
schema: agas.wind_profile/1
name: yuma_light_forecast
description: Light, steady winds; forecast 1 h old (forecast). Synthetic example profile, not measured data.
columns: [altitude_m, east_mps, north_mps]
points:
- [0.0, 1.73, 1.0]
- [100.0, 1.79, 1.0]
- [250.0, 1.87, 1.01]
- [500.0, 2.01, 1.01]
- [750.0, 2.15, 1.0]
- [1000.0, 2.3, 0.99]
- [1250.0, 2.44, 0.97]
- [1500.0, 2.58, 0.94]
- [2000.0, 2.87, 0.86]
- [2500.0, 3.16, 0.75]
- [3000.0, 3.45, 0.61]
