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
CDR (XCDR1, plain) of the few ROS 2 messages this package reads and writes, both directions.

Pure Python, :mod:`struct` and numpy: no rclpy, no rosbags, so that the node, the bag reader
and the analyzer's results writer all use it without pulling in each other's dependencies.

Decoding ``geometry_msgs/msg/WrenchStamped``
--------------------------------------------
:func:`decode_wrench_stamped` (many payloads in one buffer, vectorised: the bag reader's fast
path), :func:`decode_wrench_stamped_messages` (a list of payloads) and
:func:`wrench_stamped_from_cdr` (one payload with :mod:`struct`: the node's per-message path).
A serialized WrenchStamped is::

    offset  size  field
    0       4     encapsulation: 0x00, kind (0x00 CDR_BE, 0x01 CDR_LE), 2 option bytes
    4       4     header.stamp.sec       int32
    8       4     header.stamp.nanosec   uint32
    12      4     header.frame_id length n, counting the terminating NUL
    16      n     frame_id bytes + NUL
    4 + D   48    wrench: force x y z, torque x y z, float64

with ``D = align8(12 + n)``: CDR aligns each primitive to its size, relative to the byte after the
encapsulation header, so the padding after the string depends on its length. Messages are grouped
by (string length, endianness); each group shares one layout and is read with one numpy
structured view, so a chunk of thousands of messages costs a few numpy calls.

Validity rules are those of rosbags' deserializer (``n >= 1``, NUL terminator, UTF-8 frame id,
at most 3 trailing bytes), so that whatever this decoder accepts decodes to the same values there,
and whatever it rejects is left to rosbags (``ok`` is False), which then decodes it or raises.

Encoding the monitor's outputs
------------------------------
Little-endian template serializers, byte-identical to rosbags' and rclpy's and ~20x faster than
building message objects: :func:`float64_cdr` (``std_msgs/msg/Float64``),
:func:`float64_multiarray_cdr` and :func:`stiffness_cdr` (``std_msgs/msg/Float64MultiArray``),
:func:`pose_array_cdr` and :func:`pose_array_cdr_values` (``geometry_msgs/msg/PoseArray``).
Their ``*_many`` twins (:func:`float64_cdr_many`, :func:`float64_multiarray_cdr_many`,
:func:`stiffness_cdr_many`, :func:`pose_array_cdr_many`) encode n messages at once into the
rows of one uint8 array (the analyzer's results.mcap, a window of samples at a time).

(About 600 lines: every CDR layout the package reads or writes is kept in this one module, so
that the byte-level rules are stated once.)
"""
from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Sequence

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike, NDArray

__all__ = ['WrenchBatch', 'decode_wrench_stamped', 'decode_wrench_stamped_messages',
           'wrench_stamped_from_cdr', 'WRENCH_STAMPED', 'float64_cdr', 'float64_multiarray_cdr',
           'stiffness_cdr', 'pose_array_cdr', 'pose_array_cdr_values', 'float64_cdr_many',
           'float64_multiarray_cdr_many', 'stiffness_cdr_many', 'pose_array_cdr_many',
           'diagnostic_array_fields_cdr']

WRENCH_STAMPED = 'geometry_msgs/msg/WrenchStamped'

# -- decoding --------------------------------------------------------------------------------
_HEAD = 16          # encapsulation (4) + sec (4) + nanosec (4) + string length (4)
_WRENCH_BYTES = 48  # 6 float64
_NS = np.int64(1_000_000_000)


@dataclass(frozen=True)
class WrenchBatch:
    """
    Decoded WrenchStamped fields of ``k`` messages.

    Attributes
    ----------
    stamp_ns : ndarray of int64, shape (k,)
        ``header.stamp`` as integer nanoseconds (``sec * 10**9 + nanosec``).
    wrench : ndarray of float64, shape (k, 6)
        ``[fx, fy, fz, tx, ty, tz]`` as stored (native byte order).
    frame_index : ndarray of int32, shape (k,)
        Index of each message's ``header.frame_id`` in ``frame_ids``.
    frame_ids : tuple of str
        The distinct frame ids (in no particular order).
    ok : ndarray of bool, shape (k,)
        False for a message this decoder cannot read (other encapsulation, bad length, invalid
        string); its other fields are zero and ``frame_index`` is -1.

    """

    stamp_ns: NDArray[np.int64]
    wrench: NDArray[np.float64]
    frame_index: NDArray[np.int32]
    frame_ids: tuple[str, ...]
    ok: NDArray[np.bool_]


def _align8(value: NDArray[np.int64]) -> NDArray[np.int64]:
    return (value + 7) & ~np.int64(7)


_HEAD_DTYPE = np.dtype({
    'names': ['zero', 'kind', 'strlen_le', 'strlen_be'],
    'formats': ['u1', 'u1', '<u4', '>u4'],
    'offsets': [0, 1, 12, 12],
    'itemsize': _HEAD,
})


def _group_dtype(strlen: int, little: bool) -> np.dtype:
    """Structured dtype of one (string length, endianness) layout of a WrenchStamped."""
    end = '<' if little else '>'
    wrench_at = 4 + (-(-(12 + strlen) // 8) * 8)
    names = ['sec', 'nanosec', 'wrench']
    formats: list[object] = [end + 'i4', end + 'u4', (end + 'f8', (6,))]
    offsets = [4, 8, wrench_at]
    if strlen > 1:
        names.append('text')
        formats.append(f'V{strlen - 1}')
        offsets.append(_HEAD)
    return np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                     'itemsize': wrench_at + _WRENCH_BYTES})


def _rows(u8: NDArray[np.uint8], offs: NDArray[np.int64], dtype: np.dtype,
          stride: int) -> NDArray[np.void]:
    """
    One structured record per offset.

    With evenly spaced offsets (``stride`` > 0, the usual case: same-size records) this is a
    strided view into the buffer, no copy; otherwise the rows are gathered.
    """
    if stride > 0 and int(offs[-1]) + dtype.itemsize <= u8.shape[0]:
        return np.ndarray((offs.shape[0],), dtype=dtype, buffer=u8, offset=int(offs[0]),
                          strides=(stride,))
    return sliding_window_view(u8, dtype.itemsize)[offs].view(dtype)[:, 0]


def _stride_of(offs: NDArray[np.int64]) -> int:
    if offs.shape[0] < 2:
        return 1
    step = int(offs[1] - offs[0])
    if step > 0 and bool(np.all(np.diff(offs) == step)):
        return step
    return 0


def decode_wrench_stamped(buffer: bytes | bytearray | memoryview | NDArray[np.uint8],
                          offsets: NDArray[np.int64] | Sequence[int],
                          lengths: NDArray[np.int64] | Sequence[int]) -> WrenchBatch:
    """
    Decode many WrenchStamped CDR payloads that lie in one buffer.

    Parameters
    ----------
    buffer : bytes-like
        Memory holding the payloads (e.g. a decompressed MCAP chunk).
    offsets : array_like of int, shape (k,)
        Byte offset of each payload (its encapsulation header) in ``buffer``.
    lengths : array_like of int, shape (k,)
        Byte length of each payload; ``offsets + lengths`` must lie within ``buffer``.

    Returns
    -------
    WrenchBatch
        The decoded fields, in the order of ``offsets``.

    Raises
    ------
    ValueError
        If a payload extends past the end of ``buffer``.

    """
    u8 = np.frombuffer(buffer, dtype=np.uint8)
    offs = np.asarray(offsets, dtype=np.int64)
    lens = np.asarray(lengths, dtype=np.int64)
    k = offs.shape[0]
    stamp_ns = np.zeros(k, dtype=np.int64)
    wrench = np.zeros((k, 6), dtype=np.float64)
    frame_index = np.full(k, -1, dtype=np.int32)
    ok = np.zeros(k, dtype=bool)
    if k == 0:
        return WrenchBatch(stamp_ns, wrench, frame_index, (), ok)
    if offs.min() < 0 or int((offs + lens).max()) > u8.shape[0]:
        raise ValueError('a payload extends past the end of the buffer')

    cand = np.flatnonzero(lens >= _HEAD)
    frames: dict[bytes, int] = {}
    if cand.size == k:
        coffs, clens = offs, lens
    else:
        coffs, clens = offs[cand], lens[cand]
    if not cand.size:
        return WrenchBatch(stamp_ns, wrench, frame_index, (), ok)
    stride = _stride_of(coffs)
    head = _rows(u8, coffs, _HEAD_DTYPE, stride)
    kind = head['kind']
    little = kind == 1
    strlen = np.where(little, head['strlen_le'], head['strlen_be']).astype(np.int64)
    end = 4 + _align8(12 + strlen) + _WRENCH_BYTES
    valid = (head['zero'] == 0) & (kind <= 1) & (strlen >= 1) & (end <= clens) & (
        clens <= end + 3)
    # The NUL terminator must be there (looked at only where the string fits).
    nul_at = coffs + _HEAD + strlen - 1
    if bool(valid.all()):
        valid = u8[nul_at] == 0
    else:
        valid[valid] = u8[nul_at[valid]] == 0
    keys = strlen * 2 + little
    if bool(valid.all()) and bool(np.all(keys == keys[0])):
        rows_idx = None if cand.size == k else cand
        _decode_group(_rows(u8, coffs, _group_dtype(int(strlen[0]), bool(little[0])), stride),
                      rows_idx, stamp_ns, wrench, frame_index, ok, frames)
    else:
        sel = np.flatnonzero(valid)
        order = sel[np.argsort(keys[sel], kind='stable')]
        for group in np.split(order, np.flatnonzero(np.diff(keys[order])) + 1):
            if not group.size:
                continue
            goffs = coffs[group]
            dtype = _group_dtype(int(strlen[group[0]]), bool(little[group[0]]))
            _decode_group(_rows(u8, goffs, dtype, _stride_of(goffs)), cand[group],
                          stamp_ns, wrench, frame_index, ok, frames)
    frame_ids = tuple(raw.decode('utf-8') for raw in frames)
    return WrenchBatch(stamp_ns, wrench, frame_index, frame_ids, ok)


_SCALAR = {1: (struct.Struct('<iII'), struct.Struct('<6d')),   # CDR_LE
           0: (struct.Struct('>iII'), struct.Struct('>6d'))}   # CDR_BE


def wrench_stamped_from_cdr(data: bytes | memoryview
                            ) -> tuple[int, str, tuple[float, ...]] | None:
    """
    Decode one WrenchStamped CDR payload (the layout above) with :mod:`struct`.

    The same validity rules as :func:`decode_wrench_stamped`; this is the node's per-message
    path (a raw subscription hands over the serialized bytes; decoding them here costs about
    a tenth of rclpy's deserialisation into a message object).

    Returns
    -------
    (stamp_ns, frame_id, wrench) or None
        ``stamp_ns = sec * 10**9 + nanosec``; ``wrench`` the 6 floats ``[f; m]`` as stored.
        None when this decoder cannot read the payload (other encapsulation, bad lengths,
        invalid string): the caller then uses a full deserialiser, which decodes it or raises.

    """
    size = len(data)
    if size < _HEAD + 1 + _WRENCH_BYTES or data[0] != 0:
        return None
    formats = _SCALAR.get(data[1])
    if formats is None:
        return None
    head, six = formats
    sec, nanosec, n = head.unpack_from(data, 4)
    end = 4 + ((12 + n + 7) & ~7) + _WRENCH_BYTES
    if n < 1 or not end <= size <= end + 3 or data[_HEAD + n - 1] != 0:
        return None
    try:
        frame_id = bytes(data[_HEAD:_HEAD + n - 1]).decode('utf-8')
    except UnicodeDecodeError:
        return None
    return sec * 1_000_000_000 + nanosec, frame_id, six.unpack_from(data, end - _WRENCH_BYTES)


def _distinct(text: NDArray[np.void]) -> tuple[NDArray[np.int32], list[bytes]]:
    """Codes and table of the distinct values of a fixed-width byte array (few expected)."""
    codes = np.zeros(text.shape[0], dtype=np.int32)
    table = [text[0].tobytes()]
    rest = np.flatnonzero(text != text[0])
    while rest.size:
        if len(table) >= 16:   # many distinct frame ids: sort instead of peeling
            uniq, inverse = np.unique(text[rest], return_inverse=True)
            codes[rest] = len(table) + inverse.reshape(-1)
            table.extend(u.tobytes() for u in uniq)
            break
        value = text[rest[0]]
        same = text[rest] == value
        codes[rest[same]] = len(table)
        table.append(value.tobytes())
        rest = rest[~same]
    return codes, table


def _decode_group(view: NDArray[np.void], rows_idx: NDArray[np.int64] | None,
                  stamp_ns: NDArray[np.int64], wrench: NDArray[np.float64],
                  frame_index: NDArray[np.int32], ok: NDArray[np.bool_],
                  frames: dict[bytes, int]) -> None:
    """Decode one layout group into the output arrays (at ``rows_idx``; None: all rows)."""
    if 'text' in view.dtype.names:
        codes, table = _distinct(view['text'])
    else:
        codes, table = np.zeros(view.shape[0], dtype=np.int32), [b'']
    remap = np.empty(len(table), dtype=np.int32)
    for i, raw in enumerate(table):
        try:
            raw.decode('utf-8')
        except UnicodeDecodeError:
            remap[i] = -1
            continue
        remap[i] = frames.setdefault(raw, len(frames))
    codes = remap[codes]
    stamps = view['sec'].astype(np.int64) * _NS + view['nanosec']
    if rows_idx is None and bool(np.all(codes >= 0)):
        stamp_ns[:] = stamps
        wrench[:] = view['wrench']
        frame_index[:] = codes
        ok[:] = True
        return
    if rows_idx is None:
        rows_idx = np.arange(view.shape[0])
    good = codes >= 0
    target = rows_idx[good]
    stamp_ns[target] = stamps[good]
    wrench[target] = view['wrench'][good]
    frame_index[target] = codes[good]
    ok[target] = True


def decode_wrench_stamped_messages(payloads: Sequence[bytes | memoryview]) -> WrenchBatch:
    """
    Decode a list of separate WrenchStamped CDR payloads.

    Parameters
    ----------
    payloads : sequence of bytes-like
        One serialized message each.

    Returns
    -------
    WrenchBatch
        The decoded fields, in the order of ``payloads``.

    """
    lengths = np.fromiter((len(p) for p in payloads), dtype=np.int64, count=len(payloads))
    offsets = np.zeros(len(payloads), dtype=np.int64)
    if len(payloads) > 1:
        np.cumsum(lengths[:-1], out=offsets[1:])
    return decode_wrench_stamped(b''.join(bytes(p) for p in payloads), offsets, lengths)


# -- encoding --------------------------------------------------------------------------------
_CDR_LE = b'\x00\x01\x00\x00'
_F64 = struct.Struct('<d')


class _Cdr:
    """Minimal little-endian CDR builder (alignment relative to the body after the header)."""

    def __init__(self) -> None:
        self.body = bytearray()

    def align(self, size: int) -> None:
        self.body.extend(b'\x00' * ((-len(self.body)) % size))

    def u32(self, value: int) -> None:
        self.align(4)
        self.body.extend(struct.pack('<I', value))

    def i32(self, value: int) -> None:
        self.align(4)
        self.body.extend(struct.pack('<i', value))

    def string(self, text: str) -> None:
        raw = text.encode('utf-8') + b'\x00'
        self.u32(len(raw))
        self.body.extend(raw)

    def f64s(self, values: np.ndarray) -> None:
        self.align(8)
        self.body.extend(np.ascontiguousarray(values, dtype='<f8').tobytes())

    def tobytes(self) -> bytes:
        return _CDR_LE + bytes(self.body)


def float64_cdr(value: float) -> bytes:
    """Return the CDR of ``std_msgs/msg/Float64(data=value)``."""
    return _CDR_LE + _F64.pack(value)


def _multiarray_prefix(dims: Sequence[tuple[str, int, int]], data_offset: int,
                       count: int) -> bytes:
    """Return a Float64MultiArray's CDR up to its first double (the layout and data count)."""
    cdr = _Cdr()
    cdr.u32(len(dims))
    for label, size, stride in dims:
        cdr.string(label)
        cdr.u32(size)
        cdr.u32(stride)
    cdr.u32(data_offset)
    cdr.u32(count)
    if count:
        cdr.align(8)
    return cdr.tobytes()


_PREFIX_CACHE: dict[tuple[tuple[tuple[str, int, int], ...], int, int], bytes] = {}


def float64_multiarray_cdr(data: ArrayLike, dims: Sequence[tuple[str, int, int]] = (),
                           data_offset: int = 0) -> bytes:
    """
    Return the CDR of a ``std_msgs/msg/Float64MultiArray``.

    Parameters
    ----------
    data : array_like of float
        Flattened in C order.
    dims : sequence of (label, size, stride)
        The layout's ``MultiArrayDimension`` entries.
    data_offset : int
        ``layout.data_offset``.

    """
    flat = np.ascontiguousarray(data, dtype='<f8').reshape(-1)
    key = (tuple((str(a), int(b), int(c)) for a, b, c in dims), int(data_offset), flat.size)
    prefix = _PREFIX_CACHE.get(key)
    if prefix is None:
        if len(_PREFIX_CACHE) > 64:
            _PREFIX_CACHE.clear()
        prefix = _PREFIX_CACHE[key] = _multiarray_prefix(*key)
    return prefix + flat.tobytes()


_STIFFNESS_DIMS = (('row', 6, 36), ('col', 6, 6))


def stiffness_cdr(stiffness: ArrayLike) -> bytes:
    """Return the CDR of a 6x6 stiffness as ``Float64MultiArray`` (row-major, dims row, col)."""
    return float64_multiarray_cdr(stiffness, _STIFFNESS_DIMS)


def pose_array_cdr(stamp_ns: int, frame_id: str, positions: ArrayLike,
                   quaternions: ArrayLike) -> bytes:
    """
    Return the CDR of a ``geometry_msgs/msg/PoseArray``.

    Parameters
    ----------
    stamp_ns : int
        ``header.stamp`` in nanoseconds.
    frame_id : str
        ``header.frame_id``.
    positions : array_like, shape (F, 3)
        Pose positions.
    quaternions : array_like, shape (F, 4)
        Pose orientations ``(x, y, z, w)``.

    """
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    quat = np.asarray(quaternions, dtype=np.float64).reshape(-1, 4)
    count = pos.shape[0]
    poses = np.empty((count, 7), dtype='<f8')
    poses[:, :3] = pos
    poses[:, 3:] = quat
    return _pose_array_head(stamp_ns, frame_id, count) + poses.tobytes()


def pose_array_cdr_values(stamp_ns: int, frame_id: str, values: Sequence[float]) -> bytes:
    """
    Return :func:`pose_array_cdr` of a flat sequence ``x, y, z, qx, qy, qz, qw`` per pose.

    Plain Python floats: the node's per-sample path, where numpy calls cost more than the
    packing.
    """
    count = len(values) // 7
    return _pose_array_head(stamp_ns, frame_id, count) + struct.pack(f'<{7 * count}d', *values)


def _pose_array_head(stamp_ns: int, frame_id: str, count: int) -> bytes:
    """Return the encapsulation, header and pose count of a PoseArray, up to its first double."""
    key = (frame_id, count)
    tail = _POSE_TAIL_CACHE.get(key)
    if tail is None:
        cdr = _Cdr()
        cdr.body.extend(bytes(8))   # the stamp, filled in per message
        cdr.string(frame_id)
        cdr.u32(count)
        if count:
            cdr.align(8)
        tail = bytes(cdr.body[8:])
        if len(_POSE_TAIL_CACHE) > 64:
            _POSE_TAIL_CACHE.clear()
        _POSE_TAIL_CACHE[key] = tail
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    return _CDR_LE + _STAMP.pack(sec, nsec) + tail


_POSE_TAIL_CACHE: dict[tuple[str, int], bytes] = {}
_STAMP = struct.Struct('<iI')


# -- vectorised encoding: one fixed-width row of bytes per message -----------------------------
# For the analyzer's results.mcap: n messages of one type become one (n, width) uint8 array (a
# message that is shorter than the width leaves its tail unused, see ``lengths``), built with a
# few numpy assignments instead of n calls. Row i equals the scalar encoder's bytes of message i.
_CDR_LE_U8 = np.frombuffer(_CDR_LE, dtype=np.uint8)


def _put(rows: NDArray[np.uint8], at: int, dtype: str, values: ArrayLike) -> None:
    """Store ``values`` (n, k) of ``dtype`` (a little-endian numpy type) at byte ``at`` of rows."""
    values = np.asarray(values)
    k = values.shape[1] if values.ndim > 1 else 1
    size = np.dtype(dtype).itemsize
    rows[:, at:at + k * size].view(dtype)[:] = values.reshape(len(rows), k)


def float64_cdr_many(values: ArrayLike) -> NDArray[np.uint8]:
    """
    Return :func:`float64_cdr` of each value, as rows.

    Parameters
    ----------
    values : array_like of float, shape (n,)
        The ``data`` of each ``std_msgs/msg/Float64``.

    Returns
    -------
    ndarray of uint8, shape (n, 12)
        Row i is ``float64_cdr(values[i])``.

    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    rows = np.empty((v.shape[0], 12), dtype=np.uint8)
    rows[:, :4] = _CDR_LE_U8
    _put(rows, 4, '<f8', v)
    return rows


def float64_multiarray_cdr_many(data: ArrayLike, dims: Sequence[tuple[str, int, int]] = (),
                                data_offset: int = 0) -> NDArray[np.uint8]:
    """
    Return :func:`float64_multiarray_cdr` of each of n arrays of one shape, as rows.

    Parameters
    ----------
    data : array_like of float, shape (n, ...)
        Message i's data is ``data[i]`` flattened in C order.
    dims, data_offset
        The layout shared by every message, as :func:`float64_multiarray_cdr`.

    Returns
    -------
    ndarray of uint8, shape (n, P + 8 m)
        ``m = data[i].size``; row i is ``float64_multiarray_cdr(data[i], dims, data_offset)``.

    """
    flat = np.asarray(data, dtype=np.float64)
    flat = flat.reshape(flat.shape[0], -1)
    prefix = np.frombuffer(float64_multiarray_cdr(np.zeros(flat.shape[1]), dims, data_offset),
                           dtype=np.uint8)[:-8 * flat.shape[1] or None]
    rows = np.empty((flat.shape[0], prefix.shape[0] + 8 * flat.shape[1]), dtype=np.uint8)
    rows[:, :prefix.shape[0]] = prefix
    if flat.shape[1]:
        _put(rows, prefix.shape[0], '<f8', flat)
    return rows


def stiffness_cdr_many(stiffness: ArrayLike) -> NDArray[np.uint8]:
    """Return :func:`stiffness_cdr` of each 6x6 matrix of ``stiffness`` (n, 6, 6), as rows."""
    return float64_multiarray_cdr_many(np.asarray(stiffness).reshape(-1, 36), _STIFFNESS_DIMS)


def pose_array_cdr_many(stamp_ns: ArrayLike, frame_id: str, poses: ArrayLike,
                        counts: ArrayLike) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    """
    Return :func:`pose_array_cdr` of n ``geometry_msgs/msg/PoseArray`` messages, as rows.

    Parameters
    ----------
    stamp_ns : array_like of int, shape (n,)
        ``header.stamp`` of each message [ns].
    frame_id : str
        ``header.frame_id`` (shared).
    poses : array_like of float, shape (n, F, 7)
        ``x, y, z, qx, qy, qz, qw`` per pose; message i holds the first ``counts[i]`` of its F.
    counts : array_like of int, shape (n,)
        Poses per message, ``0 <= counts[i] <= F``.

    Returns
    -------
    rows : ndarray of uint8, shape (n, width)
        Row i starts with the bytes of message i (the rest of the row is unused).
    lengths : ndarray of int64, shape (n,)
        Bytes of message i (what ``pose_array_cdr`` returns for it).

    """
    stamps = np.asarray(stamp_ns, dtype=np.int64).reshape(-1)
    p = np.asarray(poses, dtype=np.float64)
    n, F = stamps.shape[0], p.shape[1]
    c = np.asarray(counts, dtype=np.int64).reshape(-1)
    empty = len(_pose_array_head(0, frame_id, 0))     # head of a message without poses
    head = len(_pose_array_head(0, frame_id, 1))      # ... with poses (+ padding to 8)
    rows = np.zeros((n, head + 56 * F), dtype=np.uint8)
    rows[:, :head] = np.frombuffer(_pose_array_head(0, frame_id, 1), dtype=np.uint8)
    sec, nsec = np.divmod(stamps, _NS)
    _put(rows, 4, '<i4', sec)
    _put(rows, 8, '<u4', nsec)
    _put(rows, empty - 4, '<u4', c)
    if F:
        _put(rows, head, '<f8', p.reshape(n, 7 * F))
    lengths = np.where(c > 0, head + 56 * c, empty)
    return rows, lengths


_U32 = struct.Struct('<I')


def _append_u32(out: bytearray, value: int) -> None:
    """Append a uint32 aligned to 4 (offsets count from the end of the 4-byte encapsulation)."""
    out += bytes((4 - len(out)) % 4)
    out += _U32.pack(value)


def _append_string(out: bytearray, text: str) -> None:
    """Append a CDR string: uint32 length with the NUL, UTF-8 bytes, NUL."""
    raw = text.encode('utf-8')
    _append_u32(out, len(raw) + 1)
    out += raw
    out.append(0)


def diagnostic_array_fields_cdr(
        stamp_ns: int,
        statuses: Sequence[tuple[str, str, int, str, Sequence[tuple[str, str]]]]) -> bytes:
    """
    Serialize a ``diagnostic_msgs/DiagnosticArray`` (plain CDR, little endian) from its fields.

    Parameters
    ----------
    stamp_ns : int
        ``header.stamp`` [ns]; ``header.frame_id`` is empty.
    statuses : sequence of (name, hardware_id, level, message, values)
        One ``DiagnosticStatus`` each; ``values`` are ``(key, value)`` strings.

    Returns
    -------
    bytes
        What rclpy publishes for the message (its deserializer reads it back).

    """
    out = bytearray(_CDR_LE)
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    out += _STAMP.pack(sec, nsec)
    _append_string(out, '')
    _append_u32(out, len(statuses))
    for name, hardware_id, level, message, values in statuses:
        out.append(int(level))
        _append_string(out, name)
        _append_string(out, message)
        _append_string(out, hardware_id)
        _append_u32(out, len(values))
        for key, value in values:
            _append_string(out, key)
            _append_string(out, value)
    return bytes(out)
