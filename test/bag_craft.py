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
Hostile MCAP files built by hand from the MCAP specification, for the bag-reader tests.

Independent of the package's reader and writer: records are packed here with ``struct``
(https://mcap.dev/spec), WrenchStamped payloads from the CDR rules (the schema's text comes
from rosbags). :func:`records_of` scans a
file's top-level records the same independent way (the tests' oracle of where chunks are).
"""
from __future__ import annotations

from dataclasses import dataclass
import struct
import zlib

import lz4.frame
import zstandard

MAGIC = b'\x89MCAP0\r\n'
WS = 'geometry_msgs/msg/WrenchStamped'
TOPICS = ('/f1/wrench', '/f2/wrench', '/f3/wrench')
T0 = 1_700_000_000_000_000_000


def wrench_cdr(stamp_ns, frame, values):
    """Return a little-endian CDR WrenchStamped (header stamp, frame_id, 6 doubles)."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    text = frame.encode() + b'\x00'
    body = struct.pack('<iII', sec, nsec, len(text)) + text
    body += b'\x00' * ((-len(body)) % 8) + struct.pack('<6d', *values)
    return b'\x00\x01\x00\x00' + body


def string(text):
    raw = text.encode()
    return struct.pack('<I', len(raw)) + raw


def record(op, body):
    return struct.pack('<BQ', op, len(body)) + body


def header_record():
    return record(0x01, string('ros2') + string('bag_craft'))


def ws_msgdef():
    """Return the ros2msg definition of WrenchStamped (what rosbags' typestore checks)."""
    from rosbags.typesys import get_typestore, Stores
    text, _ = get_typestore(Stores.ROS2_JAZZY).generate_msgdef(WS, ros_version=2)
    return text.encode()


def schema_record(sid=1, name=WS, encoding='ros2msg', data=None):
    data = ws_msgdef() if data is None else data
    return record(0x03, struct.pack('<H', sid) + string(name) + string(encoding)
                  + struct.pack('<I', len(data)) + data)


def channel_record(cid, topic, sid=1, encoding='cdr'):
    return record(0x04, struct.pack('<HH', cid, sid) + string(topic) + string(encoding)
                  + struct.pack('<I', 0))


def message_record(cid, log_time, data, seq=0):
    return record(0x05, struct.pack('<HIQQ', cid, seq, log_time, log_time) + data)


def chunk_record(records, start, end, *, compression='zstd', crc=True, declared=None,
                 payload=None):
    """
    Return a Chunk record holding ``records``.

    ``declared`` overrides the uncompressed size in the header, ``payload`` the compressed
    data (a bomb); the CRC is of ``records`` (0 when ``crc`` is False).
    """
    if payload is None:
        payload = {'': lambda x: x, 'zstd': zstandard.ZstdCompressor().compress,
                   'lz4': lz4.frame.compress}[compression](records)
    size = len(records) if declared is None else declared
    head = struct.pack('<QQQI', start, end, size, zlib.crc32(records) if crc else 0)
    return record(0x06, head + string(compression) + struct.pack('<Q', len(payload)) + payload)


def message_index_record(cid, entries):
    flat = b''.join(struct.pack('<QQ', t, o) for t, o in entries)
    return record(0x07, struct.pack('<HI', cid, len(flat)) + flat)


def tail_records():
    """DataEnd, a Footer without summary, the closing magic."""
    return record(0x0F, struct.pack('<I', 0)) + record(0x02, struct.pack('<QQI', 0, 0, 0)) + MAGIC


@dataclass
class Crafted:
    """A crafted file: its bytes and, per chunk, (offset, end of record, end of its indexes)."""

    data: bytes
    chunks: list
    #: messages per chunk, in order: lists of (topic, log_time, stamp_ns, values)
    messages: list


def build_mcap(chunks=3, per_chunk=60, *, compression='zstd', crc=True, index=True):
    """Return a :class:`Crafted` file: 3 WrenchStamped channels, ``chunks`` chunks of messages."""
    out = bytearray(MAGIC + header_record() + schema_record())
    for cid, topic in enumerate(TOPICS, 1):
        out += channel_record(cid, topic)
    spans, groups = [], []
    k = 0
    for _ in range(chunks):
        body = bytearray()
        entries = {cid: [] for cid in range(1, 4)}
        group = []
        for _ in range(per_chunk):
            cid = k % 3 + 1
            log = T0 + k * 1_000_000
            stamp = log - 1000
            values = [float(k), -0.5 * k, 1.0 + k, 0.25, -0.125, float(cid)]
            entries[cid].append((log, len(body)))
            body += message_record(cid, log, wrench_cdr(stamp, f'f{cid}_ft_link', values), k)
            group.append((TOPICS[cid - 1], log, stamp, values))
            k += 1
        offset = len(out)
        out += chunk_record(bytes(body), group[0][1], group[-1][1], compression=compression,
                            crc=crc)
        end = len(out)
        if index:
            for cid, rows in entries.items():
                out += message_index_record(cid, rows)
        spans.append((offset, end, len(out)))
        groups.append(group)
    out += tail_records()
    return Crafted(bytes(out), spans, groups)


def records_of(data):
    """Return the top-level records of an MCAP file: (offset, opcode, content length)."""
    pos, found = len(MAGIC), []
    while pos + 9 <= len(data):
        op, length = struct.unpack_from('<BQ', data, pos)
        found.append((pos, op, length))
        if op == 0x02 or pos + 9 + length > len(data):
            break
        pos += 9 + length
    return found


def zeros_lz4(size):
    """Return an lz4 frame of ``size`` zero bytes, compressed piece by piece."""
    enc = lz4.frame.LZ4FrameCompressor()
    piece = bytes(min(size, 1 << 24))
    parts, left = [enc.begin()], size
    while left:
        parts.append(enc.compress(piece[:min(left, len(piece))]))
        left -= min(left, len(piece))
    return b''.join(parts) + enc.flush()


def zeros_zstd(size, content_size=True):
    """Return a zstd frame of ``size`` zero bytes (its header carrying the size, or not)."""
    enc = zstandard.ZstdCompressor(write_content_size=content_size).compressobj(
        size=size if content_size else -1)
    piece = bytes(min(size, 1 << 24))
    parts, left = [], size
    while left:
        parts.append(enc.compress(piece[:min(left, len(piece))]))
        left -= min(left, len(piece))
    return b''.join(parts) + enc.flush()


def with_bomb(crafted, keep_chunks, compression, declared, real, content_size=True):
    """
    Return ``crafted``'s bytes up to chunk ``keep_chunks``, then a bomb chunk and the tail.

    The bomb declares ``declared`` uncompressed bytes and expands to ``real`` zero bytes.
    """
    cut = crafted.chunks[keep_chunks][0] if keep_chunks < len(crafted.chunks) else (
        crafted.chunks[-1][2])
    payload = (zeros_lz4(real) if compression == 'lz4' else
               zeros_zstd(real, content_size))
    last = crafted.messages[keep_chunks - 1][-1][1] if keep_chunks else T0
    bomb = chunk_record(b'', last + 1, last + 2, compression=compression, crc=False,
                        declared=declared, payload=payload)
    return crafted.data[:cut] + bomb + tail_records()
