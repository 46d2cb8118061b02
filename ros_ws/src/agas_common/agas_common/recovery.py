"""A node restarted in flight waits, bounded, for the state the graph keeps for it.

A restarted pma_node or guidance_node knows it starts mid-flight from its first input (an
epoch after the release) and then rebuilds its state from a latched topic of another process
(the plant's ``/sim/actuators``). :class:`LatchedWait` says how long to hold that input: at
least ``min_s`` (DDS discovery of the latched publisher may lag the input), then as long as a
publisher of the topic is in the graph, at most ``timeout_s`` in all (wall time). Without a
publisher (a node tested alone) the node goes on after ``min_s``.
"""
from __future__ import annotations

import time

#: Shortest hold, s: the latched publisher's discovery may lag the first input (more than 1 s
#: was seen on two loaded cores).
MIN_HOLD_S = 3.0


class LatchedWait:
    """Bounded wait for a latched topic (module docstring)."""

    def __init__(self, node, topic: str, timeout_s: float, min_s: float = MIN_HOLD_S):
        self._node, self._topic = node, topic
        self._timeout_s, self._min_s = timeout_s, min(min_s, timeout_s)
        self._start: float | None = None

    def holding(self) -> bool:
        """Whether to keep holding (starts the clock on the first call)."""
        now = time.monotonic()
        if self._start is None:
            self._start = now
        waited = now - self._start
        if waited < self._min_s:
            return True
        return waited < self._timeout_s and self._node.count_publishers(self._topic) > 0
