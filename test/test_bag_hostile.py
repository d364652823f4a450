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
Regression tests of the hostile bags of issue #14, one per reproduced case, and at the CLI.

Decompression bombs stay bounded (tracemalloc peak), malformed fields are BagErrors naming the
file and the offset, complete chunks before a cut index are kept, a read that finds nothing is
an error, chunk CRCs are verified on every path. The bags are built by hand
(:mod:`bag_craft`) or cut from the bundled ``three_finger_hold``.
"""
from __future__ import annotations

import json
from pathlib import Path
import shutil
import struct
import subprocess
import sys
import tracemalloc

from bag_craft import (build_mcap, channel_record, chunk_record, header_record, MAGIC,
                       message_index_record, message_record, records_of, schema_record,
                       T0, tail_records, TOPICS, with_bomb, wrench_cdr)
from grasp_stiffness_ros.bag.decompress import MAX_CHUNK_BYTES
from grasp_stiffness_ros.bag.errors import (BagEmptyError, BagError, BagTopicError,
                                            BagTruncatedError)
from grasp_stiffness_ros.bag.reader import BagSource, iter_wrench_windows, read_wrenches
import pytest

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / 'bags' / 'three_finger_hold'
#: Peak of the memory traced while reading one bomb [bytes] (its chunk declares at most 1 MiB).
BOMB_PEAK = 40 * 2**20


def _peak_of(fn):
    tracemalloc.start()
    try:
        fn()
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return peak


def _kept(err):
    return sum(len(err.partial[t]) for t in err.partial.topic_names)


def _bundled_copy(tmp_path):
    bag = tmp_path / 'bag'
    shutil.copytree(BUNDLED, bag)
    return bag, bag / 'three_finger_hold.mcap'


# -- item 3: decompression bombs ------------------------------------------------------------
@pytest.mark.parametrize('kind,declared,content_size', [
    ('lz4', 1 << 20, True),            # the issue: 1 MiB declared, 1 GiB real (3.2 GB RSS)
    ('zstd', 2**62, True),             # the issue: frame content size 1 GiB, chunk 2**62
    ('zstd', MAX_CHUNK_BYTES, True),   # under the cap, the frame says more: refused unread
    ('zstd', 1 << 20, False),          # no content size in the frame: stopped at 1 MiB + 1
])
def test_decompression_bombs_stay_bounded(tmp_path, kind, declared, content_size):
    crafted = build_mcap(chunks=2, per_chunk=30)
    path = tmp_path / 'bomb.mcap'
    path.write_bytes(with_bomb(crafted, 2, kind, declared, 1 << 30, content_size))
    bomb_at = crafted.chunks[-1][2]
    for engine in ('auto', 'rosbags'):
        errors = []

        def read():
            try:
                read_wrenches(path, TOPICS, engine=engine)
            except BagError as err:
                errors.append(err)
        assert _peak_of(read) < BOMB_PEAK
        (err,) = errors
        assert isinstance(err, BagTruncatedError)
        assert err.file == path and err.offset == bomb_at
        assert f'chunk at byte offset {bomb_at}' in str(err)
        assert _kept(err) == 60 if engine == 'auto' else _kept(err) >= 0


def test_declaration_above_the_cap_is_refused_unread(tmp_path):
    crafted = build_mcap(chunks=1, per_chunk=3, compression='')
    (offset, _, _), = crafted.chunks
    data = bytearray(crafted.data)
    struct.pack_into('<Q', data, offset + 9 + 16, MAX_CHUNK_BYTES + 1)
    path = tmp_path / 'big.mcap'
    path.write_bytes(bytes(data))
    with pytest.raises(BagTruncatedError, match='refused unread') as info:
        read_wrenches(path, TOPICS)
    assert info.value.offset == offset


# -- item 4: malformed fields are BagErrors with file and offset ---------------------------
@pytest.mark.parametrize('text,match', [
    (b'rosbag2_bagfile_information:\n  storage_identifier: mcap\xff\xfe\n', 'byte offset 55'),
    (b'[1, 2, 3]\n', 'rosbag2_bagfile_information'),
    (b'rosbag2_bagfile_information: {storage_identifier: mcap}\n', 'relative_file_paths'),
    (b'rosbag2_bagfile_information: {storage_identifier: 7, relative_file_paths: [a]}\n',
     'storage_identifier'),
    (b'rosbag2_bagfile_information: {storage_identifier: mcap, relative_file_paths: [1]}\n',
     'relative_file_paths'),
    (b'rosbag2_bagfile_information: {storage_identifier: mcap, relative_file_paths: [a],'
     b' compression_mode: [x]}\n', 'compression_mode'),
    (b'rosbag2_bagfile_information: [\n', 'not valid YAML'),
    (b'{' * 5000 + b'}' * 5000, 'metadata'),
])
def test_malformed_metadata_yaml_is_named(tmp_path, text, match):
    bag, _ = _bundled_copy(tmp_path)
    (bag / 'metadata.yaml').write_bytes(text)
    with pytest.raises(BagError, match=match) as info:
        read_wrenches(bag, TOPICS)
    assert info.value.file == bag / 'metadata.yaml'
    if b'\xff' in text:
        assert info.value.offset == text.index(b'\xff')


def _bag_with_log_time(log_time, index):
    out = bytearray(MAGIC + header_record() + schema_record())
    for cid, topic in enumerate(TOPICS, 1):
        out += channel_record(cid, topic)
    body, entries = bytearray(), []
    for k in range(9):
        t = T0 + k if k != 6 else log_time
        entries.append((t, len(body)))
        body += message_record(k % 3 + 1, t, wrench_cdr(T0, 'f', [1.0] * 6))
    offset = len(out)
    out += chunk_record(bytes(body), T0, max(T0 + 8, log_time), compression='')
    if index:
        for cid in (1, 2, 3):
            out += message_index_record(
                cid, [e for j, e in enumerate(entries) if j % 3 + 1 == cid])
    return bytes(out + tail_records()), offset


@pytest.mark.parametrize('index', [False, True])
def test_log_time_beyond_int64_is_located(tmp_path, index):
    data, offset = _bag_with_log_time(2**64 - 1, index)
    path = tmp_path / 'late.mcap'
    path.write_bytes(data)
    with pytest.raises(BagTruncatedError, match='beyond the int64 range') as info:
        read_wrenches(path, TOPICS)
    assert info.value.offset == offset and 'chunk at byte offset' in str(info.value)
    assert _kept(info.value) == 6             # CRC matched: the messages before it are kept


def test_loose_message_with_log_time_beyond_int64(tmp_path):
    out = bytearray(MAGIC + header_record() + schema_record() + channel_record(1, TOPICS[0]))
    out += message_record(1, T0, wrench_cdr(T0, 'f', [1.0] * 6))
    bad = len(out)
    out += message_record(1, 2**64 - 1, wrench_cdr(T0, 'f', [1.0] * 6))
    path = tmp_path / 'loose.mcap'
    path.write_bytes(bytes(out + tail_records()))
    with pytest.raises(BagTruncatedError, match='beyond the int64') as info:
        read_wrenches(path, TOPICS[:1])
    assert info.value.offset == bad and _kept(info.value) == 1


def test_chunk_header_times_are_checked_not_trusted(tmp_path):
    crafted = build_mcap(chunks=3, per_chunk=9)
    second = crafted.chunks[1][0]
    data = bytearray(crafted.data)
    struct.pack_into('<Q', data, second + 9, 2**64 - 1)      # start time beyond every range
    path = tmp_path / 'times.mcap'
    path.write_bytes(bytes(data))
    with pytest.raises(BagTruncatedError, match='outside the') as info:
        read_wrenches(path, TOPICS)
    assert info.value.offset == second and _kept(info.value) == 9


# -- item 5: complete chunks before a cut index are kept -----------------------------------
def test_cut_inside_the_message_indexes_keeps_the_complete_chunk(tmp_path):
    bag, mcap = _bundled_copy(tmp_path)
    data = mcap.read_bytes()
    records = records_of(data)
    first = next(i for i, r in enumerate(records) if r[1] == 0x06)
    indexes = []
    for r in records[first + 1:]:
        if r[1] != 0x07:
            break
        indexes.append(r)
    want = read_wrenches(bag, TOPICS)
    n_first = None
    for cut in (indexes[0][0] + 20, indexes[1][0] + 20, indexes[-1][0] + 9):
        mcap.write_bytes(data[:cut])
        with pytest.raises(BagTruncatedError) as info:
            read_wrenches(bag, TOPICS)
        kept = _kept(info.value)
        n_first = kept if n_first is None else n_first
        assert kept == n_first > 3000            # the whole first chunk (~1 100 samples)
        for t in TOPICS:
            n = len(info.value.partial[t])
            assert (info.value.partial[t].wrench == want[t].wrench[:n]).all()
        windows = iter_wrench_windows(bag, TOPICS, window_messages=500)
        assert sum(len(w) for w in windows) == kept and windows.error is not None


# -- item 6: never an empty success ---------------------------------------------------------
def test_metadata_listing_wrench_topics_the_mcap_lacks(tmp_path):
    bag, mcap = _bundled_copy(tmp_path)
    out = bytearray(MAGIC + header_record() + schema_record() + channel_record(1, '/other'))
    out += chunk_record(message_record(1, T0, wrench_cdr(T0, 'f', [0.0] * 6)), T0, T0)
    mcap.write_bytes(bytes(out + tail_records()))
    with pytest.raises(BagEmptyError, match='no storage file') as info:
        read_wrenches(bag, TOPICS)
    assert info.value.file == bag / 'metadata.yaml'
    windows = iter_wrench_windows(bag, TOPICS)
    assert list(windows) == [] and isinstance(windows.error, BagEmptyError)


def test_metadata_listing_no_storage_file(tmp_path):
    bag, _ = _bundled_copy(tmp_path)
    meta = bag / 'metadata.yaml'
    text = meta.read_text().replace('relative_file_paths:\n  - three_finger_hold.mcap',
                                    'relative_file_paths: []')
    assert 'relative_file_paths: []' in text
    meta.write_text(text)
    with pytest.raises(BagEmptyError, match='lists no storage file'):
        read_wrenches(bag, TOPICS)
    windows = iter_wrench_windows(bag, TOPICS)     # a broken bag: the iteration's error
    assert list(windows) == [] and isinstance(windows.error, BagEmptyError)


def test_an_empty_wrench_topic_is_an_error(tmp_path):
    out = bytearray(MAGIC + header_record() + schema_record())
    for cid, topic in enumerate(TOPICS, 1):
        out += channel_record(cid, topic)
    body = b''.join(message_record(1 + k % 2, T0 + k, wrench_cdr(T0, 'f', [1.0] * 6))
                    for k in range(10))                 # /f3/wrench never publishes
    out += chunk_record(body, T0, T0 + 9)
    path = tmp_path / 'f3.mcap'
    path.write_bytes(bytes(out + tail_records()))
    with pytest.raises(BagEmptyError, match='no messages on /f3/wrench') as info:
        read_wrenches(path, TOPICS)
    assert len(info.value.partial['/f1/wrench']) == 5
    assert len(read_wrenches(path, TOPICS[:2])) == 10
    with pytest.raises(BagError, match='holds no part of the bag'):   # a usage problem
        read_wrenches(path, TOPICS[:2], start_s=5.0)


@pytest.mark.parametrize('cut', [100, 50_000])
def test_damage_before_the_first_chunk_is_reported_where_it_is(tmp_path, cut):
    bag, mcap = _bundled_copy(tmp_path)
    data = mcap.read_bytes()
    # The first record after the magic (8 bytes) and the Header record (opcode, u64 length).
    first = 8 + 9 + int.from_bytes(data[9:17], 'little')
    mcap.write_bytes(data[:cut])
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(bag, TOPICS)
    err = info.value
    assert not isinstance(err, BagTopicError) and err.offset == first and err.file == mcap
    assert f'record at byte offset {first}' in str(err) and 'truncated' in str(err)
    windows = iter_wrench_windows(bag, TOPICS)     # no exception: the iteration's error
    assert list(windows) == [] and windows.error.offset == first


# -- item 10: CRCs verified on every path ---------------------------------------------------
def test_crc_mismatch_is_an_error_at_that_chunk_on_every_path(tmp_path):
    crafted = build_mcap(chunks=4, per_chunk=30, compression='zstd')
    third = crafted.chunks[2][0]
    data = bytearray(crafted.data)
    struct.pack_into('<I', data, third + 9 + 24, struct.unpack_from(
        '<I', data, third + 9 + 24)[0] ^ 0x1)             # the data is intact, the CRC is not
    path = tmp_path / 'crc.mcap'
    path.write_bytes(bytes(data))
    for engine in ('auto', 'rosbags'):
        with pytest.raises(BagTruncatedError) as info:
            read_wrenches(path, TOPICS, engine=engine)
        assert info.value.offset == third and info.value.file == path
        assert 'mismatch' in str(info.value)
        if engine == 'auto':
            assert _kept(info.value) == 60
    with BagSource(path) as source:
        with pytest.raises(BagTruncatedError, match=f'chunk at byte offset {third}'):
            list(source.iter_raw())


def test_crc_zero_means_not_computed(tmp_path):
    crafted = build_mcap(chunks=2, per_chunk=9, crc=False)
    path = tmp_path / 'nocrc.mcap'
    path.write_bytes(crafted.data)
    assert len(read_wrenches(path, TOPICS)) == 18
    assert len(read_wrenches(path, TOPICS, engine='rosbags')) == 18


def test_a_summary_failing_its_crc_does_not_hide_intact_data(tmp_path):
    from grasp_stiffness_ros.bag.mcapwrite import McapWriter
    path = tmp_path / 'own.mcap'
    with open(path, 'wb') as fobj:
        writer = McapWriter(fobj, profile='ros2', library='test', chunk_size=2000)
        sid = writer.register_schema('geometry_msgs/msg/WrenchStamped', 'ros2msg', b'')
        ids = [writer.register_channel(t, 'cdr', sid, {}) for t in TOPICS]
        for k in range(90):
            writer.add_message(ids[k % 3], T0 + k, wrench_cdr(T0 + k, 'f', [k] * 6), T0 + k)
        writer.finish()
    data = bytearray(path.read_bytes())
    summary = next(pos for pos, op, _ in records_of(bytes(data)) if op == 0x0F) + 13
    at = data.index(b'/f2/wrench', summary)
    data[at + 1] ^= 0x20                        # the summary's channel says /F2/wrench
    path.write_bytes(bytes(data))
    assert len(read_wrenches(path, TOPICS)) == 90


# -- the command line -----------------------------------------------------------------------
def _analyze(bag, out):
    exe = shutil.which('grasp-stiffness')
    cmd = [exe] if exe else [sys.executable, '-m', 'grasp_stiffness_ros']
    return subprocess.run(cmd + ['analyze', str(bag), '--params',
                                 str(BUNDLED / 'grasp_monitor.yaml'), '--out', str(out),
                                 '--quiet'], capture_output=True, text=True, timeout=300)


def _second_chunk(data):
    return [pos for pos, op, _ in records_of(data) if op == 0x06][1]


def _bomb(data):
    """Return the bundled bag up to its second chunk, then an lz4 bomb (1 MiB for 1 GiB)."""
    from bag_craft import zeros_lz4
    second = _second_chunk(data)
    return data[:second] + chunk_record(b'', T0, T0 + 1, compression='lz4', crc=False,
                                        declared=1 << 20, payload=zeros_lz4(1 << 30)
                                        ) + tail_records(), second


def _cut_index(data):
    records = records_of(data)
    first = next(i for i, r in enumerate(records) if r[1] == 0x06)
    cut = [r for r in records[first + 1:] if r[1] == 0x07][1][0] + 20
    return data[:cut], records[first + 2][0]


def _bad_crc(data):
    second = _second_chunk(data)
    buf = bytearray(data)
    struct.pack_into('<I', buf, second + 9 + 24, 0x12345678)   # rosbags wrote 0: "none"
    return bytes(buf), second


@pytest.mark.parametrize('hostile', [_bomb, _cut_index, _bad_crc])
def test_analyze_cli_on_hostile_bags(tmp_path, hostile):
    bag, mcap = _bundled_copy(tmp_path)
    data, offset = hostile(mcap.read_bytes())
    mcap.write_bytes(data)
    proc = _analyze(bag, tmp_path / 'out')
    assert proc.returncode == 1, proc.stderr
    assert 'Traceback' not in proc.stderr
    assert str(mcap) in proc.stderr and f'byte offset {offset}' in proc.stderr
    assert (tmp_path / 'out' / 'summary.json').exists()


def test_analyze_cli_on_damage_before_the_first_chunk(tmp_path):
    bag, mcap = _bundled_copy(tmp_path)
    data = mcap.read_bytes()
    first = 8 + 9 + int.from_bytes(data[9:17], 'little')   # the record after the Header
    mcap.write_bytes(data[:100])
    proc = _analyze(bag, tmp_path / 'out')
    assert 'Traceback' not in proc.stderr
    assert proc.returncode == 1 and f'byte offset {first}' in proc.stderr
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    assert summary['samples'] == 0 and f'byte offset {first}' in summary['error']
    assert sorted(p.name for p in (tmp_path / 'out').iterdir()) == ['summary.json']


@pytest.mark.parametrize('opcode', [0x07, 0x16, 0x86])
def test_a_chunk_whose_opcode_is_damaged_is_not_skipped_silently(tmp_path, opcode):
    """0x07: it would pass for a message index; 0x16: undefined; 0x86: private (the summary)."""
    from grasp_stiffness_ros.bag.mcapwrite import McapWriter
    path = tmp_path / 'own.mcap'
    with open(path, 'wb') as fobj:
        writer = McapWriter(fobj, profile='ros2', library='test', chunk_size=2000)
        sid = writer.register_schema('geometry_msgs/msg/WrenchStamped', 'ros2msg', b'')
        ids = [writer.register_channel(t, 'cdr', sid, {}) for t in TOPICS]
        for k in range(150):
            writer.add_message(ids[k % 3], T0 + k, wrench_cdr(T0 + k, 'f', [k] * 6), T0 + k)
        writer.finish()
    data = bytearray(path.read_bytes())
    chunks = [pos for pos, op, _ in records_of(bytes(data)) if op == 0x06]
    assert len(chunks) >= 3
    data[chunks[1]] = opcode
    path.write_bytes(bytes(data))
    with pytest.raises(BagTruncatedError) as info:
        read_wrenches(path, TOPICS)
    # at the chunk, or (0x86, skipped as private) at its message indexes that follow no chunk
    assert chunks[1] <= info.value.offset < chunks[2]
    kept = _kept(info.value)
    assert kept > 0 and all(info.value.partial[t].log_ns.max() < T0 + kept for t in TOPICS)
