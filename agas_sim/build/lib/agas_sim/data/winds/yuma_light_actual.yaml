# yaml-language-server: $schema=../../../../docs/schemas/wind.schema.json
# AGAS wind profile (fields: docs/schemas/wind.schema.json).
# altitude_m above the drop-zone ground; east/north: velocity of the air, m/s.
schema: agas.wind_profile/1
name: yuma_light_actual
description: Light, steady winds; forecast 1 h old (actual). Synthetic example profile, not measured data.
columns: [altitude_m, east_mps, north_mps]
points:
- [0.0, 2.16, 0.79]
- [100.0, 2.22, 0.77]
- [250.0, 2.32, 0.75]
- [500.0, 2.47, 0.7]
- [750.0, 2.62, 0.64]
- [1000.0, 2.77, 0.57]
- [1250.0, 2.93, 0.49]
- [1500.0, 3.07, 0.4]
- [2000.0, 3.36, 0.2]
- [2500.0, 3.63, -0.05]
- [3000.0, 3.89, -0.34]
