"""Worker processes of ``sas_design_node``: imported by the spawned processes, so no rclpy."""
from __future__ import annotations

import signal

from .. import service


def init_worker(aircraft: str) -> None:
    """Process initializer: leave SIGINT to the node (which shuts the pool down cleanly) and
    load the aircraft once, so that the first request is not slower than the others."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    service.warm_up(aircraft)
