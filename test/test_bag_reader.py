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
Tests of grasp_stiffness_ros.bag.reader and .mcapread on bags written by rosbags, mcap, mcap_ros2.

Every expected value comes from the messages the test wrote, and the fast path is also compared
array for array with the rosbags path.
"""
from __future__ import annotations

import struct
import threading

from grasp_stiffness_ros.bag import mcapread
from grasp_stiffness_ros.bag.errors import BagError, BagTopicError, BagTruncatedError
from grasp_stiffness_ros.bag.reader import BagSource, read_wrenches
import numpy as np
import pytest

rosbags_typesys = pytest.importorskip('rosbags.typesys')
rosbag2 = pytest.importorskip('rosbags.rosbag2')
pytest.importorskip('mcap')
from rosbags.highlevel import AnyReader, AnyReaderError  # noqa: E402, I100

TS = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
T = TS.types
WS = 'geometry_msgs/msg/WrenchStamped'
TOPICS = ('/f1/wrench', '/f2/wrench', '/f3/wrench')
FRAMES = {'/f1/wrench': ['', 'a', 'abc'], '/f2/wrench': ['abcdefg', 'abcdefgh'],
          '/f3/wrench': ['x' * 50]}
T0 = 1_700_000_000_000_000_000


def wrench_msg(stamp_ns, frame, values):
    vec = T['geometry_msgs/msg/Vector3']
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return T[WS](T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](sec, nsec), frame),
                 T['geometry_msgs/msg/Wrench'](vec(*values[:3]), vec(*values[3:])))


def big_endian_raw(stamp_ns, frame, values):
    """Build a CDR_BE WrenchStamped by hand from the CDR rules (not by a serializer)."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    text = frame.encode() + b'\x00'
    body = struct.pack('>iII', sec, nsec, len(text)) + text
    body += b'\x00' * ((-len(body)) % 8) + struct.pack('>6d', *values)
    return b'\x00\x00\x00\x00' + body


def make_messages(count=1500, seed=0, ties=True, shuffle_block=False):
    """
    Make a list of (topic, log_ns, raw, (stamp_ns, frame, values)) in writing order.

    Frame ids of length 0, 1, 3, 7, 8 and 50, both endiannesses, equal log times across topics
    (ties) and, optionally, blocks written out of log-time order.
    """
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        for k, topic in enumerate(TOPICS):
            log_ns = T0 + i * 1_000_000 + (0 if ties else k * 1000)
            stamp = log_ns - int(rng.integers(0, 500_000))
            frame = FRAMES[topic][i % len(FRAMES[topic])]
            values = rng.normal(size=6).tolist()
            if (i + k) % 5 == 0:
                raw = big_endian_raw(stamp, frame, values)
            else:
                raw = bytes(TS.serialize_cdr(wrench_msg(stamp, frame, values), WS,
                                             little_endian=bool((i + k) % 2)))
            out.append((topic, log_ns, raw, (stamp, frame, values)))
    if shuffle_block:   # reverse blocks of 7 so that log times go backwards inside chunks
        out = [m for j in range(0, len(out), 7) for m in reversed(out[j:j + 7])]
    return out


def write_rosbags(path, messages, storage='mcap', zstd=False, extra=()):
    plugin = rosbag2.StoragePlugin.MCAP if storage == 'mcap' else rosbag2.StoragePlugin.SQLITE3
    writer = rosbag2.Writer(path, version=9, storage_plugin=plugin)
    if zstd:
        writer.set_compression(rosbag2.CompressionMode.STORAGE, rosbag2.CompressionFormat.ZSTD)
    with writer:
        conns = {t: writer.add_connection(t, WS, typestore=TS) for t in TOPICS}
        for topic, msgtype in extra:
            conns[topic] = writer.add_connection(topic, msgtype, typestore=TS)
        for topic, log_ns, raw, _ in messages:
            writer.write(conns[topic], log_ns, raw)
    return path


def write_mcap(path, messages, compression='zstd', index=True, crc=True, chunk_size=1 << 20):
    """Write a bare .mcap with the mcap library (schema = full msgdef), raw CDR payloads."""
    from mcap.writer import CompressionType, IndexType, Writer
    kinds = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
             '': CompressionType.NONE}
    msgdef, _ = TS.generate_msgdef(WS, ros_version=2)
    with open(path, 'wb') as fobj:
        writer = Writer(fobj, chunk_size=chunk_size, compression=kinds[compression],
                        index_types=IndexType.ALL if index else IndexType.NONE,
                        enable_crcs=crc)
        writer.start(profile='ros2', library='test')
        schema = writer.register_schema(WS, 'ros2msg', msgdef.encode())
        channels = {t: writer.register_channel(t, 'cdr', schema) for t in TOPICS}
        for seq, (topic, log_ns, raw, _) in enumerate(messages):
            writer.add_message(channels[topic], log_ns, raw, log_ns, seq)
        writer.finish()
    return path


def write_mcap_ros2(path, messages):
    """Write a bare .mcap with mcap_ros2 (its own CDR encoder), little-endian messages."""
    from mcap_ros2.writer import Writer
    msgdef, _ = TS.generate_msgdef(WS, ros_version=2)
    with open(path, 'wb') as fobj:
        writer = Writer(fobj)
        schema = writer.register_msgdef(WS, msgdef)
        for seq, (topic, log_ns, _, (stamp, frame, values)) in enumerate(messages):
            sec, nsec = divmod(stamp, 1_000_000_000)
            msg = {'header': {'stamp': {'sec': sec, 'nanosec': nsec}, 'frame_id': frame},
                   'wrench': {'force': dict(zip('xyz', values[:3])),
                              'torque': dict(zip('xyz', values[3:]))}}
            writer.write_message(topic, schema, msg, log_time=log_ns, publish_time=log_ns,
                                 sequence=seq)
        writer.finish()
    return path


def expected_records(messages, lo=None, hi=None):
    """Per topic (stamps, logs, frames, wrench) in log-time order, ties in writing order."""
    kept = [(m, j) for j, m in enumerate(messages)
            if (lo is None or m[1] >= lo) and (hi is None or m[1] <= hi)]
    kept.sort(key=lambda x: (x[0][1], x[1]))
    out = {}
    for topic in TOPICS:
        rows = [m for m, _ in kept if m[0] == topic]
        out[topic] = ([r[3][0] for r in rows], [r[1] for r in rows], [r[3][1] for r in rows],
                      [r[3][2] for r in rows])
    order = [TOPICS.index(m[0]) for m, _ in kept]
    return out, order


def assert_matches(records, messages, lo=None, hi=None):
    want, order = expected_records(messages, lo, hi)
    for topic in TOPICS:
        got = records[topic]
        stamps, logs, frames, values = want[topic]
        assert got.stamp_ns.dtype == np.int64 and got.log_ns.dtype == np.int64
        assert got.stamp_ns.tolist() == stamps
        assert got.log_ns.tolist() == logs
        assert got.frame_id_list() == frames
        assert got.wrench.shape == (len(stamps), 6)
        assert got.wrench.tolist() == values
    assert records.order_topic.tolist() == order
    # order_index walks every topic's arrays 0, 1, 2, ... in recorded order
    for k, topic in enumerate(TOPICS):
        assert records.order_index[records.order_topic == k].tolist() == list(
            range(len(want[topic][0])))


def assert_same(a, b):
    assert a.topic_names == b.topic_names
    for topic in a.topic_names:
        x, y = a[topic], b[topic]
        for name in ('stamp_ns', 'log_ns', 'wrench', 'frame_index'):
            assert np.array_equal(getattr(x, name), getattr(y, name)), (topic, name)
        assert x.frame_ids == y.frame_ids
    assert np.array_equal(a.order_topic, b.order_topic)
    assert np.array_equal(a.order_index, b.order_index)


# -- happy paths ----------------------------------------------------------------------------
@pytest.mark.parametrize('zstd', [False, True])
def test_rosbags_mcap_directory_fast_equals_rosbags_and_truth(tmp_path, zstd):
    messages = make_messages(count=4000)     # > 1 MiB: several chunks
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=zstd)
    fast = read_wrenches(bag, TOPICS)
    slow = read_wrenches(bag, TOPICS, engine='rosbags')
    assert fast.engine == 'fast' and slow.engine == 'rosbags'
    assert fast.fallback_decoded == 0
    assert_matches(fast, messages)
    assert_same(fast, slow)
    assert len(fast) == len(messages)
    with BagSource(bag) as source:
        assert len(source.mcap_files()[0].chunks) > 1


def test_out_of_order_log_times_are_sorted_stably(tmp_path):
    messages = make_messages(count=600, shuffle_block=True)
    bag = write_rosbags(tmp_path / 'bag', messages)
    fast = read_wrenches(bag, TOPICS)
    assert_matches(fast, messages)
    assert_same(fast, read_wrenches(bag, TOPICS, engine='rosbags'))


def test_bare_mcap_written_by_mcap_ros2(tmp_path):
    messages = make_messages(count=500)
    path = write_mcap_ros2(tmp_path / 'ros2.mcap', messages)
    fast = read_wrenches(path, TOPICS)
    assert_matches(fast, messages)
    assert_same(fast, read_wrenches(path, TOPICS, engine='rosbags'))


@pytest.mark.parametrize('compression,index', [('lz4', True), ('', False), ('zstd', False)])
def test_mcap_library_files_with_and_without_message_index(tmp_path, compression, index):
    messages = make_messages(count=800)
    path = write_mcap(tmp_path / 'x.mcap', messages, compression=compression, index=index,
                      chunk_size=50_000)
    fast = read_wrenches(path, TOPICS)
    assert_matches(fast, messages)
    assert_same(fast, read_wrenches(path, TOPICS, engine='rosbags'))


def test_the_mcap_inside_a_directory_opens_bare(tmp_path):
    messages = make_messages(count=300)
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=True)
    assert_matches(read_wrenches(bag / 'bag.mcap', TOPICS), messages)


def test_sqlite_bag_goes_through_rosbags(tmp_path):
    messages = make_messages(count=300, ties=False)
    bag = write_rosbags(tmp_path / 'bag', messages, storage='sqlite3')
    records = read_wrenches(bag, TOPICS)
    assert records.engine == 'rosbags'
    assert_matches(records, messages)
    with pytest.raises(BagError, match='fast path'):
        read_wrenches(bag, TOPICS, engine='fast')


def test_bag_without_message_definitions_reads_with_the_jazzy_types(tmp_path):
    # An older rosbag2 sqlite3 bag carries no definitions: rosbags needs a default typestore,
    # which BagSource builds only then (it costs ~0.3 s that a bag with definitions skips).
    import sqlite3
    messages = make_messages(count=300, ties=False)
    bag = write_rosbags(tmp_path / 'bag', messages, storage='sqlite3')
    with sqlite3.connect(next(bag.glob('*.db3'))) as db:
        db.execute('DELETE FROM message_definitions')
    with pytest.raises(AnyReaderError, match='no type definitions'):
        with AnyReader([bag]):
            pass
    records = read_wrenches(bag, TOPICS)
    assert records.engine == 'rosbags'
    assert_matches(records, messages)


def test_time_range_is_inclusive_in_ns_and_relative_in_s(tmp_path):
    messages = make_messages(count=400)
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=True)
    lo, hi = T0 + 100 * 1_000_000, T0 + 250 * 1_000_000
    records = read_wrenches(bag, TOPICS, start_ns=lo, end_ns=hi)
    assert_matches(records, messages, lo, hi)
    assert records['/f1/wrench'].log_ns[[0, -1]].tolist() == [lo, hi]
    again = read_wrenches(bag, TOPICS, start_s=0.1, end_s=0.25)
    assert_same(records, again)
    assert_same(records, read_wrenches(bag, TOPICS, start_ns=lo, end_ns=hi, engine='rosbags'))
    with pytest.raises(ValueError):
        read_wrenches(bag, TOPICS, start_ns=lo, start_s=0.1)


def test_subset_of_topics_and_other_types_in_the_bag(tmp_path):
    messages = make_messages(count=200)
    bag = write_rosbags(tmp_path / 'bag', messages,
                        extra=[('/chatter', 'std_msgs/msg/String')])
    records = read_wrenches(bag, ['/f2/wrench'])
    assert records.topic_names == ('/f2/wrench',)
    assert records['/f2/wrench'].stamp_ns.tolist() == expected_records(messages)[0][
        '/f2/wrench'][0]
    assert set(records.order_topic.tolist()) == {0}


def test_fallback_to_rosbags_for_rows_the_decoder_refuses(tmp_path, monkeypatch):
    """Rows the vectorised decoder marks undecodable are decoded by rosbags, same result."""
    messages = make_messages(count=300)
    bag = write_rosbags(tmp_path / 'bag', messages)
    real = mcapread.decode_wrench_stamped

    def refuse_every_third(buffer, offsets, lengths):
        batch = real(buffer, offsets, lengths)
        batch.ok[::3] = False
        batch.frame_index[::3] = -1
        batch.wrench[::3] = 0.0
        return batch

    monkeypatch.setattr(mcapread, 'decode_wrench_stamped', refuse_every_third)
    records = read_wrenches(bag, TOPICS)
    assert records.fallback_decoded > len(messages) // 4
    assert_matches(records, messages)


def test_bag_source_metadata_and_raw_iteration(tmp_path):
    from rosbags.highlevel import AnyReader
    messages = make_messages(count=300, shuffle_block=True)
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=True)
    with BagSource(bag) as source:
        assert source.topics == {t: WS for t in TOPICS}
        assert source.message_count('/f2/wrench') == 300
        assert source.start_ns == min(m[1] for m in messages)
        assert source.end_ns == max(m[1] for m in messages)
        got = list(source.iter_raw(['/f3/wrench', '/f1/wrench']))
        ranged = list(source.iter_raw(start_ns=T0 + 10_000_000, end_ns=T0 + 20_000_000))
        msg = source.deserialize(got[0][2], WS)
    with AnyReader([bag], default_typestore=TS) as reference:
        conns = [c for c in reference.connections if c.topic in ('/f1/wrench', '/f3/wrench')]
        want = [(c.topic, t, bytes(raw)) for c, t, raw in reference.messages(connections=conns)]
    assert got == want
    assert {m[1] for m in ranged} == set(range(T0 + 10_000_000, T0 + 20_000_001, 1_000_000))
    assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == next(
        m[3][0] for m in messages if m[2] == got[0][2])


# -- errors ---------------------------------------------------------------------------------
def test_missing_topic_names_it_and_lists_the_bag(tmp_path):
    bag = write_rosbags(tmp_path / 'bag', make_messages(count=10),
                        extra=[('/chatter', 'std_msgs/msg/String')])
    with pytest.raises(BagTopicError) as info:
        read_wrenches(bag, ['/f1/wrench', '/f9/wrench'])
    text = str(info.value)
    assert info.value.topic == '/f9/wrench' and '/f9/wrench' in text
    assert '/f1/wrench (geometry_msgs/msg/WrenchStamped)' in text
    assert '/chatter (std_msgs/msg/String)' in text
    assert str(bag) in text


def test_wrong_type_names_both_types(tmp_path):
    bag = write_rosbags(tmp_path / 'bag', make_messages(count=10),
                        extra=[('/chatter', 'std_msgs/msg/String')])
    with pytest.raises(BagTopicError, match='/chatter.*has type std_msgs/msg/String, '
                                            'expected geometry_msgs/msg/WrenchStamped'):
        read_wrenches(bag, ['/chatter'])


def test_not_a_bag(tmp_path):
    with pytest.raises(BagError, match='no such bag'):
        read_wrenches(tmp_path / 'nothing', TOPICS)
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'hello world, not an mcap file')
    with pytest.raises(BagError):
        read_wrenches(junk, TOPICS)
    other = tmp_path / 'x.bin'
    other.write_bytes(b'')
    with pytest.raises(BagError, match='unrecognised'):
        BagSource(other)


def _check_partial(err, full):
    """Check that the partial records are a non-empty proper prefix of the full read."""
    partial = err.partial
    assert 0 < len(partial) < len(full)
    for topic in TOPICS:
        n = len(partial[topic])
        assert n > 0
        for name in ('stamp_ns', 'log_ns', 'wrench'):
            assert np.array_equal(getattr(partial[topic], name), getattr(full[topic], name)[:n])
        assert partial[topic].frame_id_list() == full[topic].frame_id_list()[:n]


@pytest.mark.parametrize('zstd', [False, True])
def test_truncated_mcap_keeps_what_came_before(tmp_path, zstd):
    messages = make_messages(count=6000)
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=zstd)
    full = read_wrenches(bag, TOPICS)
    path = bag / 'bag.mcap'
    data = path.read_bytes()
    path.write_bytes(data[:int(len(data) * 0.6)])
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(bag, TOPICS)
    err = info.value
    assert 'byte offset' in err.where and 'truncated' in str(err)
    assert err.path == path
    _check_partial(err, full)
    with BagSource(bag) as source:        # rosbags refuses the file; the scanner does not
        assert source.damaged is not None
        assert source.topics == {t: WS for t in TOPICS}
        count = 0
        with pytest.raises(BagTruncatedError):
            for _ in source.iter_raw():
                count += 1
        assert count == len(err.partial)


def test_corrupt_chunk_with_crc_is_located(tmp_path):
    messages = make_messages(count=3000)
    path = write_mcap(tmp_path / 'crc.mcap', messages, chunk_size=100_000)
    full = read_wrenches(path, TOPICS)
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid:mid + 16] = bytes(b ^ 0x5A for b in data[mid:mid + 16])
    path.write_bytes(bytes(data))
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(path, TOPICS)
    err = info.value
    assert err.where.startswith('chunk at byte offset ')
    offset = int(err.where.split()[-1])
    assert offset < mid and data[offset] == 0x06          # it names the chunk record
    assert 'CRC' in str(err) or 'decompression' in str(err)
    _check_partial(err, full)
    # Later chunks were being decompressed ahead: that thread is gone before the file closes.
    assert not [t for t in threading.enumerate() if t.name.startswith('mcap_decompress')]


def test_corrupt_zstd_chunk_from_rosbags(tmp_path):
    messages = make_messages(count=6000)
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=True)
    full = read_wrenches(bag, TOPICS)
    path = bag / 'bag.mcap'
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid:mid + 64] = bytes(b ^ 0xFF for b in data[mid:mid + 64])
    path.write_bytes(bytes(data))
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(bag, TOPICS)
    # rosbags' zstd frames carry no checksum and its chunks no CRC: the damage shows either as
    # a decompression error or as a record or message that no longer decodes, in that chunk.
    assert 'chunk at byte offset ' in info.value.where
    _check_partial(info.value, full)


def _with_bad_message(bad_at):
    messages = make_messages(count=100)
    topic, log_ns, raw, meta = messages[3 * bad_at + 1]        # /f2/wrench message bad_at
    assert topic == '/f2/wrench'
    messages[3 * bad_at + 1] = (topic, log_ns, raw[:12] + b'\xff\xff\x00\x00' + raw[16:], meta)
    return messages


def test_undecodable_message_in_a_crc_checked_chunk_keeps_what_precedes(tmp_path):
    bad_at = 40
    path = write_mcap(tmp_path / 'bad.mcap', _with_bad_message(bad_at))
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(path, TOPICS)
    err = info.value
    assert err.topic == '/f2/wrench'
    assert err.where.startswith(f'message {bad_at} of /f2/wrench (chunk at byte offset ')
    assert len(err.partial['/f2/wrench']) == bad_at
    assert len(err.partial['/f1/wrench']) == bad_at + 1
    with pytest.raises(BagTruncatedError, match=f'message {bad_at} of /f2/wrench'):
        read_wrenches(path, TOPICS, engine='rosbags')


def test_undecodable_message_in_a_chunk_without_crc_drops_the_chunk(tmp_path):
    """Drop the whole chunk: rosbags writes no CRC, so what decodes there may be damaged."""
    bad_at = 40
    bag = write_rosbags(tmp_path / 'bag', _with_bad_message(bad_at))
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(bag, TOPICS)
    err = info.value
    assert err.where.startswith(f'message {bad_at} of /f2/wrench (chunk at byte offset ')
    assert 'no CRC' in str(err)
    assert len(err.partial) == 0          # one chunk only, and it is not kept
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(bag, TOPICS, engine='rosbags')
    assert len(info.value.partial['/f2/wrench']) == bad_at     # rosbags: up to the message


def test_progress_reaches_the_total(tmp_path):
    messages = make_messages(count=3000)
    bag = write_rosbags(tmp_path / 'bag', messages, zstd=True)
    for engine in ('fast', 'rosbags'):
        calls = []
        read_wrenches(bag, TOPICS, engine=engine, progress=lambda d, t: calls.append((d, t)))
        assert calls and calls[-1][0] == calls[-1][1] > 0
        assert [d for d, _ in calls] == sorted(d for d, _ in calls)
