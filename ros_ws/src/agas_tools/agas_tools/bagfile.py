"""rosbag2 bags (format version 9, mcap or sqlite3) through ``rosbags``, without rclpy.

The pure part of ``bag_recorder``, ``bag_player`` and ``agas bag`` (docs/bags.md):

* opening bags for writing and reading with one-line errors (:class:`BagError`, a
  ``ValueError``: a node refusing it exits with code 2, the CLI prints it),
* the ``ros2 bag info`` summary (:func:`read_info`, :func:`format_info`).

Message definitions and type hashes, QoS rules, topic selection and remapping, and pacing are
in :mod:`agas_tools.bagtopics` (re-exported here); recovery (``agas bag recover``) in
:mod:`agas_tools.bagrecover`.

Times are integer nanoseconds; bag time stamps are the recorder's clock (sim time in AGAS).
"""
from __future__ import annotations

import json
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import Reader, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

from . import bagscan
# Message types, QoS and topic lists live in bagtopics (split by concern); re-exported here,
# where the recorder, the player, the CLI and the tests find them as bagfile.<name>.
from .bagtopics import (DEFAULT_OFFER, INFINITE_NS, BagError, Pacer,  # noqa: F401
                        TopicSelection, TypeRegistry, message_class, offered_qos, parse_remaps,
                        parse_topics, playback_qos, qos_ns, request_qos, split_list)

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


def __getattr__(name: str):
    """``bagfile.recover_bag`` and ``bagfile.Recovery``, which live in :mod:`.bagrecover`
    (it imports this module, so they are looked up on first use, PEP 562)."""
    if name in ('recover_bag', 'Recovery'):
        from . import bagrecover
        return getattr(bagrecover, name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
