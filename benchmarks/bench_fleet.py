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
Throughput of ``grasp-stiffness analyze-many``: bags/s and messages/s, end to end.

The set is the 6 bundled bags copied ``--copies`` times (each copy a bag directory of its own,
with its params file beside it). The command runs as a user runs it (a subprocess, every output
written) at ``--jobs 1``, ``--jobs 2`` and on a 2-worker Dask ``LocalCluster`` started here
(``--scheduler``); median of ``--runs`` runs each. Messages are the bags' total message counts
(metadata.yaml). Peak RSS: of the command and its local worker processes (``/usr/bin/time``-style
``RUSAGE_CHILDREN`` of a fresh wrapper process per run), and for Dask the largest worker's.

    .venv/bin/python benchmarks/bench_fleet.py [--copies 2] [--runs 3]
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').is_file())

# Runs one command, reports its wall time and the peak RSS of it and its waited-for children.
WRAPPER = """
import json, resource, subprocess, sys, time
t0 = time.perf_counter()
rc = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode
wall = time.perf_counter() - t0
print(json.dumps({'rc': rc, 'wall': wall,
                  'rss_kb': resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}))
"""


def make_set(folder: Path, copies: int) -> tuple[list[Path], int]:
    """Copy the bundled bags ``copies`` times into ``folder``; return them and their messages."""
    bags, messages = [], 0
    for k in range(copies):
        for src in BUNDLED:
            dst = folder / f'{src.name}_{k}'
            shutil.copytree(src, dst)
            meta = yaml.safe_load((dst / 'metadata.yaml').read_text())
            messages += int(meta['rosbag2_bagfile_information']['message_count'])
            bags.append(dst)
    return bags, messages


def run_once(bags: list[Path], out: Path, extra: list[str]) -> dict:
    """Run analyze-many once in a fresh wrapper process; return rc, wall time, peak RSS."""
    if out.exists():
        shutil.rmtree(out)
    cmd = [sys.executable, '-m', 'grasp_stiffness_ros', 'analyze-many', *map(str, bags),
           '--out', str(out), '--quiet', *extra]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    r = subprocess.run([sys.executable, '-c', WRAPPER, *cmd], capture_output=True, text=True,
                       cwd=ROOT, env=env, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--copies', type=int, default=2, help='copies of the 6 bundled bags')
    parser.add_argument('--runs', type=int, default=3, help='runs per configuration (median)')
    args = parser.parse_args(argv)
    from dask.distributed import LocalCluster

    with tempfile.TemporaryDirectory(prefix='bench_fleet_') as tmp:
        tmp = Path(tmp)
        bags, messages = make_set(tmp / 'bags', args.copies)
        print(f'{len(bags)} bags, {messages} messages; {os.cpu_count()} CPUs; '
              f'median of {args.runs} runs', flush=True)
        results = {}
        for label, extra in (('--jobs 1', ['--jobs', '1']), ('--jobs 2', ['--jobs', '2'])):
            runs = [run_once(bags, tmp / 'out', extra) for _ in range(args.runs)]
            results[label] = (runs, None)
            print(f'  {label}: ' + ', '.join(f"{r['wall']:.1f} s" for r in runs), flush=True)
        cluster = LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                               dashboard_address=None)
        try:
            from dask.distributed import Client
            runs = [run_once(bags, tmp / 'out', ['--scheduler', cluster.scheduler_address])
                    for _ in range(args.runs)]
            with Client(cluster) as client:
                import resource
                peaks = client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
            results['dask 2 workers'] = (runs, max(peaks.values()))
            print('  dask: ' + ', '.join(f"{r['wall']:.1f} s" for r in runs), flush=True)
        finally:
            cluster.close()
    print()
    print(f"{'configuration':<16} {'wall [s]':>9} {'bags/s':>8} {'messages/s':>11} "
          f"{'peak RSS [MB]':>14} {'worker RSS [MB]':>16} {'exit':>5}")
    for label, (runs, worker_kb) in results.items():
        wall = statistics.median(r['wall'] for r in runs)
        rss = max(r['rss_kb'] for r in runs) / 1024
        worker = f'{worker_kb / 1024:.0f}' if worker_kb else '-'
        rcs = ','.join(sorted({str(r['rc']) for r in runs}))
        print(f'{label:<16} {wall:>9.2f} {len(bags) / wall:>8.3f} {messages / wall:>11.0f} '
              f'{rss:>14.0f} {worker:>16} {rcs:>5}')
    return 0


if __name__ == '__main__':
    t = time.perf_counter()
    status = main()
    print(f'(benchmark took {time.perf_counter() - t:.0f} s)')
    sys.exit(status)
