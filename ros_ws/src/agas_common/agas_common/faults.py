"""Message loss injected at a publisher (the scenario's ``faults.message_loss``).

A node's ``message_loss`` parameter lists ``topic=p`` pairs (comma separated, '' = none) of
topics it publishes; :func:`publisher` then wraps that topic's publisher in a
:class:`LossyPublisher`, which drops each publication (re-sends included) with probability p,
drawn from a generator seeded by the topic name (reproducible, independent per topic).
"""
from __future__ import annotations

import zlib

import numpy as np

from .params import ConfigError


def parse_message_loss(text: str, topics) -> dict[str, float]:
    """``'topic=p,...'`` -> {topic: p}; ConfigError naming the entry unless each topic is one
    of ``topics`` (those the node publishes) and p a number in [0, 1)."""
    losses = {}
    for entry in filter(None, (e.strip() for e in text.split(','))):
        topic, _, value = entry.partition('=')
        try:
            p = float(value)
        except ValueError:
            p = float('nan')
        if topic not in topics or not 0.0 <= p < 1.0:
            raise ConfigError(f"parameter 'message_loss' entry {entry!r} not allowed; allowed: "
                              f"'topic=p' with topic one of {', '.join(topics)} and p in [0, 1)")
        losses[topic] = p
    return losses


class LossyPublisher:
    """A publisher that loses each message with probability ``p`` (module docstring)."""

    def __init__(self, inner, p: float, rng: np.random.Generator):
        self._inner, self._p, self._rng = inner, p, rng
        self.lost = 0

    def publish(self, msg) -> None:
        if self._rng.random() < self._p:
            self.lost += 1
            return
        self._inner.publish(msg)

    def __getattr__(self, name):
        return getattr(self._inner, name)


def publisher(node, msg_type, topic: str, qos, losses: dict[str, float]):
    """``node.create_lifecycle_publisher`` (or ``create_publisher``), lossy if ``losses``
    names ``topic``."""
    create = getattr(node, 'create_lifecycle_publisher', node.create_publisher)
    pub = create(msg_type, topic, qos)
    if losses.get(topic, 0.0) > 0.0:
        return LossyPublisher(pub, losses[topic],
                              np.random.default_rng(zlib.crc32(topic.encode())))
    return pub
