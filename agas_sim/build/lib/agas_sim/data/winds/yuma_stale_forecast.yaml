# yaml-language-server: $schema=../../../../docs/schemas/wind.schema.json
# AGAS wind profile (fields: docs/schemas/wind.schema.json).
# altitude_m above the drop-zone ground; east/north: velocity of the air, m/s.
schema: agas.wind_profile/1
name: yuma_stale_forecast
description: 'Forecast 6 h old: the actual wind has backed and strengthened since (forecast). Synthetic example profile, not measured data.'
columns: [altitude_m, east_mps, north_mps]
points:
- [0.0, 3.0, 0.0]
- [100.0, 3.07, -0.02]
- [250.0, 3.17, -0.05]
- [500.0, 3.33, -0.1]
- [750.0, 3.5, -0.15]
- [1000.0, 3.66, -0.21]
- [1250.0, 3.82, -0.28]
- [1500.0, 3.98, -0.35]
- [2000.0, 4.3, -0.5]
- [2500.0, 4.62, -0.68]
- [3000.0, 4.92, -0.87]
