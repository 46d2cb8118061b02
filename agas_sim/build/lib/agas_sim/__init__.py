"""AGAS simulated plant: parachute dynamics, PMA actuators, GPS and compass models.

The pure core (no rclpy) lives in :mod:`agas_sim.core`; the ROS 2 node shells in
:mod:`agas_sim.nodes`.
"""
