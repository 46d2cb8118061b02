"""ROS 2 shell of the SAS designer: :mod:`.sas_design_node` (messages in, engine call, messages
out) and :mod:`.worker` (the side of it that runs in the worker processes, without rclpy)."""
