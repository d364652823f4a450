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
Benchmark: the fast bag reader against a plain rosbags deserialize-and-loop baseline.

Generates a 10-minute, 3-finger, 1 kHz WrenchStamped bag (rosbag2 directory, MCAP, zstd chunk
compression, as docs/design.md §6 specifies) in a temporary directory with the rosbags Writer, then
times, 3 runs each, median reported:

* ``fast``: ``read_wrenches(bag, topics)`` (direct MCAP chunks + vectorised CDR), giving arrays;
* ``baseline``: ``AnyReader.messages()`` + ``AnyReader.deserialize()`` per message, pulling the
  same fields (stamp, frame_id, 6 wrench values) into Python lists.

Run: ``.venv/bin/python benchmarks/bench_read.py [--minutes 10] [--runs 3] [--keep DIR]``.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import statistics
import sys
import tempfile
import time

import numpy as np

TOPICS = ('/f1/wrench', '/f2/wrench', '/f3/wrench')
FRAMES = ('f1_ft_link', 'f2_ft_link', 'f3_ft_link')
START_NS = 1_700_000_000_000_000_000
PERIOD_NS = 1_000_000


def _payloads(frame: str, stamps: np.ndarray, wrench: np.ndarray) -> list[bytes]:
    """Little-endian CDR WrenchStamped payloads built in bulk (checked against rosbags)."""
    text = frame.encode() + b'\x00'
    pad = (-(12 + len(text))) % 8
    n = stamps.shape[0]
    dtype = np.dtype([('encap', 'u1', 4), ('sec', '<i4'), ('nsec', '<u4'), ('len', '<u4'),
                      ('text', f'S{len(text)}'), ('pad', 'u1', pad) if pad else ('pad', 'u1', 0),
                      ('wrench', '<f8', 6)])
    rec = np.zeros(n, dtype=dtype)
    rec['encap'][:, 1] = 1
    rec['sec'] = stamps // 1_000_000_000
    rec['nsec'] = stamps % 1_000_000_000
    rec['len'] = len(text)
    rec['text'] = text
    rec['wrench'] = wrench
    blob = rec.tobytes()
    size = dtype.itemsize
    return [blob[i * size:(i + 1) * size] for i in range(n)]


def generate(path: Path, minutes: float, seed: int = 1) -> int:
    """Write the benchmark bag; return the number of messages."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    msgtype = 'geometry_msgs/msg/WrenchStamped'
    rng = np.random.default_rng(seed)
    n = int(minutes * 60 * 1000)
    stamps = START_NS + np.arange(n, dtype=np.int64) * PERIOD_NS
    per_topic = []
    for frame in FRAMES:
        wrench = rng.normal(0.0, 1.0, size=(n, 6)) + np.array([0, 0, -5.0, 0, 0, 0])
        per_topic.append(_payloads(frame, stamps, wrench))
    check = ts.deserialize_cdr(per_topic[0][0], msgtype)
    assert check.header.frame_id == FRAMES[0]
    assert bytes(ts.serialize_cdr(check, msgtype)) == per_topic[0][0]
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        conns = [writer.add_connection(t, msgtype, typestore=ts) for t in TOPICS]
        write = writer.write
        for i, stamp in enumerate(stamps.tolist()):
            for conn, payloads in zip(conns, per_topic):
                write(conn, stamp, payloads[i])
    return n * len(TOPICS)


def run_fast(path: Path) -> int:
    from grasp_stiffness_ros.bag.reader import read_wrenches
    records = read_wrenches(path, TOPICS)
    assert records.engine == 'fast' and records.fallback_decoded == 0
    return len(records)


def run_baseline(path: Path) -> int:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    rows: dict[str, list[tuple[object, ...]]] = {t: [] for t in TOPICS}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic in TOPICS]
        for conn, log_ns, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            f, m = msg.wrench.force, msg.wrench.torque
            rows[conn.topic].append((log_ns, msg.header.stamp.sec, msg.header.stamp.nanosec,
                                     msg.header.frame_id, f.x, f.y, f.z, m.x, m.y, m.z))
    return sum(len(r) for r in rows.values())


def _median_time(func, path: Path, runs: int) -> tuple[float, int]:
    times = []
    count = 0
    for _ in range(runs):
        t0 = time.perf_counter()
        count = func(path)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), count


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--keep', type=Path, help='write the bag here and keep it')
    args = parser.parse_args(argv)
    tmp = None
    if args.keep:
        bag = args.keep
        if bag.exists():
            shutil.rmtree(bag)
    else:
        tmp = tempfile.mkdtemp(prefix='bench_read_')
        bag = Path(tmp) / 'bench'
    try:
        t0 = time.perf_counter()
        total = generate(bag, args.minutes)
        size = sum(p.stat().st_size for p in bag.iterdir())
        print(f'bag: {total} messages, {size / 1e6:.1f} MB, generated in '
              f'{time.perf_counter() - t0:.1f} s')
        fast, n_fast = _median_time(run_fast, bag, args.runs)
        base, n_base = _median_time(run_baseline, bag, args.runs)
        assert n_fast == n_base == total, (n_fast, n_base, total)
        print(f'fast read_wrenches : median {fast:7.3f} s  {total / fast:12,.0f} msg/s')
        print(f'rosbags baseline   : median {base:7.3f} s  {total / base:12,.0f} msg/s')
        print(f'ratio              : {base / fast:.1f}x')
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
