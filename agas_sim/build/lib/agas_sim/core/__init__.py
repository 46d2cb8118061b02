"""Pure core of the AGAS plant and sensors: numpy, scipy, pydantic; no rclpy.

Conventions (REP-103): SI units, world frame ENU (x east, y north, z up), heading as
yaw in radians counter-clockwise from east. Arrays are shaped ``(n_drops, ...)`` so the
same functions serve one drop in the node graph and many drops in the batch engine.
"""
