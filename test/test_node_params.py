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
Parameters of the grasp_monitor node: start-up and run-time validation, updates, int literals.

Start-up failures run the real entry point in a subprocess (exit status 2, one line naming the
parameter); run-time changes go through ``set_parameters`` and through the parameter service.
"""
from __future__ import annotations

import math
import os
import sys
import time

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(2)  # this run's domain + 2, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from geometry_msgs.msg import WrenchStamped  # noqa: E402
from grasp_stiffness_ros.core.errors import GraspConfigError  # noqa: E402
from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402
from grasp_stiffness_ros.core.parameters import (  # noqa: E402
    FINGER_PARAMETERS, GLOBAL_PARAMETERS)
from grasp_stiffness_ros.ros.node import GraspMonitorNode  # noqa: E402
from grasp_stiffness_ros.ros.params import prepare_ros_args  # noqa: E402
from node_support import (  # noqa: E402
    base_parameters, CONFIG, DT_NS, forward_wrench, Harness, read_until, reference_states,
    start_node, stop_node, T0_NS, wrench_msg)
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402


INT_LITERALS_YAML = """\
/**:
  ros__parameters:
    fingers: [f1, f2]
    stability_threshold: 1000
    characteristic_length: 0
    tare_samples: 10
    contacts:
      f1:
        sensor_position: [0, 0.05, 0]
        sensor_orientation: [0.7071067811865476, 0, 0, 0.7071067811865476]
        object_radius: 1
      f2:
        sensor_position: [0, -0.05, 0]
        sensor_orientation: [-0.7071067811865476, 0, 0, 0.7071067811865476]
"""

#: (parameter, value as -p text) invalid at start-up; the message must name the parameter.
STARTUP_INVALID = [
    ('stability_threshold', '-1.0'),
    ('contacts.f1.fingertip_radii', '[0.01, -0.01, 0.01]'),
    ('model', 'banana'),
    ('contacts.f2.sensor_orientation', '[0.0, 0.0, 0.0, 2.0]'),
    ('object.material', 'unobtainium'),
    ('stale_timeout', '0.0001'),
    ('contacts.f3.wrench_sign', '0.5'),
    # issue #14: the bounds, refused at start-up as grasp-stiffness params refuses them
    ('diagnostic_period', '1.0e-9'),
    ('tare_samples', '1000000'),
    ('contacts.f1.sensor_position', '[1.0e200, 0.0, 0.0]'),
]


@pytest.fixture(scope='module')
def startup_failures():
    """Start one node per invalid value, all at once (they fail fast); collect the results."""
    procs = [(name, start_node(DOMAIN, '--params-file', str(CONFIG), '-p', f'{name}:={value}'))
             for name, value in STARTUP_INVALID]
    missing = start_node(DOMAIN, '--params-file', str(CONFIG), '-p', 'fingers:=[f1, f2, f3, f4]')
    results = {}
    for name, proc in procs + [('contacts.f4', missing)]:
        try:
            out, _ = proc.communicate(timeout=60)
        except Exception:
            proc.kill()
            out, _ = proc.communicate()
        results[name] = (proc.returncode, out)
    return results


@pytest.mark.parametrize('name', [n for n, _ in STARTUP_INVALID] + ['contacts.f4'])
def test_invalid_parameter_at_startup_exits_2_naming_it(startup_failures, name):
    code, out = startup_failures[name]
    assert code == 2, out
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) == 1, out  # one clear line
    assert name in lines[0]
    assert 'invalid parameter' in lines[0]


def test_unparseable_params_file_exits_2(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    fingers: [f1\n')
    proc = start_node(DOMAIN, '--params-file', str(bad))
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 2, out
    assert len([line for line in out.splitlines() if line.strip()]) == 1, out


#: Other nodes' parameters (and a typo) in the shared ``/**`` block (issue #11, bring-up).
SHARED_EXTRA = """\
    robot_description: '<robot/>'
    other_node_param: 3
    stabilty_threshold: 5.0
"""


def test_other_nodes_parameters_in_a_shared_file_are_a_warning(tmp_path):
    """The node starts with them, warns once naming them, and publishes."""
    text = CONFIG.read_text(encoding='utf-8')
    block = '/**:\n  ros__parameters:\n'
    assert text.count(block) == 1
    shared = tmp_path / 'shared.yaml'
    shared.write_text(text.replace(block, block + SHARED_EXTRA), encoding='utf-8')
    config = load_config(CONFIG)
    proc = start_node(DOMAIN, '--params-file', str(shared),
                      '-p', 'contacts.f4.sensor_position:=[0.0, 0.0, 0.0]')
    context = Context()
    rclpy.init(args=[], context=context, domain_id=DOMAIN)
    probe = rclpy.create_node('shared_file_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    try:
        lines = read_until(proc, 'monitoring 3 fingers')
        assert any('monitoring 3 fingers' in line for line in lines), ''.join(lines)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        pubs = [probe.create_publisher(WrenchStamped, f.wrench_topic, qos)
                for f in config.contacts]
        index = []
        probe.create_subscription(Float64, '/grasp_monitor/stability_index',
                                  lambda m: index.append(m.data), 1000)

        def spin_until(predicate, timeout=30.0):
            end = time.monotonic() + timeout
            while time.monotonic() < end and not predicate():
                executor.spin_once(timeout_sec=0.05)
            return predicate()

        assert spin_until(lambda: all(p.get_subscription_count() for p in pubs)
                          and probe.count_publishers('/grasp_monitor/stability_index'))
        # the node's inputs are best effort: publish in rounds until ten samples came out
        for k in range(0, 300, 30):
            for i in range(k, k + 30):
                for pub, finger in zip(pubs, config.contacts):
                    pub.publish(wrench_msg(T0_NS + i * DT_NS, forward_wrench(finger, 3.0),
                                           finger.frame_id))
            if spin_until(lambda: len(index) >= 10, timeout=3.0):
                break
        assert len(index) >= 10, len(index)
        assert all(math.isfinite(v) and v > config.stability_threshold for v in index)
    finally:
        executor.shutdown(timeout_sec=1.0)
        probe.destroy_node()
        rclpy.try_shutdown(context=context)
        code, out = stop_node(proc)
    assert code == 0, ''.join(lines) + out
    warnings = [line for line in lines if 'robot_description' in line]
    assert len(warnings) == 1, ''.join(lines)
    warning = warnings[0]
    assert warning.startswith('[WARN]') and '[grasp_monitor]' in warning, warning
    for name in ('robot_description', 'other_node_param', 'stabilty_threshold',
                 'contacts.f4.sensor_position'):
        assert name in warning, warning
    assert "did you mean 'stability_threshold'" in warning
    assert "finger 'f4' is not listed in fingers" in warning


def test_integer_literals_params_file_in_process(tmp_path):
    path = tmp_path / 'ints.yaml'
    path.write_text(INT_LITERALS_YAML)
    context = Context()
    with prepare_ros_args(['--ros-args', '--params-file', str(path)]) as args:
        rclpy.init(args=args, context=context)
    try:
        node = GraspMonitorNode(context=context)
        try:
            threshold = node.get_parameter('stability_threshold')
            assert threshold.type_ == Parameter.Type.DOUBLE and threshold.value == 1000.0
            position = node.get_parameter('contacts.f1.sensor_position')
            assert position.type_ == Parameter.Type.DOUBLE_ARRAY
            assert list(position.value) == [0.0, 0.05, 0.0]
            assert node.get_parameter('contacts.f1.object_radius').value == 1.0
            assert node.get_parameter('characteristic_length').value == 0.0
            assert node.get_parameter('tare_samples').type_ == Parameter.Type.INTEGER
            assert node.config.stability_threshold == 1000.0
            np.testing.assert_array_equal(node.config.contacts[0].sensor_position,
                                          [0.0, 0.05, 0.0])
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_integer_literals_params_file_subprocess(tmp_path):
    """The entry point accepts the file (rcl alone rejects the mixed list) and stops on SIGINT."""
    path = tmp_path / 'ints.yaml'
    path.write_text(INT_LITERALS_YAML)
    proc = start_node(DOMAIN, '--params-file', str(path), '-p', 'alert_hysteresis:=0',
                      '-p', 'contacts.f2.fingertip_center:=[0, 0, 0.0]')
    lines = read_until(proc, 'monitoring 2 fingers')
    code, out = stop_node(proc)
    text = ''.join(lines) + out
    assert 'monitoring 2 fingers' in text, text
    assert 'threshold 1000' in text
    assert code == 0, text


def test_model_dependent_defaults():
    params = {**base_parameters(), 'model': 'paper'}
    for name in ('normal_stiffness', 'partial_slip', 'index'):
        params.pop(name, None)
    params['index'] = 'scaled'  # explicit: kept
    context = Context()
    rclpy.init(args=[], context=context)
    try:
        node = GraspMonitorNode(
            context=context, parameter_overrides=[
                Parameter(k, value=list(v) if isinstance(v, tuple) else v)
                for k, v in params.items()])
        try:
            assert node.get_parameter('model').value == 'paper'
            assert node.get_parameter('normal_stiffness').value == 'secant'
            assert node.get_parameter('partial_slip').value is False
            assert node.get_parameter('index').value == 'scaled'
            assert node.config.normal_stiffness == 'secant'
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_every_spec_parameter_is_declared_with_a_descriptor():
    context = Context()
    rclpy.init(args=[], context=context)
    params = base_parameters()
    try:
        node = GraspMonitorNode(context=context, parameter_overrides=[
            Parameter(k, value=list(v) if isinstance(v, tuple) else v)
            for k, v in params.items()])
        try:
            names = [p.name for p in GLOBAL_PARAMETERS]
            names += [p.full_name(f) for f in ('f1', 'f2', 'f3') for p in FINGER_PARAMETERS]
            for name in names:
                assert node.has_parameter(name), name
            d = node.describe_parameter('stability_threshold')
            assert d.description and d.floating_point_range
            assert d.floating_point_range[0].from_value == 0.0
            assert node.describe_parameter('fingers').read_only
            assert node.describe_parameter('contacts.f1.wrench_topic').read_only
            assert not node.describe_parameter('contacts.f1.sensor_position').read_only
            assert node.describe_parameter('tare_samples').integer_range[0].from_value == 1
            assert 'rad' in node.describe_parameter('contacts.f1.fingertip_half_angle').description
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


#: (parameter, invalid run-time value).
RUNTIME_INVALID = [
    ('stability_threshold', -5.0),
    ('stability_threshold', 'abc'),
    ('contacts.f1.fingertip_radii', [0.01, 0.0, 0.01]),
    ('contacts.f1.fingertip_radii', [0.01, 0.01]),
    ('alert_hysteresis', 1.0),
    ('friction_coefficient', 0.0),
    ('contacts.f2.sensor_orientation', [0.0, 0.0, 0.0, 2.0]),
    ('object.material', 'unobtainium'),
    ('normal_stiffness', 'banana'),
    ('stale_timeout', 0.0001),
    ('contacts.f3.wrench_sign', 0.5),
    ('contacts.f1.object_radius', 0.0),
    ('contacts.f1.object_radius', -0.005),
    ('partial_slip', 1),
    ('fingers', ['f1', 'f2']),
    ('contacts.f1.frame_id', 'other'),
    # issue #14: bounds, and hostile types through the run-time path
    ('stale_timeout', 2 ** 63 - 1),  # an INTEGER for a double: was accepted, broke the timers
    ('pose_timeout', 1e300),
    ('diagnostic_period', 1e-9),
    ('diagnostic_period', math.inf),
    ('tare_samples', 2 ** 62),
    ('tare_samples', -5),
    ('tare_samples', True),
    ('alert_clear_samples', 2.0),
    ('max_force', 'abc'),
    ('stability_threshold', math.nan),
    ('contacts.f1.sensor_position', [1e200, 0.0, 0.0]),
    ('contacts.f1.sensor_position', []),
    ('contacts.f1.fingertip_radii', [0.01, 0.01, 0.01, 0.01]),
    ('contacts.f1.fingertip_center', [True, False, True]),
    ('object.inertia', [1e9, 1.0, 1.0, 0.0, 0.0, 0.0]),
]


@pytest.fixture(scope='class')
def harness():
    with Harness(base_parameters()) as h:
        yield h


class TestRuntime:
    """Run-time changes on one node (it lives for this class only)."""

    @pytest.mark.parametrize('name,value', RUNTIME_INVALID)
    def test_runtime_invalid_value_rejected_naming_it(self, harness, name, value):
        node = harness.node
        before = node.get_parameter(name).value
        config_before = node.config
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful
        assert name in result.reason, result.reason
        assert node.get_parameter(name).value == before
        assert node.config is config_before

    def test_runtime_rejection_through_the_parameter_service(self, harness):
        client = AsyncParameterClient(harness.io, 'grasp_monitor')
        assert harness.spin_until(lambda: client.services_are_ready())
        future = client.set_parameters([Parameter('contacts.f1.fingertip_radii',
                                                  value=[0.01, -0.02, 0.01])])
        assert harness.spin_until(future.done)
        result = future.result().results[0]
        assert not result.successful
        assert 'contacts.f1.fingertip_radii' in result.reason
        assert 'element 1' in result.reason

    def test_huge_timeout_through_the_service_is_refused_and_the_node_keeps_working(
            self, harness):
        """An int64 ``stale_timeout`` was accepted and broke the timers (issue #14)."""
        h = harness
        client = AsyncParameterClient(h.io, 'grasp_monitor')
        assert h.spin_until(lambda: client.services_are_ready())
        # (rclpy's check of the descriptor's range, made from the same spec bound, answers
        # first: 'out of range Min: 0.001, Max: 3600.0')
        for name, value, bound in (('stale_timeout', 2 ** 63 - 1, '3600'),
                                   ('diagnostic_period', 1e-9, '0.1')):
            future = client.set_parameters([Parameter(name, value=value)])
            assert h.spin_until(future.done)
            result = future.result().results[0]
            assert not result.successful
            assert name in result.reason and bound in result.reason, result.reason
        before = h.node.get_parameter('stale_timeout').value
        result = h.node.set_parameters([Parameter('stale_timeout', value=0.2)])[0]
        assert result.successful, result.reason
        assert h.node.monitor.sync.stale_timeout_ns == 200_000_000
        assert h.node.set_parameters([Parameter('stale_timeout', value=before)])[0].successful

    def test_runtime_updates_applied(self, harness):
        h = harness
        config = h.config
        stamp = [T0_NS]

        def publish(n, P=3.0):
            rows = []
            for _ in range(n):
                stamp[0] += DT_NS
                rows.append((stamp[0], [forward_wrench(f, P, 0.0, 0.0) for f in config.contacts]))
            h.publish_samples(rows)
            count = len(h.index) + n
            assert h.spin_until(lambda: len(h.index) >= count)
            return rows

        publish(30)
        index_before = h.index[-1]
        assert index_before > 9000.0  # 3 N: stable under three_finger_paper.yaml
        assert 'unstable' not in h.alerts[-1].message

        # an integer literal through the parameter service: coerced to a double and applied
        client = AsyncParameterClient(h.io, 'grasp_monitor')
        assert h.spin_until(lambda: client.services_are_ready())
        future = client.set_parameters([Parameter('stability_threshold', value=50000)])
        assert h.spin_until(future.done)
        assert future.result().results[0].successful, future.result().results[0].reason
        value = h.node.get_parameter('stability_threshold')
        assert value.type_ == Parameter.Type.DOUBLE and value.value == 50000.0
        assert h.node.monitor.config.stability_threshold == 50000.0
        publish(5)
        assert h.spin_until(lambda: 'unstable' in h.alerts[-1].message)

        # a pose update (the gripper moved f1): the index follows MonitorCore with the new pose
        new_position = [0.05, 0.0, 0.002]
        result = h.node.set_parameters([Parameter('contacts.f1.sensor_position',
                                                  value=new_position)])[0]
        assert result.successful, result.reason
        np.testing.assert_array_equal(h.node.config.contacts[0].sensor_position, new_position)
        start = len(h.index)
        rows = publish(10)
        params = {**h.parameters, 'stability_threshold': 50000.0,
                  'contacts.f1.sensor_position': new_position}
        _, reference = reference_states(params, rows)
        np.testing.assert_allclose(h.index[start:], [s.index for s in reference], rtol=1e-9)
        assert abs(h.index[-1] - index_before) > 1e-6 * index_before

        # back to the file's values
        results = h.node.set_parameters([
            Parameter('stability_threshold', value=9000.0),
            Parameter('contacts.f1.sensor_position', value=[0.05, 0.0, 0.0])])
        assert all(r.successful for r in results)
        assert h.node.config.stability_threshold == 9000.0

    def test_atomic_update_validates_the_merged_set(self, harness):
        node = harness.node
        # sync_slop above the current stale_timeout alone is invalid, together with a larger
        # stale_timeout it is valid: set atomically
        result = node.set_parameters_atomically([Parameter('sync_slop', value=0.2),
                                                 Parameter('stale_timeout', value=0.5)])
        assert result.successful, result.reason
        assert node.monitor.sync.sync_slop_ns == 200_000_000
        assert node.monitor.sync.stale_timeout_ns == 500_000_000
        result = node.set_parameters_atomically([Parameter('sync_slop', value=0.0005),
                                                 Parameter('stale_timeout', value=0.1)])
        assert result.successful
        result = node.set_parameters([Parameter('sync_slop', value=0.2)])[0]
        assert not result.successful and 'stale_timeout' in result.reason


def test_startup_error_in_process_raises_naming_it():
    params = {**base_parameters(), 'contacts.f2.fingertip_radii': [0.01, 0.01, -1.0]}
    context = Context()
    rclpy.init(args=[], context=context)
    try:
        with pytest.raises(GraspConfigError, match='contacts.f2.fingertip_radii'):
            GraspMonitorNode(context=context, parameter_overrides=[
                Parameter(k, value=list(v) if isinstance(v, tuple) else v)
                for k, v in params.items()])
    finally:
        rclpy.try_shutdown(context=context)
