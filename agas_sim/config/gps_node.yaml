# Default parameters of agas_sim/gps_node (descriptions and ranges: gps_node.py).
gps_node:
  ros__parameters:
    use_sim_time: true
    model: no_sa                   # sa | no_sa | perfect (SA was switched off in May 2000)
    rate_hz: 1.0                   # commercial receivers of the paper's time
    seed: 0
    origin_latitude_deg: 33.0178   # frames.YPG_DROP_ZONE (approximate, see frames.py)
    origin_longitude_deg: -114.2530
    origin_altitude_m: 100.0       # above the WGS-84 ellipsoid
    frame_id: gps_link
    world_frame: map
    outage_start_s: -1.0           # -1 = no outage
    outage_duration_s: 0.0
    outage_mode: no_fix            # no_fix | silent
    message_loss: ''               # faults (docs/faults.md), e.g. '/gps/fix=0.2'
