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
Core speed: one 3-finger update (sensing, stiffness, K, eigen, alerts) and the batch API.

Targets (docs/design.md §7): per-sample update median <= 50 us; batch >= 200 000 samples/s.
The batch figure is the median of the calls after the first in the process (the first also pays
for first-touching its result memory, reported beside it). Baseline run alongside: a
straightforward numpy implementation of the same sample (per-contact
6x6 adjoints, ``Ad K_c Ad^T`` summed, ``eigh``), so the ratio shows what the fast path buys.

    .venv/bin/python benchmarks/bench_core.py [--samples 200000] [--repeats 7] [--measures]

``--measures`` adds the optional measures' cost (core/measures.py: index_std, natural
frequency, Ferrari-Canny epsilon), printed separately; the targets are those of the defaults.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import statistics
import sys
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'test'))

from grasp_stiffness_ros.core.grasp_stiffness import (  # noqa: E402, I100
    contact_stiffness_matrix, grasp_stiffness)
from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402
from grasp_stiffness_ros.core.pipeline import GraspPipeline  # noqa: E402
import numpy as np  # noqa: E402


def sample_wrenches(config, P, rng):
    """Object-on-fingertip wrenches of a squeeze with tangential load and torsion."""
    out = []
    for f in config.contacts:
        R = np.asarray(f.sensor_rotation)
        # direction from the fingertip centre to the grasp origin, sensor frame
        centre = np.asarray(f.sensor_position) + R @ np.asarray(f.fingertip_center)
        n = R.T @ (-centre / np.linalg.norm(centre))
        c = np.asarray(f.fingertip_center) + np.asarray(f.fingertip_radii) * n
        t = rng.normal(size=3)
        t -= t.dot(n) * n
        t *= 0.2 * P / max(np.linalg.norm(t), 1e-12)
        force = -P * n + t
        moment = np.cross(c, force) + 1e-3 * n
        out.append(tuple(float(v) for v in np.r_[force, moment]))
    return out


def baseline_update(config, wrench_list, pipeline):
    """Return eigh(K) of the same sample the textbook way: per-contact adjoints and congruences."""
    # Reuse the package's sensing results so only the assembly + eigen route differs.
    state = pipeline.update(0, wrench_list)
    R = np.array([np.array(f.frame_grasp) for f in state.fingers])
    p = np.array([f.point_grasp for f in state.fingers])
    Kc = contact_stiffness_matrix([f.normal_stiffness for f in state.fingers],
                                  [f.tangential_stiffness for f in state.fingers],
                                  [f.torsional_stiffness for f in state.fingers])
    K = grasp_stiffness(R, p, Kc)
    return np.linalg.eigh(K)


def time_per_call(fn, calls, repeats):
    """Median over ``repeats`` of the mean time per call, in microseconds."""
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        runs.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(runs), runs


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--samples', type=int, default=200_000)
    parser.add_argument('--repeats', type=int, default=7)
    parser.add_argument('--config', default=str(ROOT / 'config' / 'three_finger_paper.yaml'))
    parser.add_argument('--measures', action='store_true',
                        help='also time the optional measures (printed separately)')
    args = parser.parse_args()
    config = load_config(args.config)
    rng = np.random.default_rng(0)
    wrenches = sample_wrenches(config, 5.0, rng)
    pipeline = GraspPipeline(config)
    state = pipeline.update(0, wrenches)
    assert all(f.in_contact for f in state.fingers), [f.status for f in state.fingers]

    per_sample, runs = time_per_call(lambda: pipeline.update(0, wrenches), 5000, args.repeats)
    base, _ = time_per_call(lambda: baseline_update(config, wrenches, pipeline), 2000,
                            args.repeats)
    print(f'per-sample update (3 fingers): median {per_sample:.1f} us '
          f'(runs {", ".join(f"{r:.1f}" for r in runs)}); target <= 50 us')
    print(f'baseline (update + per-contact Ad K_c Ad^T + eigh): median {base:.1f} us')

    N = args.samples
    W = np.empty((N, len(config.contacts), 6))
    for i in range(N // 1000):
        P = 0.5 + 9.5 * (i + 0.5) / (N // 1000)
        W[i * 1000:(i + 1) * 1000] = np.array(sample_wrenches(config, P, rng))
    W[(N // 1000) * 1000:] = W[0]
    stamps = np.arange(N, dtype=np.int64) * 1_000_000
    # The first call in a process also pays for the first touch of its ~1 kB/sample of result
    # memory (slow on this VM: ~2.7 ms/MB); the throughput is the median of the calls after it.
    batch_runs = []
    for _ in range(1 + max(5, args.repeats // 2)):
        batch = GraspPipeline(config)
        t0 = time.perf_counter()
        batch.update_many(stamps, W)
        batch_runs.append(N / (time.perf_counter() - t0))
    first, batch_runs = batch_runs[0], batch_runs[1:]
    rate = statistics.median(batch_runs)
    print(f'batch update_many: median {rate:,.0f} samples/s over {N} samples '
          f'({", ".join(f"{r:,.0f}" for r in batch_runs)}); target >= 200,000')
    print(f'  first call in this process: {first:,.0f} samples/s (fresh result memory)')
    loop_rate = 1e6 / per_sample
    print(f'batch / per-sample loop: {rate / loop_rate:.1f}x')
    ok = per_sample <= 50.0 and rate >= 200_000
    print('targets met' if ok else 'TARGETS NOT MET')
    if args.measures:
        optional_measures(config, wrenches, W[:20_000], stamps[:20_000], per_sample, rate,
                          args.repeats)
    return 0 if ok else 1


def optional_measures(config, wrenches, W, stamps, per_sample, rate, repeats):
    """Time each optional measure on its own: per sample (us) and in the batch (samples/s)."""
    noise = {}
    for f in config.fingers:
        noise[f'contacts.{f}.force_noise_std'] = 0.02
        noise[f'contacts.{f}.torque_noise_std'] = 2e-4
    inertia = {'object.mass': 0.2, 'object.inertia': [2e-4, 1.5e-4, 1e-4, 1e-5, 0.0, 0.0]}
    cases = {
        'index_std (noise given, read per sample)': noise,
        'index_std + alert_confidence 2': noise | {'alert_confidence': 2.0},
        'natural_frequency_min (inertia given)': inertia,
        'index: frequency': inertia | {'index': 'frequency', 'stability_threshold': 1.0},
    }
    print('optional measures (cost over the defaults; the targets are for the defaults):')
    for name, changes in cases.items():
        pipe = GraspPipeline(config.with_changes(changes))
        t, _ = time_per_call(lambda: pipe.update(0, wrenches).index_std, 300, repeats)
        n = len(W) // 4 if 'index_std' in name else len(W)
        runs = []
        for _ in range(3):
            batch = GraspPipeline(config.with_changes(changes))
            t0 = time.perf_counter()
            batch.update_many(stamps[:n], W[:n])
            runs.append(n / (time.perf_counter() - t0))
        r = statistics.median(runs)
        print(f'  {name}: per-sample {t:.1f} us (+{t - per_sample:.1f}); batch {r:,.0f} '
              f'samples/s ({1e6 / r - 1e6 / rate:+.2f} us/sample)')
    cfg = config.with_changes({'ferrari_canny': True})
    pipe = GraspPipeline(cfg)
    state = pipe.update(0, wrenches)
    t, _ = time_per_call(lambda: pipe.epsilon_of(state), 20, repeats)
    n = 100
    batch = GraspPipeline(cfg)
    t0 = time.perf_counter()
    batch.update_many(stamps[:n], W[:n])
    per = (time.perf_counter() - t0) / n * 1e6
    print(f'  epsilon (ferrari_canny, 8 edges): per call {t / 1000:.1f} ms; batch '
          f'{per / 1000:.1f} ms/sample')


if __name__ == '__main__':
    sys.exit(main())
