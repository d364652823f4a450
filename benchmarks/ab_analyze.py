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
Compare ``analyze``'s read and compute phases of two versions, interleaved (not a verdict).

On a shared VM whose speed drifts within minutes, figures taken at different times do not
compare two versions; this alternates them. A git worktree of ``--base`` and this checkout each
run, in their own process and in turn, ``read_wrenches`` then ``run_pipeline`` three times on
the same bench_analyze bag, and report the best of the last two runs; medians over ``--pairs``.

    .venv/bin/python benchmarks/ab_analyze.py --base REV [--pairs 6] [--minutes 10]
"""
from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import sys, time
sys.path.insert(0, sys.argv[1])
import grasp_stiffness_ros
assert grasp_stiffness_ros.__file__.startswith(sys.argv[1]), grasp_stiffness_ros.__file__
from grasp_stiffness_ros.bag import analyze as an
from grasp_stiffness_ros.bag.reader import read_wrenches
from grasp_stiffness_ros.core.param_file import load_config
topics = ('/f1/wrench', '/f2/wrench', '/f3/wrench')
config = load_config(sys.argv[1] + '/bags/three_finger_hold/grasp_monitor.yaml')
reads, computes = [], []
for _ in range(3):
    t0 = time.perf_counter()
    records = read_wrenches(sys.argv[2], list(topics))
    t1 = time.perf_counter()
    result, core = an.run_pipeline(config, records, topics)
    reads.append(t1 - t0)
    computes.append(time.perf_counter() - t1)
    del records, result, core
print(min(reads[1:]), min(computes[1:]))
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--base', required=True, help='git revision to compare against')
    parser.add_argument('--pairs', type=int, default=6)
    parser.add_argument('--minutes', type=float, default=10.0)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / 'benchmarks'))
    import bench_analyze
    tmp = Path(tempfile.mkdtemp(prefix='ab_analyze_'))
    base = tmp / 'base'
    try:
        subprocess.run(['git', '-C', str(ROOT), 'worktree', 'add', '--detach', str(base),
                        args.base], check=True, capture_output=True)
        bag = tmp / 'bag'
        print(f'bag: {bench_analyze.generate(bag, args.minutes):,} messages')
        times: dict[str, list[tuple[float, float]]] = {args.base: [], 'this checkout': []}
        for _ in range(args.pairs):
            for name, root in ((args.base, base), ('this checkout', ROOT)):
                out = subprocess.run([sys.executable, '-c', CHILD, str(root), str(bag)],
                                     capture_output=True, text=True, cwd=tmp, check=True)
                read, compute = map(float, out.stdout.split())
                times[name].append((read, compute))
        for name, pairs in times.items():
            print(f'{name}: read median {statistics.median(p[0] for p in pairs):.2f} s, '
                  f'run_pipeline median {statistics.median(p[1] for p in pairs):.2f} s '
                  f'(runs: ' + ', '.join(f'{p[1]:.2f}' for p in pairs) + ')')
    finally:
        subprocess.run(['git', '-C', str(ROOT), 'worktree', 'remove', '--force', str(base)],
                       capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
