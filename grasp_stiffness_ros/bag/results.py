"""
Writer of ``results.mcap``: the analyzer's output topics as a bare, indexed ROS 2 MCAP file.

The file has profile ``ros2``, zstd-compressed 1 MiB chunks with CRCs, message indexes, a summary
with Statistics (which Jazzy's ``ros2 bag play`` needs for a bare file), one ``ros2msg`` schema per
type holding the full concatenated definition (what Foxglove needs to decode it), and per channel
``offered_qos_profiles`` and ``topic_type_hash`` metadata as rosbag2 writes them. rosbags'
``AnyReader`` and ``mcap_ros2``'s decoder both read it.

Messages are rosbags typestore objects (``writer.types['std_msgs/msg/Float64'](data=1.0)``) or
already-serialized CDR bytes. The hot topics have template serializers (:func:`float64_cdr`,
:func:`stiffness_cdr`, :func:`pose_array_cdr`) that are byte-identical to rosbags' and ~20x faster.
"""
from __future__ import annotations

from pathlib import Path
import struct
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .errors import BagError

__all__ = ['ResultsWriter', 'RESULT_TOPICS', 'float64_cdr', 'float64_multiarray_cdr',
           'stiffness_cdr', 'pose_array_cdr', 'pose_array_cdr_values']

#: The analyzer's output topics and their types (DESIGN.md §5).
RESULT_TOPICS: dict[str, str] = {
    '/grasp_monitor/stability_index': 'std_msgs/msg/Float64',
    '/grasp_monitor/stiffness': 'std_msgs/msg/Float64MultiArray',
    '/grasp_monitor/contact_points': 'geometry_msgs/msg/PoseArray',
    '/grasp_monitor/alert': 'diagnostic_msgs/msg/DiagnosticStatus',
}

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
    """CDR of ``std_msgs/msg/Float64(data=value)``."""
    return _CDR_LE + _F64.pack(value)


def _multiarray_prefix(dims: Sequence[tuple[str, int, int]], data_offset: int,
                       count: int) -> bytes:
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
    CDR of a ``std_msgs/msg/Float64MultiArray``.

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
    """CDR of the 6x6 grasp stiffness as ``Float64MultiArray`` (row-major, dims row, col)."""
    return float64_multiarray_cdr(stiffness, _STIFFNESS_DIMS)


def pose_array_cdr(stamp_ns: int, frame_id: str, positions: ArrayLike,
                   quaternions: ArrayLike) -> bytes:
    """
    CDR of a ``geometry_msgs/msg/PoseArray``.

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
    :func:`pose_array_cdr` from a flat sequence ``x, y, z, qx, qy, qz, qw`` per pose (plain
    Python floats: the node's per-sample path, where numpy calls cost more than the packing).
    """
    count = len(values) // 7
    return _pose_array_head(stamp_ns, frame_id, count) + struct.pack(f'<{7 * count}d', *values)


def _pose_array_head(stamp_ns: int, frame_id: str, count: int) -> bytes:
    """Encapsulation, header and pose count of a PoseArray, padded to its first double."""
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


def _qos_metadata(latched: bool) -> str:
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)
    from rosbags.rosbag2.metadata import dump_qos_v8

    zero = QosTime(0, 0)
    qos = Qos(QosHistory.KEEP_LAST, 1 if latched else 10, QosReliability.RELIABLE,
              QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
              zero, zero, QosLiveliness.AUTOMATIC, zero, False)
    return dump_qos_v8([qos])


class ResultsWriter:
    """
    Write a bare ``results.mcap`` (a context manager; the file is complete after ``close``).

    Parameters
    ----------
    path : str or Path
        The file to write (replaced if it exists; its folder must exist).
    chunk_size : int
        Uncompressed chunk size in bytes.

    Examples
    --------
    >>> with ResultsWriter(tmp / 'results.mcap') as out:               # doctest: +SKIP
    ...     out.add_topic('/grasp_monitor/stability_index', 'std_msgs/msg/Float64')
    ...     out.write('/grasp_monitor/stability_index', stamp_ns, float64_cdr(1234.5))
    """

    def __init__(self, path: str | Path, *, chunk_size: int = 1 << 20) -> None:
        from rosbags.typesys import Stores, get_typestore

        from .mcapwrite import McapWriter

        self.path = Path(path)
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.types = self.typestore.types
        try:
            self._stream = self.path.open('wb')
        except OSError as err:
            raise BagError(self.path, f'cannot write: {err.strerror or err}') from err
        from grasp_stiffness_ros import __version__
        self._writer = McapWriter(self._stream, profile='ros2',
                                  library=f'grasp_stiffness_ros {__version__}',
                                  chunk_size=chunk_size)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, tuple[int, str]] = {}
        self._sequence: dict[str, int] = {}
        self.message_count = 0
        self._closed = False

    def add_topic(self, topic: str, msgtype: str, *, latched: bool | None = None) -> int:
        """
        Declare a topic before writing to it; returns its channel id.

        Parameters
        ----------
        topic : str
            Topic name.
        msgtype : str
            ``pkg/msg/Type`` known to the Jazzy typestore.
        latched : bool, optional
            Record transient-local depth-1 QoS (default: True for DiagnosticStatus alerts).
        """
        if topic in self._channels:
            if self._channels[topic][1] != msgtype:
                raise BagError(self.path, f'already added as {self._channels[topic][1]}',
                               topic=topic)
            return self._channels[topic][0]
        if msgtype not in self.types:
            raise BagError(self.path, f'unknown message type {msgtype!r}', topic=topic)
        if msgtype not in self._schemas:
            msgdef, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
            self._schemas[msgtype] = self._writer.register_schema(
                name=msgtype, encoding='ros2msg', data=msgdef.encode())
        if latched is None:
            latched = msgtype == 'diagnostic_msgs/msg/DiagnosticStatus'
        metadata = {'offered_qos_profiles': _qos_metadata(latched),
                    'topic_type_hash': self.typestore.hash_rihs01(msgtype)}
        channel = self._writer.register_channel(topic=topic, message_encoding='cdr',
                                                schema_id=self._schemas[msgtype],
                                                metadata=metadata)
        self._channels[topic] = (channel, msgtype)
        self._sequence[topic] = 0
        return channel

    def add_result_topics(self) -> None:
        """Declare every topic of :data:`RESULT_TOPICS`."""
        for topic, msgtype in RESULT_TOPICS.items():
            self.add_topic(topic, msgtype)

    def write(self, topic: str, log_time_ns: int, message: Any) -> None:
        """
        Write one message (publish time = log time).

        Parameters
        ----------
        topic : str
            A topic declared with :meth:`add_topic`.
        log_time_ns : int
            Log time in nanoseconds (the analyzer uses the input stamp).
        message : rosbags message object, or bytes-like CDR
            Serialized with the typestore unless already bytes.
        """
        try:
            channel, msgtype = self._channels[topic]
        except KeyError:
            raise BagError(self.path, 'topic not added (call add_topic first)',
                           topic=topic) from None
        if isinstance(message, (bytes, bytearray, memoryview)):
            data = bytes(message)
        else:
            data = bytes(self.typestore.serialize_cdr(message, msgtype))
        seq = self._sequence[topic]
        self._sequence[topic] = seq + 1
        self._writer.add_message(channel, int(log_time_ns), data, int(log_time_ns), seq)
        self.message_count += 1

    def write_float64(self, topic: str, log_time_ns: int, value: float) -> None:
        """Write a ``std_msgs/msg/Float64`` from a float (template serializer)."""
        self.write(topic, log_time_ns, _CDR_LE + _F64.pack(value))

    def close(self) -> None:
        """Write the summary and footer, close the file."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
        finally:
            self._stream.close()

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
