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
Offline analysis speed, end to end: ``analyze`` as a user runs it (docs/design.md §7).

The bag is the bundled ``three_finger_hold`` grasp (squeeze, hold, disturbance, noise) repeated
to the requested length with shifted stamps, written as a rosbag2 MCAP bag with zstd chunks.
Measured in the same invocation, in ``--runs`` rounds that alternate the three timed commands
(the machine's speed drifts: each ratio is taken within its round, the figure is their
median):

* end to end: the command ``grasp-stiffness analyze BAG --params P --out DIR --quiet`` as a
  subprocess (a fresh interpreter: imports, reading, computing and writing every default output,
  samples.csv, results.mcap, index.png, summary.json), wall time;
* its phases, from the summary.json it writes (``timings_s``: ``read_decode``, ``compute``,
  ``write`` and the writers' ``write_samples``, ``write_results``, ``write_plot``);
* read + decode + compute alone: the same windowed pipeline (:func:`bag.analyze.iter_pipeline`
  over :func:`bag.reader.iter_wrench_windows`) in a child process with nothing written, since
  inside the end-to-end run the writer threads share the cores with it;
* baseline: a plain rosbags ``AnyReader`` deserialize-and-loop over the same messages (no
  computation, nothing written);
* peak RSS of the analyze process (``os.wait4``'s rusage of that child) at two bag lengths
  (``--rss-minutes``), to show the memory is bounded.

Targets: end to end >= 3x the baseline, read + decode + compute >= 5x the baseline, peak RSS
<= 500 MB at both lengths and within 15 % of each other.

The package is byte-compiled first (``compileall``), as ``pip install`` and ``colcon build``
leave it: under ``PYTHONDONTWRITEBYTECODE`` every run would otherwise compile it again.

    .venv/bin/python benchmarks/bench_analyze.py [--minutes 10] [--runs 3] [--rss-minutes 3 30]
"""
from __future__ import annotations

import argparse
import compileall
import json
import os
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'benchmarks'))

import bench_read  # noqa: E402, I100
from bench_read import _payloads  # noqa: E402
from grasp_stiffness_ros.bag.reader import read_wrenches  # noqa: E402

SOURCE = ROOT / 'bags' / 'three_finger_hold'
PARAMS = SOURCE / 'grasp_monitor.yaml'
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


def analyze_command(bag: Path, out: Path) -> list[str]:
    """Return the user's command line (the console script when installed, else ``-m``)."""
    script = shutil.which('grasp-stiffness')
    head = [script] if script else [sys.executable, '-m', 'grasp_stiffness_ros']
    return head + ['analyze', str(bag), '--params', str(PARAMS), '--out', str(out), '--quiet']


def run_analyze(bag: Path, out: Path) -> tuple[float, int, dict]:
    """Run the command once; return wall time [s], peak RSS [bytes] and summary.json."""
    if out.exists():
        shutil.rmtree(out)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    t0 = time.perf_counter()
    proc = subprocess.Popen(analyze_command(bag, out), env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode(errors='replace')
    proc.stderr.close()
    if proc.returncode != 0:
        raise SystemExit(f'analyze exited with {proc.returncode}: {err}')
    rss = usage.ru_maxrss * 1024   # kilobytes on Linux
    return wall, rss, json.loads((out / 'summary.json').read_text())


def run_baseline(bag: Path) -> int:
    """Plain rosbags: deserialize every message and pull its fields into Python lists."""
    bench_read.TOPICS = TOPICS
    return bench_read.run_baseline(bag)


def run_baseline_process(bag: Path) -> tuple[float, int]:
    """
    Run :func:`run_baseline` in a child process; return its time [s] and message count.

    A child's peak RSS (``ru_maxrss``) starts at its parent's high-water mark (Linux records
    the old memory map's at exec), so the baseline, which holds the whole bag in Python lists,
    must not grow this process before the analyze runs whose peak is measured.
    """
    code = ('import sys, time; from pathlib import Path; sys.path[:0] = sys.argv[2:]; '
            'import bench_analyze as b; t0 = time.perf_counter(); '
            'n = b.run_baseline(Path(sys.argv[1])); print(time.perf_counter() - t0, n)')
    out = subprocess.run([sys.executable, '-c', code, str(bag), str(ROOT / 'benchmarks'),
                          str(ROOT)], check=True, capture_output=True, text=True).stdout
    seconds, n = out.split()
    return float(seconds), int(n)


def run_compute_process(bag: Path) -> float:
    """Read, decode and evaluate ``bag`` window by window in a child, writing nothing; [s]."""
    code = ('import sys, time; from pathlib import Path; sys.path[:0] = sys.argv[3:]; '
            'from grasp_stiffness_ros.bag import analyze as a; '
            'from grasp_stiffness_ros.bag.reader import iter_wrench_windows; '
            'from grasp_stiffness_ros.core.param_file import load_config; '
            'cfg = load_config(sys.argv[2]); '
            'topics = [a.resolve_topic(c.wrench_topic) for c in cfg.contacts]; '
            't0 = time.perf_counter(); '
            'n = sum(len(w.result.stamp_ns) for w in a.iter_pipeline('
            'cfg, iter_wrench_windows(Path(sys.argv[1]), topics), topics)); '
            'print(time.perf_counter() - t0, n)')
    out = subprocess.run([sys.executable, '-c', code, str(bag), str(PARAMS), str(ROOT)],
                         check=True, capture_output=True, text=True).stdout
    return float(out.split()[0])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--rss-minutes', type=float, nargs=2, default=(3.0, 30.0),
                        metavar=('SHORT', 'LONG'))
    parser.add_argument('--keep', type=Path, help='keep the generated bags in this folder')
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix='bench_analyze_'))
    bags_dir = args.keep or tmp
    bags_dir.mkdir(parents=True, exist_ok=True)

    def bag_of(minutes: float) -> tuple[Path, int]:
        bag = bags_dir / f'bag_{minutes:g}min'
        if not bag.exists():
            t0 = time.perf_counter()
            generate(bag, minutes)
            print(f'bag {minutes:g} min: generated in {time.perf_counter() - t0:.0f} s')
        size = sum(p.stat().st_size for p in bag.iterdir())
        return bag, size

    compileall.compile_dir(str(ROOT / 'grasp_stiffness_ros'), quiet=1)
    try:
        bag, size = bag_of(args.minutes)
        print('command: ' + ' '.join(analyze_command(bag, tmp / 'out')))
        # Rounds of analyze, the baseline and compute alone, alternated: the machine's speed
        # drifts (plain Python, which the baseline is, more than numpy), so each round's
        # ratios are taken within the round and their median is the figure.
        walls, rss, phases, bases, alone = [], [], [], [], []
        for _ in range(args.runs):
            wall, peak, summary = run_analyze(bag, tmp / 'out')
            walls.append(wall)
            rss.append(peak)
            phases.append(summary['timings_s'])
            seconds, n = run_baseline_process(bag)
            bases.append(seconds)
            alone.append(run_compute_process(bag))
        samples = summary['samples']
        med = statistics.median(walls)

        def phase(key: str) -> float:
            return statistics.median(p.get(key, float('nan')) for p in phases)

        def runs(values: list[float]) -> str:
            return ', '.join(f'{v:.2f}' for v in values)

        inside = statistics.median(p['read_decode'] + p['compute'] for p in phases)
        print(f'{args.minutes:g} min bag: {size / 1e6:.0f} MB, {samples:,} samples')
        print(f'end to end (analyze --quiet, all outputs): median {med:.2f} s; runs '
              f'{runs(walls)}')
        print(f"  summary.json phases (median): read+decode {phase('read_decode'):.2f} s, "
              f"compute {phase('compute'):.2f} s, waiting for the writers and drawing "
              f"{phase('write'):.2f} s; startup and the rest "
              f"{med - inside - phase('write'):.2f} s")
        print('  writer threads, overlapping the above: samples.csv '
              f"{phase('write_samples'):.2f} s, results.mcap {phase('write_results'):.2f} s; "
              f"index.png {phase('write_plot'):.2f} s")
        analysis = statistics.median(alone)
        print(f'read+decode+compute alone (nothing written): median {analysis:.2f} s; runs '
              f'{runs(alone)} -> {n / analysis:,.0f} messages/s')
        base = statistics.median(bases)
        print(f'baseline rosbags deserialize-and-loop: median {base:.2f} s; runs {runs(bases)} '
              f'-> {n / base:,.0f} messages/s')
        e2e = [b / w for b, w in zip(bases, walls)]
        comp = [b / c for b, c in zip(bases, alone)]
        e2e_ratio, analysis_ratio = statistics.median(e2e), statistics.median(comp)
        print(f'end to end / baseline, per round: {runs(e2e)}: median {e2e_ratio:.2f}x (target '
              f'>= 3x); read+decode+compute / baseline: {runs(comp)}: median '
              f'{analysis_ratio:.2f}x (target >= 5x)')
        peaks = {}
        for minutes in args.rss_minutes:
            if minutes == args.minutes:
                peaks[minutes] = statistics.median(rss)
                continue
            short_bag, _ = bag_of(minutes)
            peaks[minutes] = run_analyze(short_bag, tmp / 'out_rss')[1]
        (short, p_short), (long_, p_long) = sorted(peaks.items())
        print(f'peak RSS: {p_short / 1e6:.0f} MB at {short:g} min, {p_long / 1e6:.0f} MB at '
              f'{long_:g} min (target <= 500 MB, within 15 %)')
        ok_rss = max(p_short, p_long) <= 500e6 and p_long <= 1.15 * p_short
        ok = e2e_ratio >= 3.0 and analysis_ratio >= 5.0 and ok_rss
        print('targets met' if ok else 'TARGETS NOT MET')
        return 0 if ok else 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    sys.exit(main())
