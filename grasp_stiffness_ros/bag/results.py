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
Writer of ``results.mcap``: the analyzer's output topics as a bare, indexed ROS 2 MCAP file.

The file has profile ``ros2``, zstd-compressed 1 MiB chunks with CRCs, message indexes, a summary
with Statistics (which Jazzy's ``ros2 bag play`` needs for a bare file), one ``ros2msg`` schema per
type holding the full concatenated definition (what Foxglove needs to decode it), and per channel
``offered_qos_profiles`` and ``topic_type_hash`` metadata as rosbag2 writes them. rosbags'
``AnyReader`` and ``mcap_ros2``'s decoder both read it.

Messages are rosbags typestore objects (``writer.types['std_msgs/msg/Float64'](data=1.0)``) or
already-serialized CDR bytes. The hot topics have template serializers in
:mod:`grasp_stiffness_ros.cdr` (:func:`~grasp_stiffness_ros.cdr.float64_cdr`, ``stiffness_cdr``,
``pose_array_cdr``) that are byte-identical to rosbags' and ~20x faster.

:meth:`ResultsWriter.write_rows` writes many samples at once: per topic one row of CDR bytes per
sample (:mod:`grasp_stiffness_ros.cdr`'s ``*_many`` encoders), interleaved sample by sample into
MCAP records with numpy (no per-message Python), the same file as writing them one by one.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .errors import BagError
from ..cdr import float64_cdr

__all__ = ['ResultsWriter', 'RESULT_TOPICS']

#: The analyzer's output topics and their types (docs/design.md §5).
RESULT_TOPICS: dict[str, str] = {
    '/grasp_monitor/stability_index': 'std_msgs/msg/Float64',
    '/grasp_monitor/stiffness': 'std_msgs/msg/Float64MultiArray',
    '/grasp_monitor/contact_points': 'geometry_msgs/msg/PoseArray',
    '/grasp_monitor/alert': 'diagnostic_msgs/msg/DiagnosticStatus',
}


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
    ...     out.write_float64('/grasp_monitor/stability_index', stamp_ns, 1234.5)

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
        data = self._serialize(message, msgtype)
        seq = self._sequence[topic]
        self._sequence[topic] = seq + 1
        self._writer.add_message(channel, int(log_time_ns), data, int(log_time_ns), seq)
        self.message_count += 1

    def _serialize(self, message: Any, msgtype: str) -> bytes:
        if isinstance(message, (bytes, bytearray, memoryview)):
            return bytes(message)
        return bytes(self.typestore.serialize_cdr(message, msgtype))

    def _channel(self, topic: str) -> int:
        try:
            return self._channels[topic][0]
        except KeyError:
            raise BagError(self.path, 'topic not added (call add_topic first)',
                           topic=topic) from None

    def write_rows(self, log_time_ns: np.ndarray,
                   parts: Sequence[tuple[str, np.ndarray, np.ndarray | None]],
                   extra: Mapping[int, Sequence[tuple[str, Any]]] | None = None, *,
                   block: int = 8192) -> None:
        """
        Write n samples' messages: sample by sample, each part's message, then its extras.

        The file equals :meth:`write` called for every message in that order.

        Parameters
        ----------
        log_time_ns : ndarray of int, shape (n,)
            Log time of each sample's messages [ns].
        parts : sequence of (topic, rows, lengths)
            One message per sample on ``topic``: row i of ``rows`` (uint8, (n, width)) holds
            sample i's CDR bytes, its first ``lengths[i]`` bytes (``lengths`` None: all).
        extra : mapping {sample index: [(topic, message), ...]}, optional
            Messages written after sample i's parts (as :meth:`write` takes them), on topics
            that are not among ``parts``.
        block : int
            Samples encoded at a time (bounds the memory of a long call).

        """
        from .mcapwrite import message_headers

        log = np.asarray(log_time_ns, dtype=np.int64)
        n = len(log)
        extra = dict(extra or {})
        part_topics = [topic for topic, _, _ in parts]
        channels = [self._channel(topic) for topic in part_topics]
        for messages in extra.values():
            for topic, _ in messages:
                self._channel(topic)
                if topic in part_topics:
                    raise BagError(self.path, 'an extra message on a per-sample topic',
                                   topic=topic)
        for lo in range(0, n, block):
            hi = min(n, lo + block)
            rows, lens = [], []
            for (topic, data, lengths), channel in zip(parts, channels):
                data = data[lo:hi]
                size = (np.full(hi - lo, data.shape[1], np.int64) if lengths is None
                        else np.asarray(lengths[lo:hi], np.int64))
                seq = self._sequence[topic] + np.arange(hi - lo)
                self._sequence[topic] += hi - lo
                rows += [message_headers(channel, seq, log[lo:hi], size), data]
                lens += [np.full(hi - lo, 31, np.int64), size]
            self._write_block(log[lo:hi], rows, lens, channels,
                              {i - lo: extra[i] for i in sorted(extra) if lo <= i < hi})
        self.message_count += n * len(parts) + sum(len(m) for m in extra.values())

    def _write_block(self, log: np.ndarray, rows: list[np.ndarray], lens: list[np.ndarray],
                     channels: list[int], extra: dict[int, Sequence[tuple[str, Any]]]) -> None:
        """Interleave one block's rows (header, data, header, data, ...) into MCAP records."""
        from .mcapwrite import message_headers

        n, parts = len(log), len(channels)
        mat = np.concatenate(rows, axis=1)
        if all(bool(np.all(size == r.shape[1])) for r, size in zip(rows, lens)):
            flat = mat.reshape(-1)
        else:
            mask = np.concatenate([np.arange(r.shape[1]) < size[:, None]
                                   for r, size in zip(rows, lens)], axis=1)
            flat = mat[mask]
        rec_len = np.stack([lens[2 * p] + lens[2 * p + 1] for p in range(parts)],
                           axis=1).reshape(-1)
        rec_ch = np.tile(np.asarray(channels, np.int64), n)
        rec_t = np.repeat(log, parts)
        pieces: list[Any] = []
        if extra:
            row_end = np.cumsum(rec_len.reshape(n, parts).sum(axis=1))
            at, add_len, add_ch, add_t = [], [], [], []
            done = 0
            for i, messages in extra.items():
                pieces.append(flat[done:int(row_end[i])])
                done = int(row_end[i])
                for topic, message in messages:
                    channel, msgtype = self._channels[topic]
                    data = self._serialize(message, msgtype)
                    seq = self._sequence[topic]
                    self._sequence[topic] = seq + 1
                    head = message_headers(channel, np.array([seq]), log[i:i + 1], len(data))
                    pieces += [head.tobytes(), data]
                    at.append((i + 1) * parts)
                    add_len.append(31 + len(data))
                    add_ch.append(channel)
                    add_t.append(int(log[i]))
            pieces.append(flat[done:])
            rec_len = np.insert(rec_len, at, add_len)
            rec_ch = np.insert(rec_ch, at, add_ch)
            rec_t = np.insert(rec_t, at, add_t)
            records: Any = b''.join(pieces)
        else:
            records = flat
        starts = np.zeros(len(rec_len), np.int64)
        np.cumsum(rec_len[:-1], out=starts[1:])
        self._writer.add_records(records, starts, rec_ch, rec_t)

    def write_float64(self, topic: str, log_time_ns: int, value: float) -> None:
        """Write a ``std_msgs/msg/Float64`` from a float (template serializer)."""
        self.write(topic, log_time_ns, float64_cdr(value))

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
