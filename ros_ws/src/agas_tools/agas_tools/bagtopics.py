"""Message types, QoS and topic lists of rosbag2 bags, without rclpy (split from
:mod:`agas_tools.bagfile`, which re-exports every public name):

* :class:`BagError` (a ``ValueError``: a node refusing it exits with code 2, the CLI prints
  it), the one error of the bag modules,
* message definitions and RIHS01 type hashes (:class:`TypeRegistry`: rosbags' Jazzy typestore
  plus any installed interface package, e.g. ``agas_interfaces``, read from
  ``share/<pkg>/msg/<Name>.msg``),
* QoS: the profiles publishers offer (as stored in the bag), what the recorder requests and what
  the player offers (the rules of Jazzy rosbag2's ``Rosbag2QoS``),
* topic selection and remapping lists, playback pacing (:class:`Pacer`).
"""
from __future__ import annotations

import importlib
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import (
    Nodetype,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

#: rmw's infinite duration (``RMW_DURATION_INFINITE``), ns.
INFINITE_NS = 2**63 - 1
_INFINITE = QosTime(INFINITE_NS // 10**9, INFINITE_NS % 10**9)
#: What the player offers on a topic whose recorded offers are missing or disagree: Jazzy
#: rosbag2's default offer (reliable, volatile; history and depth are the player's).
DEFAULT_OFFER = Qos(QosHistory.KEEP_LAST, 0, QosReliability.RELIABLE, QosDurability.VOLATILE,
                    _INFINITE, _INFINITE, QosLiveliness.AUTOMATIC, _INFINITE, False)



#: Line breaks (``str.splitlines``'s) escaped in error messages, which are one line.
_LINE_BREAKS = str.maketrans({c: repr(c)[1:-1] for c in '\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029'})


class BagError(ValueError):
    """A bag cannot be written or read; the message names the path and the reason, on one
    line whatever the path holds (a line break in it is written escaped, ``\\n``)."""

    def __init__(self, message: str = ''):
        super().__init__(str(message).translate(_LINE_BREAKS))



# -- message types -----------------------------------------------------------------------------

def _split_type(msgtype: str) -> tuple[str, str, str]:
    parts = msgtype.split('/')
    if len(parts) != 3 or not all(parts):
        raise BagError(f"message type '{msgtype}' is not of the form package/msg/Name")
    return parts[0], parts[1], parts[2]


def message_class(msgtype: str):
    """The Python class of ``pkg/msg/Name`` (the role of rosidl_runtime_py's ``get_message``)."""
    pkg, kind, name = _split_type(msgtype)
    try:
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (ImportError, AttributeError):
        raise BagError(f"unknown message type '{msgtype}': no Python module {pkg}.{kind} with "
                       f"'{name}' (is its interface package installed and sourced?)") from None


def installed_msg_file(msgtype: str) -> Path:
    """``share/<pkg>/msg/<Name>.msg`` of an installed interface package (ament index)."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    pkg, kind, name = _split_type(msgtype)
    try:
        share = Path(get_package_share_directory(pkg))
    except PackageNotFoundError:
        raise BagError(f"unknown message type '{msgtype}': package '{pkg}' is not in the "
                       'ament index') from None
    return share / kind / f'{name}.msg'


def _referenced_types(desc) -> Iterator[str]:
    """Message types a rosbags field description refers to."""
    kind, rest = desc
    if kind == Nodetype.NAME:
        yield rest
    elif kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        yield from _referenced_types(rest[0])


class TypeRegistry:
    """Message definitions (``ros2msg``) and RIHS01 hashes for the bag metadata.

    Starts from rosbags' ``Stores.ROS2_JAZZY`` typestore; a type it lacks (our
    ``agas_interfaces`` types, any other installed package) is parsed from the package's
    installed ``.msg`` file on first use, with every type it refers to.
    """

    def __init__(self, find_msg_file=installed_msg_file):
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self._find = find_msg_file

    def ensure(self, msgtype: str) -> None:
        """Register ``msgtype`` and its dependencies; BagError if a definition is missing."""
        todo = [msgtype]
        while todo:
            name = todo.pop()
            if name in self.store.fielddefs:
                continue
            path = self._find(name)
            try:
                text = path.read_text(encoding='utf-8')
            except OSError:
                raise BagError(f"unknown message type '{name}': no definition {path}") from None
            try:
                self.store.register(get_types_from_msg(text, name))
            except TypesysError as exc:
                raise BagError(f"message type '{name}': cannot parse {path}: {exc}") from None
            for _, desc in self.store.fielddefs[name][1]:
                todo.extend(_referenced_types(desc))

    def describe(self, msgtype: str) -> tuple[str, str]:
        """``(message definition, RIHS01 hash)`` of ``msgtype`` as rosbag2 stores them."""
        self.ensure(msgtype)
        return self.store.generate_msgdef(msgtype, ros_version=2)[0], \
            self.store.hash_rihs01(msgtype)


# -- QoS ---------------------------------------------------------------------------------------

def _qos_time(ns: int) -> QosTime:
    return QosTime(int(ns) // 10**9, int(ns) % 10**9)


def offered_qos(profile) -> Qos:
    """The bag form of a publisher's offered profile (rclpy ``QoSProfile`` or alike).

    Graph queries report ``history: unknown, depth: 0`` for remote publishers; those are stored
    as they are, as Jazzy's recorder does.
    """
    return Qos(QosHistory(int(profile.history)), int(profile.depth),
               QosReliability(int(profile.reliability)), QosDurability(int(profile.durability)),
               _qos_time(profile.deadline.nanoseconds), _qos_time(profile.lifespan.nanoseconds),
               QosLiveliness(int(profile.liveliness)),
               _qos_time(profile.liveliness_lease_duration.nanoseconds),
               bool(profile.avoid_ros_namespace_conventions))


def request_qos(offers: list[Qos]) -> tuple[QosReliability, QosDurability]:
    """Reliability and durability the recorder requests so that it matches every publisher.

    RELIABLE only if every publisher is reliable (else BEST_EFFORT, which matches both);
    TRANSIENT_LOCAL only if every publisher is (so a latched topic's last message is received),
    else VOLATILE.
    """
    reliable = bool(offers) and all(q.reliability == QosReliability.RELIABLE for q in offers)
    latched = bool(offers) and all(q.durability == QosDurability.TRANSIENT_LOCAL for q in offers)
    return (QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
            QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE)


def playback_qos(offers: list[Qos]) -> Qos:
    """The profile the player offers: the recorded one if every recorded offer agrees on the
    policies that decide compatibility (reliability, durability, deadline, liveliness, lease),
    else :data:`DEFAULT_OFFER`. Unknown or default policies become the default offer's."""
    if not offers:
        return DEFAULT_OFFER

    def key(q: Qos):
        return q.reliability, q.durability, q.deadline, q.liveliness, q.liveliness_lease_duration

    if any(key(q) != key(offers[0]) for q in offers[1:]):
        return DEFAULT_OFFER
    q = offers[0]
    usable_r = (QosReliability.RELIABLE, QosReliability.BEST_EFFORT)
    usable_d = (QosDurability.TRANSIENT_LOCAL, QosDurability.VOLATILE)
    usable_l = (QosLiveliness.AUTOMATIC, QosLiveliness.MANUAL_BY_TOPIC)
    return q._replace(
        history=QosHistory.KEEP_LAST, depth=0,
        reliability=q.reliability if q.reliability in usable_r else DEFAULT_OFFER.reliability,
        durability=q.durability if q.durability in usable_d else DEFAULT_OFFER.durability,
        liveliness=q.liveliness if q.liveliness in usable_l else DEFAULT_OFFER.liveliness)


def qos_ns(t: QosTime) -> int:
    """A QoS duration in ns (``INFINITE_NS`` for rmw's infinite)."""
    return min(int(t.sec) * 10**9 + int(t.nsec), INFINITE_NS)


# -- topic lists, remapping, selection -------------------------------------------------------

def split_list(text: str) -> list[str]:
    """Items of a parameter list written as one string, separated by spaces or commas.

    (Lists are strings because rcl's YAML parser cannot express an empty string array.)
    """
    return [item for item in re.split(r'[\s,]+', text.strip()) if item]


def _check_topic(name: str, what: str) -> str:
    if not re.fullmatch(r'(/[A-Za-z0-9_~{}]+)+', name):
        raise BagError(f"{what}: '{name}' is not an absolute topic name (e.g. /gps/fix)")
    return name


def parse_topics(text: str, what: str = "parameter 'topics'") -> list[str]:
    """Absolute topic names of a ``topics`` list (empty: all)."""
    return [_check_topic(t, what) for t in split_list(text)]


def parse_remaps(text: str, what: str = "parameter 'remap'") -> dict[str, str]:
    """``{old: new}`` from ``OLD:=NEW`` entries (absolute topic names)."""
    remaps = {}
    for entry in split_list(text):
        old, sep, new = entry.partition(':=')
        if not sep:
            raise BagError(f"{what}: entry '{entry}' is not OLD:=NEW")
        remaps[_check_topic(old, what)] = _check_topic(new, what)
    return remaps


def _compile(pattern: str, what: str) -> re.Pattern | None:
    if not pattern:
        return None
    try:
        return re.compile(pattern)
    except re.error as exc:
        raise BagError(f"{what} = {pattern!r} is not a valid regular expression: {exc}") from None


def is_hidden(topic: str) -> bool:
    """rcl's hidden names: a path element starting with an underscore (e.g. ``/_action/x``)."""
    return any(part.startswith('_') for part in topic.split('/'))


@dataclass(frozen=True)
class TopicSelection:
    """Which topics a recorder takes: ``topics`` (explicit), plus those matching ``regex``
    (``re.search``), minus those matching ``exclude``; with neither topics nor regex, every
    topic that is not hidden (``ros2 bag record -a``)."""

    topics: frozenset[str] = frozenset()
    regex: re.Pattern | None = None
    exclude: re.Pattern | None = None

    @classmethod
    def from_params(cls, topics: str, regex: str, exclude: str) -> TopicSelection:
        return cls(frozenset(parse_topics(topics)), _compile(regex, "parameter 'regex'"),
                   _compile(exclude, "parameter 'exclude_regex'"))

    def wants(self, topic: str) -> bool:
        if self.exclude is not None and self.exclude.search(topic):
            return False
        if topic in self.topics:
            return True
        if self.regex is not None:
            return bool(self.regex.search(topic))
        return not self.topics and not is_hidden(topic)


# -- playback pacing ---------------------------------------------------------------------------

@dataclass
class Pacer:
    """Bag time (ns) as a function of wall time (s, any monotonic origin).

    While playing, ``bag = anchor_ns + (wall - anchor_wall) * rate``; paused (``anchor_wall``
    None, the initial state) the bag time holds at ``anchor_ns``.
    """

    rate: float
    anchor_ns: int
    anchor_wall: float | None = None     # None: paused

    def now_ns(self, wall: float) -> int:
        if self.anchor_wall is None or wall <= self.anchor_wall:
            return self.anchor_ns
        return self.anchor_ns + int((wall - self.anchor_wall) * self.rate * 1e9)

    @property
    def paused(self) -> bool:
        return self.anchor_wall is None

    def pause(self, wall: float) -> None:
        if not self.paused:
            self.anchor_ns, self.anchor_wall = self.now_ns(wall), None

    def resume(self, wall: float) -> None:
        if self.paused:
            self.anchor_wall = wall
