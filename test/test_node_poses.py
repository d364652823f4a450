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
The node with live fingertip poses over real DDS (loopback), and ``analyze`` on the same data.

A helper node publishes the moving-gripper scenario of ``pose_scenario.py`` (wrenches at 1 kHz,
sensor poses at 100 Hz running one pose period ahead, a 200 ms gap in the poses, a pose in the
wrong frame and one with a non-unit quaternion). The node's index must equal MonitorCore's on the
same messages, and the offline analysis of a bag holding the same messages must equal the node.
"""
from __future__ import annotations

import os
from pathlib import Path
import sys

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(23)  # this run's domain + 23, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from geometry_msgs.msg import PoseStamped  # noqa: E402
from grasp_stiffness_ros.bag.analyze import analyze  # noqa: E402
from grasp_stiffness_ros.core.monitor import MonitorCore  # noqa: E402
from grasp_stiffness_ros.ros.conversions import ns_to_stamp  # noqa: E402
from node_support import diag_values, Harness  # noqa: E402
import numpy as np  # noqa: E402
from pose_scenario import (  # noqa: E402
    alert_runs, config, feed_live, GRASP_FRAME, messages, parameters, pose_at, POSE_TOPICS)
import pytest  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
import yaml  # noqa: E402

N = 1200
#: pose periods 40..59 (400..590 ms) missing: the last pose before is at 390 ms
GAP = ((40, 60),)


def bad_poses(cfg):
    """Give the scenario's two rejected poses (finger left): a wrong frame, a non-unit q."""
    return {20: ('world', pose_at(cfg, 0, 200)[1]), 30: (GRASP_FRAME, (0.0, 0.0, 0.1, 1.2))}


def pose_msg(stamp_ns, frame, p, q) -> PoseStamped:
    """Build a PoseStamped."""
    msg = PoseStamped()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame
    pos, ori = msg.pose.position, msg.pose.orientation
    pos.x, pos.y, pos.z = (float(v) for v in p)
    ori.x, ori.y, ori.z, ori.w = (float(v) for v in q)
    return msg


def pose_overrides(depth: int = 1000) -> dict[str, object]:
    """Give QoS overrides making the pose inputs reliable and deep (exact counts)."""
    out: dict[str, object] = {}
    for topic in POSE_TOPICS:
        out[f'qos_overrides.{topic}.subscription.reliability'] = 'reliable'
        out[f'qos_overrides.{topic}.subscription.depth'] = depth
    return out


@pytest.fixture(scope='module')
def run():
    """Feed one node the scenario; give the harness outputs, the messages and the reference."""
    cfg = config()
    msgs = messages(cfg, N, pose_gaps=GAP, bad_poses=bad_poses(cfg))
    with Harness({**parameters(), **pose_overrides(), 'diagnostic_period': 0.2}) as h:
        node = h.node
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        pose_pubs = [h.io.create_publisher(PoseStamped, t, reliable) for t in POSE_TOPICS]
        assert h.spin_until(lambda: all(p.get_subscription_count() >= 1 for p in pose_pubs))
        histories = node.monitor.pose_histories
        sent = [0, 0]
        since_spin = 0
        for m in msgs:
            if m[0] == 'pose':
                _, j, stamp, frame, p, q = m
                pose_pubs[j].publish(pose_msg(stamp, frame, p, q))
                sent[j] += 1
                # the node has it (or counted it rejected) before any later wrench
                assert h.spin_until(lambda: all(
                    histories[k].received + sum(node.monitor.finger_rejected[k][r]
                                                for r in ('wrong_frame', 'bad_input'))
                    >= sent[k] for k in range(2)))
            else:
                h.publish(m[1], m[2], m[3])
                since_spin += 1
                if since_spin >= 40:
                    since_spin = 0
                    for _ in range(40):
                        h.executor.spin_once(timeout_sec=0.0)
        h.settle([N, N])
        h.spin_for(0.3)
        reference = MonitorCore(cfg)
        states = feed_live(reference, msgs)[:len(h.index)]
        yield h, msgs, reference, states


def test_node_index_equals_the_core_on_the_same_moving_poses(run):
    h, _, _, states = run
    assert len(h.index) == N == len(states)
    ref = np.array([s.index for s in states])
    np.testing.assert_allclose(h.index, ref, rtol=1e-9, atol=1e-9)
    # the poses move the index: up by more than a third over the closing
    assert ref[-1] > 1.3 * ref[0]


def test_pose_stale_raised_when_the_poses_stop_and_cleared_when_they_resume(run):
    h, _, _, states = run
    alerts = [s.alerts for s in states]
    # raised 100 ms after the last pose before the gap (390 ms); the pose of 600 ms releases
    # it, cleared after alert_clear_samples (20)
    assert alert_runs(alerts, 'pose_stale', 'left') == [(491, 618)]
    messages_seen = [diag_values(a).get('alerts', '') for a in h.sample_alerts()]
    raised = [k for k, m in enumerate(messages_seen) if 'pose_stale: left, right' in m]
    assert raised, messages_seen
    assert 'pose_stale' not in messages_seen[-1]
    assert any('pose_stale' in m for m in messages_seen[raised[0]:]) and any(
        'pose_stale' not in m for m in messages_seen[raised[-1]:])


def test_wrong_frame_and_non_unit_quaternion_poses_are_rejected(run):
    h, _, reference, states = run
    node = h.node
    for core in (node.monitor, reference):
        assert core.finger_rejected[0]['wrong_frame'] == 1
        assert core.finger_rejected[0]['bad_input'] == 1
        assert core.finger_rejected[1]['wrong_frame'] == 0
    # reported in /diagnostics as every other rejection
    _, values = h.finger_diag(0)
    assert values['rejected.wrong_frame'] == '1' and values['rejected.bad_input'] == '1'
    # and raised bad_input at the next samples
    assert alert_runs([s.alerts for s in states], 'bad_input', 'left')[:2] == [
        (201, 220), (301, 320)]


def _write_bag(path: Path, msgs) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores
    ts = get_typestore(Stores.ROS2_JAZZY)
    pose_t = ts.types['geometry_msgs/msg/PoseStamped']
    wrench_t = ts.types['geometry_msgs/msg/WrenchStamped']
    header_t, time_t = ts.types['std_msgs/msg/Header'], ts.types['builtin_interfaces/msg/Time']
    point_t, quat_t = ts.types['geometry_msgs/msg/Point'], ts.types['geometry_msgs/msg/Quaternion']
    pose_inner, wrench_inner = ts.types['geometry_msgs/msg/Pose'], ts.types[
        'geometry_msgs/msg/Wrench']
    vec_t = ts.types['geometry_msgs/msg/Vector3']

    def header(stamp, frame):
        return header_t(stamp=time_t(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id=frame)

    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    with writer:
        conns = {}
        for topic, mtype in (('/left/wrench', wrench_t), ('/right/wrench', wrench_t),
                             (POSE_TOPICS[0], pose_t), (POSE_TOPICS[1], pose_t)):
            conns[topic] = writer.add_connection(topic, mtype.__msgtype__, typestore=ts)
        log = msgs[0][2]
        for m in msgs:
            log += 1000  # the publishing order
            if m[0] == 'pose':
                _, j, stamp, frame, p, q = m
                msg = pose_t(header=header(stamp, frame), pose=pose_inner(
                    position=point_t(x=p[0], y=p[1], z=p[2]),
                    orientation=quat_t(x=q[0], y=q[1], z=q[2], w=q[3])))
                writer.write(conns[POSE_TOPICS[j]], log, ts.serialize_cdr(msg, pose_t.__msgtype__))
            else:
                _, j, stamp, w = m
                msg = wrench_t(header=header(stamp, ''), wrench=wrench_inner(
                    force=vec_t(x=w[0], y=w[1], z=w[2]), torque=vec_t(x=w[3], y=w[4], z=w[5])))
                topic = ('/left/wrench', '/right/wrench')[j]
                writer.write(conns[topic], log, ts.serialize_cdr(msg, wrench_t.__msgtype__))


def _nested(flat: dict[str, object]) -> dict:
    out: dict = {}
    for name, value in flat.items():
        node = out
        *parents, leaf = name.split('.')
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = list(value) if isinstance(value, tuple) else value
    return out


def test_offline_analyze_of_a_bag_with_pose_topics_equals_the_live_node(run, tmp_path):
    h, msgs, _, states = run
    bag = tmp_path / 'moving_gripper'
    _write_bag(bag, msgs)
    params = tmp_path / 'params.yaml'
    params.write_text(yaml.safe_dump({'/**': {'ros__parameters': _nested(parameters())}}))
    analysis, status = analyze(bag, params, tmp_path / 'out')
    assert status == 0
    r = analysis.result
    assert len(r.index) == N
    np.testing.assert_allclose(r.index, h.index, rtol=1e-9, atol=1e-9)
    assert r.alerts == [s.alerts for s in states]
    assert analysis.core.finger_rejected[0]['wrong_frame'] == 1
    assert analysis.core.finger_rejected[0]['bad_input'] == 1
    events = [(e['kind'], e['finger'], e['event']) for e in analysis.events
              if e['kind'] == 'pose_stale']
    assert events == [('pose_stale', 'left', 'raised'), ('pose_stale', 'right', 'raised'),
                      ('pose_stale', 'left', 'cleared'), ('pose_stale', 'right', 'cleared')]


def test_default_pose_qos_matches_reliable_and_best_effort_publishers():
    with Harness(parameters()) as h:
        node = h.node
        pubs = [h.io.create_publisher(PoseStamped, POSE_TOPICS[0], QoSProfile(
                    depth=10, reliability=ReliabilityPolicy.RELIABLE)),
                h.io.create_publisher(PoseStamped, POSE_TOPICS[1], QoSProfile(
                    depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))]
        subs = node._pose_subscriptions
        assert h.spin_until(lambda: all(s.get_publisher_count() >= 1 for s in subs.values()))
        assert node.pose_topics == POSE_TOPICS
        cfg = node.config
        histories = node.monitor.pose_histories

        def received():
            return all(hist.received >= 1 for hist in histories)

        for k in range(50):  # best effort: publish until something arrives
            for j, pub in enumerate(pubs):
                p, q = pose_at(cfg, j, 0)
                pub.publish(pose_msg(10**18 + k, GRASP_FRAME, p, q))
            if h.spin_until(received, timeout=0.2):
                break
        assert received()
