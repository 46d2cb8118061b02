"""Reading rosbag2 storage files record by record, to check them and to salvage them.

rosbags reads a bag through its indexes (the mcap summary, sqlite3 queries, metadata.yaml) and
trusts them: a damaged file gives it exceptions of any kind, and an index that disagrees with
the data silently gives other messages. This module reads the data itself, without rclpy and
without rosbags' reader, and says exactly what is wrong and where:

* **mcap** (the MCAP format specification, https://mcap.dev/spec: magic, then records of
  opcode u8, length u64, content; strings are u32 length + UTF-8): every record of the data
  section, inside every chunk (decompressed, CRC checked when the writer set one), then the
  summary (schemas, channels, chunk indexes, statistics) compared with what the data holds:
  the parts rosbags' reader relies on.
* **sqlite3** (Jazzy's schema): ``PRAGMA integrity_check`` (the timestamp index rosbags
  reads by must match the table), then every topic and message row.
  A journal left next to the ``.db3`` is a transaction its writer never finished; reading it
  means rolling it back, which is done on a copy (``salvage=True``), never on the original.
* **metadata.yaml**: the keys and types rosbag2 writes, and agreement with the storage
  (per-topic counts, types, offered QoS, first stamp and duration).

The mcap reader is :mod:`agas_tools.mcapscan`, the records both readers yield
:mod:`agas_tools.bagrecords` (re-exported here).

:class:`Scan` reads one storage file; ``problems`` lists what is wrong, first the damage where
reading stopped. :func:`check_bag` is the check behind ``agas bag info`` and the player;
``bagrecover.recover_bag`` writes a new bag from a scan's topics and messages.
"""
from __future__ import annotations

import json
import shutil
import sqlite3
from collections import Counter
from collections.abc import Iterator
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from tempfile import TemporaryDirectory

import yaml

# The scan records and the mcap reader live in bagrecords and mcapscan (split by concern);
# re-exported here, where the bag tools and the tests find them as bagscan.<name>.
from .bagrecords import (STORAGE_BY_SUFFIX, Damage, Message, Topic,  # noqa: F401
                         offered_qos, storage_of)
from .mcapscan import CHUNK, DATA_END, McapScan  # noqa: F401

#: Files sqlite leaves next to a database whose writer died inside a transaction.
SQLITE_SIDE_FILES = ('-journal', '-wal')
#: Custom-data key of the recorder's lost-message counts (JSON object topic: count).
LOST_KEY = 'agas.lost_messages'

_YAML = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)      # libyaml's, if PyYAML has it


@dataclass
class Scan:
    """One pass over a storage file; iterate :meth:`items`, or call :meth:`run`.

    After the pass: ``topics`` and ``counts`` (messages read, by topic id) hold what was
    readable; ``problems`` what is wrong (empty: the file is sound); ``closed`` whether its
    writer finished it (mcap summary and footer written, no sqlite3 journal left);
    ``announced`` the per-topic counts the file's own index states (mcap statistics), if any.

    ``salvage`` reads on where a check stops: an unfinished sqlite3 transaction is rolled back
    on a copy; an mcap chunk whose CRC does not match is read anyway (reported); a message
    whose channel record was lost with a damaged chunk gets the channel from the summary, if
    the file has one.
    """

    path: Path
    salvage: bool = False       # read what can be read (for recovery), see the class doc
    topics: dict[int, Topic] = field(default_factory=dict)
    counts: Counter = field(default_factory=Counter)
    start_ns: int | None = None
    end_ns: int | None = None
    problems: list[str] = field(default_factory=list)
    closed: bool = False
    announced: dict[int, int] | None = None

    @property
    def storage(self) -> str | None:
        return storage_of(self.path)

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())

    def items(self, with_data: bool = True) -> Iterator[Topic | Message]:
        """Topics (each before its first message) and messages, in file order."""
        self.topics.clear()
        self.counts.clear()
        self.problems.clear()
        self.start_ns = self.end_ns = self.announced = None
        self.closed = False
        reader = {'mcap': McapScan, 'sqlite3': _SqliteScan}.get(self.storage)
        if reader is None:
            self.problems.append('not a .mcap or .db3 storage file')
            return
        for item in reader(self, with_data).items():
            if isinstance(item, Message):
                self.counts[item.topic] += 1
                self.start_ns = item.time if self.start_ns is None else min(self.start_ns,
                                                                            item.time)
                self.end_ns = item.time if self.end_ns is None else max(self.end_ns, item.time)
            else:
                self.topics[item.id] = item
            yield item

    def run(self) -> Scan:
        """Read the whole file without keeping message data; returns self."""
        for _ in self.items(with_data=False):
            pass
        return self


# -- sqlite3 ------------------------------------------------------------------------------------

def sqlite_side_files(path: Path) -> list[Path]:
    """Journal files sqlite left next to ``path`` (non-empty): an unfinished transaction."""
    out = []
    for suffix in SQLITE_SIDE_FILES:
        side = Path(f'{path}{suffix}')
        if side.is_file() and side.stat().st_size > 0:
            out.append(side)
    return out


def _text(value):
    """A TEXT value read as bytes, decoded (None if it is not UTF-8; other types as they are)."""
    if not isinstance(value, bytes):
        return value
    try:
        return value.decode('utf-8')
    except UnicodeDecodeError:
        return None


class _SqliteScan:
    """The sqlite3 reading of :class:`Scan`."""

    def __init__(self, scan: Scan, with_data: bool):
        self.scan, self.with_data = scan, with_data

    def items(self) -> Iterator[Topic | Message]:
        scan = self.scan
        side = sqlite_side_files(scan.path)
        if side and not scan.salvage:
            scan.problems.append(f'{side[0].name} is next to it: its writer did not finish a '
                                 'transaction')
            return
        if not scan.path.is_file() or scan.path.stat().st_size == 0:
            scan.problems.append('the file is empty')
            return
        with ExitStack() as stack:
            path = scan.path
            if side:                    # sqlite rolls the journal back: on a copy
                tmp = Path(stack.enter_context(TemporaryDirectory(prefix='agas-recover-')))
                for src in (path, *side):
                    shutil.copy2(src, tmp / src.name)
                path = tmp / path.name
            uri = f'file:{path}' + ('' if side else '?mode=ro')
            try:
                db = sqlite3.connect(uri, uri=True)
                stack.callback(db.close)
                yield from self._rows(db)
            except sqlite3.Error as exc:
                scan.problems.append(f'sqlite3: {exc}')
            except UnicodeDecodeError:  # sqlite's error message quoted damaged schema text
                scan.problems.append('sqlite3: the database schema is damaged')
            else:
                scan.closed = not side

    def _rows(self, db: sqlite3.Connection) -> Iterator[Topic | Message]:
        scan = self.scan
        db.text_factory = bytes         # damaged text must not raise inside a query
        tables = {_text(r[0]) for r in db.execute(
            "SELECT name FROM sqlite_master WHERE type='table'")}
        if not {'topics', 'messages'} <= tables:
            scan.problems.append('no topics and messages tables: not a rosbag2 database')
            return
        check = db.execute('PRAGMA integrity_check').fetchall()    # indexes too
        if check != [(b'ok',)]:
            scan.problems.append(f'database damaged: {_text(check[0][0])}')
        columns = {_text(r[1]) for r in db.execute('PRAGMA table_info(topics)')}
        qos_col = 'offered_qos_profiles' if 'offered_qos_profiles' in columns else "''"
        hash_col = 'type_description_hash' if 'type_description_hash' in columns else "''"
        definitions = {}
        if 'message_definitions' in tables:
            for row in db.execute('SELECT topic_type, encoding, encoded_message_definition '
                                  'FROM message_definitions'):
                if all(isinstance(_text(v), str) for v in row):
                    definitions[_text(row[0])] = (_text(row[1]), _text(row[2]))
        for row in db.execute(f'SELECT id, name, type, serialization_format, {qos_col}, '
                              f'{hash_col}, typeof(name) || typeof(type) || '
                              'typeof(serialization_format) FROM topics ORDER BY id'):
            tid, name, msgtype, fmt, qos, digest = row[0], *(_text(v) for v in row[1:6])
            if not (isinstance(tid, int) and (row[6] == b'texttexttext' or scan.salvage) and all(
                    isinstance(v, str) for v in (name, msgtype, fmt, qos, digest))):
                scan.problems.append(f'topics row {tid!r} has fields of the wrong type or '
                                     'text that is not UTF-8')
                continue
            if fmt != 'cdr':
                scan.problems.append(f"topic {name}: serialization format '{fmt}' is not cdr")
                continue
            try:
                profiles = offered_qos(qos)
            except Exception as exc:    # noqa: BLE001 - rosbags' QoS parser on damaged text
                scan.problems.append(f'topic {name}: unreadable offered_qos_profiles '
                                     f'({type(exc).__name__})')
                continue
            encoding, msgdef = definitions.get(msgtype, ('', ''))
            yield Topic(tid, name, msgtype, msgdef, encoding, fmt, profiles, digest)
        data, skipped = ('data' if self.with_data else 'NULL'), 0
        for rowid, tid, stamp, raw, kind in db.execute(
                f'SELECT id, topic_id, timestamp, {data}, typeof(data) FROM messages ORDER BY id'):
            if tid not in scan.topics or not isinstance(stamp, int) or stamp < 0 \
                    or not (kind == b'blob' or scan.salvage and isinstance(raw, bytes)):
                if not skipped:
                    scan.problems.append(f'message row {rowid} (topic {tid!r}, time {stamp!r}) '
                                         'is damaged')
                if not scan.salvage:
                    return
                skipped += 1
                continue
            yield Message(tid, stamp, raw)
        if skipped > 1:
            scan.problems.append(f'{skipped} damaged message rows left out')


# -- metadata.yaml and the whole bag --------------------------------------------------------------

def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def read_metadata(path: Path) -> tuple[dict | None, str | None]:
    """``(rosbag2_bagfile_information, None)`` of a bag directory, or ``(None, what is
    wrong)``: unreadable, not YAML, or without the keys and types rosbag2 writes."""
    try:
        doc = yaml.load((path / 'metadata.yaml').read_text(encoding='utf-8'), Loader=_YAML)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        return None, f'metadata.yaml is unreadable ({type(exc).__name__})'
    meta = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
    if not isinstance(meta, dict):
        return None, 'metadata.yaml has no rosbag2_bagfile_information'

    def wrong(key: str, what: str):
        return None, f"metadata.yaml: '{key}' {what}"

    if not _is_int(meta.get('version')) or not 1 <= meta['version'] <= 9:
        return wrong('version', 'is not a rosbag2 version (1 to 9)')
    if meta.get('storage_identifier') not in ('mcap', 'sqlite3'):
        return wrong('storage_identifier', 'is not mcap or sqlite3')
    files = meta.get('relative_file_paths')
    if not isinstance(files, list) or not files or \
            not all(isinstance(f, str) and f for f in files):
        return wrong('relative_file_paths', 'is not a list of file names')
    if not _is_int(meta.get('message_count')):
        return wrong('message_count', 'is not a count')
    for key, sub in (('duration', 'nanoseconds'), ('starting_time', 'nanoseconds_since_epoch')):
        if not isinstance(meta.get(key), dict) or not _is_int(meta[key].get(sub)):
            return wrong(f'{key}.{sub}', 'is not a time in ns')
    topics = meta.get('topics_with_message_count')
    if not isinstance(topics, list):
        return wrong('topics_with_message_count', 'is not a list')
    for t in topics:
        tm = t.get('topic_metadata') if isinstance(t, dict) else None
        if not isinstance(tm, dict) or not _is_int(t.get('message_count')) or \
                not all(isinstance(tm.get(k), str) for k in ('name', 'type',
                                                              'serialization_format')):
            return wrong('topics_with_message_count', 'has an entry without name, type, '
                         'serialization_format or message_count')
        if not isinstance(tm.get('offered_qos_profiles', []), (list, str)) or \
                not isinstance(tm.get('type_description_hash', ''), str):
            return wrong('topics_with_message_count', f"entry {tm['name']} has a bad "
                         'offered_qos_profiles or type_description_hash')
    custom = meta.get('custom_data')
    if custom is not None and not (isinstance(custom, dict) and all(
            isinstance(k, str) and isinstance(v, str) for k, v in custom.items())):
        return wrong('custom_data', 'is not a map of strings')
    if custom and LOST_KEY in custom and lost_counts(custom) is None:
        return wrong(f'custom_data.{LOST_KEY}', 'is not a JSON object of counts')
    return meta, None


def lost_counts(custom: dict | None) -> dict[str, int] | None:
    """The recorder's lost-message counts (topic: count) from a bag's custom_data; None if
    absent or malformed."""
    try:
        lost = json.loads((custom or {})[LOST_KEY])
    except (KeyError, TypeError, ValueError):
        return None
    if not isinstance(lost, dict) or not all(isinstance(k, str) and _is_int(v)
                                             for k, v in lost.items()):
        return None
    return lost


def metadata_problem(meta: dict, scans: list[Scan]) -> str | None:
    """What in metadata.yaml disagrees with the storage files' data (None: they agree)."""
    stored: Counter = Counter()
    profiles: dict[tuple[str, str], list] = {}
    for scan in scans:
        for tid, t in scan.topics.items():
            stored[(t.name, t.msgtype)] += scan.counts[tid]
            profiles.setdefault((t.name, t.msgtype), []).append(
                (t.serialization_format, t.qos, t.type_hash))
    listed: Counter = Counter()
    for entry in meta['topics_with_message_count']:
        tm = entry['topic_metadata']
        key, digest = (tm['name'], tm['type']), tm.get('type_description_hash', '')
        listed[key] += entry['message_count']
        try:
            offer = (tm['serialization_format'], offered_qos(tm.get('offered_qos_profiles', [])))
        except Exception as exc:        # noqa: BLE001 - rosbags' QoS parser on damaged text
            return f"metadata.yaml: offered_qos_profiles of {tm['name']} unreadable " \
                   f'({type(exc).__name__})'
        # as rosbags matches them: same format and QoS, and hashes equal where both have one
        if not any(offer == (fmt, qos) and (not digest or not stored_hash or digest == stored_hash)
                   for fmt, qos, stored_hash in profiles.get(key, [])):
            return f"metadata.yaml lists {tm['name']} ({tm['type']}) with a format, QoS or " \
                   'type hash the storage does not have'
    for key in sorted(set(stored) | set(listed)):
        if stored[key] != listed[key]:
            return f'metadata.yaml counts {listed[key]} messages on {key[0]}, the storage ' \
                   f'holds {stored[key]}'
    total = sum(s.message_count for s in scans)
    if meta['message_count'] != total:
        return f"metadata.yaml counts {meta['message_count']} messages, the storage holds {total}"
    if total:
        first = min(s.start_ns for s in scans if s.message_count)
        last = max(s.end_ns for s in scans if s.message_count)
        if (meta['starting_time']['nanoseconds_since_epoch'], meta['duration']['nanoseconds']) \
                != (first, last - first):
            return "metadata.yaml's start time or duration differs from the messages'"
    return None


def storage_files(path: Path) -> list[Path]:
    """The storage files of a bag directory, in name order (all of them, also those its
    metadata.yaml may no longer list)."""
    return sorted(p for p in path.iterdir() if p.is_file() and storage_of(p))


def one_line(text: str) -> str:
    """``text`` on one line (sqlite's and the parsers' messages can span several)."""
    return ' '.join(str(text).split())


def check_bag(path: Path) -> str | None:
    """What is wrong with the bag at ``path`` (a directory, or a .mcap/.db3 file), in one line
    naming the file; None if it is sound. Reads every record (about 30 MB/s)."""
    return inspect_bag(Path(path))[2]


def inspect_bag(path: Path) -> tuple[dict | None, list[Scan] | None, str | None]:
    """``(metadata, scans, problem)`` of the bag at ``path``: its metadata.yaml (None for a
    bare storage file), a :class:`Scan` of each storage file (None for file-compressed bags,
    which only rosbags reads), and what is wrong, in one line (None: sound)."""
    path = Path(path)
    if path.is_file():
        scan = Scan(path).run()
        return None, [scan], one_line(f'{path.name}: {scan.problems[0]}') \
            if scan.problems else None
    meta, problem = read_metadata(path)
    if problem:
        return None, None, one_line(problem)
    if meta.get('compression_mode', '') in ('file', 'FILE'):
        return meta, None, None
    scans = []
    for name in meta['relative_file_paths']:
        file = path / Path(name).name
        if not file.is_file():
            return meta, None, f'metadata.yaml lists {name}, which is missing'
        if storage_of(file) != meta['storage_identifier']:
            return meta, None, one_line(f"metadata.yaml lists {name} as "
                                        f"{meta['storage_identifier']} storage")
        scan = Scan(file).run()
        if scan.problems:
            return meta, None, one_line(f'{file.name}: {scan.problems[0]}')
        scans.append(scan)
    problem = metadata_problem(meta, scans)
    return meta, scans, None if problem is None else one_line(problem)
