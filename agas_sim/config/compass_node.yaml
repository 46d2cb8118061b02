# Default parameters of agas_sim/compass_node (descriptions and ranges: compass_node.py).
compass_node:
  ros__parameters:
    use_sim_time: true
    mode: paper                    # paper | gaussian | perfect
    rate_hz: 1.0
    seed: 0
    bias_deg: 0.0                  # the scenario draws it per drop, U(-limit, +limit)
    bias_limit_deg: 2.0            # paper: AHRS static error 2 deg
    dynamic_fraction: 0.02         # paper: dynamic component 2 %
    frame_id: compass_link
    bias_jump_start_s: -1.0        # faults (docs/faults.md): -1 = no bias jump
    bias_jump_deg: 0.0
    message_loss: ''               # e.g. '/compass/heading=0.2'
