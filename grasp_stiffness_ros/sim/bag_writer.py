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
Serialise a simulated recording as a rosbag2 bag (metadata.yaml v9 + zstd-chunked MCAP).

The messages and their order (:func:`bag_messages`), the connections (:mod:`.topics`, QoS
reliable / volatile / keep_last 10), the custom data (scenario, seed, noise) and the scenario's
``grasp_monitor.yaml`` (:mod:`.params`) beside the MCAP file. rosbags is imported when used.

rosbags' ``Writer`` makes the bag (connections, metadata.yaml), but its MCAP storage writes every
CRC as 0 ("not computed"), so a flipped byte in a chunk goes unnoticed. The ``.mcap`` is
therefore written by :class:`CrcMcapStorage`, the ``mcap`` library's writer in rosbags' storage
protocol, with the layout of rosbags' own: schemas and channels in the first chunk, zstd chunks
closed after 1 MiB, a MessageIndex per channel after each chunk, the ``rosbag2`` Metadata record
(``serialized_metadata``: the metadata.yaml content), a summary with schemas, channels,
Statistics, chunk and metadata indexes, plus the chunk CRCs, the data-section CRC (DataEnd) and
the summary CRC (Footer) that the MCAP specification defines.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .params import PARAMS_FILE, params_yaml
from .sensor import Recording
from .topics import (
    contact_topic, EVENTS_TOPIC, EXTERNAL_TOPIC, FLOAT_TYPE, normal_force_topic, POINT_TYPE,
    STRING_TYPE, topic_list, topic_types, torsion_topic, wrench_topic, WRENCH_TYPE,
)


def _time(ts: Any, ns: int) -> Any:
    """Return a builtin_interfaces/msg/Time of ``ns`` nanoseconds since the epoch."""
    return ts.types['builtin_interfaces/msg/Time'](sec=ns // 1_000_000_000,
                                                   nanosec=ns % 1_000_000_000)


def bag_messages(rec: Recording, typestore: Any) -> list[tuple[str, str, int, Any]]:
    """
    List the messages of a recording, in the order they are written.

    Parameters
    ----------
    rec : Recording
        From :func:`record`.
    typestore : rosbags.typesys.store.Typestore
        A ROS 2 Jazzy typestore.

    Returns
    -------
    list of (topic, msgtype, log_ns, message)
        Sorted by log time (ties: topic order, then generation order).

    """
    ts = typestore
    t = ts.types
    header_t, vec_t = t['std_msgs/msg/Header'], t['geometry_msgs/msg/Vector3']
    wrench_t, wstamped_t = t['geometry_msgs/msg/Wrench'], t[WRENCH_TYPE]
    point_t, pstamped_t = t['geometry_msgs/msg/Point'], t[POINT_TYPE]
    float_t, string_t = t[FLOAT_TYPE], t[STRING_TYPE]
    sc = rec.truth.scenario
    truth = rec.truth
    out: list[tuple[int, int, int, str, str, Any]] = []
    order = {name: j for j, name in enumerate(topic_list(sc))}
    start = int(truth.tick_ns[0])
    for j, ev in enumerate(rec.events):
        out.append((start, order[EVENTS_TOPIC], j, EVENTS_TOPIC, STRING_TYPE,
                    string_t(data=json.dumps(ev, sort_keys=True))))
    for k in range(sc.n_ticks):
        stamp = int(truth.tick_ns[k])
        w = truth.external_wrench[k]
        msg = wstamped_t(header=header_t(stamp=_time(ts, stamp), frame_id=sc.grasp_frame),
                         wrench=wrench_t(force=vec_t(x=float(w[0]), y=float(w[1]), z=float(w[2])),
                                         torque=vec_t(x=float(w[3]), y=float(w[4]),
                                                      z=float(w[5]))))
        out.append((stamp, order[EXTERNAL_TOPIC], k, EXTERNAL_TOPIC, WRENCH_TYPE, msg))
    index = {f.name: i for i, f in enumerate(sc.fingers)}
    for seq, r in enumerate(rec.wrenches):
        i = index[r.finger]
        w = r.wrench
        header = header_t(stamp=_time(ts, r.stamp_ns), frame_id=r.frame_id)
        msg = wstamped_t(header=header, wrench=wrench_t(force=vec_t(x=w[0], y=w[1], z=w[2]),
                                                        torque=vec_t(x=w[3], y=w[4], z=w[5])))
        topic = wrench_topic(r.finger)
        out.append((r.log_ns, order[topic], seq, topic, WRENCH_TYPE, msg))
        if not r.regular:
            continue
        spec = sc.fingers[i]
        p = float(truth.normal_force[i, r.tick])
        c = truth.geometry[i].contact_sensor if p > 0.0 else np.full(3, math.nan)
        point = pstamped_t(header=header_t(stamp=_time(ts, r.stamp_ns), frame_id=spec.frame_id),
                           point=point_t(x=float(c[0]), y=float(c[1]), z=float(c[2])))
        log = r.log_ns
        for topic, mtype, m in (
                (contact_topic(r.finger), POINT_TYPE, point),
                (normal_force_topic(r.finger), FLOAT_TYPE, float_t(data=p)),
                (torsion_topic(r.finger), FLOAT_TYPE,
                 float_t(data=float(truth.torsion[i, r.tick])))):
            out.append((log, order[topic], seq, topic, mtype, m))
    out.sort(key=lambda x: (x[0], x[1], x[2]))
    return [(topic, mtype, log, msg) for log, _, _, topic, mtype, msg in out]


def _reliable_qos() -> Any:
    """Return the offered QoS of every connection: reliable, volatile, keep_last 10."""
    from rosbags.interfaces import (
        Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime,
    )
    infinite = QosTime(sec=9223372036, nsec=854775807)
    return Qos(history=QosHistory.KEEP_LAST, depth=10, reliability=QosReliability.RELIABLE,
               durability=QosDurability.VOLATILE, deadline=infinite, lifespan=infinite,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=infinite,
               avoid_ros_namespace_conventions=False)


class CrcMcapStorage:
    """
    rosbags' MCAP storage protocol (``rosbags.rosbag2.writer.StorageWriter``) with CRCs.

    Written by ``mcap.writer.Writer(enable_crcs=True, enable_data_crcs=True)``, zstd chunks of
    1 MiB (closed, as rosbags closes them, by the first record that takes the chunk over 1 MiB),
    channel metadata ``offered_qos_profiles`` as rosbags writes it, channel id = connection id.
    """

    def __init__(self, path: Path, compression: Any) -> None:
        from mcap.writer import CompressionType, Writer
        from rosbags.rosbag2 import CompressionMode

        self.path = path / f'{path.name}.mcap'
        self._stream = self.path.open('xb')
        zstd = compression == CompressionMode.STORAGE
        self._writer = Writer(self._stream, chunk_size=1 << 20,
                              compression=CompressionType.ZSTD if zstd else CompressionType.NONE,
                              enable_crcs=True, enable_data_crcs=True)
        self._writer.start(profile='ros2', library=f'grasp_stiffness_ros.sim ({_mcap_version()})')
        self._schemas: dict[str, int] = {}

    def add_msgtype(self, connection: Any) -> None:
        """Register the schema of ``connection``'s message type (full ``ros2msg`` definition)."""
        from rosbags.interfaces import MessageDefinitionFormat

        encoding = ('ros2msg' if connection.msgdef.format == MessageDefinitionFormat.MSG
                    else 'ros2idl')
        self._schemas[connection.msgtype] = self._writer.register_schema(
            name=connection.msgtype, encoding=encoding, data=connection.msgdef.data.encode())

    def add_connection(self, connection: Any, offered_qos_profiles: str) -> None:
        """Register ``connection`` as a channel (its id must be the next channel id)."""
        channel = self._writer.register_channel(
            topic=connection.topic, message_encoding=connection.ext.serialization_format,
            schema_id=self._schemas[connection.msgtype],
            metadata={'offered_qos_profiles': offered_qos_profiles})
        if channel != connection.id:
            raise RuntimeError(f'channel id {channel} != connection id {connection.id}')

    def write(self, connection: Any, timestamp: int, data: bytes | memoryview) -> None:
        """Write one message (log time = publish time = ``timestamp``, sequence 0)."""
        self._writer.add_message(connection.id, timestamp, bytes(data), timestamp)

    def close(self, version: int, metadata: str) -> None:
        """Write the ``rosbag2`` metadata record, the summary and the footer; close the file."""
        self._writer.add_metadata('rosbag2', {'serialized_metadata': metadata})
        self._writer.finish()
        self._stream.close()

    def abort(self) -> None:
        """Close without summary and footer."""
        self._stream.close()


def _mcap_version() -> str:
    from importlib.metadata import version
    return f'mcap {version("mcap")}'


def write_bag(rec: Recording, out_dir: str | Path) -> Path:
    """
    Write a recording as a rosbag2 directory (metadata.yaml v9 + zstd-chunked MCAP with CRCs).

    Parameters
    ----------
    rec : Recording
        From :func:`record`.
    out_dir : str or Path
        Must not exist.

    Returns
    -------
    Path
        The bag directory; it also holds the scenario's ``grasp_monitor.yaml``.

    """
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores

    class _CrcWriter(Writer):
        """rosbags' rosbag2 writer with :class:`CrcMcapStorage` as its MCAP storage."""

        STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: CrcMcapStorage}

    out = Path(out_dir)
    ts = get_typestore(Stores.ROS2_JAZZY)
    sc = rec.truth.scenario
    qos = _reliable_qos()
    types = topic_types(sc)
    messages = bag_messages(rec, ts)
    writer = _CrcWriter(out, version=9, storage_plugin=StoragePlugin.MCAP)
    # STORAGE mode = MCAP chunk compression (zstd); metadata.yaml then declares no rosbag2
    # file/message compression, as `ros2 bag record --storage mcap` with chunk compression.
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.set_custom_data('grasp_stiffness_ros.scenario', sc.name)
    writer.set_custom_data('grasp_stiffness_ros.seed', str(rec.seed))
    writer.set_custom_data('grasp_stiffness_ros.noise', 'true' if rec.noise else 'false')
    with writer:
        conns = {topic: writer.add_connection(topic, types[topic], typestore=ts,
                                              offered_qos_profiles=[qos])
                 for topic in topic_list(sc)}
        for topic, mtype, log_ns, msg in messages:
            writer.write(conns[topic], log_ns, ts.serialize_cdr(msg, mtype))
    (out / PARAMS_FILE).write_text(params_yaml(sc), encoding='utf-8')
    return out
