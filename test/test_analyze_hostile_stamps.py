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
``grasp-stiffness analyze`` on real MCAP bags with hostile stamps and data (issue #14).

Ten far-future stamps (``sec = 2**31 - 1``) cost those ten messages only, with exit 0 (the bag
is readable: rejected messages are data, counted in summary.json, not a break); every finger
NaN for half a second raises ``not_monitored`` (ERROR) and clears it after good samples.
"""
import json
from pathlib import Path
import subprocess
import sys

from grasp_stiffness_ros.bag.analyze import analyze
from grasp_stiffness_ros.core.param_file import load_config
import numpy as np
import pytest

rosbags_typesys = pytest.importorskip('rosbags.typesys')
rosbag2 = pytest.importorskip('rosbags.rosbag2')

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'three_finger_paper.yaml'
TS = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
T = TS.types
WS = 'geometry_msgs/msg/WrenchStamped'
T0 = 1_700_000_000 * 1_000_000_000
DT = 1_000_000
FAR_SEC = 2 ** 31 - 1


def wrench_raw(stamp_ns, values):
    vec = T['geometry_msgs/msg/Vector3']
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    msg = T[WS](T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](sec, nsec), ''),
                T['geometry_msgs/msg/Wrench'](vec(*values[:3]), vec(*values[3:])))
    return bytes(TS.serialize_cdr(msg, WS))


def good_wrenches(config):
    """Per finger a 3 N contact at the facing pole: f = -P n, m = c x f (sensor frame)."""
    out = []
    for finger in config.contacts:
        n = np.asarray(finger.facing, dtype=float)
        c = np.asarray(finger.fingertip_center, dtype=float) + finger.fingertip_radii[0] * n
        f = -3.0 * n
        out.append([float(v) for v in np.concatenate([f, np.cross(c, f)])])
    return out


def write_bag(path, ticks=3000, far=(), nan_ticks=range(0), jump_at=None):
    """
    Write a bag of three fingers at 1 kHz; ``far``: ticks where f1 also sends a 2038 stamp.

    ``jump_at``: from this tick on every stamp is 20 s earlier (the log times go on).
    """
    config = load_config(CONFIG)
    good = good_wrenches(config)
    writer = rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP)
    with writer:
        conns = [writer.add_connection(f'/f{j + 1}/wrench', WS, typestore=TS) for j in range(3)]
        for k in range(ticks):
            for j in range(3):
                stamp = log = T0 + k * DT + j * 7000
                if jump_at is not None and k >= jump_at:
                    stamp -= 20_000_000_000
                values = [float('nan')] * 6 if k in nan_ticks else good[j]
                writer.write(conns[j], log + 150_000, wrench_raw(stamp, values))
                if j == 0 and k in far:
                    writer.write(conns[0], stamp + 160_000,
                                 wrench_raw(FAR_SEC * 1_000_000_000 + k, good[0]))
    return path


def test_ten_far_future_stamps_lose_nothing_but_themselves(tmp_path):
    far = tuple(range(100, 2900, 280))
    assert len(far) == 10
    clean = write_bag(tmp_path / 'clean')
    hostile = write_bag(tmp_path / 'hostile', far=far)
    a_clean, s_clean = analyze(clean, CONFIG, tmp_path / 'out_clean')
    a_bad, s_bad = analyze(hostile, CONFIG, tmp_path / 'out_bad')
    assert s_clean == s_bad == 0
    assert a_bad.result.stamp_ns.tolist() == a_clean.result.stamp_ns.tolist()
    assert len(a_bad.result.stamp_ns) >= 2990
    np.testing.assert_array_equal(a_bad.result.index, a_clean.result.index)
    summary = json.loads((tmp_path / 'out_bad' / 'summary.json').read_text())
    assert summary['samples'] == len(a_clean.result.stamp_ns)
    assert summary['rejected']['stamp_ahead'] == 10
    assert summary['rejected']['out_of_order'] == 0
    assert summary['rejected_per_finger']['f1']['stamp_ahead'] == 10
    raised = [e for e in summary['alerts'] if e['event'] == 'raised']
    assert len([e for e in raised if (e['kind'], e['finger']) == ('bad_input', 'f1')]) == 10
    assert not [e for e in raised if e['kind'] in ('not_monitored', 'clock_jump')]
    # the CLI says the same: exit 0, the CSV has every sample
    out = tmp_path / 'cli'
    proc = subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', 'analyze', str(hostile),
                           '--params', str(CONFIG), '--out', str(out), '--quiet'],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = (out / 'samples.csv').read_text().splitlines()
    assert len(rows) - 1 == len(a_clean.result.stamp_ns)


def test_every_finger_nan_raises_not_monitored_offline(tmp_path):
    bag = write_bag(tmp_path / 'nan', ticks=2000, nan_ticks=range(800, 1300))
    analysis, status = analyze(bag, CONFIG, tmp_path / 'out')
    assert status == 0
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    events = [e for e in summary['alerts'] if e['kind'] == 'not_monitored']
    assert [e['event'] for e in events] == ['raised', 'cleared']
    assert events[0]['level'] == 2
    # raised stale_timeout (0.1 s) into the fault, on the log times; cleared after it
    start = T0 + 800 * DT
    assert 100_000_000 < events[0]['stamp_ns'] - start <= 102_000_000
    assert events[1]['stamp_ns'] > T0 + 1300 * DT
    assert summary['rejected']['bad_input'] == 1500
    kinds = {(e['kind'], e['finger']) for e in summary['alerts'] if e['event'] == 'raised'}
    assert {('bad_input', 'f1'), ('bad_input', 'f2'), ('bad_input', 'f3')} <= kinds


def test_a_whole_stream_clock_jump_resets_and_raises_clock_jump(tmp_path):
    bag = write_bag(tmp_path / 'jump', ticks=3000, jump_at=1500)
    analysis, status = analyze(bag, CONFIG, tmp_path / 'out', window_messages=1000)
    assert status == 0
    stamps = analysis.result.stamp_ns
    after = stamps[stamps < T0]
    assert len(after) >= 1495 and len(stamps) >= 2990  # both time lines, nothing lost
    assert after[0] - (T0 - 20_000_000_000 + 1500 * DT) <= 100_000_000
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    jumps = [e for e in summary['alerts'] if e['kind'] == 'clock_jump']
    assert [e['event'] for e in jumps] == ['raised', 'cleared']
    assert jumps[0]['level'] == 1
    assert summary['rejected']['out_of_order'] <= 3
