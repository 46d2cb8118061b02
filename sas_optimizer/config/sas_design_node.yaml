# Default parameters of sas_optimizer/sas_design_node (see sas_design_node.py for descriptions
# and ranges).
sas_design_node:
  ros__parameters:
    use_sim_time: false   # an offline service: no /clock; compute times and logs in wall time
    aircraft: jacc        # flight conditions the request ids refer to (packaged name or path)
    workers: 2            # design worker processes (2 cores: designs run in parallel)
    cache_size: 256       # responses kept (least recently used dropped first); 0 = no cache
    queue_size: 64        # computations waiting beyond the running ones; more are refused (busy)
    time_limit_s: 120.0   # a computation unfinished this long after its request is cancelled
