"""The ``agas`` command-line tool, the drop launcher and the rosbag2 recorder/player nodes."""
