"""QoS profiles of the AGAS graph, named once.

Every publisher and subscriber in AGAS uses one of these. The simulation loop is lock-stepped
(see docs/architecture.md), so its streams are RELIABLE: an epoch must never be lost. A
BEST_EFFORT subscriber (e.g. ``qos_profile_sensor_data`` in RViz or a user's node) is still
compatible with a RELIABLE publisher.
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Truth, sensor and actuator-state streams.
SIM_STREAM = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=50,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

#: Commands (guidance -> actuators): reliable, small queue.
COMMAND = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

#: Latched, once-per-run data (planned trajectory, touchdown): late joiners get the last one.
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: /clock as published by the dynamics node. rclpy's TimeSource subscribes BEST_EFFORT depth 1,
#: which is compatible; the bag recorder gets every tick.
CLOCK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

#: Services that must receive every request, however many arrive at once (/sas/design,
#: /sas/evaluate): KEEP_ALL on the server's request reader and response writer. With rclpy's
#: default service QoS (KEEP_LAST 10) 50 designs sent at once got 10 answers (in-process;
#: 18 across processes): the executor takes one request per wait, and the reader's history of
#: 10 overwrote the others, silently. The server bounds its own queue instead
#: (sas_design_node's queue_size) and refuses beyond it with a message. Clients may keep
#: rclpy's default: a KEEP_LAST 10 client delivered all 50 to a KEEP_ALL server.
SERVICE_ALL_REQUESTS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
