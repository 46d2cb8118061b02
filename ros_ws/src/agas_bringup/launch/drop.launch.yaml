# The AGAS drop graph: the five nodes of one guided drop and the scene publisher viz_node
# (RViz, Foxglove), in ROS 2's YAML launch format.
#   ros2 launch agas_bringup drop.launch.yaml            (a real ROS 2 Jazzy install)
#   agas launch agas_bringup drop.launch.yaml            (here; same file, same meaning)
# Each node reads its package's defaults (config/<node>.yaml), then the drop's parameters
# (drop_params: one file with a section per node, written by `agas drop --out DIR` as
# DIR/drop.params.yaml, the shipped default scenario's by default), then the launch's own.
# The dynamics node releases the canopy once the graph is connected and ends at touchdown,
# which ends the launch (exit 0).
launch:
- arg:
    name: drop_params
    default: $(find-pkg-share agas_bringup)/config/default_drop.params.yaml
    description: parameters of the drop's nodes (one section per node), from a scenario
- arg:
    name: use_sim_time
    default: 'true'
    description: every node on the dynamics node's /clock
- arg:
    name: start_when_subscribed
    default: 'true'
    description: release once the graph is connected (false - wait for /dynamics_node/start)
- arg:
    name: respawn
    default: 'false'
    description: restart a node that dies (not the dynamics node, which owns the plant and /clock)
- arg:
    name: exit_at_touchdown
    default: 'true'
    description: the dynamics node, and so the launch, ends at touchdown
- node:
    pkg: agas_sim
    exec: dynamics_node
    name: dynamics_node
    output: screen
    on_exit: shutdown
    param:
    - from: $(find-pkg-share agas_sim)/config/dynamics_node.yaml
    - from: $(var drop_params)
    - {name: use_sim_time, value: $(var use_sim_time)}
    - {name: autostart, value: false}
    - {name: start_when_subscribed, value: $(var start_when_subscribed)}
    - {name: exit_at_touchdown, value: $(var exit_at_touchdown)}
- node:
    pkg: agas_sim
    exec: pma_node
    name: pma_node
    output: log
    respawn: $(var respawn)
    respawn_delay: 0.5
    param:
    - from: $(find-pkg-share agas_sim)/config/pma_node.yaml
    - from: $(var drop_params)
    - {name: use_sim_time, value: $(var use_sim_time)}
- node:
    pkg: agas_sim
    exec: gps_node
    name: gps_node
    output: log
    respawn: $(var respawn)
    respawn_delay: 0.5
    param:
    - from: $(find-pkg-share agas_sim)/config/gps_node.yaml
    - from: $(var drop_params)
    - {name: use_sim_time, value: $(var use_sim_time)}
- node:
    pkg: agas_sim
    exec: compass_node
    name: compass_node
    output: log
    respawn: $(var respawn)
    respawn_delay: 0.5
    param:
    - from: $(find-pkg-share agas_sim)/config/compass_node.yaml
    - from: $(var drop_params)
    - {name: use_sim_time, value: $(var use_sim_time)}
- node:
    pkg: agas_guidance
    exec: guidance_node
    name: guidance_node
    output: log
    respawn: $(var respawn)
    respawn_delay: 0.5
    param:
    - from: $(find-pkg-share agas_guidance)/config/guidance_node.yaml
    - from: $(var drop_params)
    - {name: use_sim_time, value: $(var use_sim_time)}
- node:
    pkg: agas_guidance
    exec: viz_node
    name: viz_node
    output: log
    param:
    - from: $(find-pkg-share agas_guidance)/config/viz_node.yaml
    - from: $(var drop_params)
    - {name: use_sim_time, value: $(var use_sim_time)}
