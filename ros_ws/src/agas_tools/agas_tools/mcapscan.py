"""Reading an mcap storage file record by record (the MCAP format specification,
https://mcap.dev/spec: magic, then records of opcode u8, length u64, content; strings are
u32 length + UTF-8): every record of the data section, inside every chunk (decompressed, CRC
checked when the writer set one), then the summary (schemas, channels, chunk indexes,
statistics) compared with what the data holds. Used by :class:`agas_tools.bagscan.Scan`."""
from __future__ import annotations

import mmap
import struct
import zlib
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import lz4.frame

try:                                    # Python >= 3.14; rosbags uses the backport before
    from compression import zstd
except ImportError:
    from backports import zstd

from .bagrecords import Damage, Message, Topic, offered_qos

if TYPE_CHECKING:                       # the scan this reader fills (it imports this module)
    from .bagscan import Scan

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
_DECOMPRESS = {'': lambda data: data, 'zstd': zstd.decompress, 'lz4': lz4.frame.decompress}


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


class McapScan:
    """The MCAP reading of :class:`~agas_tools.bagscan.Scan` (one instance per pass)."""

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
