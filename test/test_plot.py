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
index.png plotting (bag/plot.py) against independent results.

The envelope against a brute-force min/max per column, the incremental Envelope against the
one-shot one, alert intervals from events, PNGs written for a bundled bag and for a one-hour
10 M-sample series.
"""
from pathlib import Path
import subprocess
import sys
import time

from grasp_stiffness_ros.bag.plot import Envelope, envelope, Interval, intervals_from_events
from grasp_stiffness_ros.bag.plot import plot_index_samples, time_unit
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def brute_envelope(t, y, t0, width, columns):
    """Min and max of the finite values of each column, one column at a time."""
    y = np.asarray(y, float).reshape(len(t), -1)
    lo = np.full((columns, y.shape[1]), np.nan)
    hi = lo.copy()
    col = np.clip((np.asarray(t) - t0) // width, 0, columns - 1)
    for c in range(columns):
        for k in range(y.shape[1]):
            v = y[col == c, k]
            v = v[np.isfinite(v)]
            if v.size:
                lo[c, k], hi[c, k] = v.min(), v.max()
    return lo, hi


@pytest.mark.parametrize('shuffle', [False, True])
def test_envelope_equals_brute_force(shuffle):
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.integers(0, 3_000_000, 5000)) + 10**18  # repeats and gaps
    y = rng.normal(size=(5000, 3))
    y[rng.random((5000, 3)) < 0.05] = np.nan
    y[1000:1400] = np.nan  # whole columns without a finite sample
    if shuffle:
        p = rng.permutation(len(t))
        t, y = t[p], y[p]
    env = envelope(t, y, 97)
    width = int(env.t_ns[1] - env.t_ns[0])
    assert env.t_ns[0] == t.min() and env.t_ns[-1] + width > t.max()
    lo, hi = brute_envelope(t, y, int(t.min()), width, 97)
    np.testing.assert_array_equal(env.lo, lo)
    np.testing.assert_array_equal(env.hi, hi)
    assert np.isnan(env.lo).any()
    one = envelope(t, y[:, 0], 97)
    np.testing.assert_array_equal(one.hi, hi[:, 0])


def test_envelope_accumulator_equals_one_shot_and_stays_bounded():
    rng = np.random.default_rng(2)
    n = 200_000
    t = 5 * 10**17 + np.cumsum(rng.integers(1, 2_000_000, n))
    y = np.stack([np.sin(np.arange(n) / 500.0), rng.normal(size=n)], 1)
    acc = Envelope(bins=64)
    sizes = set()
    for a in range(0, n, 7919):  # uneven chunks, the span grows with every chunk
        acc.add(t[a:a + 7919], y[a:a + 7919])
        sizes.add((acc.lo.shape, acc.hi.shape))
    assert sizes == {((64, 2), (64, 2))}
    res = acc.result()
    width = int(res.t_ns[1] - res.t_ns[0])
    assert width * 64 > t[-1] - t[0] >= width * 32  # doubled just enough
    lo, hi = brute_envelope(t, y, int(t[0]), width, 64)
    np.testing.assert_array_equal(res.lo, lo)
    np.testing.assert_array_equal(res.hi, hi)
    fixed = Envelope(bins=64, span_ns=int(t[-1] - t[0]))
    fixed.add(t, y)
    w = int(fixed.result().t_ns[1] - fixed.result().t_ns[0])
    lo, hi = brute_envelope(t, y, int(t[0]), w, 64)
    np.testing.assert_array_equal(fixed.result().hi, hi)
    assert Envelope(8).result().t_ns.size == 0
    with pytest.raises(ValueError):
        Envelope(7)


def test_intervals_from_events():
    ev = [
        {'stamp_ns': 10, 'kind': 'unstable', 'finger': '', 'event': 'raised'},
        {'stamp_ns': 10, 'kind': 'slip_risk', 'finger': 'f1', 'event': 'raised'},
        {'stamp_ns': 15, 'kind': 'slip_risk', 'finger': 'f2', 'event': 'raised'},
        {'stamp_ns': 20, 'kind': 'slip_risk', 'finger': 'f1', 'event': 'cleared'},
        {'stamp_ns': 25, 'kind': 'slip_risk', 'finger': 'f1', 'event': 'cleared'},  # stray
        {'stamp_ns': 30, 'kind': 'unstable', 'finger': '', 'event': 'cleared'},
        {'stamp_ns': 40, 'kind': 'unstable', 'finger': '', 'event': 'raised'},
    ]
    assert intervals_from_events(ev, 99) == [
        Interval('slip_risk', 'f1', 10, 20), Interval('unstable', '', 10, 30),
        Interval('slip_risk', 'f2', 15, 99), Interval('unstable', '', 40, 99)]
    assert intervals_from_events([], 5) == []


def test_time_unit():
    assert time_unit(4.0) == ('s', 1.0)
    assert time_unit(600.0) == ('min', 60.0)
    assert time_unit(5 * 3600.0) == ('h', 3600.0)


def test_index_png_of_a_bundled_bag(tmp_path):
    bag = ROOT / 'bags' / 'slip_onset'
    r = subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', 'analyze', str(bag),
                        '--params', str(bag / 'grasp_monitor.yaml'), '--out', str(tmp_path),
                        '--quiet'], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    data = (tmp_path / 'index.png').read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 20_000


def test_one_hour_ten_million_samples(tmp_path):
    n = 10_000_000
    t = 10**18 + np.arange(n, dtype=np.int64) * 360_000  # 1 h
    s = np.arange(n) * 3.6e-4
    rng = np.random.default_rng(3)
    index = 12000 + 3000 * np.sin(s / 300) + rng.normal(0, 300, n)
    force = np.stack([2 + 0.5 * np.sin(s / 200 + k) for k in range(3)], 1)
    events = []
    for k in range(300):
        start = int(t[0] + k * 12 * 10**9)
        kind, finger = [('unstable', ''), ('slip_risk', 'f2'), ('stale', 'f3')][k % 3]
        events += [{'stamp_ns': start, 'kind': kind, 'finger': finger, 'event': 'raised'},
                   {'stamp_ns': start + 2 * 10**9, 'kind': kind, 'finger': finger,
                    'event': 'cleared'}]
    t0 = time.perf_counter()
    env = envelope(t, index, 1000)
    took = time.perf_counter() - t0
    assert took < 10.0, took
    assert env.hi.max() == index.max() and env.lo.min() == index.min()
    t0 = time.perf_counter()
    plot_index_samples(tmp_path / 'index.png', t, index, force, events,
                       fingers=['f1', 'f2', 'f3'], threshold=9000.0, min_contact_force=0.2)
    took = time.perf_counter() - t0
    assert took < 90.0, took
    assert (tmp_path / 'index.png').read_bytes().startswith(PNG_MAGIC)


def test_a_recording_without_samples_gives_an_empty_plot(tmp_path):
    """No sample (a bag that broke before its first): a valid PNG, no reshape error."""
    path = tmp_path / 'index.png'
    plot_index_samples(path, np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 3)), [],
                       fingers=['f1', 'f2', 'f3'])
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
