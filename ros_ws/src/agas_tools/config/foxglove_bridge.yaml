# Default parameters of agas_tools/foxglove_bridge (descriptions and ranges: foxglove_bridge.py).
foxglove_bridge:
  ros__parameters:
    use_sim_time: true
    host: 127.0.0.1
    port: 8765
    client_timeout_s: 0.0
    discovery_period_s: 0.5
    queue_depth: 100
