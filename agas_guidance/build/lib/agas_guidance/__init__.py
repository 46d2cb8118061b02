"""AGAS guidance: planned trajectory, bang-bang tracking, navigation, and the batch engine.

Pure core (no rclpy): :mod:`.schemas` (the scenario and Monte Carlo file models),
:mod:`.scenario`, :mod:`.drop_parameters` (a scenario's per-node parameters),
:mod:`.planner`, :mod:`.control`, :mod:`.tracking`, :mod:`.navigation`, :mod:`.batch_engine`,
the :mod:`.montecarlo` package. The ROS 2 node shell is
:mod:`agas_guidance.nodes.guidance_node`. Module map: docs/architecture.md.
"""
