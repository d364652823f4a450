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
The bundled config's relative input topics follow the node's namespace and remappings.

The node runs as a process (the real entry point) with ``config/three_finger_paper.yaml``;
a probe node checks over DDS which topics it subscribes and publishes, and drives it with
wrenches on those topics until ``stability_index`` comes out where it should.
"""
from __future__ import annotations

import math
import os
import sys
import time

from domains import module_domain

DOMAIN = module_domain(7)  # this run's domain + 7, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from geometry_msgs.msg import WrenchStamped  # noqa: E402
from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402
from node_support import (  # noqa: E402
    CONFIG, DT_NS, forward_wrench, read_until, start_node, stop_node, T0_NS, wrench_msg)
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402


def _run(ros_args, inputs, node_namespace, index_topic, absent):
    """
    Start the node with ``ros_args``, check its graph, drive it and return its index values.

    ``inputs``: the absolute wrench topic of each finger (config order) the node must subscribe;
    ``node_namespace``: the namespace it must subscribe them from; ``index_topic``: where its
    ``~/stability_index`` must appear; ``absent``: topics nobody may subscribe or publish.
    Returns ``(index values, node start-up lines)``.
    """
    config = load_config(CONFIG)
    proc = start_node(DOMAIN, '--params-file', str(CONFIG), *ros_args)
    context = Context()
    rclpy.init(args=[], context=context, domain_id=DOMAIN)
    probe = rclpy.create_node('namespace_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    lines: list[str] = []
    try:
        lines = read_until(proc, 'monitoring 3 fingers')
        assert any('monitoring 3 fingers' in line for line in lines), ''.join(lines)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        pubs = [probe.create_publisher(WrenchStamped, t, qos) for t in inputs]
        index: list[float] = []
        sub = probe.create_subscription(Float64, index_topic, lambda m: index.append(m.data),
                                        1000)

        def spin_until(predicate, timeout=20.0):
            end = time.monotonic() + timeout
            while time.monotonic() < end and not predicate():
                executor.spin_once(timeout_sec=0.05)
            return predicate()

        def subscribers():
            return [[(i.node_name, i.node_namespace)
                     for i in probe.get_subscriptions_info_by_topic(t)] for t in inputs]

        # node names come with the participant's discovery data, possibly after the endpoints
        expected = [[('grasp_monitor', node_namespace)]] * len(inputs)
        assert spin_until(lambda: sub.get_publisher_count() and subscribers() == expected), (
            subscribers(), ''.join(lines))
        assert all(p.get_subscription_count() == 1 for p in pubs)
        for topic in absent:
            assert probe.count_subscribers(topic) == 0, topic
            assert probe.count_publishers(topic) == 0, topic
        # the node's inputs are best effort: publish in rounds until ten samples came out
        for k in range(0, 300, 30):
            for i in range(k, k + 30):
                for pub, finger in zip(pubs, config.contacts):
                    pub.publish(wrench_msg(T0_NS + i * DT_NS, forward_wrench(finger, 3.0),
                                           finger.frame_id))
            if spin_until(lambda: len(index) >= 10, timeout=3.0):
                break
    finally:
        executor.shutdown(timeout_sec=1.0)
        probe.destroy_node()
        rclpy.try_shutdown(context=context)
        code, out = stop_node(proc)
    assert code == 0, ''.join(lines) + out
    assert len(index) >= 10, (len(index), ''.join(lines) + out)
    assert all(math.isfinite(v) and v > config.stability_threshold for v in index), index
    return index, lines


def test_node_namespace_moves_the_bundled_input_topics():
    """``__ns:=/left_hand``: inputs and outputs under /left_hand, nothing at the root."""
    fingers = ('f1', 'f2', 'f3')
    inputs = [f'/left_hand/{f}/wrench' for f in fingers]
    _, lines = _run(['-r', '__ns:=/left_hand'], inputs, '/left_hand',
                    '/left_hand/grasp_monitor/stability_index',
                    absent=[f'/{f}/wrench' for f in fingers]
                    + ['/grasp_monitor/stability_index'])
    started = next(line for line in lines if 'monitoring 3 fingers' in line)
    for f, topic in zip(fingers, inputs):
        assert f'{f} <- {topic}' in started, started


def test_remapping_one_finger_input():
    """``f1/wrench:=/ft_thumb/wrench`` moves finger f1 only; f2 and f3 keep their topics."""
    inputs = ['/ft_thumb/wrench', '/f2/wrench', '/f3/wrench']
    _, lines = _run(['-r', 'f1/wrench:=/ft_thumb/wrench'], inputs, '/',
                    '/grasp_monitor/stability_index', absent=['/f1/wrench'])
    started = next(line for line in lines if 'monitoring 3 fingers' in line)
    assert 'f1 <- /ft_thumb/wrench' in started, started
