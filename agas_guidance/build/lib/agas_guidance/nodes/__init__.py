"""ROS 2 node shell of the AGAS guidance."""
