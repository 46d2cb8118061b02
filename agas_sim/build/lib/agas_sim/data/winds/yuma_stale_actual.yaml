# yaml-language-server: $schema=../../../../docs/schemas/wind.schema.json
# AGAS wind profile (fields: docs/schemas/wind.schema.json).
# altitude_m above the drop-zone ground; east/north: velocity of the air, m/s.
schema: agas.wind_profile/1
name: yuma_stale_actual
description: 'Forecast 6 h old: the actual wind has backed and strengthened since (actual). Synthetic example profile, not measured data.'
columns: [altitude_m, east_mps, north_mps]
points:
- [0.0, 2.58, 3.69]
- [100.0, 2.65, 3.74]
- [250.0, 2.76, 3.82]
- [500.0, 2.94, 3.94]
- [750.0, 3.12, 4.07]
- [1000.0, 3.31, 4.18]
- [1250.0, 3.5, 4.3]
- [1500.0, 3.7, 4.4]
- [2000.0, 4.1, 4.61]
- [2500.0, 4.52, 4.79]
- [3000.0, 4.95, 4.95]
