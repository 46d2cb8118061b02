# Default parameters of agas_sim/pma_node (see pma_node.py for descriptions and ranges).
pma_node:
  ros__parameters:
    use_sim_time: true
    vent_time_constant_s: 1.5        # reconstructed, calibrated to the paper's ~3 s response
    pressurise_time_constant_s: 0.8  # reconstructed, back to trim ~5 s after re-pressurising
    gas_budget_inputs: 25            # paper: the prototype could provide about 25 inputs
    enforce_budget: true
    publish_rate_hz: 10.0
    stuck_riser: -1                  # faults (docs/faults.md): -1 = no stuck valve
    stuck_from_s: 0.0
    leak_rate_inputs_per_s: 0.0      # no leak
    leak_from_s: 0.0
    recover_timeout_s: 20.0          # a restarted node waits up to this long for the plant's state
    message_loss: ''                 # e.g. '/pma/state=0.2'
