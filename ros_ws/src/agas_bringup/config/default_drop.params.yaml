# The parameters of one AGAS drop, a section per node (written by agas drop; the drop_params
# argument of agas_bringup/launch/drop.launch.yaml).
dynamics_node:
  ros__parameters:
    canopy: C-9
    payload_kg: 136.078
    wind_profile: yuma_shear_actual
    release_position_m:
    - -935.9809509869476
    - -384.75205029247263
    - 1500.0
    initial_yaw_rad: -2.229786024288285
    turn_rate_deg_s: 1.1596814716013335
    ground_altitude_m: 100.0
    step_s: 0.05
    turbulence_w20_mps: 0.0
    seed: 1
    stuck_riser: -1
    stuck_from_s: 0.0
    message_loss: ''
    truth_rate_hz: 2.0
    lockstep: true
    sync_rate_hz: 1.0
    sync_timeout_s: 5.0
    autostart: false
    real_time_factor: 0.0
pma_node:
  ros__parameters:
    gas_budget_inputs: 25
    enforce_budget: true
    vent_time_constant_s: 1.5
    pressurise_time_constant_s: 0.8
    stuck_riser: -1
    stuck_from_s: 0.0
    leak_rate_inputs_per_s: 0.0
    leak_from_s: 0.0
    message_loss: ''
    publish_rate_hz: 1.0
gps_node:
  ros__parameters:
    model: sa
    rate_hz: 1.0
    seed: 1
    origin_latitude_deg: 33.0178
    origin_longitude_deg: -114.253
    origin_altitude_m: 100.0
    outage_start_s: -1.0
    outage_duration_s: 0.0
    outage_mode: no_fix
    message_loss: ''
compass_node:
  ros__parameters:
    mode: paper
    rate_hz: 1.0
    seed: 1
    bias_deg: -1.3026579145076167
    bias_limit_deg: 2.0
    dynamic_fraction: 0.02
    bias_jump_start_s: -1.0
    bias_jump_deg: 0.0
    message_loss: ''
guidance_node:
  ros__parameters:
    enabled: true
    navigation: raw
    canopy: C-9
    payload_kg: 136.078
    forecast_wind: yuma_shear_forecast
    release_altitude_m: 1500.0
    target_enu_m:
    - 0.0
    - 0.0
    origin_latitude_deg: 33.0178
    origin_longitude_deg: -114.253
    origin_altitude_m: 100.0
    nav_rate_hz: 1.0
    step_s: 0.05
    cone_top_m: 182.88
    cone_ground_m: 18.288
    deadband_m: 9.144
    axis_threshold: 0.3
    command_timeout_s: 5.0
    law: bang_bang
    input_price_m: 8.0
    wind_correlation_length_m: 300.0
    gas_budget_inputs: 25
    message_loss: ''
viz_node:
  ros__parameters:
    target_enu_m:
    - 0.0
    - 0.0
