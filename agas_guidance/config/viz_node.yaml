# Default parameters of agas_guidance/viz_node (descriptions and ranges: viz_node.py).
viz_node:
  ros__parameters:
    use_sim_time: true
    target_enu_m: [0.0, 0.0]
    world_frame: map
    rate_hz: 1.0
    static_period_s: 10.0
