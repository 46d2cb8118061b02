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

:class:`Scan` reads one storage file; ``problems`` lists what is wrong, first the damage where
reading stopped. :func:`check_bag` is the check behind ``agas bag info`` and the player;
``bagfile.recover_bag`` writes a new bag from a scan's topics and messages.
"""
from __future__ import annotations

import functools
import json
import mmap
import shutil
import sqlite3
import struct
import zlib
from collections import Counter
from collections.abc import Iterator
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import NamedTuple

import lz4.frame
import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import parse_qos

try:                                    # Python >= 3.14; rosbags uses the backport before
    from compression import zstd
except ImportError:
    from backports import zstd

#: Storage suffix by rosbag2 storage identifier (as ``bagfile.SUFFIXES``).
STORAGE_BY_SUFFIX = {'.mcap': 'mcap', '.db3': 'sqlite3'}
#: Files sqlite leaves next to a database whose writer died inside a transaction.
SQLITE_SIDE_FILES = ('-journal', '-wal')
#: Custom-data key of the recorder's lost-message counts (JSON object topic: count).
LOST_KEY = 'agas.lost_messages'

MAGIC = b'\x89MCAP0\r\n'
(HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX, ATTACHMENT,
 ATTACHMENT_INDEX, STATISTICS, METADATA, METADATA_INDEX, SUMMARY_OFFSET, DATA_END) = range(1, 16)
RECORD_NAMES = {HEADER: 'header', FOOTER: 'footer', SCHEMA: 'schema', CHANNEL: 'channel',
                MESSAGE: 'message', CHUNK: 'chunk', MESSAGE_INDEX: 'message index',
                CHUNK_INDEX: 'chunk index', ATTACHMENT: 'attachment',
                ATTACHMENT_INDEX: 'attachment index', STATISTICS: 'statistics',
                METADATA: 'metadata', METADATA_INDEX: 'metadata index',
                SUMMARY_OFFSET: 'summary offset', DATA_END: 'data end'}
#: Largest decompressed chunk accepted, bytes (a damaged size must not allocate gigabytes).
MAX_CHUNK_BYTES = 1 << 32
_RECORD = struct.Struct('<BQ')
_MESSAGE = struct.Struct('<HIQQ')
_CHUNK = struct.Struct('<QQQI')
_FOOTER = struct.Struct('<BQQQI')
_U16, _U32, _U64 = struct.Struct('<H'), struct.Struct('<I'), struct.Struct('<Q')
_YAML = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)      # libyaml's, if PyYAML has it
_DECOMPRESS = {'': lambda data: data, 'zstd': zstd.decompress, 'lz4': lz4.frame.decompress}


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
        reader = {'mcap': _McapScan, 'sqlite3': _SqliteScan}.get(self.storage)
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


# -- mcap --------------------------------------------------------------------------------------

class _Fields:
    """Little-endian fields of one record's content, bounds-checked (Damage past its end)."""

    __slots__ = ('buf', 'pos', 'end', 'what')

    def __init__(self, buf, start: int, end: int, what: str):
        self.buf, self.pos, self.end, self.what = buf, start, end, what

    def _take(self, n: int) -> int:
        at = self.pos
        if n > self.end - at:
            raise Damage(at, f'{self.what} record ends inside a field')
        self.pos = at + n
        return at

    def u16(self) -> int:
        return _U16.unpack_from(self.buf, self._take(2))[0]

    def u32(self) -> int:
        return _U32.unpack_from(self.buf, self._take(4))[0]

    def u64(self) -> int:
        return _U64.unpack_from(self.buf, self._take(8))[0]

    def raw(self, n: int) -> bytes:
        at = self._take(n)
        return bytes(self.buf[at:at + n])

    def string(self) -> str:
        at = self.pos
        try:
            return self.raw(self.u32()).decode('utf-8')
        except UnicodeDecodeError:
            raise Damage(at, f'{self.what} record has a string that is not UTF-8') from None

    def string_map(self) -> dict[str, str]:
        size = self.u32()
        inner = _Fields(self.buf, self._take(size), self.pos, self.what)
        out = {}
        while inner.pos < inner.end:
            key = inner.string()
            out[key] = inner.string()
        return out

    def done(self) -> None:
        if self.pos != self.end:
            raise Damage(self.pos, f'{self.what} record is longer than its fields')

    def schema(self) -> tuple[int, tuple[str, str, bytes]]:
        """A schema record's ``(id, (name, encoding, data))``."""
        return self.u16(), (self.string(), self.string(), self.raw(self.u32()))

    def channel(self) -> tuple[int, int, str, str, dict[str, str]]:
        """A channel record's ``(id, schema id, topic, message encoding, metadata)``."""
        return self.u16(), self.u16(), self.string(), self.string(), self.string_map()


@dataclass
class _Chunk:
    """What the chunk index of one chunk must say (ChunkIndex fields but its offset)."""

    start: int
    stop: int
    length: int                 # of the whole chunk record, opcode and length included
    compression: str
    compressed_size: int
    uncompressed_size: int
    counts: Counter             # messages by channel
    index_offsets: dict[int, int] = field(default_factory=dict)
    index_length: int = 0       # of the message index records after it

    def key(self) -> tuple:
        return (self.start, self.stop, self.length, self.index_offsets, self.index_length,
                self.compression, self.compressed_size, self.uncompressed_size)


class _McapScan:
    """The MCAP reading of :class:`Scan` (one instance per pass)."""

    def __init__(self, scan: Scan, with_data: bool):
        self.scan, self.with_data = scan, with_data
        self.schemas: dict[int, tuple[str, str, bytes]] = {}   # id: (name, encoding, data)
        self.channels: dict[int, tuple] = {}                   # id: raw channel fields
        self.chunks: dict[int, _Chunk] = {}                    # by file offset
        self.stats = Counter()                                 # messages by channel
        self.first = self.last = None                          # message time range, ns
        self.spare: dict[int, tuple] = {}          # salvage: channel id: (channel, schema)

    def problem(self, text: str) -> None:
        self.scan.problems.append(text)

    def items(self) -> Iterator[Topic | Message]:
        path = self.scan.path
        try:
            size = path.stat().st_size
            if size == 0:
                self.problem('the file is empty')
                return
            with path.open('rb') as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as buf:
                yield from self._data(buf, size)
        except OSError as exc:
            self.problem(f'cannot read it: {exc.strerror or exc}')

    # data section: everything the writer wrote as it went

    def _data(self, buf, size: int) -> Iterator[Topic | Message]:
        if size < len(MAGIC) or buf[:len(MAGIC)] != MAGIC:
            self.problem('not an MCAP file (no MCAP magic at its start)')
            return
        if self.scan.salvage:
            self._spare_channels(buf, size)
        pos, first, chunk_at = len(MAGIC), True, None
        while True:
            if pos == size:
                self.problem(f'ends at byte {size} without its summary and footer: the '
                             'writer did not close it')
                return
            if size - pos < _RECORD.size:
                self.problem(f'byte {pos}: the file ends inside a record header')
                return
            op, length = _RECORD.unpack_from(buf, pos)
            body, name = pos + _RECORD.size, RECORD_NAMES.get(op, f'0x{op:02x}')
            if length > size - body:
                if op == CHUNK and not first:
                    yield from self._torn_chunk(buf, body, size)
                self.problem(f'byte {pos}: the file ends inside a {name} record ({length} '
                             f'bytes, {size - body} left)')
                return
            end = body + length
            try:
                if first:
                    if op != HEADER:
                        raise Damage(pos, 'the first record is not a header')
                    fields = _Fields(buf, body, end, 'header')
                    if (profile := fields.string()) != 'ros2':
                        raise Damage(pos, f"profile '{profile}' is not ros2: not a rosbag2 file")
                    fields.string()
                    first = False
                elif op == CHUNK:
                    chunk_at = pos
                    yield from self._chunk(buf, pos, body, end)
                elif op in (SCHEMA, CHANNEL, MESSAGE):
                    chunk_at = None
                    yield from self._record(op, buf, pos, body, end, None)
                elif op == MESSAGE_INDEX:
                    self._message_index(buf, pos, body, end, chunk_at)
                elif op == DATA_END:
                    self._summary(buf, size, end)
                    return
                elif op == FOOTER:
                    raise Damage(pos, 'footer without a data end record before it')
                elif op < 0x80 and op not in RECORD_NAMES:   # 0x80-0xff: user records
                    raise Damage(pos, f'unknown record opcode 0x{op:02x}')
                else:
                    chunk_at = None
            except Damage as exc:
                self.problem(str(exc))
                if first and not self.scan.salvage:
                    return
                first = False
            pos = end

    def _record(self, op: int, buf, pos: int, body: int, end: int,
                times: tuple[int, int] | None) -> Iterator[Topic | Message]:
        """A schema, channel or message record (in a chunk: ``times`` = its time range)."""
        if op == MESSAGE:
            if end - body < _MESSAGE.size:
                raise Damage(pos, 'message record shorter than its header')
            cid, _seq, log_time, _pub = _MESSAGE.unpack_from(buf, body)
            if cid not in self.scan.topics and cid in self.spare:
                channel, schema = self.spare.pop(cid)
                if channel[1]:
                    self.schemas.setdefault(channel[1], schema)
                yield from self._channel(pos, channel)
            if cid not in self.scan.topics:
                raise Damage(pos, f'message on channel {cid}, which has no channel record')
            if times is not None and not times[0] <= log_time <= times[1]:
                raise Damage(pos, "message time outside its chunk's time range")
            self.stats[cid] += 1
            self.first = log_time if self.first is None else min(self.first, log_time)
            self.last = log_time if self.last is None else max(self.last, log_time)
            yield Message(cid, log_time, bytes(buf[body + _MESSAGE.size:end])
                          if self.with_data else None)
        elif op == SCHEMA:
            f = _Fields(buf, body, end, 'schema')
            sid, schema = f.schema()
            f.done()
            if sid == 0:
                raise Damage(pos, 'schema record with id 0')
            if self.schemas.setdefault(sid, schema) != schema:
                raise Damage(pos, f'schema {sid} redefined differently')
        elif op == CHANNEL:
            f = _Fields(buf, body, end, 'channel')
            channel = f.channel()
            f.done()
            yield from self._channel(pos, channel)
        else:
            name = RECORD_NAMES.get(op) or f'unknown (opcode 0x{op:02x})'
            raise Damage(pos, f'{name} record inside a chunk')

    def _channel(self, pos: int, channel: tuple) -> Iterator[Topic]:
        cid, sid, topic, serialization, metadata = channel
        if serialization != 'cdr':
            raise Damage(pos, f"channel {cid} ({topic}): serialization format "
                         f"'{serialization}' is not cdr")
        if cid in self.channels:
            if self.channels[cid] != channel:
                raise Damage(pos, f'channel {cid} redefined differently')
            return
        if sid and sid not in self.schemas:
            raise Damage(pos, f'channel {cid} ({topic}) refers to schema {sid}, which has no '
                         'schema record')
        name, encoding, data = self.schemas.get(sid, ('', '', b''))
        try:
            qos = offered_qos(metadata.get('offered_qos_profiles', ''))
            msgdef = data.decode('utf-8')
        except Exception as exc:        # noqa: BLE001 - rosbags' QoS parser on damaged text
            raise Damage(pos, f'channel {cid} ({topic}): unreadable metadata '
                         f'({type(exc).__name__})') from None
        self.channels[cid] = channel
        yield Topic(cid, topic, name, msgdef, encoding, serialization, qos,
                    metadata.get('topic_type_hash', ''))

    def _chunk(self, buf, pos: int, body: int, end: int) -> Iterator[Topic | Message]:
        f = _Fields(buf, body, end, 'chunk')
        start, stop, usize, crc = _CHUNK.unpack_from(buf, f._take(_CHUNK.size))
        compression = f.string()
        csize = f.u64()
        data_at = f._take(csize)
        f.done()
        if compression not in _DECOMPRESS:
            raise Damage(pos, f"chunk compression '{compression}' unknown")
        if usize > MAX_CHUNK_BYTES:
            raise Damage(pos, f'chunk claims {usize} bytes uncompressed')
        try:
            data = _DECOMPRESS[compression](bytes(buf[data_at:data_at + csize]))
        except Exception as exc:        # noqa: BLE001 - zstd/lz4 errors on damaged data
            raise Damage(pos, f'chunk does not decompress ({type(exc).__name__})') from None
        if len(data) != usize:
            raise Damage(pos, f'chunk holds {len(data)} bytes, its header says {usize}')
        if crc and zlib.crc32(data) != crc:
            if not self.scan.salvage:
                raise Damage(pos, 'chunk CRC mismatch')
            self.problem(f'byte {pos}: chunk CRC mismatch (its records are kept)')
        before = Counter(self.stats)
        base = data_at if compression == '' else pos
        yield from self._chunk_records(data, base, (start, stop))
        self.chunks[pos] = _Chunk(start, stop, end - pos, compression, csize, usize,
                                  self.stats - before)

    def _chunk_records(self, data: bytes, base: int,
                       times: tuple[int, int]) -> Iterator[Topic | Message]:
        """The records of a decompressed chunk; offsets in Damage are file offsets only for
        uncompressed chunks (``base`` = where the records start), else the chunk's."""
        pos, size = 0, len(data)
        while pos < size:
            if size - pos < _RECORD.size:
                raise Damage(base + pos, 'chunk ends inside a record header')
            op, length = _RECORD.unpack_from(data, pos)
            if length > size - pos - _RECORD.size:
                raise Damage(base + pos, f'{RECORD_NAMES.get(op, hex(op))} record runs past '
                             'the end of its chunk')
            body = pos + _RECORD.size
            try:
                yield from self._record(op, data, pos, body, body + length, times)
            except Damage as exc:       # re-raised with the file offset
                raise Damage(base + pos, str(exc).split(': ', 1)[1]) from None
            pos = body + length

    def _torn_chunk(self, buf, body: int, size: int) -> Iterator[Topic | Message]:
        """What is complete of an uncompressed chunk the file ends in (cut while written)."""
        fixed = _CHUNK.size + 4
        if size - body < fixed or _U32.unpack_from(buf, body + _CHUNK.size)[0] != 0:
            return                      # compressed, or cut in its header: nothing to read
        start, stop, _, _ = _CHUNK.unpack_from(buf, body)
        data_at = body + fixed + 8
        if data_at >= size:
            return
        try:
            yield from self._chunk_records(bytes(buf[data_at:size]), data_at, (start, stop))
        except Damage:
            pass                        # the cut record; the caller reports the cut

    def _message_index(self, buf, pos: int, body: int, end: int, chunk_at: int | None) -> None:
        if chunk_at is None or chunk_at not in self.chunks:
            raise Damage(pos, 'message index record not after a chunk')
        f = _Fields(buf, body, end, 'message index')
        cid, entries = f.u16(), f.u32()
        f._take(entries)
        f.done()
        chunk = self.chunks[chunk_at]
        if entries % 16 or entries // 16 != chunk.counts[cid] or cid in chunk.index_offsets:
            raise Damage(pos, f'message index of channel {cid} does not match its chunk')
        chunk.index_offsets[cid] = pos
        chunk.index_length += end - pos

    def _spare_channels(self, buf, size: int) -> None:
        """Salvage: the channels (with their schemas) of the summary, if it is readable."""
        try:
            footer_at = size - len(MAGIC) - _FOOTER.size
            op, length, start, _, _ = _FOOTER.unpack_from(buf, max(footer_at, 0))
            if footer_at < len(MAGIC) or (op, length) != (FOOTER, 20) or \
                    not len(MAGIC) <= start < footer_at:
                return
            schemas, channels, pos = {}, [], start
            while pos < footer_at:
                op, length = _RECORD.unpack_from(buf, pos)
                body, end = pos + _RECORD.size, pos + _RECORD.size + length
                if end > footer_at or op in (SUMMARY_OFFSET, FOOTER):
                    break
                f = _Fields(buf, body, end, 'summary')
                if op == SCHEMA:
                    sid, schemas[sid] = f.schema()
                elif op == CHANNEL:
                    channels.append(f.channel())
                pos = end
        except (Damage, struct.error):
            return
        self.spare = {c[0]: (c, schemas.get(c[1], ('', '', b''))) for c in channels
                      if not c[1] or c[1] in schemas}

    # summary: what the writer wrote at close; rosbags' reader trusts it

    def _summary(self, buf, size: int, data_end: int) -> None:
        footer_at = size - len(MAGIC) - _FOOTER.size
        if footer_at < data_end or buf[size - len(MAGIC):size] != MAGIC:
            self.problem('no footer and end magic after the data')
            return
        op, length, start, offsets_at, _crc = _FOOTER.unpack_from(buf, footer_at)
        if (op, length) != (FOOTER, _FOOTER.size - _RECORD.size):
            self.problem(f'byte {footer_at}: invalid footer record')
            return
        if start == 0:
            self.scan.closed = True     # an unindexed file: nothing to compare
            return
        if not data_end <= start <= footer_at:
            self.problem(f'byte {footer_at}: footer points to a summary at byte {start}, '
                         'outside the file')
            return
        try:
            self._summary_records(buf, start, footer_at)
        except Damage as exc:
            self.problem(f'summary damaged at {exc}')
            return
        self.scan.closed = True

    def _summary_records(self, buf, pos: int, end: int) -> None:
        seen, stats = set(), None
        while pos < end:
            if end - pos < _RECORD.size:
                raise Damage(pos, 'summary ends inside a record header')
            op, length = _RECORD.unpack_from(buf, pos)
            body = pos + _RECORD.size
            if length > end - body:
                raise Damage(pos, 'record runs past the footer')
            if op in (SUMMARY_OFFSET, FOOTER):
                break                   # where rosbags' reader stops
            f = _Fields(buf, body, body + length, RECORD_NAMES.get(op, hex(op)))
            if op == SCHEMA:
                sid, schema = f.schema()
                if self.schemas.get(sid) != schema:
                    raise Damage(pos, f'schema {sid} differs from the data')
            elif op == CHANNEL:
                channel = f.channel()
                if self.channels.get(channel[0]) != channel:
                    raise Damage(pos, f'channel {channel[0]} differs from the data')
            elif op == CHUNK_INDEX:
                start, stop, at, length_ = f.u64(), f.u64(), f.u64(), f.u64()
                offsets = {}
                entries = _Fields(buf, f._take(f.u32()), f.pos, 'chunk index')
                while entries.pos < entries.end:
                    cid = entries.u16()
                    offsets[cid] = entries.u64()
                index_length, compression = f.u64(), f.string()
                index = (start, stop, length_, offsets, index_length, compression, f.u64(),
                         f.u64())
                if at in seen or at not in self.chunks or index != self.chunks[at].key():
                    raise Damage(pos, f'chunk index of the chunk at byte {at} does not match it')
                seen.add(at)
            elif op == STATISTICS:
                count = f.u64()
                f.raw(2 + 4 * 4)
                first, last = f.u64(), f.u64()
                entries = _Fields(buf, f._take(f.u32()), f.pos, 'statistics')
                stats = {}
                while entries.pos < entries.end:
                    cid = entries.u16()
                    stats[cid] = entries.u64()
                self.scan.announced = stats
                nonzero = {k: v for k, v in stats.items() if v}
                if count != sum(self.stats.values()) or nonzero != dict(+self.stats):
                    raise Damage(pos, f'statistics announce {count} messages, the data holds '
                                 f'{sum(self.stats.values())}')
                if count and (first, last) != (self.first, self.last):
                    raise Damage(pos, "statistics' time range differs from the messages'")
            pos = body + length
        if stats is None and not seen and self.chunks:
            raise Damage(pos, 'no chunk index and no statistics')
        if seen and seen != set(self.chunks):
            raise Damage(pos, f'{len(self.chunks) - len(seen)} chunk(s) missing from the index')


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
