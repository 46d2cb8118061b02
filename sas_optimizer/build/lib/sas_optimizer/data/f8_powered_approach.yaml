# yaml-language-server: $schema=../../../docs/schemas/aircraft.schema.json
# Navy variable-stability F-8, powered-approach cases of thesis Table II (quoted there from
# Anderson, Connors & Dillow, "Paper Pilot Ponders Pitch", AFFDL/FGC-TM-70-1, 1970, pp. 10-12).
# Only omega_n, zeta and the two rating columns are in the thesis. The airframe is rebuilt from
# (omega_sp, zeta_sp, 1/T_theta2) with Z_delta = 0 (sas_optimizer.aircraft.
# flight_condition_from_short_period). Every number: {value, tag, note}.
schema: sas_optimizer/aircraft/1
name: Navy variable-stability F-8, powered approach (thesis Table II)
source: >-
  Thesis Table II: omega_n, zeta, (a) average pilot rating of the flight tests, (b) rating of the
  original Pitch Paper Pilot program.
notes:
  inv-T-theta2: >-
    Not in the thesis (reference §6). One value for all 11 cases, calibrated together with the
    rating weights on column b: equals sas_optimizer.rating.F8_INV_T_THETA2 (a test checks it).
  M-delta: >-
    Not in the thesis. In a pure pitch-tracking loop M_delta only scales the optimal pilot gain
    Kp; the rating does not depend on it. Nominal -1.0 1/s^2.
  approach-speed: >-
    Not in the thesis; nominal powered approach (136 kt, sea level). Enters n_z only (Z_delta = 0).
  jacc-systems: >-
    The F-8 servo and sensors are not given; the JACC values are used so that the thesis pilot
    model (9th order, SAS off) can be run on these cases. The original Paper Pilot loop has no
    servo.
  column-a: >-
    "Average pilot rating for the test aircraft at the given flight condition. Individual pilot's
    ratings varied as much as three ratings for some of the flight conditions."
  column-b: '"Ratings calculated from the original Pitch Paper Pilot program."'
actuator:
  omega: {value: 20.0, tag: reconstructed, note: jacc-systems}
  rate_limit: {value: 0.5, tag: reconstructed, note: jacc-systems}
sensors:
  filter_omega: {value: 8.0, tag: reconstructed, note: jacc-systems}
  L_z: {value: 10.0, tag: reconstructed, note: jacc-systems}
  q_noise: {value: 2.5e-07, tag: reconstructed, note: jacc-systems}
  nz_noise: {value: 1.0e-04, tag: reconstructed, note: jacc-systems}
flight_conditions:
  - id: PA
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 2.15, tag: seed}
      zeta_sp: {value: 0.42, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 3.50, tag: seed, note: column-a}
      rating_paper_pilot: {value: 3.27, tag: seed, note: column-b}
  - id: PB
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 3.04, tag: seed}
      zeta_sp: {value: 0.77, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 3.70, tag: seed, note: column-a}
      rating_paper_pilot: {value: 2.83, tag: seed, note: column-b}
  - id: PC
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.53, tag: seed}
      zeta_sp: {value: 0.20, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 5.75, tag: seed, note: column-a}
      rating_paper_pilot: {value: 4.85, tag: seed, note: column-b}
  - id: PD
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.60, tag: seed}
      zeta_sp: {value: 0.29, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 4.25, tag: seed, note: column-a}
      rating_paper_pilot: {value: 4.12, tag: seed, note: column-b}
  - id: PE
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.69, tag: seed}
      zeta_sp: {value: 0.37, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 2.67, tag: seed, note: column-a}
      rating_paper_pilot: {value: 3.75, tag: seed, note: column-b}
  - id: PF
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.77, tag: seed}
      zeta_sp: {value: 0.43, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 2.50, tag: seed, note: column-a}
      rating_paper_pilot: {value: 3.51, tag: seed, note: column-b}
  - id: PG
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.21, tag: seed}
      zeta_sp: {value: 0.30, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 5.00, tag: seed, note: column-a}
      rating_paper_pilot: {value: 4.99, tag: seed, note: column-b}
  - id: PH
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.28, tag: seed}
      zeta_sp: {value: 0.40, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 4.17, tag: seed, note: column-a}
      rating_paper_pilot: {value: 4.37, tag: seed, note: column-b}
  - id: PJ
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.53, tag: seed}
      zeta_sp: {value: 0.68, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 2.50, tag: seed, note: column-a}
      rating_paper_pilot: {value: 3.59, tag: seed, note: column-b}
  - id: PK
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.00, tag: seed-fix, note: "OCR \"K .00\": leading digit lost; 1.00 fits the low-frequency, high-rating trend"}
      zeta_sp: {value: 0.39, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 7.00, tag: seed, note: column-a}
      rating_paper_pilot: {value: 5.58, tag: seed, note: column-b}
  - id: PL
    mach: {value: 0.206, tag: reconstructed, note: approach-speed}
    U0: {value: 230.0, tag: reconstructed, note: approach-speed}
    altitude: {value: 0.0, tag: reconstructed, note: approach-speed}
    qbar: {value: 62.9, tag: reconstructed, note: approach-speed}
    short_period:
      omega_sp: {value: 1.34, tag: seed}
      zeta_sp: {value: 0.80, tag: seed}
      inv_T_theta2: {value: 1.977, tag: reconstructed, note: inv-T-theta2}
      M_delta: {value: -1.0, tag: reconstructed, note: M-delta}
    reference:
      rating_actual: {value: 3.25, tag: seed, note: column-a}
      rating_paper_pilot: {value: 3.84, tag: seed, note: column-b}
