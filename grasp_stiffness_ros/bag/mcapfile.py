# Copyright 2026 grasp_stiffness_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
Low-level MCAP reading for the fast path: record framing, chunks and message location.

Written against the MCAP specification (https://mcap.dev/spec): a file is the magic
``0x89 'MCAP0' CR LF``, then records ``opcode:uint8, length:uint64, content``, little-endian.
The data section is scanned record by record from the start (a few records per 1 MiB chunk, so
this is cheap), which needs neither the summary nor the footer, so a truncated file still yields
every chunk before the cut. Messages inside a chunk are located through the chunk's
MessageIndex records (vectorised, then checked against the chunk bytes); without a usable index
the chunk's records are walked one by one.

The module is over 500 lines because it is one job: :class:`McapFile` (most of it) scans a
file, reads its summary, and locates messages in chunks, each step reusing the scanner's state
and record parsers; cutting it would split one class across modules. Reading messages out of
the scanned files is :mod:`.mcapread`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import mmap
import os
from pathlib import Path
import struct
import zlib

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import NDArray

from .decompress import decompress_chunk, DecompressError
from .errors import BagError

__all__ = ['MAGIC', 'McapChannel', 'McapChunk', 'ChunkMessages', 'ChunkError', 'McapFile']

MAGIC = b'\x89MCAP0\r\n'

OP_HEADER = 0x01
OP_FOOTER = 0x02
OP_SCHEMA = 0x03
OP_CHANNEL = 0x04
OP_MESSAGE = 0x05
OP_CHUNK = 0x06
OP_MESSAGE_INDEX = 0x07
OP_CHUNK_INDEX = 0x08
OP_STATISTICS = 0x0B
OP_DATA_END = 0x0F

_DONTNEED = getattr(mmap, 'MADV_DONTNEED', None)   # Linux, macOS; None elsewhere
_U16 = struct.Struct('<H')
_U32 = struct.Struct('<I')
_U64 = struct.Struct('<Q')
_REC = struct.Struct('<BQ')
_MSG_HEAD = struct.Struct('<HIQQ')   # channel, sequence, log_time, publish_time (22 bytes)
_CHUNK_HEAD = struct.Struct('<QQQI')  # start, end, uncompressed size, crc (28 bytes)
_MSG_FIXED = 9 + 22                  # record header + message header, before the payload
#: The largest log time this reader handles [ns] (int64 arrays; ROS time fits in it).
MAX_LOG_TIME = 2**63 - 1

_RECORD_DTYPE = np.dtype({
    'names': ['op', 'length', 'channel', 'log_time'],
    'formats': ['u1', '<u8', '<u2', '<u8'],
    'offsets': [0, 1, 9, 15],
    'itemsize': _MSG_FIXED,
})


class ChunkError(Exception):
    """
    A chunk cannot be decoded: ``offset`` is the chunk's byte offset in the file.

    ``partial`` holds the messages located before a record-framing break inside the chunk
    (None when nothing of the chunk can be trusted, e.g. a CRC mismatch).
    """

    def __init__(self, offset: int, problem: str,
                 partial: ChunkMessages | None = None) -> None:
        self.offset = offset
        self.problem = problem
        self.partial = partial
        super().__init__(f'chunk at byte offset {offset}: {problem}')


@dataclass
class McapChannel:
    """One MCAP channel with its schema's name (the ROS message type)."""

    channel_id: int
    topic: str
    msgtype: str
    message_encoding: str
    schema_id: int = 0


@dataclass
class McapChunk:
    """Where one chunk record is and what its header says."""

    offset: int
    start_time: int
    end_time: int
    uncompressed_size: int
    crc: int
    compression: str
    data_start: int
    data_length: int
    #: channel id -> (file offset, record length) of its MessageIndex record after the chunk.
    indexes: dict[int, tuple[int, int]] = field(default_factory=dict)
    #: True once the scan has passed every MessageIndex record of the chunk (another record
    #: follows them) with no channel indexed twice: only then does ``indexes`` list every
    #: channel the chunk holds (a cut or damage among them leaves it False).
    index_complete: bool = False


@dataclass
class ChunkMessages:
    """
    The messages of one chunk (or of the loose messages), in record order.

    ``payload_offset``/``payload_length`` locate each serialized message in ``buffer``;
    ``record_offset`` is the record's position (in the chunk, or in the file for loose ones).
    """

    buffer: bytes
    channel: NDArray[np.int64]
    log_time: NDArray[np.int64]
    record_offset: NDArray[np.int64]
    payload_offset: NDArray[np.int64]
    payload_length: NDArray[np.int64]

    def select(self, mask: NDArray[np.bool_]) -> ChunkMessages:
        """Return the messages where ``mask`` is True."""
        return ChunkMessages(self.buffer, self.channel[mask], self.log_time[mask],
                             self.record_offset[mask], self.payload_offset[mask],
                             self.payload_length[mask])


def _read_string(data: bytes, pos: int) -> tuple[str, int]:
    (size,) = _U32.unpack_from(data, pos)
    end = pos + 4 + size
    if end > len(data):
        raise ValueError(f'string of {size} bytes runs past its record')
    return data[pos + 4:end].decode('utf-8'), end


def _decompress(chunk: McapChunk, data: bytes) -> bytes:
    """Decompress one chunk's records (bounded, :mod:`.decompress`), check the CRC."""
    try:
        raw = decompress_chunk(chunk.compression, data, chunk.uncompressed_size)
    except DecompressError as err:
        raise ChunkError(chunk.offset, err.problem) from err
    if chunk.crc and zlib.crc32(raw) != chunk.crc:
        raise ChunkError(chunk.offset, 'CRC mismatch (corrupt chunk)')
    return raw


class McapFile:
    """
    An MCAP file opened for fast reading.

    On construction the data section is scanned: schemas, channels (also those found later inside
    chunks), chunk records and their MessageIndex records, loose message records. ``broken`` is
    ``None`` for an intact file, else ``(byte offset, problem)`` where the scan had to stop
    (truncated file, bad record framing); everything before that point stays readable.

    Parameters
    ----------
    path : Path
        The ``.mcap`` file.

    Raises
    ------
    BagError
        If the file cannot be opened or is not MCAP at all.

    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.schemas: dict[int, tuple[str, str, bytes]] = {}
        self.channels: dict[int, McapChannel] = {}
        self.chunks: list[McapChunk] = []
        self.loose: list[int] = []
        self.profile = ''
        self.broken: tuple[int, str] | None = None
        #: True when the footer's summary CRC (if not 0) does not match: the summary is ignored.
        self.summary_damaged = False
        self.summary_start = 0
        self._fd: int | None = None
        try:
            self._fd = os.open(self.path, os.O_RDONLY)
            self.size = os.fstat(self._fd).st_size
            if self.size < len(MAGIC):
                self.close()
                raise BagError(self.path, 'file is too short to be MCAP')
            self._mm = mmap.mmap(self._fd, 0, access=mmap.ACCESS_READ)
        except OSError as err:
            self.close()
            raise BagError(self.path, f'cannot open: {err.strerror or err}') from err
        if self._mm[:len(MAGIC)] != MAGIC:
            self.close()
            raise BagError(self.path, 'not an MCAP file (bad magic)', where='byte offset 0')
        try:
            self._scan()
        except BaseException:  # noqa: B902 - also Ctrl-C: the descriptor is not left open
            self.close()
            raise
        # The scan touched a record header every few kB (and the kernel maps the pages around
        # each): without this, a long bag's RSS would start about half its size high.
        self._release(0, self.size)

    # -- life cycle -------------------------------------------------------------------------
    def close(self) -> None:
        """Release the file mapping and the file."""
        mm = getattr(self, '_mm', None)
        if mm is not None:
            mm.close()
            self._mm = None
        fd = getattr(self, '_fd', None)
        if fd is not None:
            os.close(fd)
            self._fd = None

    def __enter__(self) -> McapFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- top-level scan ---------------------------------------------------------------------
    def _scan(self) -> None:
        mm = self._mm
        size = self.size
        pos = len(MAGIC)
        last_chunk: McapChunk | None = None
        duplicate = False
        ended = False
        while pos < size:
            if pos + 9 > size:
                self.broken = (pos, 'the file ends inside a record header (truncated file)')
                return
            op, length = _REC.unpack_from(mm, pos)
            body = pos + 9
            if body + length > size:
                self.broken = (pos, f'opcode 0x{op:02x} record of {length} bytes runs past '
                                    f'the end of the file ({size} bytes): truncated file')
                return
            if last_chunk is not None and op != OP_MESSAGE_INDEX:
                last_chunk.index_complete = not duplicate
                last_chunk = None
            try:
                if op == OP_CHUNK:
                    last_chunk = self._parse_chunk(pos, body, length)
                    duplicate = False
                    self.chunks.append(last_chunk)
                elif op == OP_MESSAGE_INDEX:
                    # Only right after a chunk, and framed exactly: a damaged opcode that turns
                    # a chunk into an index would otherwise drop that chunk silently.
                    if last_chunk is None:
                        raise ValueError('message index record follows no chunk')
                    if length < 6:
                        raise ValueError(f'message index record of {length} bytes')
                    channel, nbytes = struct.unpack_from('<HI', mm, body)
                    if 6 + nbytes != length or nbytes % 16:
                        raise ValueError(f'message index record of {length} bytes holds '
                                         f'{nbytes} bytes of entries')
                    duplicate = duplicate or channel in last_chunk.indexes
                    last_chunk.indexes[channel] = (pos, length)
                elif op == OP_MESSAGE:
                    if length < 22:
                        raise ValueError(f'message record of {length} bytes')
                    (log_time,) = _U64.unpack_from(mm, body + 6)
                    if log_time > MAX_LOG_TIME:
                        raise ValueError(f'message log time {log_time} ns is beyond the int64 '
                                         'range')
                    self.loose.append(pos)
                elif op in (OP_SCHEMA, OP_CHANNEL):
                    self._register(op, mm[body:body + length])
                elif op == OP_HEADER:
                    self.profile, _ = _read_string(mm[body:body + length], 0)
                elif op in (OP_DATA_END, OP_FOOTER):
                    ended = True
                    break
                elif op == 0 or OP_DATA_END < op < 0x80:
                    # reserved and not defined by the specification (0x80+ are private)
                    raise ValueError('unknown opcode (a damaged record)')
            except (ValueError, struct.error, UnicodeDecodeError) as err:
                self.broken = (pos, f'bad record (opcode 0x{op:02x}): {err}')
                return
            pos = body + length
        if not ended:
            self.broken = (pos, 'no data end or footer record (truncated file)')
            return
        self._read_summary()

    def _parse_chunk(self, pos: int, body: int, length: int) -> McapChunk:
        if length < 28 + 4 + 8:
            raise ValueError(f'chunk record of {length} bytes')
        head = self._mm[body:body + min(length, 28 + 4 + 1024)]
        start, end, usize, crc = _CHUNK_HEAD.unpack_from(head, 0)
        compression, at = _read_string(head, 28)
        (clen,) = _U64.unpack_from(self._mm, body + at)
        data_start = body + at + 8
        if data_start + clen > body + length:
            raise ValueError('compressed data exceeds its chunk record')
        return McapChunk(pos, start, end, usize, crc, compression, data_start, clen)

    def _register(self, op: int, data: bytes, override: bool = False) -> None:
        """
        Record a Schema or Channel record (from the data section, a chunk or the summary).

        The first definition of a channel id stands, unless ``override`` (a CRC-checked
        summary: its definitions are the verified ones).
        """
        (key,) = _U16.unpack_from(data, 0)
        if op == OP_SCHEMA:
            name, at = _read_string(data, 2)
            encoding, at = _read_string(data, at)
            (size,) = _U32.unpack_from(data, at)
            self.schemas[key] = (name, encoding, bytes(data[at + 4:at + 4 + size]))
            for channel in self.channels.values():   # a channel seen before its schema
                if channel.schema_id == key and not channel.msgtype:
                    channel.msgtype = name
            return
        (schema_id,) = _U16.unpack_from(data, 2)
        topic, at = _read_string(data, 4)
        encoding, at = _read_string(data, at)
        if key in self.channels and not override:
            return
        name = self.schemas.get(schema_id, ('', '', b''))[0]
        self.channels[key] = McapChannel(key, topic, name, encoding, schema_id)

    def _read_summary(self) -> None:
        """Take schemas and channels from the summary section, when the footer points to one."""
        mm = self._mm
        foot = self.size - len(MAGIC) - 29
        if foot < len(MAGIC) or mm[foot] != OP_FOOTER:
            return
        summary_start, _, crc = struct.unpack_from('<QQI', mm, foot + 9)
        if not summary_start or summary_start >= foot:
            return
        self.summary_start = summary_start
        if crc and zlib.crc32(mm[summary_start:foot + 9 + 16]) != crc:
            self.summary_damaged = True
            return
        pos = summary_start
        indexed: list[int] = []
        while pos + 9 <= foot:
            op, length = _REC.unpack_from(mm, pos)
            if pos + 9 + length > foot:
                return
            if op in (OP_SCHEMA, OP_CHANNEL):
                try:
                    self._register(op, mm[pos + 9:pos + 9 + length], override=bool(crc))
                except (ValueError, struct.error, UnicodeDecodeError):
                    return
            elif op == OP_CHUNK_INDEX and length >= 24:
                indexed.append(_U64.unpack_from(mm, pos + 9 + 16)[0])
            pos += 9 + length
        # Every chunk a CRC-checked summary indexes must be in the data section: one whose
        # record was damaged (its opcode) would otherwise be skipped silently. The data
        # section breaks there; nothing after it is read. (Without a summary CRC the index
        # may be the damaged part: not trusted for this.)
        missing = sorted(set(indexed) - {c.offset for c in self.chunks}) if crc else []
        if missing:
            at = missing[0]
            self.broken = (at, 'the summary indexes a chunk here that the data section does '
                               'not hold (a damaged record)')
            self.chunks = [c for c in self.chunks if c.offset < at]
            self.loose = [x for x in self.loose if x < at]

    # -- chunks -----------------------------------------------------------------------------
    def chunk_channels(self, chunk: McapChunk) -> set[int] | None:
        """
        Return the channel ids a chunk holds according to its message indexes (None: unknown).

        Known only when the chunk's index records are complete and name known channels: a
        partial or damaged index says nothing about the channels it does not list.
        """
        if not chunk.index_complete or not chunk.indexes:
            return None
        held = set(chunk.indexes)
        return held if held <= set(self.channels) else None

    def read_chunk(self, chunk: McapChunk) -> ChunkMessages:
        """
        Decompress one chunk and locate its messages.

        Raises
        ------
        ChunkError
            If the chunk cannot be decompressed, fails its CRC, or its records are malformed.

        """
        return self.locate(chunk, self.decompress(chunk))

    def decompress(self, chunk: McapChunk) -> bytes:
        """
        Return one chunk's records, decompressed, size and CRC checked.

        Safe on another thread: zstd and crc32 release the GIL, so :func:`.mcapread.read_fast`
        decompresses ahead.

        Raises
        ------
        ChunkError
            If the chunk cannot be decompressed or fails its size or CRC check.

        """
        return _decompress(chunk, self._pread(chunk.data_start, chunk.data_length, chunk.offset))

    def _pread(self, start: int, length: int, offset: int) -> bytes:
        """
        Return ``length`` bytes at ``start``, read from the file, not through the map.

        Pages touched through the map stay in the resident set, and the kernel maps the
        neighbours of each one touched as well (fault-around), so reading a long bag's chunks
        through it grows the RSS with the bag however often they are dropped (``madvise``).
        ``os.pread`` needs no position: safe on the decompressing thread. A read that fails
        is a :class:`ChunkError` at ``offset`` (the chunk's), as a damaged chunk is.
        """
        parts = []
        while length > 0:
            try:
                part = os.pread(self._fd, length, start)
            except OSError as err:
                raise ChunkError(offset, f'cannot read ({err.strerror or err})') from err
            if not part:
                raise ChunkError(offset, 'the file ends inside the chunk (truncated file)')
            parts.append(part)
            start += len(part)
            length -= len(part)
        return parts[0] if len(parts) == 1 else b''.join(parts)   # b'' for length 0

    def _release(self, start: int, length: int) -> None:
        """
        Drop a byte range of the map from this process's resident set.

        Used once the scan is done: the chunks and their indexes are then read with
        :meth:`_pread`, so the map's pages never come back. The pages stay in the page cache.
        """
        mm = self._mm
        if _DONTNEED is None or mm is None:
            return
        lo = start - start % mmap.PAGESIZE
        try:
            mm.madvise(_DONTNEED, lo, start + length - lo)
        except (OSError, ValueError):   # not supported here: only the RSS figure differs
            pass

    def locate(self, chunk: McapChunk, raw: bytes) -> ChunkMessages:
        """
        Return the messages of a chunk decompressed by :meth:`decompress`.

        Raises
        ------
        ChunkError
            If its records are malformed.

        """
        located = self._from_index(chunk, raw) if chunk.indexes else None
        if located is None:
            located = self._walk(chunk.offset, raw)
        if located.log_time.size:
            # The header's range places the chunk among the others (merge order, windows).
            first, last = int(located.log_time.min()), int(located.log_time.max())
            if first < chunk.start_time or last > chunk.end_time:
                raise ChunkError(chunk.offset, f'its messages are logged {first}..{last} ns, '
                                               f'outside the {chunk.start_time}..'
                                               f'{chunk.end_time} ns its header declares')
        return located

    def _from_index(self, chunk: McapChunk, raw: bytes) -> ChunkMessages | None:
        """Locate messages through the MessageIndex records; None when they do not fit."""
        parts_t, parts_o, parts_c = [], [], []
        for channel, (pos, length) in chunk.indexes.items():
            record = self._pread(pos, 9 + length, chunk.offset)
            (nbytes,) = _U32.unpack_from(record, 11)
            if nbytes % 16 or 6 + nbytes > length:
                return None
            entries = np.frombuffer(record, dtype='<u8', count=2 * (nbytes // 16),
                                    offset=15).reshape(-1, 2)
            parts_t.append(entries[:, 0])
            parts_o.append(entries[:, 1])
            parts_c.append(np.full(entries.shape[0], channel, dtype=np.int64))
        times = np.concatenate(parts_t)
        if times.size and int(times.max()) > MAX_LOG_TIME:
            return None   # the walk locates the message
        times = times.astype(np.int64)
        offs = np.concatenate(parts_o).astype(np.int64)
        chans = np.concatenate(parts_c)
        order = np.argsort(offs, kind='stable')
        times, offs, chans = times[order], offs[order], chans[order]
        usize = len(raw)
        if offs.size and (offs[0] < 0 or offs[-1] > usize - _MSG_FIXED):
            return None
        u8 = np.frombuffer(raw, dtype=np.uint8)
        if offs.size:
            heads = sliding_window_view(u8, _MSG_FIXED)[offs].view(_RECORD_DTYPE)[:, 0]
            lengths = heads['length'].astype(np.int64)
            ends = offs + 9 + lengths
            nxt = np.append(offs[1:], usize)
            if not (np.all(heads['op'] == OP_MESSAGE) and np.all(lengths >= 22)
                    and np.all(ends <= nxt)
                    and np.array_equal(heads['channel'].astype(np.int64), chans)
                    and np.array_equal(heads['log_time'].astype(np.int64), times)):
                return None
            # Whatever lies between the indexed messages must be other records (schemas,
            # channels); a message there means the index is incomplete.
            gap_from = np.concatenate(([0], ends))
            gap_to = np.concatenate((offs, [usize]))
            gaps = np.flatnonzero(gap_to > gap_from)
        else:
            lengths = offs
            gaps = np.array([0])
            gap_from = gap_to = None
        for g in gaps:
            lo = 0 if gap_from is None else int(gap_from[g])
            hi = usize if gap_to is None else int(gap_to[g])
            if not self._walk_other(raw, lo, hi):
                return None
        return ChunkMessages(raw, chans, times, offs, offs + _MSG_FIXED, lengths - 22)

    def _walk_other(self, raw: bytes, lo: int, hi: int) -> bool:
        """Register non-message records in raw[lo:hi]; False if a message or bad framing."""
        pos = lo
        while pos < hi:
            if pos + 9 > hi:
                return False
            op, length = _REC.unpack_from(raw, pos)
            if op == OP_MESSAGE or pos + 9 + length > hi:
                return False
            if op in (OP_SCHEMA, OP_CHANNEL):
                try:
                    self._register(op, raw[pos + 9:pos + 9 + length])
                except (ValueError, struct.error, UnicodeDecodeError):
                    return False
            pos += 9 + length
        return True

    def _walk(self, where: int, raw: bytes) -> ChunkMessages:
        """Walk every record of a decompressed chunk (no usable message index)."""
        chans: list[int] = []
        times: list[int] = []
        offs: list[int] = []
        lens: list[int] = []

        def found() -> ChunkMessages:
            roffs = np.asarray(offs, dtype=np.int64)
            return ChunkMessages(raw, np.asarray(chans, dtype=np.int64),
                                 np.asarray(times, dtype=np.int64), roffs, roffs + _MSG_FIXED,
                                 np.asarray(lens, dtype=np.int64))

        pos = 0
        usize = len(raw)
        unpack_rec = _REC.unpack_from
        unpack_msg = _MSG_HEAD.unpack_from
        while pos < usize:
            if pos + 9 > usize:
                raise ChunkError(where, f'record at chunk byte {pos} is cut short', found())
            op, length = unpack_rec(raw, pos)
            end = pos + 9 + length
            if end > usize:
                raise ChunkError(where, f'record at chunk byte {pos} (opcode 0x{op:02x}, '
                                        f'{length} bytes) runs past the chunk end', found())
            if op == OP_MESSAGE:
                if length < 22:
                    raise ChunkError(where, f'message record at chunk byte {pos} is too short',
                                     found())
                channel, _, log_time, _ = unpack_msg(raw, pos + 9)
                if log_time > MAX_LOG_TIME:
                    raise ChunkError(where, f'message at chunk byte {pos} has log time '
                                            f'{log_time} ns, beyond the int64 range', found())
                chans.append(channel)
                times.append(log_time)
                offs.append(pos)
                lens.append(length - 22)
            elif op in (OP_SCHEMA, OP_CHANNEL):
                try:
                    self._register(op, raw[pos + 9:end])
                except (ValueError, struct.error, UnicodeDecodeError) as err:
                    raise ChunkError(where, f'bad record at chunk byte {pos}: {err}',
                                     found()) from err
            elif op == OP_CHUNK:
                raise ChunkError(where, f'nested chunk at chunk byte {pos}', found())
            pos = end
        return found()

    def read_loose(self) -> ChunkMessages:
        """Return the message records outside chunks (offsets are file offsets)."""
        if not self.loose:
            empty = np.zeros(0, dtype=np.int64)
            return ChunkMessages(b'', empty, empty, empty, empty, empty)
        first, last = self.loose[0], self.loose[-1]
        (tail,) = _U64.unpack_from(self._mm, last + 1)
        raw = self._mm[first:last + 9 + tail]
        chans, times, offs, lens = [], [], [], []
        for pos in self.loose:
            (length,) = _U64.unpack_from(raw, pos - first + 1)
            channel, _, log_time, _ = _MSG_HEAD.unpack_from(raw, pos - first + 9)
            chans.append(channel)
            times.append(log_time)
            offs.append(pos - first)
            lens.append(length - 22)
        roffs = np.asarray(offs, dtype=np.int64)
        return ChunkMessages(raw, np.asarray(chans, dtype=np.int64),
                             np.asarray(times, dtype=np.int64), roffs + first,
                             roffs + _MSG_FIXED, np.asarray(lens, dtype=np.int64))

    def inventory(self) -> tuple[dict[int, int], int | None, int | None, ChunkError | None]:
        """
        Read every chunk once: channels defined inside chunks, counts and the time span.

        Returns
        -------
        counts : dict of int to int
            Messages per channel id.
        start, end : int or None
            First and last log time (None without messages).
        error : ChunkError or None
            The first chunk that could not be read (the inventory stops there).

        """
        counts: dict[int, int] = {}
        start: int | None = None
        end: int | None = None
        error: ChunkError | None = None
        parts = [self.read_loose()]
        for chunk in self.chunks:
            try:
                parts.append(self.read_chunk(chunk))
            except ChunkError as err:
                error = err
                break
        for part in parts:
            if part.channel.size:
                ids, num = np.unique(part.channel, return_counts=True)
                for cid, cnt in zip(ids.tolist(), num.tolist()):
                    counts[cid] = counts.get(cid, 0) + cnt
                lo, hi = int(part.log_time.min()), int(part.log_time.max())
                start = lo if start is None else min(start, lo)
                end = hi if end is None else max(end, hi)
        return counts, start, end, error
