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
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from .errors import BagError
from ..cdr import float64_cdr

__all__ = ['ResultsWriter', 'RESULT_TOPICS']

#: The analyzer's output topics and their types (DESIGN.md §5).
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
