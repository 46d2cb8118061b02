# yaml-language-server: $schema=../../../../docs/schemas/wind.schema.json
# AGAS wind profile (fields: docs/schemas/wind.schema.json).
# altitude_m above the drop-zone ground; east/north: velocity of the air, m/s.
schema: agas.wind_profile/1
name: yuma_shear_forecast
description: 'Strong shear: light south-westerly at the surface veering to a 9 m/s westerly aloft; forecast 3 h old (forecast). Synthetic example profile, not measured data.'
columns: [altitude_m, east_mps, north_mps]
points:
- [0.0, 2.12, 2.12]
- [100.0, 2.45, 2.21]
- [250.0, 2.98, 2.28]
- [500.0, 3.9, 2.25]
- [750.0, 4.85, 2.01]
- [1000.0, 5.8, 1.55]
- [1250.0, 6.69, 0.88]
- [1500.0, 7.5, 0.0]
- [2000.0, 9.0, 0.0]
- [2500.0, 9.0, 0.0]
- [3000.0, 9.0, 0.0]
