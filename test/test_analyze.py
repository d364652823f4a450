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
Test grasp-stiffness analyze on the bundled bags and on hand-made bags.

Outputs, ground truth, expected alerts, closed-form index, and the documented errors for bad bags.
"""
import csv
import json
from pathlib import Path
import shutil
import subprocess
import sys

from grasp_stiffness_ros.bag.analyze import analyze
from grasp_stiffness_ros.core.param_file import load_config
from grasp_stiffness_ros.sim import simulate
from grasp_support import squeeze_wrench
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())
TS = get_typestore(Stores.ROS2_JAZZY)
MS = 1_000_000


def cli(*args):
    return subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


def ground_truth(bag):
    """Read the expected events and true contact points {(finger, stamp_ns): xyz} from a bag."""
    events, contacts = [], {}
    with AnyReader([bag], default_typestore=TS) as reader:
        conns = [c for c in reader.connections if c.topic.startswith('/ground_truth/')]
        for conn, _, raw in reader.messages(connections=conns):
            if conn.topic == '/ground_truth/events':
                events.append(json.loads(reader.deserialize(raw, conn.msgtype).data))
            elif conn.topic.endswith('/contact'):
                msg = reader.deserialize(raw, conn.msgtype)
                finger = conn.topic.split('/')[2]
                stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                contacts[finger, stamp] = (msg.point.x, msg.point.y, msg.point.z)
    return events, contacts


def read_csv(path):
    with open(path, newline='') as fh:
        rows = list(csv.DictReader(fh))
    return rows


@pytest.fixture(scope='module')
def analysed(tmp_path_factory):
    out = {}
    for bag in BAGS:
        d = tmp_path_factory.mktemp(bag.name)
        analysis, status = analyze(bag, bag / 'grasp_monitor.yaml', d)
        assert status == 0
        out[bag.name] = (bag, d, analysis)
    return out


def test_outputs_follow_the_contract(analysed):
    for name, (bag, d, analysis) in analysed.items():
        for f in ('samples.csv', 'summary.json', 'results.mcap', 'index.png'):
            assert (d / f).stat().st_size > 0, (name, f)
        header = next(csv.reader(open(d / 'samples.csv')))
        assert header[:10] == ['stamp_ns', 'index', 'raw_min_eigenvalue', 'level'] + [
            f'eig_{i}' for i in range(6)]
        for finger in analysis.config.fingers:
            assert all(f'{finger}.{c}' in header for c in (
                'in_contact', 'contact_x', 'contact_y', 'contact_z', 'normal_x', 'normal_y',
                'normal_z', 'normal_force', 'tangential_force', 'torsion'))
        summary = json.loads((d / 'summary.json').read_text())
        assert summary['samples'] == len(read_csv(d / 'samples.csv'))
        assert set(summary['index']) == {'min', 'median', 'max'}
        assert 'NaN' not in (d / 'summary.json').read_text()
        for ev in summary['alerts']:
            assert set(ev) >= {'stamp_ns', 'kind', 'finger', 'level', 'message'}
        # results.mcap opens with rosbags and holds one index per sample at the input stamps.
        with AnyReader([d / 'results.mcap'], default_typestore=TS) as reader:
            conns = [c for c in reader.connections
                     if c.topic == '/grasp_monitor/stability_index']
            got = [(t, reader.deserialize(raw, c.msgtype).data)
                   for c, t, raw in reader.messages(connections=conns)]
        assert [t for t, _ in got] == analysis.result.stamp_ns.tolist()
        np.testing.assert_array_equal([v for _, v in got], analysis.result.index)


TOLERANCE_NS = {'stale': 5 * MS, 'bad_input': 2 * MS, 'contact_lost': 10 * MS}


def test_expected_alerts_fire_at_ground_truth_times(analysed):
    """Every alert bags/README.md lists fires within tolerance of its ground-truth start."""
    for name, (bag, d, analysis) in analysed.items():
        events, _ = ground_truth(bag)
        raised = [e for e in analysis.events if e['event'] == 'raised']
        start = int(analysis.result.stamp_ns[0])
        for ev in events:
            tol = TOLERANCE_NS.get(ev['kind'], 15 * MS)
            t0 = max(ev['start_ns'], start)
            hits = [r for r in raised if r['kind'] == ev['kind'] and r['finger'] == ev['finger']
                    and abs(r['stamp_ns'] - t0) <= tol]
            # An alert already active at the expected start (raised earlier, not cleared) counts.
            active = [i for i, a in enumerate(analysis.result.alerts)
                      if (ev['kind'], ev['finger']) in a
                      and abs(int(analysis.result.stamp_ns[i]) - t0) <= tol]
            assert hits or active, (name, ev)


def test_contact_points_match_ground_truth(analysed):
    errors = []
    # Pair by the finger's own stamp: re-read the per-finger stamps from the sample wrenches.
    for name, (bag, d, analysis) in analysed.items():
        _, truth = ground_truth(bag)
        cfg = analysis.config
        stamps_by_finger = {}
        with AnyReader([bag], default_typestore=TS) as reader:
            for finger in cfg.fingers:
                conns = [c for c in reader.connections if c.topic == f'/{finger}/wrench']
                stamps_by_finger[finger] = sorted(
                    (lambda m: m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)(
                        reader.deserialize(raw, c.msgtype))
                    for c, _, raw in reader.messages(connections=conns))
        r = analysis.result
        for j, finger in enumerate(cfg.fingers):
            own = np.asarray(stamps_by_finger[finger])
            ref = r.stamp_ns
            for i in np.flatnonzero(r.in_contact[:, j] & (r.normal_force[:, j] > 1.0))[::11]:
                # the finger's stamp is within sync_slop below the sample stamp
                k = np.searchsorted(own, ref[i], side='right') - 1
                cands = [own[q] for q in (k, k - 1) if q >= 0 and (finger, own[q]) in truth]
                stamp = min(cands, key=lambda s: abs(s - ref[i]))
                errors.append(np.linalg.norm(r.point[i, j] - np.array(truth[finger, stamp])))
    errors = np.asarray(errors)
    assert len(errors) > 500
    print(f'contact-point error under noise: median {np.median(errors) * 1e3:.4f} mm, '
          f'p99 {np.percentile(errors, 99) * 1e3:.4f} mm, n = {len(errors)}')
    # Noise model: 4 mN / 0.02 N mm plus quantisation, P > 1 N: tenths of a mm at worst.
    assert np.percentile(errors, 99) < 0.3e-3
    assert np.median(errors) < 0.05e-3


def test_noise_free_bag_recovers_contact_points_to_round_off(tmp_path):
    bag = simulate('three_finger_hold', tmp_path / 'exact', seed=3, noise=False)
    analysis, status = analyze(bag, bag / 'grasp_monitor.yaml', tmp_path / 'out')
    assert status == 0
    _, truth = ground_truth(bag)
    r = analysis.result
    checked = 0
    stamps = {}
    with AnyReader([bag], default_typestore=TS) as reader:
        for finger in analysis.config.fingers:
            conns = [c for c in reader.connections if c.topic == f'/{finger}/wrench']
            stamps[finger] = np.array(sorted(
                reader.deserialize(raw, c.msgtype).header.stamp.nanosec
                + 1_000_000_000 * reader.deserialize(raw, c.msgtype).header.stamp.sec
                for c, _, raw in reader.messages(connections=conns)))
    for j, finger in enumerate(analysis.config.fingers):
        own = stamps[finger]
        for i in np.flatnonzero(r.in_contact[:, j])[::5]:
            k = np.searchsorted(own, r.stamp_ns[i], side='right') - 1
            for q in (k, k - 1):
                if q >= 0 and (finger, own[q]) in truth and abs(own[q] - r.stamp_ns[i]) <= 5e5:
                    err = np.linalg.norm(r.point[i, j] - np.array(truth[finger, own[q]]))
                    assert err < 1e-9 * 0.01, (finger, i, err)  # 1e-9 of the tip size
                    checked += 1
                    break
    assert checked > 500


def test_bag_written_directly_with_rosbags_gives_the_closed_form_index(tmp_path):
    """A plain rosbags bag (not the simulator's): 5 N squeeze -> 13 849 N/m (CM section 4.6)."""
    params = ROOT / 'config' / 'three_finger_paper.yaml'
    cfg = load_config(params)
    WrenchStamped = TS.types['geometry_msgs/msg/WrenchStamped']
    Header = TS.types['std_msgs/msg/Header']
    Time = TS.types['builtin_interfaces/msg/Time']
    Wrench = TS.types['geometry_msgs/msg/Wrench']
    Vector3 = TS.types['geometry_msgs/msg/Vector3']
    qos = Qos(QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE,
              QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
    path = tmp_path / 'plain'
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = [writer.add_connection(f.wrench_topic if f.wrench_topic.startswith('/')
                                       else '/' + f.wrench_topic,
                                       WrenchStamped.__msgtype__, typestore=TS,
                                       offered_qos_profiles=[qos])
                 for f in cfg.contacts]
        t0 = 1_600_000_000 * 1_000_000_000
        for k in range(200):
            for j, f in enumerate(cfg.contacts):
                w = squeeze_wrench(f, 5.0)
                stamp = t0 + k * MS + j * 50_000
                msg = WrenchStamped(
                    Header(Time(stamp // 1_000_000_000, stamp % 1_000_000_000), f'tip{j}'),
                    Wrench(Vector3(*w[:3]), Vector3(*w[3:])))
                writer.write(conns[j], stamp + 200_000,
                             TS.serialize_cdr(msg, WrenchStamped.__msgtype__))
    analysis, status = analyze(path, params, tmp_path / 'out')
    assert status == 0
    assert len(analysis.result.index) == 200
    np.testing.assert_allclose(analysis.result.index, 13849, rtol=5e-4)
    assert all(not a for a in analysis.result.alerts[1:]) or all(
        k == 'hertz_validity' for a in analysis.result.alerts for k, _ in a)


def test_truncated_bag_keeps_what_came_before(tmp_path):
    src = ROOT / 'bags' / 'three_finger_hold'
    bag = tmp_path / 'cut'
    shutil.copytree(src, bag)
    mcap = bag / 'three_finger_hold.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(len(data) * 0.6)])
    out = tmp_path / 'out'
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', out, '--quiet')
    assert r.returncode == 1, r.stderr
    assert 'three_finger_hold.mcap' in r.stderr
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['error'] and summary['samples'] > 1000
    assert len(read_csv(out / 'samples.csv')) == summary['samples']


def test_missing_topic_wrong_type_and_bad_params_exit_2(tmp_path):
    bag = ROOT / 'bags' / 'three_finger_hold'
    r = cli('analyze', bag, '--params', ROOT / 'bags' / 'two_finger_pinch' / 'grasp_monitor.yaml',
            '--out', tmp_path / 'a', '--quiet')
    assert r.returncode == 2 and '/left/wrench' in r.stderr
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', tmp_path / 'b',
            '--quiet', '--remap', '/f1/wrench:=/ground_truth/f1/contact')
    assert r.returncode == 2 and '/ground_truth/f1/contact' in r.stderr
    assert 'PointStamped' in r.stderr
    bad = tmp_path / 'bad.yaml'
    bad.write_text((bag / 'grasp_monitor.yaml').read_text().replace(
        'friction_coefficient: 0.8', 'friction_coefficient: -0.8'))
    r = cli('analyze', bag, '--params', bad, '--out', tmp_path / 'c', '--quiet')
    assert r.returncode == 2 and 'friction_coefficient' in r.stderr


def test_start_end_and_remap(tmp_path):
    bag = ROOT / 'bags' / 'three_finger_hold'
    analysis, status = analyze(bag, bag / 'grasp_monitor.yaml', tmp_path / 'w', start_s=1.0,
                               end_s=2.0)
    assert status == 0
    t = (analysis.result.stamp_ns - analysis.result.stamp_ns[0]) / 1e9
    assert 995 <= len(t) <= 1001 and t[-1] <= 1.0
