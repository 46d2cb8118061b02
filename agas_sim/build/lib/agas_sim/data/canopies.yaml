# Canopy data for the AGAS plant. SI units; the paper's English units in comments.
# Provenance per value: [paper] read in Dellicker, Benney & Brown, J. Aircraft 38(5) 2001;
# [reconstructed] chosen here, with the reason (see docs/plant.md).
schema: agas.canopies/1
canopies:
  C-9:
    description: 28 ft flat circular canopy, the AGAS sub-scale test article
    nominal_diameter_m: 8.5344      # 28 ft [paper]
    # C_D0 on the nominal area S0 = pi D0^2 / 4. [reconstructed] The paper gives only the
    # descent rate, ~23 ft/s (7.0 m/s) with the 300 lb payload; W = 1/2 rho V^2 S0 C_D0 at
    # ISA sea level gives 0.777; Knacke's flat-circular solid-cloth range is 0.75-0.80.
    drag_coefficient: 0.78
    porosity: 0.0432                # geometric porosity, for the added-mass coefficient [reconstructed: RocketPy default]
    payload_kg: 136.078             # 300 lb test payload [paper]
    # Control effect of one vented riser (paper: glide ratio ~0.5 -> ~1.0 with a ~3 s time
    # constant, back to trim ~5 s after re-pressurising; dual input gives no more drive).
    # [reconstructed] The model has zero glide at trim (the paper's 0.4-0.5 is oscillation-
    # induced), so the increment of 0.5 is the commanded glide ratio; two risers vented at once
    # are scaled by 1/sqrt(2), so their combined drive equals one riser's.
    control_glide_ratio: 0.5
    dual_input_factor: 0.7071
  G-12:
    description: 64 ft flat circular cargo canopy (AGAS full-scale target)
    nominal_diameter_m: 19.5072     # 64 ft [paper; the paper's "(17 m)" is inconsistent with 64 ft]
    drag_coefficient: 0.78          # [reconstructed] as the C-9 (same construction)
    porosity: 0.0432
    payload_kg: 997.903             # 2200 lb design load [paper]
    control_glide_ratio: 0.5        # [reconstructed] as the C-9: no full-scale data in the paper
    dual_input_factor: 0.7071
