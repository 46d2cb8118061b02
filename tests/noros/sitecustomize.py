"""Make ROS unimportable: put this folder first on PYTHONPATH and ``import rclpy`` (or any
message package, the ament index, agas_interfaces, agas_common) raises ModuleNotFoundError,
as in a plain Python venv without ROS 2 (tests/test_pure_commands.py,
tests/test_architecture.py)."""
import sys

BLOCKED = ('rclpy', 'rcl_interfaces', 'rosidl_runtime_py', 'rosidl_parser', 'ament_index_python',
           'builtin_interfaces', 'agas_interfaces', 'agas_common', 'rosbags', 'foxglove')


class _NoRos:
    def find_spec(self, name, path=None, target=None):
        top = name.split('.')[0]
        if top in BLOCKED or top.endswith(('_msgs', '_srvs')):
            raise ModuleNotFoundError(f"No module named '{name}' (no ROS here)", name=name)
        return None


sys.meta_path.insert(0, _NoRos())
