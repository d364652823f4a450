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
Where ``analyze``'s time goes: its phases on the bench_analyze bag (not a benchmark verdict).

Runs read + :func:`bag.analyze.run_pipeline` ``--runs`` times in one process (each run's arrays
released before the next) and prints, per run, the wall time of: reading and decoding,
:meth:`MonitorCore.ingest_recording` (gate + grouping), :meth:`GraspPipeline.begin_many` and,
inside it, the main thread's blocks (``_batch_block``), :meth:`PendingBatch.complete` (waiting
for the eigen worker, taking back its blocks not started) and, inside it, the alerts
(``_batch_alerts``); read + run_pipeline's CPU seconds (both threads) beside its wall.
Then each output of that result written alone in this thread (samples.csv, results.mcap,
index.png: the classes ``analyze`` writes them with), CPU seconds beside wall, which is what
the work costs however it is overlapped. The first run also pays for first-touching fresh
memory (and the first index.png for importing matplotlib).

    .venv/bin/python benchmarks/profile_analyze.py [--minutes 10] [--runs 3] [--bag BAG]

``--bag`` takes a bag bench_analyze generated (``--keep``) instead of generating one.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'benchmarks'))

import bench_analyze  # noqa: E402
from grasp_stiffness_ros.bag import analyze as an  # noqa: E402
from grasp_stiffness_ros.bag import outputs  # noqa: E402
from grasp_stiffness_ros.bag.reader import read_wrenches  # noqa: E402
from grasp_stiffness_ros.core import batch, monitor, pipeline  # noqa: E402
from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402

PHASES = ((monitor.MonitorCore, 'ingest_recording'), (pipeline.GraspPipeline, 'begin_many'),
          (pipeline.GraspPipeline, '_batch_block'), (batch.PendingBatch, 'complete'),
          (pipeline.GraspPipeline, '_batch_alerts'))


def timed(totals: dict[str, float], cls, name: str) -> None:
    """Wrap ``cls.name`` so that its wall time adds up in ``totals[name]``."""
    original = getattr(cls, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            totals[name] = totals.get(name, 0.0) + time.perf_counter() - t0
    setattr(cls, name, wrapper)


def write_alone(config, result, tmp: Path) -> dict[str, tuple[float, float]]:
    """Write each output of ``result`` alone; return {file: (CPU s, wall s)}."""
    def samples() -> None:
        writer = outputs.SamplesCsv(tmp / 'samples.csv', outputs.sample_columns(config))
        writer.write(result)
        writer.close()

    def results() -> None:
        writer = outputs.ResultsMcap(tmp / 'results.mcap', config.grasp_frame)
        writer.write(result)
        writer.close()

    def plot() -> None:
        writer = outputs.IndexPlot(config)
        writer.add(result)
        writer.draw(tmp / 'index.png')

    times = {}
    for name, write in (('samples.csv', samples), ('results.mcap', results),
                        ('index.png', plot)):
        c0, w0 = time.process_time(), time.perf_counter()
        write()
        times[name] = (time.process_time() - c0, time.perf_counter() - w0)
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--bag', type=Path, help='a bag of bench_analyze (default: generate)')
    args = parser.parse_args()
    config = load_config(bench_analyze.SOURCE / 'grasp_monitor.yaml')
    totals: dict[str, float] = {}
    for cls, name in PHASES:
        timed(totals, cls, name)
    tmp = Path(tempfile.mkdtemp(prefix='profile_analyze_'))
    try:
        bag = args.bag or tmp / 'bag'
        if args.bag is None:
            total = bench_analyze.generate(bag, args.minutes)
        else:
            total = sum(len(t.stamp_ns) for t in read_wrenches(
                bag, list(bench_analyze.TOPICS)).topics.values())
        print(f'bag: {total:,} messages')
        for k in range(args.runs):
            totals.clear()
            c0 = time.process_time()
            t0 = time.perf_counter()
            records = read_wrenches(bag, list(bench_analyze.TOPICS))
            t1 = time.perf_counter()
            result, core = an.run_pipeline(config, records, bench_analyze.TOPICS)
            t2 = time.perf_counter()
            cpu = time.process_time() - c0
            print(f'run {k + 1}: read {t1 - t0:.2f} s, run_pipeline {t2 - t1:.2f} s ('
                  + ', '.join(f'{name} {totals.get(name, 0.0):.2f} s' for _, name in PHASES)
                  + f') -> {total / (t2 - t0):,.0f} messages/s; read + run_pipeline '
                  f'{cpu:.2f} s CPU ({t2 - t0:.2f} s wall)')
            print('         alone: ' + ', '.join(
                f'{name} {cpu:.2f} s CPU ({wall:.2f} s wall)'
                for name, (cpu, wall) in write_alone(config, result, tmp).items()))
            del records, result, core
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
