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
Bounded decompression of MCAP chunks: never more output than the chunk header declares.

An MCAP chunk record declares the size of its records once decompressed. That size is the
output bound handed to the decompressor, so a chunk that would expand beyond it (a
decompression bomb) stops at the bound and is refused, and a declaration above
:data:`MAX_CHUNK_BYTES` is refused before anything is decompressed. Output shorter or longer
than declared is an error. zstd: a frame whose own content size equals the declaration is
decompressed in one call (the frame size is then the bound, the common case and the fast one);
any other frame through a stream reader reading at most the declared size + 1 bytes. lz4: a
frame decompressor object with ``max_length``.

:func:`bound_rosbags_decompressors` gives rosbags' MCAP reader (the general path of
:mod:`.reader`) the same bounds.
"""
from __future__ import annotations

from typing import Any

__all__ = ['DecompressError', 'MAX_CHUNK_BYTES', 'bound_rosbags_decompressors',
           'decompress_chunk']

#: The largest uncompressed chunk accepted [bytes]; a larger declaration is refused unread.
#: Writers close chunks at about 1 MiB (rosbag2, mcap's default 1 MiB, this package's writer).
MAX_CHUNK_BYTES = 256 * 1024 * 1024


#: Output asked of a streaming decompressor at a time [bytes]: the decompressors allocate what
#: is asked before they know what the data holds.
_PIECE = 1 << 20


class DecompressError(ValueError):
    """A chunk cannot be decompressed within its declared size; ``problem`` says why."""

    def __init__(self, problem: str) -> None:
        self.problem = problem
        super().__init__(problem)


def decompress_chunk(compression: str, data: Any, declared: int) -> bytes:
    """
    Return the records of one chunk, decompressed to exactly ``declared`` bytes.

    Parameters
    ----------
    compression : str
        The chunk's compression: ``''``, ``'zstd'`` or ``'lz4'``.
    data : bytes-like
        The chunk's compressed data.
    declared : int
        The chunk header's uncompressed size [bytes].

    Raises
    ------
    DecompressError
        The declaration exceeds :data:`MAX_CHUNK_BYTES`, the compression is unknown, the data
        is corrupt, or it decompresses to more or fewer bytes than declared.

    """
    if declared > MAX_CHUNK_BYTES:
        raise DecompressError(f'declares {declared} uncompressed bytes, more than the '
                              f'{MAX_CHUNK_BYTES} accepted (refused unread)')
    if compression == '':
        raw = bytes(data)
    elif compression == 'zstd':
        raw = _zstd(data, declared)
    elif compression == 'lz4':
        raw = _lz4(data, declared)
    else:
        raise DecompressError(f'unsupported chunk compression {compression!r}')
    if len(raw) > declared:
        raise DecompressError(f'{compression or "uncompressed"} data holds more than the '
                              f'{declared} bytes its header declares (stopped there)')
    if len(raw) < declared:
        raise DecompressError(f'decompressed to {len(raw)} bytes, header says {declared}')
    return raw


def _zstd(data: Any, declared: int) -> bytes:
    import zstandard
    try:
        size = zstandard.frame_content_size(data)
        if size == declared:
            # The frame's own size bounds the output (zstd refuses to write past it).
            return zstandard.ZstdDecompressor().decompress(data)
        if size not in (-1, zstandard.CONTENTSIZE_UNKNOWN):   # -1: unknown, as 0.26 says it
            raise DecompressError(f'its zstd frame declares {size} bytes, the chunk header '
                                  f'{declared}')
        reader = zstandard.ZstdDecompressor().stream_reader(data, read_across_frames=True)
        parts = []
        left = declared + 1
        while left > 0:
            part = reader.read(min(left, _PIECE))
            if not part:
                break
            parts.append(part)
            left -= len(part)
        return b''.join(parts)
    except zstandard.ZstdError as err:
        raise DecompressError(f'zstd decompression failed ({err})') from err


def _lz4(data: Any, declared: int) -> bytes:
    import lz4.frame
    parts = []
    left = declared + 1
    rest = bytes(data)
    try:
        while rest and left > 0:
            decoder = lz4.frame.LZ4FrameDecompressor()
            part = decoder.decompress(rest, max_length=min(left, _PIECE))
            parts.append(part)
            left -= len(part)
            while left > 0 and not decoder.eof and not decoder.needs_input:
                part = decoder.decompress(b'', max_length=min(left, _PIECE))
                parts.append(part)
                left -= len(part)
            if not decoder.eof:
                if left > 0:
                    raise DecompressError('lz4 data ends inside its frame')
                break
            rest = decoder.unused_data or b''
    except RuntimeError as err:   # what lz4.frame raises for corrupt data
        raise DecompressError(f'lz4 decompression failed ({err})') from err
    return b''.join(parts)


def _rosbags_bounded(kind: str, data: bytes, size: int) -> bytes:
    """One entry of rosbags' decompressor table, bounded (raises DecompressError)."""
    try:
        return decompress_chunk(kind, data, size)
    except DecompressError as err:
        raise DecompressError(f'MCAP chunk: {err.problem}') from err


def bound_rosbags_decompressors() -> None:
    """
    Bound the chunk decompression of rosbags' MCAP reader the same way (idempotent).

    rosbags (0.11) decompresses MCAP chunks through the table ``DECOMPRESSORS`` of
    ``rosbags.rosbag2.storage_mcap``, each entry called as ``(data, declared size)``; its
    entries ignore the size, so a bomb in a bag without a summary would be expanded while the
    bag is merely opened. The entries are replaced by :func:`decompress_chunk` (rosbags still
    checks the size and the CRC after it). A rosbags without that table is left alone.
    """
    try:
        from rosbags.rosbag2 import storage_mcap
    except ImportError:   # pragma: no cover - rosbags is a dependency
        return
    table = getattr(storage_mcap, 'DECOMPRESSORS', None)
    if not isinstance(table, dict) or getattr(table.get('zstd'), '_bounded', False):
        return
    for kind in ('zstd', 'lz4'):
        def entry(data: bytes, size: int, kind: str = kind) -> bytes:
            return _rosbags_bounded(kind, data, size)
        entry._bounded = True  # type: ignore[attr-defined]
        table[kind] = entry
