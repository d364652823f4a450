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
"""Tests of results.mcap writing: read back with rosbags, mcap_ros2 and our own reader."""
from __future__ import annotations

from grasp_stiffness_ros.bag.errors import BagError
from grasp_stiffness_ros.bag.reader import BagSource
from grasp_stiffness_ros.bag.results import RESULT_TOPICS, ResultsWriter
from grasp_stiffness_ros.cdr import float64_cdr, pose_array_cdr, stiffness_cdr
import numpy as np
import pytest

rosbags_typesys = pytest.importorskip('rosbags.typesys')
pytest.importorskip('mcap_ros2')
TS = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
T = TS.types
T0 = 1_700_000_000_000_000_000


def write_sample_file(path, samples=300):
    status = T['diagnostic_msgs/msg/DiagnosticStatus']
    keyvalue = T['diagnostic_msgs/msg/KeyValue']
    pos = np.array([[0, 0.05, 0], [0.04, -0.02, 0], [-0.04, -0.02, 0]])
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
    with ResultsWriter(path, chunk_size=8192) as out:
        out.add_result_topics()
        for i in range(samples):
            stamp = T0 + i * 1_000_000
            out.write_float64('/grasp_monitor/stability_index', stamp, 1000.0 + i)
            out.write('/grasp_monitor/stiffness', stamp, stiffness_cdr(np.eye(6) * i))
            out.write('/grasp_monitor/contact_points', stamp,
                      pose_array_cdr(stamp, 'object', pos, quat))
            if i % 100 == 0:      # a message object, serialized by the writer
                out.write('/grasp_monitor/alert', stamp, status(
                    level=1, name='grasp', message=f'unstable {i}', hardware_id='',
                    values=[keyvalue(key='alerts', value='unstable')]))
        assert out.message_count == samples * 3 + (samples + 99) // 100
    return path


def test_read_back_with_rosbags_anyreader(tmp_path):
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    path = write_sample_file(tmp_path / 'results.mcap')
    with AnyReader([Path(path)], default_typestore=TS) as reader:
        topics = {name: (info.msgtype, info.msgcount) for name, info in reader.topics.items()}
        assert topics == {
            '/grasp_monitor/stability_index': ('std_msgs/msg/Float64', 300),
            '/grasp_monitor/stiffness': ('std_msgs/msg/Float64MultiArray', 300),
            '/grasp_monitor/contact_points': ('geometry_msgs/msg/PoseArray', 300),
            '/grasp_monitor/alert': ('diagnostic_msgs/msg/DiagnosticStatus', 3)}
        assert reader.start_time == T0 and reader.end_time == T0 + 299 * 1_000_000 + 1
        index = []
        for conn, log_ns, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic.endswith('stability_index'):
                index.append((log_ns, msg.data))
            elif conn.topic.endswith('stiffness') and log_ns == T0 + 7 * 1_000_000:
                assert msg.data.reshape(6, 6).tolist() == (np.eye(6) * 7).tolist()
                assert [d.label for d in msg.layout.dim] == ['row', 'col']
            elif conn.topic.endswith('contact_points') and log_ns == T0:
                assert msg.header.frame_id == 'object' and len(msg.poses) == 3
                assert msg.poses[1].position.x == 0.04
            elif conn.topic.endswith('alert'):
                assert msg.values[0].key == 'alerts'
        assert index == [(T0 + i * 1_000_000, 1000.0 + i) for i in range(300)]
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
        assert qos['/grasp_monitor/alert'].durability.name == 'TRANSIENT_LOCAL'
        assert qos['/grasp_monitor/stiffness'].reliability.name == 'RELIABLE'


def test_read_back_with_mcap_ros2_decoder_and_crc_check(tmp_path):
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader
    from mcap_ros2.decoder import DecoderFactory
    path = write_sample_file(tmp_path / 'results.mcap')
    with open(path, 'rb') as fobj:
        reader = make_reader(fobj, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert reader.get_header().profile == 'ros2'
        assert summary.statistics.message_count == 903
        assert all(c.compression == 'zstd' for c in summary.chunk_indexes)
        assert len(summary.chunk_indexes) > 1
        schemas = {s.name: s for s in summary.schemas.values()}
        assert schemas['std_msgs/msg/Float64MultiArray'].encoding == 'ros2msg'
        assert b'MSG: std_msgs/MultiArrayDimension' in schemas[
            'std_msgs/msg/Float64MultiArray'].data
        alerts = [(m.log_time, d.message) for _, c, m, d in reader.iter_decoded_messages(
            topics=['/grasp_monitor/alert'])]
        assert alerts == [(T0 + i * 1_000_000, f'unstable {i}') for i in (0, 100, 200)]
        values = [d.data for _, _, _, d in reader.iter_decoded_messages(
            topics=['/grasp_monitor/stability_index'], log_time_order=True)]
        assert values == [1000.0 + i for i in range(300)]
    with open(path, 'rb') as fobj:
        records = list(StreamReader(fobj, validate_crcs=True).records)
    assert type(records[-1]).__name__ == 'Footer'


def test_our_reader_opens_it_too(tmp_path):
    path = write_sample_file(tmp_path / 'results.mcap', samples=50)
    with BagSource(path) as source:
        assert source.topics == RESULT_TOPICS
        raw = list(source.iter_raw(['/grasp_monitor/stability_index']))
        assert [source.deserialize(r[2], 'std_msgs/msg/Float64').data for r in raw] == [
            1000.0 + i for i in range(50)]


def test_errors_name_file_and_topic(tmp_path):
    with ResultsWriter(tmp_path / 'r.mcap') as out:
        with pytest.raises(BagError, match='/nope.*add_topic'):
            out.write('/nope', 0, float64_cdr(1.0))
        with pytest.raises(BagError, match='unknown message type'):
            out.add_topic('/x', 'no_msgs/msg/Nothing')
        out.add_topic('/a', 'std_msgs/msg/Float64')
        with pytest.raises(BagError, match='already added'):
            out.add_topic('/a', 'std_msgs/msg/String')
    with pytest.raises(BagError, match='cannot write'):
        ResultsWriter(tmp_path / 'missing_dir' / 'r.mcap')


def test_write_rows_is_the_same_file_as_writing_one_by_one(tmp_path):
    """Rows of CDR (variable lengths, extras after some samples) against write() per message."""
    from grasp_stiffness_ros.cdr import float64_cdr_many, pose_array_cdr_many
    rng = np.random.default_rng(7)
    n = 700
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    values = rng.standard_normal(n)
    poses = rng.standard_normal((n, 3, 7))
    counts = rng.integers(0, 4, n)
    status = T['diagnostic_msgs/msg/DiagnosticStatus']
    alerts = {0: 'first', 5: 'a', 6: 'b', 333: 'c', n - 1: 'last'}
    for chunk_size in (4096, 1 << 20):
        with ResultsWriter(tmp_path / 'one.mcap', chunk_size=chunk_size) as out:
            out.add_result_topics()
            for i in range(n):
                t = int(stamps[i])
                out.write_float64('/grasp_monitor/stability_index', t, values[i])
                out.write('/grasp_monitor/contact_points', t, pose_array_cdr(
                    t, 'object', poses[i, :counts[i], :3], poses[i, :counts[i], 3:]))
                if i in alerts:
                    out.write('/grasp_monitor/alert', t, status(
                        level=1, name='g', message=alerts[i], hardware_id='', values=[]))
            count = out.message_count
        with ResultsWriter(tmp_path / 'rows.mcap', chunk_size=chunk_size) as out:
            out.add_result_topics()
            extra = {i: [('/grasp_monitor/alert',
                          status(level=1, name='g', message=m, hardware_id='', values=[]))]
                     for i, m in alerts.items()}
            for lo, hi in ((0, 1), (1, 250), (250, 251), (251, n)):   # in several calls
                out.write_rows(stamps[lo:hi], [
                    ('/grasp_monitor/stability_index', float64_cdr_many(values[lo:hi]), None),
                    ('/grasp_monitor/contact_points',
                     *pose_array_cdr_many(stamps[lo:hi], 'object', poses[lo:hi],
                                          counts[lo:hi]))],
                    {i - lo: m for i, m in extra.items() if lo <= i < hi}, block=100)
            assert out.message_count == count
        assert (tmp_path / 'rows.mcap').read_bytes() == (tmp_path / 'one.mcap').read_bytes()
    with ResultsWriter(tmp_path / 'bad.mcap') as out:
        out.add_result_topics()
        with pytest.raises(BagError, match='per-sample topic'):
            rows = [('/grasp_monitor/alert', float64_cdr_many([1, 2]), None)]
            out.write_rows(stamps[:2], rows, {0: [('/grasp_monitor/alert', float64_cdr(1.0))]})
