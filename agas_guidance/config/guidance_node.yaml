# Default parameters of agas_guidance/guidance_node (descriptions, ranges: guidance_node.py).
guidance_node:
  ros__parameters:
    use_sim_time: true
    enabled: true
    navigation: raw               # raw GPS fixes, as in the paper; or kalman
    canopy: C-9
    payload_kg: 136.078
    forecast_wind: calm
    release_altitude_m: 1500.0
    target_enu_m: [0.0, 0.0]
    origin_latitude_deg: 33.0178  # Yuma Proving Ground (approximate), as gps_node
    origin_longitude_deg: -114.2530
    origin_altitude_m: 100.0
    nav_rate_hz: 1.0
    step_s: 0.05
    cone_top_m: 182.88            # 600 ft [paper]
    cone_ground_m: 18.288         # 60 ft [paper]
    deadband_m: 9.144             # 30 ft [paper]
    axis_threshold: 0.3           # [paper]
    command_timeout_s: 5.0        # PMA watchdog: re-pressurise if guidance goes silent
    law: bang_bang                # the paper's tracking; pip: predicted-impact guidance
    input_price_m: 8.0            # pip: predicted miss an input must gain
    wind_correlation_length_m: 300.0   # pip: fading of the measured forecast error
    gas_budget_inputs: 25         # pip: inputs it may spend (the PMA budget)
    world_frame: map
    recover_timeout_s: 20.0       # a restarted node waits up to this long for the plant's state
    message_loss: ''              # faults (docs/faults.md), e.g. '/pma/command=0.2'
