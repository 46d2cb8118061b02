"""The records every storage scan yields (:class:`Topic`, :class:`Message`), its
:class:`Damage`, and the storage of a file name; split from :mod:`agas_tools.bagscan`, which
re-exports them."""
from __future__ import annotations

import functools
from pathlib import Path
from typing import NamedTuple

from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import parse_qos

#: Storage suffix by rosbag2 storage identifier (as ``bagfile.SUFFIXES``).
STORAGE_BY_SUFFIX = {'.mcap': 'mcap', '.db3': 'sqlite3'}


@functools.lru_cache(maxsize=256)
def _parse_qos_text(text: str) -> tuple[Qos, ...]:
    return tuple(parse_qos(text))


def offered_qos(value) -> tuple[Qos, ...]:
    """Offered QoS profiles as stored (YAML text, or a list of maps in metadata.yaml), with
    rosbags' parser (its YAML parser is slow: text is parsed once per distinct string)."""
    return _parse_qos_text(value) if isinstance(value, str) else tuple(parse_qos(value))


class Topic(NamedTuple):
    """One topic (mcap channel, sqlite3 topics row) as its storage file describes it."""

    id: int
    name: str
    msgtype: str
    msgdef: str                 # message definition ('' if the file has none)
    encoding: str               # of the definition: ros2msg, ros2idl or ''
    serialization_format: str
    qos: tuple[Qos, ...]        # offered QoS profiles
    type_hash: str              # RIHS01 hash if the file stores one, else ''


class Message(NamedTuple):
    """One message: its topic's id, time stamp (ns) and serialized data (None if not kept)."""

    topic: int
    time: int
    data: bytes | None


class Damage(Exception):
    """Reading stopped at ``offset`` (bytes into the file) because of ``reason``."""

    def __init__(self, offset: int, reason: str):
        super().__init__(f'byte {offset}: {reason}')


def storage_of(path: Path) -> str | None:
    """rosbag2 storage identifier of a storage file name (None if neither mcap nor sqlite3)."""
    return STORAGE_BY_SUFFIX.get(Path(path).suffix)
