#!/usr/bin/env python3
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
Offline analysis speed: ``analyze`` on a 10-minute, 3-finger, 1 kHz bag (DESIGN.md section 7).

The bag is the bundled ``three_finger_hold`` grasp (squeeze, hold, disturbance, noise) repeated
to the requested length with shifted stamps, written as a rosbag2 MCAP bag with zstd chunks.
Timed, median of ``--runs`` runs each:

* ``analyze`` read + decode + compute: :func:`bag.reader.read_wrenches` then
  :func:`bag.analyze.run_pipeline` (gate, synchronise, per-sample pipeline, alerts): the same
  work as ``grasp-stiffness analyze`` before it writes its files;
* writing the outputs (samples.csv, results.mcap, index.png, summary.json), reported separately;
* baseline: a plain rosbags ``AnyReader`` deserialize-and-loop over the same messages (no
  computation at all).

Targets: >= 250 000 messages/s and >= 5x the baseline, on the median run; every run is printed,
the first one (fresh process memory: slow to first-touch on some VMs) too.

    .venv/bin/python benchmarks/bench_analyze.py [--minutes 10] [--runs 3]
"""
from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import statistics
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'benchmarks'))

import bench_read  # noqa: E402
from bench_read import _payloads  # noqa: E402
from grasp_stiffness_ros.bag import analyze as an  # noqa: E402
from grasp_stiffness_ros.bag.reader import read_wrenches  # noqa: E402
from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402
import numpy as np  # noqa: E402

SOURCE = ROOT / 'bags' / 'three_finger_hold'
TOPICS = ('/f1/wrench', '/f2/wrench', '/f3/wrench')


def generate(path: Path, minutes: float) -> int:
    """Tile the bundled grasp to ``minutes``; return the number of messages written."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores

    src = read_wrenches(SOURCE, list(TOPICS))
    span = max(int(r.stamp_ns[-1] - r.stamp_ns[0]) for r in src.topics.values()) + 1_000_000
    reps = max(1, int(round(minutes * 60e9 / span)))
    ts = get_typestore(Stores.ROS2_JAZZY)
    msgtype = 'geometry_msgs/msg/WrenchStamped'
    streams = []
    for topic in TOPICS:
        r = src.topics[topic]
        shift = np.repeat(np.arange(reps, dtype=np.int64) * span, len(r.stamp_ns))
        stamps = np.tile(r.stamp_ns, reps) + shift
        logs = np.tile(r.log_ns, reps) + shift
        payloads = _payloads(r.frame_ids[0], stamps, np.tile(r.wrench, (reps, 1)))
        streams.append((logs, payloads))
    logs = np.concatenate([s[0] for s in streams])
    which = np.concatenate([np.full(len(s[0]), j) for j, s in enumerate(streams)])
    index = np.concatenate([np.arange(len(s[0])) for s in streams])
    order = np.lexsort((which, logs))
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        conns = [writer.add_connection(t, msgtype, typestore=ts) for t in TOPICS]
        for k in order.tolist():
            j = which[k]
            writer.write(conns[j], int(logs[k]), streams[j][1][index[k]])
    return len(order)


def analyse(bag: Path, config):
    records = read_wrenches(bag, list(TOPICS))
    t_read = time.perf_counter()
    result, core = an.run_pipeline(config, records, TOPICS)
    return records, result, core, t_read


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--baseline-runs', type=int, default=1)
    args = parser.parse_args()
    config = load_config(SOURCE / 'grasp_monitor.yaml')
    tmp = Path(tempfile.mkdtemp(prefix='bench_analyze_'))
    try:
        bag = tmp / 'bag'
        t0 = time.perf_counter()
        total = generate(bag, args.minutes)
        size = sum(p.stat().st_size for p in bag.iterdir())
        print(f'bag: {total:,} messages, {size / 1e6:.0f} MB (generated in '
              f'{time.perf_counter() - t0:.0f} s)')
        runs, reads, computes = [], [], []
        records = result = core = None
        for _ in range(args.runs):
            # The previous run's arrays are released first: held, they would double the
            # memory and make every run pay for fresh pages (see the first run's figure).
            records = result = core = None
            t0 = time.perf_counter()
            records, result, core, t_read = analyse(bag, config)
            t1 = time.perf_counter()
            runs.append(t1 - t0)
            reads.append(t_read - t0)
            computes.append(t1 - t_read)
        samples = len(result.stamp_ns)
        med = statistics.median(runs)
        rate = total / med
        print(f'analyze read+decode+compute: median {med:.2f} s '
              f'(read {statistics.median(reads):.2f} s, compute '
              f'{statistics.median(computes):.2f} s) -> {rate:,.0f} messages/s, '
              f'{samples:,} samples')
        print('  runs: ' + ', '.join(f'{t:.2f} s (read {r:.2f})' for t, r in zip(runs, reads))
              + f'; the first, in a fresh process, first-touches ~0.8 GB of new memory: '
              f'{total / runs[0]:,.0f} messages/s')
        out = tmp / 'out'
        out.mkdir()
        analysis = an.Analysis(config, result, core, an.alert_events(result, config.fingers),
                               None, {}, TOPICS)
        timings = {}
        for name, fn in (('samples.csv', an.write_samples_csv),
                         ('results.mcap', an.write_results_mcap),
                         ('index.png', an.write_index_png)):
            t0 = time.perf_counter()
            fn(out / name, analysis)
            timings[name] = time.perf_counter() - t0
        print('output writing (separate): '
              + ', '.join(f'{k} {v:.2f} s' for k, v in timings.items()))
        base_times = []
        for _ in range(args.baseline_runs):
            t0 = time.perf_counter()
            n = run_baseline(bag)
            base_times.append(time.perf_counter() - t0)
        assert n == total
        base = statistics.median(base_times)
        print(f'baseline rosbags deserialize-and-loop: median {base:.2f} s -> '
              f'{total / base:,.0f} messages/s')
        ratio = base / med
        print(f'analyze / baseline: {ratio:.1f}x')
        ok = rate >= 250_000 and ratio >= 5.0
        print('targets met (>= 250 000 msg/s, >= 5x)' if ok else 'TARGETS NOT MET')
        return 0 if ok else 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_baseline(bag: Path) -> int:
    """Plain rosbags: deserialize every message and pull its fields into Python lists."""
    bench_read.TOPICS = TOPICS
    return bench_read.run_baseline(bag)


if __name__ == '__main__':
    sys.exit(main())
