# yaml-language-server: $schema=../../../docs/schemas/aircraft.schema.json
# JACC 1970 Design Challenge aircraft (Rediess & Taylor), as used by Denaro & Greenleaf,
# "Selection of Optimal Stability Augmentation System Parameters for a High Performance
# Aircraft Using Pitch Paper Pilot", AFIT GGC/EE/73-3 (1972), DTIC AD-757 879.
# Every number: {value, tag: seed | seed-fix | reconstructed, note}. Notes that are keys of
# `notes` below are expanded by the loader. Units: ft, ft/s, psf, rad, s, g.
# The derivative block is the output of sas_optimizer.reconstruction (tests check it).
schema: sas_optimizer/aircraft/1
name: JACC 1970 Design Challenge aircraft
source: >-
  Thesis Table IV (flight conditions), Table V (derivatives; unreadable, reconstructed),
  eqs. 12-17 and 30-39 (actuator, sensors, bending), Tables VI, VII, IX, XII (results).
notes:
  tableV-anchor: >-
    Table V unreadable. Flight condition with (omega_sp, zeta_sp) in thesis Table XII:
    -(Z_alpha + M_q) = 2 zeta omega and Z_alpha M_q - M_alpha = omega^2 met exactly;
    the damping split between Z_alpha and M_q from the Table V fragments of FC 2 and 9
    (sas_optimizer.reconstruction.SPLIT_KNOTS).
  tableV-scaling: >-
    Table V unreadable. Physical scaling (Z_alpha, M_q, Z_delta ~ qbar/U0; M_alpha,
    M_delta ~ qbar) with non-dimensional coefficients interpolated in Mach through the
    Table XII anchors and the legible fragments, and a linear qbar (aeroelastic) correction
    from the Mach-3 anchors FC 9 and 13; see sas_optimizer.reconstruction and
    docs/paper_pilot.md.
  noise-intensity: >-
    The thesis gives E(n^2) of a white noise; used as its (two-sided) intensity.
  rate-constraint: >-
    Thesis ch. IV: the SAS optimisation keeps 3 sigma of the elevator rate within
    0.5 rad/s (the eq. 17 rate limit itself is illegible).
actuator:
  omega: {value: 20.0, tag: seed}
  rate_limit: {value: 0.5, tag: seed, note: rate-constraint}
sensors:
  filter_omega: {value: 8.0, tag: seed}
  L_z: {value: 10.0, tag: seed}
  q_noise: {value: 2.5e-07, tag: reconstructed, note: noise-intensity}
  nz_noise: {value: 1.0e-04, tag: reconstructed, note: noise-intensity}
bending:
  psi_coefficient: {value: -4.0, tag: seed}
  modes:
    - omega: {value: 30.0, tag: seed}
      zeta: {value: 0.01, tag: seed}
      q_slope: {value: -0.025, tag: seed}
      nz_displacement: {value: -0.15, tag: seed}
    - omega: {value: 50.0, tag: seed}
      zeta: {value: 0.012, tag: seed}
      q_slope: {value: 0.040, tag: seed}
      nz_displacement: {value: 0.45, tag: seed}
flight_conditions:
  - id: 1
    mach: {value: 0.35, tag: seed}
    U0: {value: 391, tag: seed}
    altitude: {value: 0, tag: seed}
    qbar: {value: 153, tag: seed}
    derivatives:
      Z_alpha: {value: -0.4036846154, tag: reconstructed, note: tableV-anchor}
      M_alpha: {value: -1.508447384, tag: reconstructed, note: tableV-anchor}
      M_q: {value: -0.1960753846, tag: reconstructed, note: tableV-anchor}
      Z_delta: {value: -0.1068181012, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -2.810204082, tag: reconstructed, note: tableV-scaling}
    reference:
      table_xii_omega_sp: {value: 1.26, tag: seed}
      table_xii_zeta_sp: {value: 0.238, tag: seed}
      table_vi_Kq: {value: -0.24, tag: seed}
      table_vi_Kn: {value: -0.0014, tag: seed}
      table_vi_Kdelta: {value: -0.63, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.9, tag: seed}
      table_vii_rate_3sigma: {value: 0.502, tag: seed}
      table_vii_rating: {value: 2.9, tag: seed}
      table_ix_rate_3sigma: {value: 0.22, tag: seed-fix, note: "OCR \".22?\", last digit lost"}
      table_ix_rating: {value: 2.18, tag: seed-fix, note: "OCR \"2.18 -\", last digit lost"}
  - id: 2
    mach: {value: 0.63, tag: seed}
    U0: {value: 704, tag: seed}
    altitude: {value: 0, tag: seed}
    qbar: {value: 490, tag: seed}
    derivatives:
      Z_alpha: {value: -0.91, tag: seed-fix, note: "Table V fragment '-0,910'"}
      M_alpha: {value: -4, tag: seed-fix, note: "Table V fragment '-4.0Oo'"}
      M_q: {value: -0.442, tag: seed-fix, note: "Table V fragment '-0,442'"}
      Z_delta: {value: -0.19, tag: seed-fix, note: "Table V fragment '-019r0'"}
      M_delta: {value: -9, tag: seed-fix, note: "Table V fragment '- 9.(CO'"}
    reference:
      table_vi_Kq: {value: -0.17, tag: seed}
      table_vi_Kn: {value: -0.0002, tag: seed}
      table_vi_Kdelta: {value: -0.2, tag: seed}
      table_vi_rate_3sigma: {value: 0.493, tag: seed}
      table_vi_rating: {value: 2.597, tag: seed}
      table_vii_rate_3sigma: {value: 0.501, tag: seed}
      table_vii_rating: {value: 2.59, tag: seed}
      table_ix_rate_3sigma: {value: 0.131, tag: seed}
      table_ix_rating: {value: 1.86, tag: seed}
  - id: 3
    mach: {value: 0.86, tag: seed}
    U0: {value: 961, tag: seed}
    altitude: {value: 0, tag: seed}
    qbar: {value: 830, tag: seed}
    derivatives:
      Z_alpha: {value: -2.205250173, tag: reconstructed, note: tableV-anchor}
      M_alpha: {value: -16.03257985, tag: reconstructed, note: tableV-anchor}
      M_q: {value: -1.114349827, tag: reconstructed, note: tableV-anchor}
      Z_delta: {value: -0.2224160176, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -14.57092052, tag: reconstructed, note: tableV-scaling}
    reference:
      table_xii_omega_sp: {value: 4.3, tag: seed}
      table_xii_zeta_sp: {value: 0.386, tag: seed}
      table_vi_Kq: {value: -0.09, tag: seed}
      table_vi_Kn: {value: -0.0001, tag: seed}
      table_vi_Kdelta: {value: 0.09, tag: seed, note: "sign uncertain in the OCR"}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.51, tag: seed}
      table_vii_rate_3sigma: {value: 0.5, tag: seed}
      table_vii_rating: {value: 2.511, tag: seed}
      table_ix_rate_3sigma: {value: 0.104, tag: seed}
      table_ix_rating: {value: 1.748, tag: seed}
  - id: 4
    mach: {value: 1.03, tag: seed}
    U0: {value: 1151, tag: seed}
    altitude: {value: 0, tag: seed}
    qbar: {value: 1160, tag: seed}
    derivatives:
      Z_alpha: {value: -2.872504538, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -36.34044477, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -1.494108082, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.2480180272, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -19.66795832, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.04, tag: seed}
      table_vi_Kn: {value: 0.0001, tag: seed}
      table_vi_Kdelta: {value: -0.38, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.447, tag: seed-fix, note: "OCR \"2.,47\"; Table VII 2.448"}
      table_vii_rate_3sigma: {value: 0.5, tag: seed}
      table_vii_rating: {value: 2.448, tag: seed}
      table_ix_rate_3sigma: {value: 0.181, tag: seed}
      table_ix_rating: {value: 1.652, tag: seed}
  - id: 5
    mach: {value: 1.14, tag: seed}
    U0: {value: 1272, tag: seed}
    altitude: {value: 0, tag: seed}
    qbar: {value: 1500, tag: seed}
    derivatives:
      Z_alpha: {value: -3.559680392, tag: reconstructed, note: tableV-anchor}
      M_alpha: {value: -58.57198985, tag: reconstructed, note: tableV-anchor}
      M_q: {value: -1.886239608, tag: reconstructed, note: tableV-anchor}
      Z_delta: {value: -0.2814860174, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -24.85016792, tag: reconstructed, note: tableV-scaling}
    reference:
      table_xii_omega_sp: {value: 8.08, tag: seed}
      table_xii_zeta_sp: {value: 0.337, tag: seed}
      table_vi_Kq: {value: -0.04, tag: seed}
      table_vi_Kn: {value: 0, tag: seed}
      table_vi_Kdelta: {value: -0.45, tag: seed-fix, note: "OCR \"-0.4S\""}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.45, tag: seed-fix, note: "OCR \"2. 5\"; Table XII 2.45"}
      table_vii_rate_3sigma: {value: 0.501, tag: seed}
      table_vii_rating: {value: 2.45, tag: seed}
      table_ix_rate_3sigma: {value: 0.201, tag: seed}
      table_ix_rating: {value: 1.601, tag: seed}
  - id: 6
    mach: {value: 1.6, tag: seed}
    U0: {value: 1670, tag: seed}
    altitude: {value: 18500, tag: seed}
    qbar: {value: 1500, tag: seed}
    derivatives:
      Z_alpha: {value: -2.314650768, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -51.50809238, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -1.3240971, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.1866300216, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -22.41410488, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.04, tag: seed}
      table_vi_Kn: {value: 0.0001, tag: seed}
      table_vi_Kdelta: {value: -0.34, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.33, tag: seed-fix, note: "OCR \"2 . 5\"; Table VII 2.328"}
      table_vii_rate_3sigma: {value: 0.5, tag: seed}
      table_vii_rating: {value: 2.328, tag: seed}
      table_ix_rate_3sigma: {value: 0.187, tag: seed}
      table_ix_rating: {value: 1.611, tag: seed}
  - id: 7
    mach: {value: 2.07, tag: seed}
    U0: {value: 2046, tag: seed}
    altitude: {value: 31500, tag: seed}
    qbar: {value: 1500, tag: seed}
    derivatives:
      Z_alpha: {value: -1.573517462, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -44.29063193, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -0.9717994878, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.1291719642, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -19.92508396, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.07, tag: seed-fix, note: "OCR \"-0.007\"; Table VIII -0.07"}
      table_vi_Kn: {value: 0.0002, tag: seed}
      table_vi_Kdelta: {value: -0.54, tag: seed}
      table_vi_rate_3sigma: {value: 0.495, tag: seed}
      table_vi_rating: {value: 2.184, tag: seed-fix, note: "OCR \"2.1E4\""}
      table_vii_rate_3sigma: {value: 0.499, tag: seed}
      table_vii_rating: {value: 2.184, tag: seed}
      table_ix_rate_3sigma: {value: 0.21, tag: seed}
      table_ix_rating: {value: 1.603, tag: seed}
  - id: 8
    mach: {value: 2.54, tag: seed}
    U0: {value: 2460, tag: seed}
    altitude: {value: 41000, tag: seed}
    qbar: {value: 1500, tag: seed}
    derivatives:
      Z_alpha: {value: -1.058737994, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -37.07317147, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -0.7049725835, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.08817054535, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -17.43606303, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.08, tag: seed}
      table_vi_Kn: {value: 0.0002, tag: seed}
      table_vi_Kdelta: {value: -0.67, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.224, tag: seed}
      table_vii_rate_3sigma: {value: 0.502, tag: seed}
      table_vii_rating: {value: 2.222, tag: seed}
      table_ix_rate_3sigma: {value: 0.316, tag: seed}
      table_ix_rating: {value: 1.723, tag: seed}
  - id: 9
    mach: {value: 3, tag: seed}
    U0: {value: 2904, tag: seed}
    altitude: {value: 50000, tag: seed}
    qbar: {value: 1500, tag: seed}
    derivatives:
      Z_alpha: {value: -0.7, tag: reconstructed, note: tableV-anchor}
      M_alpha: {value: -30.009274, tag: reconstructed, note: tableV-anchor}
      M_q: {value: -0.50118, tag: reconstructed, note: tableV-anchor}
      Z_delta: {value: -0.0587195122, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -15, tag: seed, note: "Table V fragment '-15.00'"}
    reference:
      table_xii_omega_sp: {value: 5.51, tag: seed}
      table_xii_zeta_sp: {value: 0.109, tag: seed}
      table_vi_Kq: {value: -0.06, tag: seed}
      table_vi_Kn: {value: 0, tag: seed}
      table_vi_Kdelta: {value: -0.49, tag: seed}
      table_vi_rate_3sigma: {value: 0.497, tag: seed}
      table_vi_rating: {value: 3.26, tag: seed-fix, note: "OCR \". 26\"; Table VII 3.26, Table XII 3.27"}
      table_vii_rate_3sigma: {value: 0.501, tag: seed}
      table_vii_rating: {value: 3.26, tag: seed}
  - id: 10
    mach: {value: 3, tag: seed}
    U0: {value: 2904, tag: seed}
    altitude: {value: 55000, tag: seed}
    qbar: {value: 1155, tag: seed}
    derivatives:
      Z_alpha: {value: -0.5465080564, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -27.1, tag: seed, note: "Table V fragment '-27,100'"}
      M_q: {value: -0.3912841539, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.04521402439, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -11.205, tag: seed-fix, note: "Table V fragment \"'-11 .2CS\""}
    reference:
      table_vi_Kq: {value: -0.09, tag: seed}
      table_vi_Kn: {value: 0, tag: seed}
      table_vi_Kdelta: {value: -0.59, tag: seed}
      table_vi_rate_3sigma: {value: 0.487, tag: seed}
      table_vi_rating: {value: 2.916, tag: seed}
      table_vii_rate_3sigma: {value: 0.489, tag: seed}
      table_vii_rating: {value: 2.925, tag: seed}
      table_ix_rate_3sigma: {value: 0.19, tag: seed}
      table_ix_rating: {value: 1.775, tag: seed}
  - id: 11
    mach: {value: 3, tag: seed}
    U0: {value: 2904, tag: seed}
    altitude: {value: 62000, tag: seed}
    qbar: {value: 820, tag: seed}
    derivatives:
      Z_alpha: {value: -0.3931729525, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -19.2, tag: seed-fix, note: "Table V fragment '-it.Z00'"}
      M_q: {value: -0.2815006005, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.0321, tag: seed, note: "Table V fragment '-0 03,21'"}
      M_delta: {value: -8.2, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.11, tag: seed}
      table_vi_Kn: {value: 0.0004, tag: seed}
      table_vi_Kdelta: {value: -0.74, tag: seed}
      table_vi_rate_3sigma: {value: 0.498, tag: seed}
      table_vi_rating: {value: 2.415, tag: seed}
      table_vii_rate_3sigma: {value: 0.5, tag: seed}
      table_vii_rating: {value: 2.412, tag: seed}
      table_ix_rate_3sigma: {value: 0.199, tag: seed}
      table_ix_rating: {value: 1.849, tag: seed}
  - id: 12
    mach: {value: 3, tag: seed}
    U0: {value: 2904, tag: seed}
    altitude: {value: 74000, tag: seed}
    qbar: {value: 490, tag: seed}
    derivatives:
      Z_alpha: {value: -0.2379915606, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -11.5, tag: seed-fix, note: "Table V fragment '- 1.500'"}
      M_q: {value: -0.1703951577, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.01918170732, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -4.9, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.15, tag: seed}
      table_vi_Kn: {value: 0.0006, tag: seed}
      table_vi_Kdelta: {value: -0.77, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.62, tag: seed}
      table_vii_rate_3sigma: {value: 0.503, tag: seed}
      table_vii_rating: {value: 2.615, tag: seed}
      table_ix_rate_3sigma: {value: 0.192, tag: seed}
      table_ix_rating: {value: 2.031, tag: seed}
  - id: 13
    mach: {value: 3, tag: seed}
    U0: {value: 3020, tag: seed}
    altitude: {value: 101000, tag: seed}
    qbar: {value: 150, tag: seed}
    derivatives:
      Z_alpha: {value: -0.0709802028, tag: reconstructed, note: tableV-anchor}
      M_alpha: {value: -3.0239928, tag: reconstructed, note: tableV-anchor}
      M_q: {value: -0.0508197972, tag: reconstructed, note: tableV-anchor}
      Z_delta: {value: -0.005646406073, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -1.5, tag: reconstructed, note: tableV-scaling}
    reference:
      table_xii_omega_sp: {value: 1.74, tag: seed}
      table_xii_zeta_sp: {value: 0.035, tag: seed}
      table_vi_Kq: {value: -0.17, tag: seed}
      table_vi_Kn: {value: 0.0007, tag: seed}
      table_vi_Kdelta: {value: -0.26, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 3.972, tag: seed}
      table_vii_rate_3sigma: {value: 0.501, tag: seed}
      table_vii_rating: {value: 3.975, tag: seed}
      table_ix_rate_3sigma: {value: 0.217, tag: seed}
      table_ix_rating: {value: 3.074, tag: seed}
  - id: 14
    mach: {value: 2.33, tag: seed}
    U0: {value: 2285, tag: seed}
    altitude: {value: 88500, tag: seed}
    qbar: {value: 150, tag: seed}
    derivatives:
      Z_alpha: {value: -0.1326971696, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -4.060772827, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -0.08544968583, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.01041891214, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -1.854817877, tag: reconstructed, note: tableV-scaling}
  - id: 15
    mach: {value: 1.68, tag: seed}
    U0: {value: 1626, tag: seed}
    altitude: {value: 73000, tag: seed}
    qbar: {value: 150, tag: seed}
    derivatives:
      Z_alpha: {value: -0.2434123185, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -5.066604196, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -0.1410869063, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.01867197929, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -2.199044175, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.2, tag: seed}
      table_vi_Kn: {value: 0.0004, tag: seed}
      table_vi_Kdelta: {value: -0.69, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 2.8, tag: seed-fix, note: "OCR \"2.0o,2\"; Table VII 2.803"}
      table_vii_rate_3sigma: {value: 0.502, tag: seed}
      table_vii_rating: {value: 2.803, tag: seed}
      table_ix_rating: {value: 2.194, tag: seed}
  - id: 16
    mach: {value: 1.01, tag: seed}
    U0: {value: 907, tag: seed}
    altitude: {value: 52000, tag: seed}
    qbar: {value: 150, tag: seed}
    derivatives:
      Z_alpha: {value: -0.4837147312, tag: reconstructed, note: tableV-scaling}
      M_alpha: {value: -4.512337408, tag: reconstructed, note: tableV-scaling}
      M_q: {value: -0.2507490324, tag: reconstructed, note: tableV-scaling}
      Z_delta: {value: -0.04092139607, tag: reconstructed, note: tableV-scaling}
      M_delta: {value: -2.553862051, tag: reconstructed, note: tableV-scaling}
    reference:
      table_vi_Kq: {value: -0.04, tag: seed}
      table_vi_Kn: {value: 0.0017, tag: seed}
      table_vi_Kdelta: {value: -0.17, tag: seed}
      table_vi_rate_3sigma: {value: 0.499, tag: seed}
      table_vi_rating: {value: 3.474, tag: seed}
      table_vii_rate_3sigma: {value: 0.502, tag: seed}
      table_vii_rating: {value: 3.475, tag: seed}
      table_ix_rate_3sigma: {value: 0.093, tag: seed}
      table_ix_rating: {value: 2.705, tag: seed}
