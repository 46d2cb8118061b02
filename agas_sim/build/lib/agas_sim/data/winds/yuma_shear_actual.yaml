# yaml-language-server: $schema=../../../../docs/schemas/wind.schema.json
# AGAS wind profile (fields: docs/schemas/wind.schema.json).
# altitude_m above the drop-zone ground; east/north: velocity of the air, m/s.
schema: agas.wind_profile/1
name: yuma_shear_actual
description: 'Strong shear: light south-westerly at the surface veering to a 9 m/s westerly aloft; forecast 3 h old (actual). Synthetic example profile, not measured data.'
columns: [altitude_m, east_mps, north_mps]
points:
- [0.0, 2.01, 2.87]
- [100.0, 2.37, 3.0]
- [250.0, 2.96, 3.14]
- [500.0, 4.02, 3.18]
- [750.0, 5.14, 2.97]
- [1000.0, 6.27, 2.49]
- [1250.0, 7.36, 1.74]
- [1500.0, 8.34, 0.73]
- [2000.0, 9.96, 0.87]
- [2500.0, 9.96, 0.87]
- [3000.0, 9.96, 0.87]
