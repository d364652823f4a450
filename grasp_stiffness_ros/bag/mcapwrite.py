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
A lean indexed MCAP writer for many small messages.

The structural records (header, schemas, channels, chunks, chunk indexes, statistics, summary
offsets, footer) are serialized by the ``mcap`` library's record classes; only the per-message
work is done here, one ``struct.pack`` and two list appends per message, which is about five times
faster than ``mcap.writer.Writer.add_message``; :meth:`McapWriter.add_records` appends a whole
block of message records built with numpy (:func:`message_headers`) in a few array operations,
splitting it into chunks exactly where adding its messages one by one would.
The output follows the MCAP specification:
zstd chunks with CRCs, a MessageIndex per channel after each chunk, and a summary with the
schemas, channels, Statistics and chunk indexes, plus summary offsets. Every CRC the
specification defines is written: each chunk's ``uncompressed_crc``, the data-section CRC of
the DataEnd record (all bytes from the leading magic up to DataEnd) and the Footer's summary CRC.
"""
from __future__ import annotations

import struct
from typing import BinaryIO
import zlib

import numpy as np

__all__ = ['McapWriter', 'MESSAGE_HEADER', 'message_headers']

_MAGIC = b'\x89MCAP0\r\n'
_MSG = struct.Struct('<BQHIQQ')   # opcode, record length, channel, sequence, log, publish
#: A Message record's 31 bytes before its data (the layout of ``_MSG``), as a numpy dtype.
MESSAGE_HEADER = np.dtype({'names': ['opcode', 'length', 'channel', 'sequence', 'log_time',
                                     'publish_time'],
                           'formats': ['u1', '<u8', '<u2', '<u4', '<u8', '<u8'],
                           'offsets': [0, 1, 9, 11, 15, 23], 'itemsize': 31})
_MSG_INDEX = struct.Struct('<BQHI')


def message_headers(channel: int | np.ndarray, sequence: np.ndarray, log_time: np.ndarray,
                    data_length: int | np.ndarray) -> np.ndarray:
    """
    Return the Message record headers of n messages as rows of bytes.

    Parameters
    ----------
    channel : int or ndarray (n,)
        Channel id of each message.
    sequence : ndarray of int, shape (n,)
        Sequence numbers.
    log_time : ndarray of int, shape (n,)
        Log times [ns] (also the publish times).
    data_length : int or ndarray (n,)
        Bytes of each message's data.

    Returns
    -------
    ndarray of uint8, shape (n, 31)
        Row i followed by message i's data is its Message record.

    """
    head = np.empty(len(sequence), dtype=MESSAGE_HEADER)
    head['opcode'] = 5
    head['length'] = np.asarray(data_length, dtype=np.int64) + 22
    head['channel'] = channel
    head['sequence'] = sequence
    head['log_time'] = log_time
    head['publish_time'] = log_time
    return head.view(np.uint8).reshape(len(head), MESSAGE_HEADER.itemsize)


class McapWriter:
    """
    Write an MCAP file to an open binary stream.

    Parameters
    ----------
    stream : binary file object
        Written sequentially; not closed by :meth:`finish`.
    profile : str
        The header's profile (``'ros2'``).
    library : str
        The header's library string.
    chunk_size : int
        Uncompressed bytes after which a chunk is closed.
    level : int
        zstd compression level; 1 (the default) compresses the analyzer's results about 2.5x
        faster than zstd's default 3, for files a few percent larger.


    """

    def __init__(self, stream: BinaryIO, *, profile: str, library: str,
                 chunk_size: int = 1 << 20, level: int = 1) -> None:
        import zstandard
        from mcap.data_stream import RecordBuilder
        from mcap.records import Header

        self._stream = stream
        self._chunk_size = chunk_size
        self._compress = zstandard.ZstdCompressor(level=level).compress
        self._schemas: list[object] = []
        self._channels: list[object] = []
        self._chunk_indexes: list[object] = []
        self._counts: dict[int, int] = {}
        self._parts: list[bytes] = []
        self._size = 0
        self._index: dict[int, list[int]] = {}
        # Blocks of add_records in the open chunk: (channel, log_time, offset in chunk) arrays.
        self._blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._chunk_start = 2**64 - 1
        self._chunk_end = 0
        self.message_count = 0
        self._start = 2**64 - 1
        self._end = 0
        self._offset = 0
        self._data_crc = 0      # CRC-32 of the data section so far (DataEnd's data_section_crc)
        self._write(_MAGIC)
        builder = RecordBuilder()
        Header(profile=profile, library=library).write(builder)
        self._write(builder.end())

    def _write(self, data: bytes) -> None:
        self._stream.write(data)
        self._offset += len(data)
        self._data_crc = zlib.crc32(data, self._data_crc)

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Add a schema record; returns its id (1, 2, ...)."""
        from mcap.data_stream import RecordBuilder
        from mcap.records import Schema

        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        builder = RecordBuilder()
        schema.write(builder)
        self._write(builder.end())
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str]) -> int:
        """Add a channel record; returns its id (1, 2, ...)."""
        from mcap.data_stream import RecordBuilder
        from mcap.records import Channel

        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id,
                          metadata=dict(metadata))
        self._channels.append(channel)
        self._counts[channel.id] = 0
        builder = RecordBuilder()
        channel.write(builder)
        self._write(builder.end())
        return channel.id

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        """Append one message record to the open chunk."""
        index = self._index.get(channel_id)
        if index is None:
            index = self._index[channel_id] = []
        index.append(log_time)
        index.append(self._size)
        record = _MSG.pack(5, 22 + len(data), channel_id, sequence, log_time, publish_time)
        self._parts.append(record)
        self._parts.append(data)
        self._size += 31 + len(data)
        if log_time < self._chunk_start:
            self._chunk_start = log_time
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        self._counts[channel_id] += 1
        self.message_count += 1
        if self._size >= self._chunk_size:
            self.flush_chunk()

    def add_records(self, records: bytes | np.ndarray, starts: np.ndarray, channel: np.ndarray,
                    log_time: np.ndarray) -> None:
        """
        Append complete Message records (header and data, :func:`message_headers`) in order.

        The chunks are closed after the same messages as with :meth:`add_message` one by one.

        Parameters
        ----------
        records : bytes-like
            The records, back to back.
        starts : ndarray of int, shape (k,)
            Byte offset of each record in ``records`` (increasing, ``starts[0] == 0``).
        channel : ndarray of int, shape (k,)
            Channel id of each record (its counts go to the Statistics).
        log_time : ndarray of int, shape (k,)
            Log time of each record [ns] (the chunk's time range and message index).

        """
        buf = memoryview(records)   # slices of it are views, not copies
        if buf.ndim != 1 or buf.format != 'B':
            buf = buf.cast('B')
        starts = np.asarray(starts, dtype=np.int64)
        k = len(starts)
        if not k:
            return
        channel = np.asarray(channel, dtype=np.int64)
        log_time = np.asarray(log_time, dtype=np.uint64)
        ends = np.append(starts[1:], len(buf))
        for cid, n in zip(*np.unique(channel, return_counts=True)):
            self._counts[int(cid)] += int(n)
        self.message_count += k
        p = 0
        while p < k:
            # First record after which the open chunk reaches chunk_size (as add_message does).
            need = self._chunk_size - self._size + int(starts[p])
            j = min(int(np.searchsorted(ends, need, 'left')), k - 1)
            full = int(ends[j]) - int(starts[p]) + self._size >= self._chunk_size
            sl = slice(p, j + 1)
            self._parts.append(buf[int(starts[p]):int(ends[j])])
            self._blocks.append((channel[sl], log_time[sl],
                                 starts[sl] - int(starts[p]) + self._size))
            self._chunk_start = min(self._chunk_start, int(log_time[sl].min()))
            self._chunk_end = max(self._chunk_end, int(log_time[sl].max()))
            self._size += int(ends[j]) - int(starts[p])
            if full:
                self.flush_chunk()
            p = j + 1

    def _index_entries(self) -> list[tuple[int, bytes]]:
        """Return each channel's message index entries of the open chunk, in file order."""
        if not self._blocks:
            return [(cid, np.asarray(flat, dtype='<u8').tobytes())
                    for cid, flat in self._index.items()]
        channels = [b[0] for b in self._blocks]
        times = [b[1] for b in self._blocks]
        offsets = [b[2] for b in self._blocks]
        for cid, flat in self._index.items():
            pairs = np.asarray(flat, dtype=np.uint64).reshape(-1, 2)
            channels.append(np.full(len(pairs), cid))
            times.append(pairs[:, 0])
            offsets.append(pairs[:, 1].astype(np.int64))
        ch = np.concatenate(channels)
        t = np.concatenate(times)
        off = np.concatenate(offsets)
        order = np.argsort(off, kind='stable')
        ch, t, off = ch[order], t[order], off[order]
        out = []
        ids, first = np.unique(ch, return_index=True)
        for cid in ids[np.argsort(first)].tolist():  # channels in order of first appearance
            sel = ch == cid
            entries = np.empty((int(sel.sum()), 2), dtype='<u8')
            entries[:, 0] = t[sel]
            entries[:, 1] = off[sel]
            out.append((cid, entries.tobytes()))
        return out

    def flush_chunk(self) -> None:
        """Close the open chunk (if it has messages) and write its message indexes."""
        if not self._size:
            return
        from mcap.data_stream import RecordBuilder
        from mcap.records import Chunk, ChunkIndex

        raw = b''.join(self._parts)
        packed = self._compress(raw)
        chunk = Chunk(compression='zstd', data=packed, message_start_time=self._chunk_start,
                      message_end_time=self._chunk_end, uncompressed_crc=zlib.crc32(raw),
                      uncompressed_size=len(raw))
        builder = RecordBuilder()
        chunk.write(builder)
        chunk_start = self._offset
        self._write(builder.end())
        chunk_length = self._offset - chunk_start
        index_start = self._offset
        offsets: dict[int, int] = {}
        for channel_id, entries in self._index_entries():
            offsets[channel_id] = self._offset
            self._write(_MSG_INDEX.pack(7, 6 + len(entries), channel_id, len(entries)))
            self._write(entries)
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=chunk_start, chunk_length=chunk_length,
            message_index_offsets=offsets, message_index_length=self._offset - index_start,
            compression='zstd', compressed_size=len(packed), uncompressed_size=len(raw)))
        self._start = min(self._start, self._chunk_start)
        self._end = max(self._end, self._chunk_end)
        self._parts = []
        self._index = {}
        self._blocks = []
        self._size = 0
        self._chunk_start = 2**64 - 1
        self._chunk_end = 0

    def finish(self) -> None:
        """Write the last chunk, the data end, the summary and the footer."""
        from mcap.data_stream import RecordBuilder
        from mcap.opcode import Opcode
        from mcap.records import DataEnd, Footer, Statistics, SummaryOffset

        self.flush_chunk()
        builder = RecordBuilder()
        DataEnd(data_section_crc=self._data_crc).write(builder)
        self._write(builder.end())
        summary_start = self._offset
        summary = RecordBuilder()
        groups = []
        for opcode, records in ((Opcode.SCHEMA, self._schemas),
                                (Opcode.CHANNEL, self._channels)):
            start = summary.count
            for record in records:
                record.write(summary)
            groups.append((opcode, start, summary.count - start))
        start = summary.count
        Statistics(
            message_count=self.message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0, metadata_count=0,
            chunk_count=len(self._chunk_indexes),
            message_start_time=self._start if self.message_count else 0,
            message_end_time=self._end if self.message_count else 0,
            channel_message_counts=dict(self._counts)).write(summary)
        groups.append((Opcode.STATISTICS, start, summary.count - start))
        start = summary.count
        for record in self._chunk_indexes:
            record.write(summary)
        groups.append((Opcode.CHUNK_INDEX, start, summary.count - start))
        offset_start = summary_start + summary.count
        for opcode, start, length in groups:
            if length:
                SummaryOffset(group_opcode=opcode, group_start=summary_start + start,
                              group_length=length).write(summary)
        data = summary.end()
        crc = zlib.crc32(data)
        crc = zlib.crc32(struct.pack('<BQQQ', Opcode.FOOTER, 20, summary_start, offset_start),
                         crc)
        self._write(data)
        footer = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=offset_start,
               summary_crc=crc).write(footer)
        self._write(footer.end())
        self._write(_MAGIC)
