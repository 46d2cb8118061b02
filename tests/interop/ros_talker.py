"""A ROS 2 node publishing sensor_msgs/NavSatFix on /gps/fix at 10 Hz until SIGINT (for
test_cyclonedds.py; run it in its own process with the environment under test)."""
import signal
import sys

import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import NavSatFix

stop = []
signal.signal(signal.SIGINT, lambda *_: stop.append(1))
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = Node('interop_talker')
pub = node.create_publisher(NavSatFix, '/gps/fix', 10)
count = [0]


def tick():
    count[0] += 1
    msg = NavSatFix(latitude=33.0178, longitude=-114.2530, altitude=float(count[0]))
    msg.header.frame_id = 'gps'
    msg.position_covariance[0] = 9.0
    pub.publish(msg)


node.create_timer(0.1, tick)
sys.stdout.write('ready\n')
sys.stdout.flush()
while not stop:
    rclpy.spin_once(node, timeout_sec=0.1)
node.destroy_node()
rclpy.try_shutdown()
