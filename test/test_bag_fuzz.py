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
Mutation fuzzer over the bytes of small real MCAP bags (issue #14: analyze survives them).

Three clean bags, a few chunks each: written by the package's writer (zstd, chunk CRCs, summary
CRC), by the ``mcap`` library (lz4, no CRCs) and by hand (:mod:`bag_craft`: uncompressed, CRCs,
no summary). Each case mutates one of them (byte flips, a truncation, a huge record length, a
damaged CRC, a decompression bomb in place of a chunk) and reads it through the public API,
whole (:func:`read_wrenches`) and in windows (:func:`iter_wrench_windows`), asserting:

* nothing but the package's :class:`BagError` family is raised;
* memory stays bounded: ``ru_maxrss`` grows by less than :data:`RSS_BOUND_MB` over the run;
* no sample is lost before the break: every message of each chunk whose record ends before the
  first damaged byte comes back, equal to the clean read (and in a CRC-checked bag, everything
  that comes back equals the clean read: nothing damaged slips through).

Seeded (``derandomize=True``), no deadline, a few hundred cases in all.
"""
from __future__ import annotations

import resource
import struct

from bag_craft import build_mcap, records_of, TOPICS, with_bomb, wrench_cdr
from grasp_stiffness_ros.bag.errors import BagError
from grasp_stiffness_ros.bag.reader import iter_wrench_windows, read_wrenches
from hypothesis import given
from hypothesis import HealthCheck, settings, strategies as st
import numpy as np
import pytest

#: The largest growth of the process's peak RSS over every case of this module [MB]; a bomb
#: decompressed unbounded would take hundreds of MB at least.
RSS_BOUND_MB = 150


def fuzz(cases):
    """Return the settings of a fuzz test of ``cases`` cases: seeded, no deadline."""
    return settings(derandomize=True, deadline=None, database=None, max_examples=cases,
                    suppress_health_check=list(HealthCheck))


def _own_writer(path):
    from grasp_stiffness_ros.bag.mcapwrite import McapWriter
    crafted = build_mcap(chunks=1, per_chunk=360)   # the messages, not the file
    with open(path, 'wb') as fobj:
        writer = McapWriter(fobj, profile='ros2', library='fuzz', chunk_size=6000)
        sid = writer.register_schema('geometry_msgs/msg/WrenchStamped', 'ros2msg', b'')
        ids = {t: writer.register_channel(t, 'cdr', sid, {}) for t in TOPICS}
        for topic, log, stamp, values in crafted.messages[0]:
            writer.add_message(ids[topic], log, wrench_cdr(stamp, f'f{ids[topic]}_ft_link',
                                                           values), log)
        writer.finish()


def _mcap_library(path):
    from mcap.writer import CompressionType, Writer
    crafted = build_mcap(chunks=1, per_chunk=360)
    with open(path, 'wb') as fobj:
        writer = Writer(fobj, chunk_size=6000, compression=CompressionType.LZ4,
                        enable_crcs=False)
        writer.start(profile='ros2', library='fuzz')
        sid = writer.register_schema('geometry_msgs/msg/WrenchStamped', 'ros2msg', b'')
        ids = {t: writer.register_channel(t, 'cdr', sid) for t in TOPICS}
        for seq, (topic, log, stamp, values) in enumerate(crafted.messages[0]):
            writer.add_message(ids[topic], log, wrench_cdr(stamp, f'f{ids[topic]}_ft_link',
                                                           values), log, seq)
        writer.finish()


def _by_hand(path):
    path.write_bytes(build_mcap(chunks=5, per_chunk=72, compression='', crc=True).data)


WRITERS = {'own': (_own_writer, True), 'mcap_lz4': (_mcap_library, False),
           'craft': (_by_hand, True)}


class Clean:
    """A clean bag: its bytes, its chunk records, its clean read, its messages per chunk."""

    def __init__(self, path, crc):
        self.path = path
        self.data = path.read_bytes()
        self.crc = crc
        self.records = records_of(self.data)
        self.chunks = [(pos, pos + 9 + n) for pos, op, n in self.records if op == 0x06]
        self.data_end = next(pos for pos, op, _ in self.records if op == 0x0F)
        self.read = read_wrenches(path, TOPICS)
        # messages per topic in each chunk, from the chunk's own record (independent walk)
        self.per_chunk = [self._count(pos) for pos, _ in self.chunks]
        assert len(self.chunks) >= 3
        assert [sum(c[t] for c in self.per_chunk) for t in TOPICS] == [
            len(self.read[t]) for t in TOPICS]

    def _count(self, pos):
        import lz4.frame
        import zstandard
        body = pos + 9
        (slen,) = struct.unpack_from('<I', self.data, body + 28)
        kind = self.data[body + 32:body + 32 + slen].decode()
        (clen,) = struct.unpack_from('<Q', self.data, body + 32 + slen)
        blob = self.data[body + 40 + slen:body + 40 + slen + clen]
        raw = {'': bytes, 'lz4': lz4.frame.decompress,
               'zstd': zstandard.ZstdDecompressor().decompress}[kind](blob)
        counts, at = dict.fromkeys(TOPICS, 0), 0
        while at < len(raw):
            op, n = struct.unpack_from('<BQ', raw, at)
            if op == 0x05:
                (cid,) = struct.unpack_from('<H', raw, at + 9)
                counts[TOPICS[cid - 1]] += 1
            at += 9 + n
        return counts

    def kept_before(self, first_bad):
        """Messages per topic of the chunks whose records end before byte ``first_bad``."""
        out = dict.fromkeys(TOPICS, 0)
        for (_, end), counts in zip(self.chunks, self.per_chunk):
            if end <= first_bad:
                for t in TOPICS:
                    out[t] += counts[t]
        return out


@pytest.fixture(scope='module')
def clean(tmp_path_factory):
    root = tmp_path_factory.mktemp('fuzz')
    out = {}
    for name, (write, crc) in WRITERS.items():
        path = root / f'{name}.mcap'
        write(path)
        out[name] = Clean(path, crc)
    return out


@pytest.fixture(scope='module')
def rss_start():
    start = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    yield start
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - start) / 1024
    assert grown < RSS_BOUND_MB, f'peak RSS grew by {grown:.0f} MB over the fuzz cases'


def _records(got):
    return {t: got[t] for t in TOPICS}


def _check(bag, got, first_bad, complete):
    """Assert that ``got`` (topic -> TopicWrenches) keeps every intact chunk before the break."""
    want = bag.kept_before(first_bad)
    for t in TOPICS:
        n = want[t]
        mine, ref = got[t], bag.read[t]
        assert len(mine) >= n, (t, len(mine), n, first_bad)
        for name in ('stamp_ns', 'log_ns', 'wrench'):
            assert np.array_equal(getattr(mine, name)[:n], getattr(ref, name)[:n]), (t, name)
        if bag.crc and complete:
            # CRC-checked: whatever comes back is the clean data (a prefix of it).
            assert len(mine) <= len(ref), (t, len(mine), len(ref))
            for name in ('stamp_ns', 'log_ns', 'wrench'):
                assert np.array_equal(getattr(mine, name), getattr(ref, name)[:len(mine)])


def _concat(windows):
    out = {}
    for t in TOPICS:
        parts = [w[t] for w in windows]
        out[t] = type('T', (), {
            'stamp_ns': np.concatenate([p.stamp_ns for p in parts] or [np.zeros(0, int)]),
            'log_ns': np.concatenate([p.log_ns for p in parts] or [np.zeros(0, int)]),
            'wrench': np.concatenate([p.wrench for p in parts] or [np.zeros((0, 6))]),
            '__len__': lambda self: len(self.stamp_ns)})()
    return out


def _read_both(bag, data, first_bad, tmp_path, complete=True):
    """Read mutated bytes whole and in windows; check errors, and what is kept."""
    path = tmp_path / 'm.mcap'
    path.write_bytes(data)
    try:
        got = _records(read_wrenches(path, TOPICS))
        error = None
    except BagError as err:
        error = err
        partial = getattr(err, 'partial', None)
        got = _records(partial) if partial is not None else None
    if got is not None:
        _check(bag, got, first_bad, complete)
    elif first_bad > bag.chunks[0][1]:
        raise AssertionError(f'no partial although the first chunk is intact: {error!r}')
    if error is not None:
        assert str(path) in str(error)
    try:
        windows = iter_wrench_windows(path, TOPICS, window_messages=50)
    except BagError as err:   # refused before reading: as the whole read was
        assert type(err) is type(error), (err, error)
        return
    pieces = list(windows)
    _check(bag, _concat(pieces), first_bad, complete)
    assert (windows.error is None) == (error is None), (windows.error, error)


NAMES = sorted(WRITERS)


@fuzz(120)
@given(st.data())
def test_byte_flips(clean, rss_start, tmp_path_factory, data):
    bag = clean[data.draw(st.sampled_from(NAMES))]
    count = data.draw(st.integers(1, 4))
    buf = bytearray(bag.data)
    spots = sorted(data.draw(st.lists(st.integers(8, len(buf) - 1), min_size=count,
                                      max_size=count, unique=True)))
    for at in spots:
        buf[at] ^= data.draw(st.integers(1, 255))
    # damage to the summary is after every chunk: everything must come back
    _read_both(bag, bytes(buf), spots[0], tmp_path_factory.mktemp('flip'))


@fuzz(80)
@given(st.data())
def test_truncations(clean, rss_start, tmp_path_factory, data):
    bag = clean[data.draw(st.sampled_from(NAMES))]
    cut = data.draw(st.integers(0, len(bag.data) - 1))
    _read_both(bag, bag.data[:cut], cut, tmp_path_factory.mktemp('cut'))


@fuzz(40)
@given(st.data())
def test_huge_record_lengths(clean, rss_start, tmp_path_factory, data):
    bag = clean[data.draw(st.sampled_from(NAMES))]
    pos, _, _ = data.draw(st.sampled_from(bag.records))
    huge = data.draw(st.sampled_from([2**64 - 1, 2**63, 2**40, len(bag.data) * 2, 2**31]))
    buf = bytearray(bag.data)
    struct.pack_into('<Q', buf, pos + 1, huge)
    _read_both(bag, bytes(buf), pos, tmp_path_factory.mktemp('len'))


@fuzz(50)
@given(st.data())
def test_declared_sizes_and_crcs(clean, rss_start, tmp_path_factory, data):
    """Damage a chunk header's uncompressed size or CRC (not covered by the CRC itself)."""
    bag = clean[data.draw(st.sampled_from(NAMES))]
    pos, _ = data.draw(st.sampled_from(bag.chunks))
    buf = bytearray(bag.data)
    field = data.draw(st.sampled_from(['size', 'crc', 'start', 'end']))
    if field == 'size':
        at, value = pos + 9 + 16, data.draw(st.sampled_from(
            [0, 1, 2**62, 2**64 - 1, 2**28 + 1, 2**28 - 1]))
        struct.pack_into('<Q', buf, at, value)
    elif field == 'crc':
        at = pos + 9 + 24
        (old,) = struct.unpack_from('<I', buf, at)
        struct.pack_into('<I', buf, at, old ^ data.draw(st.integers(1, 2**32 - 1)))
    else:
        at = pos + 9 + (0 if field == 'start' else 8)
        struct.pack_into('<Q', buf, at, data.draw(st.sampled_from(
            [0, 2**63 - 1, 2**63, 2**64 - 1])))
    if bytes(buf) == bag.data:
        return
    first = next(i for i, (a, b) in enumerate(zip(buf, bag.data)) if a != b)
    _read_both(bag, bytes(buf), first, tmp_path_factory.mktemp('hdr'))


@fuzz(30)
@given(st.data())
def test_decompression_bombs(clean, rss_start, tmp_path_factory, data):
    """A bomb in place of chunk k (the bag cut there): the chunks before it are kept."""
    crafted = build_mcap(chunks=3, per_chunk=30,
                         compression=data.draw(st.sampled_from(['zstd', 'lz4', ''])))
    keep = data.draw(st.integers(0, 3))
    kind = data.draw(st.sampled_from(['lz4', 'zstd', 'zstd-no-size']))
    declared = data.draw(st.sampled_from([0, 100, 1 << 16, 1 << 20, 2**62]))
    real = data.draw(st.sampled_from([1 << 22, 1 << 26]))
    blob = with_bomb(crafted, keep, kind.split('-')[0], declared, real,
                     content_size=kind != 'zstd-no-size')
    path = tmp_path_factory.mktemp('bomb') / 'bomb.mcap'
    path.write_bytes(blob)
    with pytest.raises(BagError) as info:
        read_wrenches(path, TOPICS)
    partial = getattr(info.value, 'partial', None)
    kept = sum(len(partial[t]) for t in TOPICS) if partial is not None else 0
    assert kept == sum(len(g) for g in crafted.messages[:keep])
    if keep:
        assert 'chunk at byte offset' in str(info.value)
