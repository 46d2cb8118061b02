"""ROS 2 node shells of the AGAS plant: messages in, :mod:`agas_sim.core` call, messages out."""
