"""rosbag2 bags (format version 9, mcap or sqlite3) through ``rosbags``, without rclpy.

The pure part of ``bag_recorder``, ``bag_player`` and ``agas bag`` (docs/bags.md):

* opening bags for writing and reading with one-line errors (:class:`BagError`, a
  ``ValueError``: a node refusing it exits with code 2, the CLI prints it),
* message definitions and RIHS01 type hashes (:class:`TypeRegistry`: rosbags' Jazzy typestore
  plus any installed interface package, e.g. ``agas_interfaces``, read from
  ``share/<pkg>/msg/<Name>.msg``),
* QoS: the profiles publishers offer (as stored in the bag), what the recorder requests and what
  the player offers (the rules of Jazzy rosbag2's ``Rosbag2QoS``),
* topic selection and remapping lists, playback pacing (:class:`Pacer`),
* the ``ros2 bag info`` summary (:func:`read_info`, :func:`format_info`).

Times are integer nanoseconds; bag time stamps are the recorder's clock (sim time in AGAS).
"""
from __future__ import annotations

import importlib
import json
import re
import shutil
import tempfile
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

from rosbags.interfaces import (Connection, Nodetype, Qos, QosDurability, QosHistory,
                                QosLiveliness, QosReliability, QosTime)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

from . import bagscan

#: rosbag2 metadata version written (Jazzy's ``BagMetadata::version``).
BAG_VERSION = 9
#: Storage plugins by rosbag2 storage identifier.
STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
#: Storage file suffix by storage identifier.
SUFFIXES = {'mcap': '.mcap', 'sqlite3': '.db3'}
#: What sqlite may leave next to a ``.db3`` (journal files; part of the bag directory).
SQLITE_SIDE_FILES = bagscan.SQLITE_SIDE_FILES + ('-shm',)
#: Custom-data key (metadata.yaml) of what ``agas bag recover`` found (JSON object).
RECOVERY_KEY = 'agas.recovery'
#: rmw's infinite duration (``RMW_DURATION_INFINITE``), ns.
INFINITE_NS = 2**63 - 1
_INFINITE = QosTime(INFINITE_NS // 10**9, INFINITE_NS % 10**9)
#: What the player offers on a topic whose recorded offers are missing or disagree: Jazzy
#: rosbag2's default offer (reliable, volatile; history and depth are the player's).
DEFAULT_OFFER = Qos(QosHistory.KEEP_LAST, 0, QosReliability.RELIABLE, QosDurability.VOLATILE,
                    _INFINITE, _INFINITE, QosLiveliness.AUTOMATIC, _INFINITE, False)


class BagError(ValueError):
    """A bag cannot be written or read; the message names the path and the reason."""


# -- writing ------------------------------------------------------------------------------------

def default_output(now_s: float | None = None) -> Path:
    """``rosbag2_YYYY_MM_DD-HH_MM_SS`` in the working directory (``ros2 bag record``'s name)."""
    return Path(time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S', time.localtime(now_s)))


def is_bag_directory(path: Path) -> bool:
    """True if ``path`` is a directory holding only a rosbag2 bag (metadata and storage files)."""
    if not path.is_dir():
        return False
    names = [p.name for p in path.iterdir()]
    endings = ('.mcap', '.db3') + tuple('.db3' + side for side in SQLITE_SIDE_FILES)
    return bool(names) and all(n == 'metadata.yaml' or n.endswith(endings) for n in names)


def check_output(path: Path, overwrite: bool) -> None:
    """Refuse an output path the recorder must not use; with ``overwrite`` remove an old bag.

    Raises
    ------
    BagError
        ``path`` exists (and ``overwrite`` is off, or it is not a bag directory), or its parent
        directory is missing or not writable.
    """
    path = Path(path)
    if path.exists() or path.is_symlink():
        if not overwrite:
            raise BagError(f"output '{path}' exists; refusing to overwrite it (parameter "
                           "'overwrite' / --bag-overwrite replaces an existing bag)")
        if not is_bag_directory(path):
            raise BagError(f"output '{path}' exists and is not a rosbag2 bag directory; "
                           'not removing it')
        for child in path.iterdir():
            child.unlink()
        path.rmdir()
    parent = path.absolute().parent
    if not parent.is_dir():
        raise BagError(f"cannot create bag '{path}': directory '{parent}' does not exist")
    probe = parent / f'.{path.name}.agas-write-test'
    try:
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise BagError(f"cannot create bag '{path}': directory '{parent}' is not writable "
                       f'({exc.strerror})') from None


def open_writer(path: Path, storage: str, overwrite: bool = False) -> Writer:
    """A rosbags :class:`~rosbags.rosbag2.Writer` (version 9) for ``path``, already open."""
    if storage not in STORAGES:
        raise BagError(f"storage '{storage}' unknown; allowed: {', '.join(STORAGES)}")
    check_output(Path(path), overwrite)
    writer = Writer(path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
    try:
        writer.open()
    except (OSError, WriterError) as exc:
        raise BagError(f"cannot create bag '{path}': {exc}") from None
    if isinstance(writer.storage, Sqlite3Writer):
        # commits hand the data to the kernel without waiting for the disk (as the mcap file
        # is written): a killed process loses nothing committed, and the journal still rolls
        # back a transaction cut short; each fsync of a commit (FULL) took ~15 ms here,
        # blocking the recorder every flush_period_s. rosbag2's default sqlite3 preset is
        # synchronous=OFF too.
        writer.storage.conn.execute('PRAGMA synchronous = OFF')
    flush_writer(writer)
    return writer


def flush_writer(writer: Writer) -> None:
    """Make everything written so far survive the death of this process.

    rosbags keeps the open mcap chunk (up to 1 MiB) in memory and writes the file through a
    Python buffer, and writes sqlite3 in one transaction committed at close: a recorder killed
    before ``close`` left a 0-byte ``.mcap``, or a ``.db3`` that rolls back to no topics.
    Here the pending mcap chunk is closed (with its message indexes) and the file buffer
    handed to the kernel; the sqlite3 transaction is committed. A SIGKILL afterwards loses
    nothing written before the call (a power cut still can: nothing is fsync'ed); the
    killed bag still lacks its summary and metadata.yaml, which ``agas bag recover``
    rebuilds from the data (:mod:`agas_tools.bag_recovery`).

    Uses rosbags' storage writers (``McapWriter.close_chunk``/``bio``,
    ``Sqlite3Writer.conn``, rosbags 0.11); ``tests/bags/test_recovery.py`` pins the behaviour.
    """
    storage = writer.storage
    if isinstance(storage, McapWriter):
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()
    elif isinstance(storage, Sqlite3Writer):
        storage.conn.commit()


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


# -- reading ---------------------------------------------------------------------------------

def _recover_hint(path: Path) -> str:
    return f' (agas bag recover {path} writes a readable bag from what it holds)'


def _check_path(path: Path) -> None:
    """BagError unless ``path`` is a bag directory with metadata.yaml, or a .mcap/.db3 file."""
    if not path.exists():
        raise BagError(f"bag '{path}' does not exist")
    if path.is_dir() and not (path / 'metadata.yaml').is_file():
        stored = bagscan.storage_files(path)
        if stored:
            raise BagError(f"cannot read bag '{path}': it has {stored[0].name} but no "
                           'metadata.yaml: its recorder did not close it' + _recover_hint(path))
        raise BagError(f"'{path}' is not a rosbag2 bag: the directory has no metadata.yaml")
    if path.is_file() and path.suffix not in SUFFIXES.values():
        raise BagError(f"'{path}' is not a rosbag2 bag: expected a bag directory, a .mcap or "
                       'a .db3 file')


def _inspect(path: Path) -> tuple[dict | None, list | None]:
    """Metadata and storage scans of a sound bag (:func:`bagscan.inspect_bag`), else BagError
    saying what is wrong and where."""
    _check_path(path)
    meta, scans, problem = bagscan.inspect_bag(path)
    if problem:
        raise BagError(f"cannot read bag '{path}': {problem}" + _recover_hint(path))
    return meta, scans


def open_reader(path: Path | str, check: bool = True) -> Reader:
    """An open rosbags Reader on a bag directory or a single ``.mcap`` / ``.db3`` file.

    With ``check`` (the default) every record is read first (:func:`bagscan.check_bag`), so
    that a damaged file, or a metadata.yaml that disagrees with it, is refused with what is
    wrong and where instead of being half read.

    Raises
    ------
    BagError
        The path is missing, is not a bag, or its files are damaged (e.g. a truncated mcap).
    """
    path = Path(path)
    if check:
        _inspect(path)
    else:
        _check_path(path)
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:            # noqa: BLE001 - rosbags' parser on a damaged file
        raise BagError(f"cannot read bag '{path}': {_reason(exc)}") from None
    return reader


def _reason(exc: Exception) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]


def messages(reader: Reader, connections: Iterable[Connection] = ()) -> Iterator[
        tuple[Connection, int, bytes]]:
    """``(connection, time ns, serialized message)`` in time order; read errors as BagError."""
    try:
        yield from reader.messages(list(connections))
    except Exception as exc:            # noqa: BLE001 - rosbags' parser on a damaged file
        raise BagError(f"cannot read bag '{reader.path}': {_reason(exc)}") from None


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag."""

    name: str
    type: str
    count: int
    serialization_format: str
    type_description_hash: str
    offered_qos_profiles: list[Qos] = field(default_factory=list)


@dataclass(frozen=True)
class BagInfo:
    """What ``ros2 bag info`` shows. Times in ns; ``duration_ns`` = last - first stamp.

    ``lost_messages``: messages the recorder counted as published but not recorded, by topic
    (bag_recorder's ``agas.lost_messages`` custom data; None for bags that do not say).
    ``recovery``: what ``agas bag recover`` found, for a recovered bag (else None).
    """

    path: Path
    files: list[str]
    size_bytes: int
    storage: str
    version: int | None
    ros_distro: str
    start_ns: int
    duration_ns: int
    message_count: int
    topics: list[TopicInfo]
    lost_messages: dict[str, int] | None = None
    recovery: dict | None = None

    def to_dict(self) -> dict:
        """JSON form (``agas bag info --json``)."""
        return {
            'path': str(self.path), 'files': self.files, 'size_bytes': self.size_bytes,
            'storage': self.storage, 'version': self.version, 'ros_distro': self.ros_distro,
            'start_ns': self.start_ns, 'duration_ns': self.duration_ns,
            'duration_s': self.duration_ns * 1e-9, 'messages': self.message_count,
            'topics': [{'name': t.name, 'type': t.type, 'count': t.count,
                        'serialization_format': t.serialization_format,
                        'type_description_hash': t.type_description_hash,
                        'qos': [{'reliability': q.reliability.name.lower(),
                                 'durability': q.durability.name.lower()}
                                for q in t.offered_qos_profiles]}
                       for t in self.topics],
            'lost_messages': self.lost_messages, 'recovery': self.recovery,
        }


def read_info(path: Path | str) -> BagInfo:
    """Summary of a bag: its metadata.yaml (a bare storage file: its records), checked
    against every record of its storage files first (BagError if anything is wrong)."""
    path = Path(path)
    meta, scans = _inspect(path)
    topics: dict[str, TopicInfo] = {}

    def add(name, msgtype, count, fmt, digest, qos):   # several connections: counts add up
        t = topics.get(name)
        topics[name] = TopicInfo(name, msgtype, count + (t.count if t else 0), fmt,
                                 digest if t is None else t.type_description_hash,
                                 (t.offered_qos_profiles if t else []) + list(qos))

    if meta is None:                    # a bare .mcap or .db3: what its records say
        (scan,) = scans
        for tid, t in scan.topics.items():
            add(t.name, t.msgtype, scan.counts[tid], t.serialization_format, t.type_hash, t.qos)
        files, folder, count = [path.name], path.parent, scan.message_count
        start = scan.start_ns or 0
        duration = (scan.end_ns - scan.start_ns) if count else 0
        storage = bagscan.storage_of(path)
    else:                               # metadata.yaml, which the check found true
        for entry in meta['topics_with_message_count']:
            tm = entry['topic_metadata']
            add(tm['name'], tm['type'], entry['message_count'], tm['serialization_format'],
                tm.get('type_description_hash', ''),
                bagscan.offered_qos(tm.get('offered_qos_profiles', [])))
        files, folder = [Path(f).name for f in meta['relative_file_paths']], path
        count = meta['message_count']
        start = meta['starting_time']['nanoseconds_since_epoch'] if count else 0
        duration = meta['duration']['nanoseconds'] if count else 0
        storage = meta['storage_identifier']
    size = sum((folder / f).stat().st_size for f in files if (folder / f).is_file())
    custom = (meta or {}).get('custom_data') or {}
    try:
        recovery = json.loads(custom.get(RECOVERY_KEY, 'null'))
    except ValueError:
        recovery = None
    return BagInfo(path, files, size, storage, (meta or {}).get('version'),
                   str((meta or {}).get('ros_distro') or 'unknown'), start, duration, count,
                   list(topics.values()), bagscan.lost_counts(custom),
                   recovery if isinstance(recovery, dict) else None)


def _format_size(n: int) -> str:
    units = ('B', 'KiB', 'MiB', 'GiB', 'TiB')
    size, unit = float(n), 0
    while size >= 1024 and unit < len(units) - 1:
        size /= 1024
        unit += 1
    return f'{size:.0f} {units[0]}' if unit == 0 else f'{size:.1f} {units[unit]}'


def _format_stamp(ns: int) -> str:
    sec, frac = divmod(int(ns), 10**9)
    return (time.strftime('%b %e %Y %H:%M:%S', time.localtime(sec)) +
            f'.{frac:09d} ({sec}.{frac:09d})')


def _loss_lines(info: BagInfo, pad: str) -> list[str]:
    lines = []
    if info.lost_messages is not None:
        lost = sum(info.lost_messages.values())
        lines.append(f'Lost messages:     {lost}' + (' (recorder did not keep up: ' + ', '.join(
            f'{t} {n}' for t, n in sorted(info.lost_messages.items())) + ')' if lost else ''))
    if info.recovery is not None:
        r = info.recovery
        lost = 'unknown' if r.get('lost') is None else r['lost']
        lines.append(f"Recovered:         {r.get('messages')} messages (lost: {lost}) by agas "
                     'bag recover')
        if r.get('problem'):
            lines.append(pad + str(r['problem']))
    return lines


def format_info(info: BagInfo) -> str:
    """The text of ``ros2 bag info`` (same fields and layout) for ``info``."""
    pad = ' ' * 19
    topics = [f'Topic: {t.name} | Type: {t.type} | Count: {t.count} | '
              f'Serialization Format: {t.serialization_format}' for t in info.topics]
    sec, frac = divmod(info.duration_ns, 10**9)
    lines = [
        '',
        'Files:             ' + ('\n' + pad).join(info.files),
        f'Bag size:          {_format_size(info.size_bytes)}',
        f'Storage id:        {info.storage}',
        f'ROS Distro:        {info.ros_distro}',
        f'Duration:          {sec}.{frac:09d}s',
        f'Start:             {_format_stamp(info.start_ns)}',
        f'End:               {_format_stamp(info.start_ns + info.duration_ns)}',
        f'Messages:          {info.message_count}',
        *_loss_lines(info, pad),
        'Topic information: ' + ('\n' + pad).join(topics),
        'Service:           0',
        'Service information: ',
    ]
    return '\n'.join(lines) + '\n'


# -- recovery ----------------------------------------------------------------------------------

_RIHS01 = re.compile(r'RIHS01_[0-9a-f]{64}')


@dataclass(frozen=True)
class Recovery:
    """What :func:`recover_bag` did. ``expected``: the messages the bag's own metadata or
    index announced (None if it has none, e.g. a killed recorder's), so ``lost`` is known
    only then. ``problems``: what was wrong, ``file: what``, in file order."""

    source: Path
    output: Path | None          # None: the bag was intact, nothing written
    backup: Path | None          # in-place recovery: where the original is kept
    storage: str
    messages: int
    topics: dict[str, int]
    expected: int | None
    problems: list[str]

    @property
    def lost(self) -> int | None:
        if self.expected is None or self.expected < self.messages:
            return None
        return self.expected - self.messages

    def to_dict(self) -> dict:
        """JSON form (``agas bag recover --json``)."""
        return {'source': str(self.source),
                'output': None if self.output is None else str(self.output),
                'backup': None if self.backup is None else str(self.backup),
                'storage': self.storage, 'intact': self.output is None and not self.problems,
                'messages': self.messages, 'expected': self.expected, 'lost': self.lost,
                'topics': self.topics, 'problems': self.problems}


def _storage_files(path: Path) -> tuple[list[Path], dict | None]:
    """Storage files of the bag at ``path`` and its metadata (None if absent or unreadable)."""
    if path.is_file():
        if path.suffix not in SUFFIXES.values():
            raise BagError(f"'{path}' is not a rosbag2 bag: expected a bag directory, a .mcap "
                           'or a .db3 file')
        return [path], None
    files = bagscan.storage_files(path)
    if not files:
        raise BagError(f"'{path}' is not a rosbag2 bag: no .mcap or .db3 file in it")
    if len({f.suffix for f in files}) > 1:
        raise BagError(f"'{path}' holds both mcap and sqlite3 files; recover them one by one")
    meta = bagscan.read_metadata(path)[0] if (path / 'metadata.yaml').exists() else None
    return files, meta


class _Topics:
    """The recovered bag's connections: one per (topic, type, format, QoS), type hashes from
    the storage, the old metadata.yaml, the stored definition or the installed type."""

    def __init__(self, writer: Writer, meta: dict | None):
        self.writer, self.by_key, self.problems = writer, {}, []
        self.hashes = {}
        for entry in (meta or {}).get('topics_with_message_count', []):
            tm = entry['topic_metadata']
            self.hashes[(tm['name'], tm['type'])] = tm.get('type_description_hash', '')
        self._installed = None

    def _describe(self, t: bagscan.Topic) -> tuple[str, str] | None:
        msgdef, digest = t.msgdef, t.type_hash
        if not _RIHS01.fullmatch(digest):
            digest = self.hashes.get((t.name, t.msgtype), '')
        if msgdef and not _RIHS01.fullmatch(digest) and t.encoding == 'ros2msg':
            try:
                store = get_typestore(Stores.EMPTY)
                store.register(get_types_from_msg(msgdef, t.msgtype))
                digest = store.hash_rihs01(t.msgtype)
            except Exception:           # noqa: BLE001 - rosbags' parser on a damaged text
                digest = ''
        if not msgdef or not _RIHS01.fullmatch(digest):
            try:
                self._installed = self._installed or TypeRegistry()
                msgdef, digest = self._installed.describe(t.msgtype)
            except (BagError, ImportError, TypesysError):
                return None
        return msgdef, digest

    def add(self, t: bagscan.Topic) -> Connection | None:
        key = (t.name, t.msgtype, t.serialization_format, t.qos)
        if key not in self.by_key:
            described = self._describe(t)
            if described is None:
                self.problems.append(f'{t.name} ({t.msgtype or "no type"}): no message '
                                     'definition or type hash; its messages are left out')
                self.by_key[key] = None
            else:
                self.by_key[key] = self.writer.add_connection(
                    t.name, t.msgtype, msgdef=described[0], rihs01=described[1],
                    serialization_format=t.serialization_format,
                    offered_qos_profiles=list(t.qos))
        return self.by_key[key]


def recover_bag(path: Path | str, out: Path | str | None = None) -> Recovery:
    """Rewrite the bag at ``path`` from what its storage files hold (``agas bag recover``).

    Reads every storage file record by record (:class:`bagscan.Scan`; an unfinished sqlite3
    transaction is rolled back on a copy), keeps every message that is intact, and writes a
    new bag of the same storage with a metadata.yaml computed from the data: the role of
    ``ros2 bag reindex`` for a bag without metadata, and of ``mcap recover`` for a file cut
    short or damaged. Topics keep their type, definition, offered QoS and RIHS01 hash; the
    old metadata's custom data (the recorder's lost-message counts) is kept, and
    ``agas.recovery`` says what was found.

    ``out`` None: in place, the original moved to ``<path>.orig`` first (never deleted); a
    bare ``.mcap``/``.db3`` stays a bare file. An intact bag is left as it is (unless
    ``out`` asks for a copy).
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"bag '{path}' does not exist")
    files, meta = _storage_files(path)
    storage = bagscan.storage_of(files[0])
    if out is None:
        _, scans, problem = bagscan.inspect_bag(path)
        if problem is None and scans:
            counts = {}
            for scan in scans:
                for tid, t in scan.topics.items():
                    counts[t.name] = counts.get(t.name, 0) + scan.counts[tid]
            total = sum(s.message_count for s in scans)
            return Recovery(path, None, None, storage, total, counts, total, [])
    backup = None
    if out is not None:
        dest = Path(out)
        check_output(dest, overwrite=False)
        work = None
    else:
        backup = path.with_name(path.name + '.orig')
        if backup.exists():
            raise BagError(f"cannot recover '{path}' in place: '{backup}' (the copy of the "
                           'original it would keep) exists; move it away or give --out')
        work = Path(tempfile.mkdtemp(prefix=f'.{path.name}.recover-', dir=path.absolute().parent))
        dest = work / (path.name if path.is_dir() else path.stem)
    try:
        recovery = _rewrite(path, files, meta, storage, dest, backup)
        if work is not None:
            _swap(path, dest, backup)
    except BaseException:
        if work is None:                # a failed --out leaves nothing behind
            shutil.rmtree(dest, ignore_errors=True)
        raise
    finally:
        if work is not None:
            shutil.rmtree(work, ignore_errors=True)
    return recovery if work is None else replace(recovery, output=path)


def _rewrite(path: Path, files: list[Path], meta: dict | None, storage: str, dest: Path,
             backup: Path | None) -> Recovery:
    writer = open_writer(dest, storage)
    topics, problems, counts = _Topics(writer, meta), [], {}
    announced = 0
    try:
        for file in files:
            scan, connections = bagscan.Scan(file, salvage=True), {}
            for item in scan.items():
                if isinstance(item, bagscan.Topic):
                    connections[item.id] = conn = topics.add(item)
                    if conn is not None:
                        counts.setdefault(conn.topic, 0)
                elif (conn := connections.get(item.topic)) is not None:
                    writer.write(conn, item.time, item.data)
                    counts[conn.topic] = counts.get(conn.topic, 0) + 1
            problems += [bagscan.one_line(f'{file.name}: {p}') for p in scan.problems]
            announced = None if scan.announced is None or announced is None \
                else announced + sum(scan.announced.values())
        problems += topics.problems
        if not topics.by_key and problems:
            raise BagError(f"nothing to recover in '{path}': {problems[0]}")
        if path.is_dir() and meta is None and (path / 'metadata.yaml').exists():
            problems.append('metadata.yaml: unreadable, rewritten')
        result = Recovery(path, dest, backup, storage, sum(counts.values()), counts,
                          meta['message_count'] if meta else announced, problems)
        for key, value in ((meta or {}).get('custom_data') or {}).items():
            if key != RECOVERY_KEY:
                writer.set_custom_data(key, value)
        writer.set_custom_data(RECOVERY_KEY, json.dumps(
            {'messages': result.messages, 'lost': result.lost,
             'problem': problems[0] if problems else None}))
        writer.close()
    except BaseException:
        writer.abort()
        raise
    return result


def _swap(path: Path, recovered: Path, backup: Path) -> None:
    """Move the original ``path`` to ``backup`` and the recovered bag to ``path``."""
    if path.is_dir():
        path.rename(backup)
        try:
            recovered.rename(path)
        except OSError:
            backup.rename(path)
            raise
        return
    side = [Path(f'{path}{s}') for s in SQLITE_SIDE_FILES if Path(f'{path}{s}').exists()]
    path.rename(backup)
    for f in side:              # the journal follows its database (a hot journal next to the
        f.rename(Path(f'{backup}{f.name[len(path.name):]}'))    # new file would corrupt it)
    (recovered / f'{recovered.name}{path.suffix}').rename(path)
