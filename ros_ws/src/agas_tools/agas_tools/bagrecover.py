"""``agas bag recover``: a readable rosbag2 bag rebuilt from what a damaged or unfinished bag
holds (docs/bags.md, "Recovery"); split from :mod:`agas_tools.bagfile`."""
from __future__ import annotations

import json
import re
import shutil
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

from rosbags.interfaces import Connection
from rosbags.rosbag2 import Writer
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

from . import bagscan
from .bagfile import (RECOVERY_KEY, SQLITE_SIDE_FILES, SUFFIXES, BagError, TypeRegistry,
                      check_output, open_writer)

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
