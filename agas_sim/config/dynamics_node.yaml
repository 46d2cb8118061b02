# Default parameters of agas_sim/dynamics_node (descriptions and ranges: dynamics_node.py, or
# `ros2 param describe /dynamics_node <name>`). Use with --ros-args --params-file <this file>.
dynamics_node:
  ros__parameters:
    use_sim_time: true
    canopy: C-9
    payload_kg: 136.078           # 300 lb test payload
    wind_profile: calm
    release_position_m: [0.0, 0.0, 1500.0]
    initial_yaw_rad: 0.0
    turn_rate_deg_s: 1.8          # paper: mean of N(1.8, 1.0) deg/s
    ground_altitude_m: 0.0
    step_s: 0.05
    turbulence_w20_mps: 0.0       # Dryden turbulence off; light 7.7, moderate 15.4 m/s
    seed: 0                       # turbulence stream of the drop
    truth_rate_hz: 10.0
    lockstep: false
    sync_rate_hz: 1.0
    sync_timeout_s: 2.0
    resend_period_s: 0.5
    real_time_factor: 0.0         # as fast as possible; 1.0 = real time
    autostart: true
    start_when_subscribed: false  # launch files: start once the graph is connected
    exit_at_touchdown: false      # launch files: end the node (and the launch) at touchdown
    world_frame: map
    body_frame: base_link
    stuck_riser: -1               # faults (docs/faults.md): -1 = no stuck valve
    stuck_from_s: 0.0
    message_loss: ''              # e.g. '/sim/truth=0.2'
