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
Replay every bundled bag into the live ``grasp_monitor`` node over real DDS.

Each bag is replayed by ``grasp-stiffness replay``: the node publishes the same index sequence
as ``analyze`` on the same bag (every sample, same stamps, to 1e-9), the same contact points as
``analyze``'s results.mcap (same poses of the same fingers per sample), the same alert changes,
and the expected alerts of bags/README.md at their ground-truth times. Every published message
passes an RViz-style finiteness check, also while a finger is off contact (``contact_loss``: a
finger lifts).
"""
import json
import math
import os
from pathlib import Path
import subprocess
import sys
import time

# Message modules do not read ROS_DOMAIN_ID; rclpy is imported after module_domain.
from diagnostic_msgs.msg import DiagnosticStatus
from domains import module_domain

DOMAIN = module_domain(6)  # this run's domain + 6, localhost discovery

from geometry_msgs.msg import PoseArray  # noqa: E402
from grasp_stiffness_ros.bag.analyze import analyze  # noqa: E402
from grasp_stiffness_ros.core.alerts import alert_message  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa
from rviz_check import marker_array_problems, pose_array_problems  # noqa: E402
from std_msgs.msg import Float64, Float64MultiArray  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())
MS = 1_000_000


def env():
    e = dict(os.environ)
    e['PYTHONPATH'] = str(ROOT) + os.pathsep + e.get('PYTHONPATH', '')
    e['PYTHONUNBUFFERED'] = '1'
    return e


def node_command(params, topics):
    cmd = [sys.executable, '-m', 'grasp_stiffness_ros', 'monitor', '--ros-args',
           '--params-file', str(params)]
    for t in topics:  # reliable deep inputs: a counting test must not lose messages
        for key, value in (('reliability', 'reliable'), ('history', 'keep_last'),
                           ('depth', '5000')):
            cmd += ['-p', f'qos_overrides.{t}.subscription.{key}:={value}']
    for name in ('stability_index', 'contact_points', 'stiffness'):
        cmd += ['-p', f'qos_overrides./grasp_monitor/{name}.publisher.depth:=10000']
    cmd += ['-p', 'qos_overrides./grasp_monitor/alert.publisher.depth:=500']
    return cmd


class Listener:
    def __init__(self):
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('bag_replay_listener', context=self.context)
        deep = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000,
                          reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.index, self.points, self.alerts = [], [], []
        self.poses, self.stiffness, self.markers = [], [], []
        self.node.create_subscription(Float64, '/grasp_monitor/stability_index',
                                      lambda m: self.index.append(m.data), deep)
        self.node.create_subscription(PoseArray, '/grasp_monitor/contact_points',
                                      self.on_points, deep)
        self.node.create_subscription(Float64MultiArray, '/grasp_monitor/stiffness',
                                      lambda m: self.stiffness.append(list(m.data)), deep)
        self.node.create_subscription(MarkerArray, '/grasp_monitor/markers',
                                      self.markers.append, deep)
        self.node.create_subscription(DiagnosticStatus, '/grasp_monitor/alert',
                                      self.alerts.append, latched)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def on_points(self, msg):
        """Keep a ~/contact_points message and its stamp."""
        self.points.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
        self.poses.append(msg)

    def clear(self):
        """Forget every message received."""
        for series in (self.index, self.points, self.alerts, self.poses, self.stiffness,
                       self.markers):
            series.clear()

    def spin_until(self, predicate, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not predicate():
            self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture(scope='module')
def listener():
    lst = Listener()
    yield lst
    lst.close()


def values(status):
    return {kv.key: kv.value for kv in status.values}


@pytest.mark.parametrize('bag', BAGS, ids=[b.name for b in BAGS])
def test_live_node_matches_offline_analysis(bag, listener, tmp_path):
    params = bag / 'grasp_monitor.yaml'
    analysis, status = analyze(bag, params, tmp_path / 'offline')
    assert status == 0
    r = analysis.result
    expected_stamps = r.stamp_ns.tolist()
    topics = list(analysis.topics)
    listener.clear()
    node = subprocess.Popen(node_command(params, topics), env=env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        # Outputs are volatile: the listener must be connected before the first sample.
        outputs = ('/grasp_monitor/stability_index', '/grasp_monitor/contact_points',
                   '/grasp_monitor/alert', '/grasp_monitor/stiffness', '/grasp_monitor/markers')
        assert listener.spin_until(lambda: all(listener.node.count_publishers(t) >= 1
                                               for t in outputs), 30.0)
        listener.spin_until(lambda: False, 1.0)
        replay = subprocess.Popen(
            [sys.executable, '-m', 'grasp_stiffness_ros', 'replay', str(bag), '--topics',
             *topics, '--wait-subscribers', '1', '--wait-timeout', '30',
             '--qos-depth', '20000'],
            env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        listener.spin_until(lambda: replay.poll() is not None, 120.0)
        _, err = replay.communicate(timeout=10)
        assert replay.returncode == 0, err
        n = len(expected_stamps)
        # The node evaluates the last samples when its watchdog sees the stream stop (1 s).
        got = listener.spin_until(lambda: len(listener.index) >= n and
                                  len(listener.points) >= n and
                                  len(listener.stiffness) >= n, 30.0)
        if not got:
            missing = sorted(set(expected_stamps) - set(listener.points))
            print('missing', len(missing), (missing[0] - expected_stamps[0]) / 1e9,
                  (missing[-1] - expected_stamps[0]) / 1e9)
            extra = sorted(set(listener.points) - set(expected_stamps))
            t0 = expected_stamps[0]
            print('extra', len(extra), [(e - t0) / 1e9 for e in extra[:8]])
            print('missing first', [(e - t0) / 1e9 for e in missing[:8]])
            print('live around', [(e - t0) / 1e9 for e in listener.points[1495:1510]])
            os.killpg(node.pid, 2)
            Path('/tmp/nodeout.txt').write_text(node.communicate(timeout=20)[0])
        assert got, (len(listener.index), n)
        listener.spin_until(lambda: False, 0.5)  # nothing more may arrive
    finally:
        if node.poll() is None:
            os.killpg(node.pid, 2)
        out, _ = node.communicate(timeout=20)
    assert node.returncode == 0, out[-2000:]
    assert listener.points == expected_stamps  # every sample, none missing, same stamps
    np.testing.assert_allclose(listener.index, r.index, rtol=1e-9, atol=1e-9)
    compare_contact_points(listener.poses, tmp_path / 'offline' / 'results.mcap', r)
    check_finite(bag, listener, r)

    # The samples' own alert sets (the node merges the monitor's rejection-time bad_input
    # into `alerts` as the messages arrive, which analyze has no arrival order for).
    live = [(int(values(a)['stamp_ns']), values(a)['sample_alerts']) for a in listener.alerts
            if values(a).get('source') == 'sample']
    offline = [(int(r.stamp_ns[i]), alert_message(r.alerts[i]))
               for i in np.flatnonzero(r.alerts_changed)]
    assert live == offline

    # The expected alerts of bags/README.md, from the bag's ground truth, fire live too.
    with open(bag / 'metadata.yaml'):
        pass
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == '/ground_truth/events']
        events = [json.loads(reader.deserialize(raw, c.msgtype).data)
                  for c, _, raw in reader.messages(connections=conns)]
    raised_at = {}
    for stamp, message in live:
        for part in message.split('; ') if message else []:
            kind, _, fingers = part.partition(': ')
            for finger in (fingers.split(', ') if fingers else ['']):
                raised_at.setdefault((kind, finger), []).append(stamp)
    for ev in events:
        t0 = max(ev['start_ns'], expected_stamps[0])
        tol = 15 * MS
        stamps = raised_at.get((ev['kind'], ev['finger']), [])
        # active at the expected start: some change at or before t0 + tol lists it
        assert any(s <= t0 + tol for s in stamps), (bag.name, ev)


def pose_values(msg):
    """Give the poses of a PoseArray as an (n, 7) array ``x, y, z, qx, qy, qz, qw``."""
    return np.array([(p.position.x, p.position.y, p.position.z, p.orientation.x,
                      p.orientation.y, p.orientation.z, p.orientation.w)
                     for p in msg.poses]).reshape(-1, 7)


def compare_contact_points(live, results_mcap, r):
    """
    Check that the node's ~/contact_points equal results.mcap's, sample by sample.

    Same fingers (the ones in contact, in fingers order, the others left out), same poses.
    """
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores
    with AnyReader([results_mcap], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == '/grasp_monitor/contact_points']
        offline = [reader.deserialize(raw, c.msgtype)
                   for c, _, raw in reader.messages(connections=conns)]
    assert len(offline) == len(live) == len(r.stamp_ns)
    in_contact = r.in_contact
    for i, (a, b) in enumerate(zip(live, offline)):
        assert a.header.frame_id == b.header.frame_id
        assert (a.header.stamp.sec, a.header.stamp.nanosec) == (b.header.stamp.sec,
                                                                b.header.stamp.nanosec)
        got, want = pose_values(a), pose_values(b)
        # the same finger set: offline poses are the in-contact fingers' points, in order
        np.testing.assert_array_equal(want[:, :3], r.point_grasp[i][in_contact[i]])
        assert got.shape == want.shape, (i, got.shape, want.shape)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9, err_msg=f'sample {i}')


def check_finite(bag, listener, r):
    """Every message the node published passes the RViz-style check; K and the index finite."""
    for msg in listener.poses:
        assert pose_array_problems(msg) == []
    assert listener.markers, 'no marker message'
    for msg in listener.markers:
        assert marker_array_problems(msg) == []
    for data in listener.stiffness:
        assert len(data) == 36 and all(math.isfinite(v) for v in data)
    assert all(math.isfinite(v) for v in listener.index)
    if bag.name == 'contact_loss':
        # not vacuous: samples with a finger off contact while another holds, and markers
        # deleting that finger's ids while showing the others
        partial = [i for i, msg in enumerate(listener.poses)
                   if 0 < len(msg.poses) < r.in_contact.shape[1]]
        assert len(partial) > 100
        assert any(
            {m.action for m in msg.markers if m.ns == 'contact'} == {Marker.ADD, Marker.DELETE}
            for msg in listener.markers)
