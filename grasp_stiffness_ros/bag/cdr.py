"""
Vectorised decoder of ``geometry_msgs/msg/WrenchStamped`` CDR payloads.

A serialized WrenchStamped (plain CDR, XCDR1) is::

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
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import NDArray

__all__ = ['WrenchBatch', 'decode_wrench_stamped', 'decode_wrench_stamped_messages',
           'WRENCH_STAMPED']

WRENCH_STAMPED = 'geometry_msgs/msg/WrenchStamped'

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


def _group_dtype(strlen: int, little: bool) -> tuple[np.dtype, int]:
    """
    Structured dtype of one (string length, endianness) layout.

    Returns the dtype and the byte offset of the first float64.
    """
    end = '<' if little else '>'
    wrench_at = 4 + (-(-(12 + strlen) // 8) * 8)
    dtype = np.dtype({
        'names': ['sec', 'nanosec', 'wrench'],
        'formats': [end + 'i4', end + 'u4', (end + 'f8', (6,))],
        'offsets': [4, 8, wrench_at],
        'itemsize': wrench_at + _WRENCH_BYTES,
    })
    return dtype, wrench_at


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
    if cand.size:
        head = sliding_window_view(u8, _HEAD)[offs[cand]]
        little = head[:, 1] == 1
        encap_ok = (head[:, 0] == 0) & (head[:, 1] <= 1)
        strlen_le = head[:, 12:16].copy().view('<u4')[:, 0].astype(np.int64)
        strlen_be = head[:, 12:16].copy().view('>u4')[:, 0].astype(np.int64)
        strlen = np.where(little, strlen_le, strlen_be)
        end = 4 + _align8(12 + strlen) + _WRENCH_BYTES
        clens = lens[cand]
        valid = encap_ok & (strlen >= 1) & (end <= clens) & (clens <= end + 3)
        # The NUL terminator must be there (checked only where the string fits).
        nul_at = offs[cand] + _HEAD + strlen - 1
        valid[valid] = u8[nul_at[valid]] == 0
        cand, little, strlen = cand[valid], little[valid], strlen[valid]
    frames: dict[bytes, int] = {}
    if cand.size:
        keys = strlen * 2 + little
        order = np.argsort(keys, kind='stable')
        sorted_keys = keys[order]
        bounds = np.flatnonzero(np.diff(sorted_keys)) + 1
        for group in np.split(order, bounds):
            rows_idx = cand[group]
            n = int(strlen[group[0]])
            _decode_group(u8, offs[rows_idx], n, bool(little[group[0]]), rows_idx,
                          stamp_ns, wrench, frame_index, ok, frames)
    frame_ids = tuple(raw.decode('utf-8') for raw in frames)
    return WrenchBatch(stamp_ns, wrench, frame_index, frame_ids, ok)


def _decode_group(u8: NDArray[np.uint8], offs: NDArray[np.int64], strlen: int, little: bool,
                  rows_idx: NDArray[np.int64], stamp_ns: NDArray[np.int64],
                  wrench: NDArray[np.float64], frame_index: NDArray[np.int32],
                  ok: NDArray[np.bool_], frames: dict[bytes, int]) -> None:
    """Decode one layout group in place into the output arrays."""
    dtype, _ = _group_dtype(strlen, little)
    rows = sliding_window_view(u8, dtype.itemsize)[offs]
    view = rows.view(dtype)[:, 0]
    chars = strlen - 1
    # Frame ids: usually one per topic, so compare with the first before sorting anything.
    if chars == 0:
        codes = np.zeros(rows.shape[0], dtype=np.int32)
        table = [b'']
    else:
        text = np.ascontiguousarray(rows[:, _HEAD:_HEAD + chars]).view(f'V{chars}')[:, 0]
        if bool(np.all(text == text[0])):
            codes = np.zeros(rows.shape[0], dtype=np.int32)
            table = [text[0].tobytes()]
        else:
            uniq, inverse = np.unique(text, return_inverse=True)
            codes = inverse.reshape(-1).astype(np.int32)
            table = [u.tobytes() for u in uniq]
    remap = np.empty(len(table), dtype=np.int32)
    for i, raw in enumerate(table):
        try:
            raw.decode('utf-8')
        except UnicodeDecodeError:
            remap[i] = -1
            continue
        remap[i] = frames.setdefault(raw, len(frames))
    codes = remap[codes]
    good = codes >= 0
    target = rows_idx[good]
    stamp_ns[target] = view['sec'][good].astype(np.int64) * _NS + view['nanosec'][good]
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
