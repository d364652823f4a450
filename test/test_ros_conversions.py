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
The node's pure helpers without DDS.

Conversions, markers, diagnostics builders, parameter plumbing and the launch file.
"""
from __future__ import annotations

import math
from pathlib import Path

# Message modules do not read ROS_DOMAIN_ID; rclpy is imported after module_domain.
from builtin_interfaces.msg import Time
from domains import module_domain

DOMAIN = module_domain(4)  # this run's domain + 4, localhost discovery

from geometry_msgs.msg import WrenchStamped  # noqa: E402
from grasp_stiffness_ros.core.config import config_from_parameters  # noqa: E402
from grasp_stiffness_ros.core.conventions import Level  # noqa: E402
from grasp_stiffness_ros.core.monitor import MonitorCore  # noqa: E402
from grasp_stiffness_ros.core.param_file import load_parameters  # noqa: E402
from grasp_stiffness_ros.core.parameters import parameter_spec  # noqa: E402
from grasp_stiffness_ros.core.spatial import quaternion_from_rotation  # noqa: E402
from grasp_stiffness_ros.ros import conversions as cv  # noqa: E402
from grasp_stiffness_ros.ros.diagnostics import (  # noqa: E402
    diagnostic_array, diagnostic_array_cdr, merge_alerts, RateMeter)
from grasp_stiffness_ros.ros.markers import markers_message  # noqa: E402
from grasp_stiffness_ros.ros.params import (  # noqa: E402
    coerce_parameter, descriptor_for, prepare_ros_args)
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rviz_check import marker_array_problems, pose_array_problems  # noqa: E402
from visualization_msgs.msg import Marker  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'three_finger_paper.yaml'


def test_stamps_round_trip():
    for ns in (0, 1, 999_999_999, 1_000_000_000, 1_700_000_000_123_456_789):
        stamp = cv.ns_to_stamp(ns)
        assert 0 <= stamp.nanosec < 1_000_000_000
        assert cv.stamp_to_ns(stamp) == ns
    assert cv.stamp_to_ns(Time(sec=3, nanosec=5)) == 3_000_000_005


def test_wrench_from_msg():
    msg = WrenchStamped()
    msg.header.stamp = Time(sec=12, nanosec=34)
    msg.header.frame_id = 'f1_ft'
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = 1.0, 2.0, 3.0
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = 4.0, 5.0, 6.0
    assert cv.wrench_from_msg(msg) == (12_000_000_034, 'f1_ft', (1.0, 2.0, 3.0, 4.0, 5.0, 6.0))


@pytest.mark.parametrize('frame', ['', 'a', 'f1_ft', 'sensor_frame_1234567', 'é_frame'])
def test_wrench_from_cdr_equals_the_deserialised_message(frame):
    from rclpy.serialization import serialize_message
    msg = WrenchStamped()
    msg.header.stamp = Time(sec=-7, nanosec=999_999_999)
    msg.header.frame_id = frame
    msg.wrench.force.x, msg.wrench.torque.z = -1.5e-300, 6.25
    data = serialize_message(msg)
    assert cv.wrench_from_cdr(data) == cv.wrench_from_msg(msg)
    # more trailing bytes than the struct path reads: rclpy's deserialiser decides
    assert cv.wrench_from_cdr(data + b'\0' * 8) == cv.wrench_from_msg(msg)


def test_levels_as_bytes():
    for level in Level:
        b = cv.level_to_byte(level)
        assert isinstance(b, bytes) and len(b) == 1
        assert cv.level_from_byte(b) is level
        assert cv.level_from_byte(int(level)) is level
    assert cv.level_to_byte(Level.STALE) == b'\x03'


def test_quaternion_from_matrix_matches_the_core():
    rng = np.random.default_rng(3)
    rotations = []
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        x, y, z, w = q
        rotations.append(np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]))
    rotations += [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]),
                  np.diag([-1.0, -1.0, 1.0]), np.eye(3)]
    for R in rotations:
        got = cv.quaternion_from_matrix(R.tolist())
        np.testing.assert_allclose(got, quaternion_from_rotation(R), atol=1e-12)


@pytest.fixture(scope='module')
def states():
    """Two core states: all fingers in contact, and f3 out of contact."""
    config = config_from_parameters(load_parameters(CONFIG))
    core = MonitorCore(config)
    out = []
    for k, forces in enumerate(((3.0, 3.0, 3.0), (3.0, 3.0, 0.0))):
        stamp = 1_000_000_000 + k * 1_000_000
        for j, f in enumerate(config.contacts):
            n = np.asarray(f.facing)
            c = 0.01 * n
            force = -forces[j] * n
            out += core.on_wrench(j, stamp, '', tuple(np.concatenate([force,
                                                                      np.cross(c, force)])))
    assert len(out) == 2
    return config, core, out


def test_stiffness_message(states):
    _, _, (state, _) = states
    msg = cv.stiffness_message(state)
    dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
    assert dims == [('row', 6, 36), ('col', 6, 6)]
    assert list(msg.data) == state.stiffness.ravel().tolist()
    assert cv.index_message(state).data == state.index


@pytest.fixture(scope='module')
def lifted():
    """Give a core state with no finger in contact (every normal force zero)."""
    config = config_from_parameters(load_parameters(CONFIG))
    core = MonitorCore(config)
    out = []
    for j in range(len(config.contacts)):
        out += core.on_wrench(j, 1_000_000_000, '', (0.0,) * 6)
    assert len(out) == 1 and not any(f.in_contact for f in out[0].fingers)
    return out[0]


def test_contact_points_message(states, lifted):
    config, _, (full, partial) = states
    msg = cv.contact_points_message(full, 'object')
    assert len(msg.poses) == len(config.fingers) == 3
    assert cv.contact_slots(full) == [0, 1, 2]
    msg = cv.contact_points_message(partial, 'object')
    assert msg.header.frame_id == 'object'
    assert cv.stamp_to_ns(msg.header.stamp) == partial.stamp_ns
    # f3 is out of contact: left out, the others in fingers order, nothing but finite floats
    assert cv.contact_slots(partial) == [0, 1, -1]
    assert len(msg.poses) == 2
    assert pose_array_problems(msg) == []
    for pose, finger in zip(msg.poses, partial.fingers[:2]):
        np.testing.assert_allclose((pose.position.x, pose.position.y, pose.position.z),
                                   finger.point_grasp, atol=0)
        q = (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w)
        np.testing.assert_allclose(q, quaternion_from_rotation(np.array(finger.frame_grasp)),
                                   atol=1e-12)
    assert cv.contact_slots(lifted) == [-1, -1, -1]
    assert cv.contact_points_message(lifted, 'object').poses == []


def test_contact_points_leave_out_non_finite_geometry(states):
    """Leave out a finger flagged in contact but with a NaN or Inf point or frame."""
    import dataclasses
    _, _, (full, _) = states
    for bad in (math.nan, math.inf):
        fingers = list(full.fingers)
        fingers[1] = dataclasses.replace(fingers[1], point_grasp=(0.0, bad, 0.0))
        frame = [list(row) for row in fingers[2].frame_grasp]
        frame[2][2] = -bad
        fingers[2] = dataclasses.replace(fingers[2], frame_grasp=tuple(map(tuple, frame)))
        state = dataclasses.replace(full, fingers=fingers)
        assert cv.contact_slots(state) == [0, -1, -1]
        msg = cv.contact_points_message(state, 'object')
        assert len(msg.poses) == 1 and pose_array_problems(msg) == []
        markers = markers_message(state, 'object')
        assert marker_array_problems(markers) == []
        actions = {(m.ns, m.id): m.action for m in markers.markers}
        assert actions[('contact', 0)] == Marker.ADD
        assert actions[('contact', 1)] == actions[('force', 2)] == Marker.DELETE


@pytest.mark.parametrize('frame', ['object', '', 'a_longer_grasp_frame'])
def test_serialized_outputs_are_rclpy_serializations(states, lifted, frame):
    """
    Check the node's struct-built bytes against rclpy's serialization.

    rclpy deserializes them to the message the node would have built, and they equal its
    serialization but for the alignment padding (which Fast CDR leaves uninitialised).
    """
    from geometry_msgs.msg import PoseArray
    from rclpy.serialization import deserialize_message, serialize_message
    _, _, (full, partial) = states

    def fields(msg):
        return [msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id] + [
            repr(v) for pose in msg.poses for v in (
                pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
                pose.orientation.y, pose.orientation.z, pose.orientation.w)]

    for state, count in ((full, 3), (partial, 2), (lifted, 0)):
        ours = cv.contact_points_cdr(state, frame)
        expected = cv.contact_points_message(state, frame)
        assert len(expected.poses) == count
        assert fields(deserialize_message(ours, PoseArray)) == fields(expected)
        theirs = serialize_message(expected)
        assert len(ours) == len(theirs)
        if count:
            assert ours[-56 * count:] == theirs[-56 * count:]
        assert cv.index_cdr(state) == serialize_message(cv.index_message(state))


def test_markers(states, lifted):
    _, _, (full, partial) = states
    msg = markers_message(full, 'object')
    assert marker_array_problems(msg) == []
    keys = [(m.ns, m.id) for m in msg.markers]
    assert len(keys) == len(set(keys)) == 3 * 3 + 2
    assert all(m.action == Marker.ADD for m in msg.markers)
    assert all(m.header.frame_id == 'object' for m in msg.markers)
    force = {(m.ns, m.id): m for m in msg.markers}[('force', 0)]
    start, end = force.points
    # f1 pushes the object at (0.04, 0, 0) towards its centre: along -x
    assert end.x < start.x and abs(end.y - start.y) < 1e-12
    msg = markers_message(partial, 'object')
    assert marker_array_problems(msg) == []
    by_key = {(m.ns, m.id): m for m in msg.markers}
    # every id of every finger is in every message: RViz keeps a marker until it is deleted
    assert len(by_key) == len(msg.markers) == 3 * 3 + 2
    assert [by_key[(ns, 2)].action for ns in ('contact', 'normal', 'force')] == [
        Marker.DELETE] * 3
    assert by_key[('contact', 0)].action == Marker.ADD
    assert by_key[('weakest', 0)].action == Marker.ADD
    msg = markers_message(lifted, 'object')
    assert marker_array_problems(msg) == []
    assert len(msg.markers) == 3 * 3 + 2
    assert all(m.action == Marker.DELETE for m in msg.markers)


def test_markers_without_a_finite_weakest_direction(states):
    """Delete the weakest markers for a K with NaN (eigh fails) or a NaN eigenvector."""
    import dataclasses
    _, _, (full, _) = states
    nan_k = dataclasses.replace(full, decomposed=np.full((6, 6), math.nan))
    nan_w = dataclasses.replace(full)
    nan_w.__dict__['weakest'] = np.full(6, math.nan)  # the cached property, preset
    for state in (nan_k, nan_w):
        msg = markers_message(state, 'object')
        assert marker_array_problems(msg) == []
        actions = {(m.ns, m.id): m.action for m in msg.markers}
        assert actions[('weakest', 0)] == actions[('weakest', 1)] == Marker.DELETE
        assert actions[('contact', 0)] == Marker.ADD


def test_diagnostic_array_names_levels_and_keys(states):
    config, core, (_, partial) = states
    alerts = merge_alerts(partial.alerts, [('stale', 'f1')], config.fingers)
    msg = diagnostic_array(Time(sec=5), 'grasp_monitor', config, core, partial, alerts,
                           [1000.0, 999.0, 0.0], [2, 2, 2], ['/f1/wrench'] * 3)
    assert [s.name for s in msg.status] == [
        'grasp_monitor: grasp', 'grasp_monitor: finger f1', 'grasp_monitor: finger f2',
        'grasp_monitor: finger f3']
    assert cv.level_from_byte(msg.status[0].level) == Level.STALE
    assert cv.level_from_byte(msg.status[1].level) == Level.STALE
    values = {kv.key: kv.value for kv in msg.status[3].values}
    assert values['status'] == 'no_contact'
    assert values['in_contact'] == 'false'
    assert values['contact_points_slot'] == '-1'  # left out of ~/contact_points
    slots = [{kv.key: kv.value for kv in s.values}['contact_points_slot']
             for s in msg.status[1:3]]
    assert slots == ['0', '1']
    grasp = {kv.key: kv.value for kv in msg.status[0].values}
    assert grasp['contact_points_fingers'] == 'f1 f2'
    assert values['message_rate_hz'] == '0.0'
    assert values['rejected.no_contact'] == '1'
    assert msg.status[3].hardware_id == 'none'


@pytest.mark.parametrize('with_state', [True, False])
def test_diagnostic_array_cdr_is_the_message(states, with_state):
    """Check that rclpy deserializes the struct-built /diagnostics to diagnostic_array's."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message
    config, core, (_, partial) = states
    state = partial if with_state else None
    alerts = merge_alerts(partial.alerts, [('stale', 'f1')], config.fingers)
    args = ('grasp_monitor', config, core, state, alerts, [1000.0, math.nan, 0.0], [2, 2, 2],
            ['/f1/wrench', '/f2/wrench', '/é/wrench'], True)
    expected = diagnostic_array(Time(sec=5, nanosec=7), *args)
    got = deserialize_message(diagnostic_array_cdr(5_000_000_007, *args), DiagnosticArray)
    assert (got.header.stamp.sec, got.header.stamp.nanosec) == (5, 7)
    assert got.header.frame_id == expected.header.frame_id == ''

    def fields(msg):
        return [(s.level, s.name, s.message, s.hardware_id,
                 [(kv.key, kv.value) for kv in s.values]) for s in msg.status]
    assert fields(got) == fields(expected)
    assert len(fields(got)) == 4 and len(fields(got)[1][4]) > (20 if with_state else 10)


def test_merge_alerts_keeps_canonical_order():
    merged = merge_alerts([('hertz_validity', 'f1'), ('unstable', '')],
                          [('stale', 'f2'), ('stale', 'f1')], ['f1', 'f2'])
    assert merged == (('unstable', ''), ('stale', 'f1'), ('stale', 'f2'),
                      ('hertz_validity', 'f1'))


def test_rate_meter():
    meter = RateMeter(2, start_ns=1_000_000_000)
    meter.counts[0] += 50
    assert meter.update(1_500_000_000) == [100.0, 0.0]
    meter.counts[1] += 10
    assert meter.update(2_500_000_000) == [0.0, 10.0]
    assert all(math.isnan(r) for r in RateMeter(1).rates)


def test_format_value():
    assert cv.format_value(np.float64(1.5)) == '1.5'
    assert cv.format_value(float('nan')) == 'nan'
    assert cv.format_value(True) == 'true'
    assert cv.format_value((1.0, 2.0)) == '1.0 2.0'
    assert cv.format_value(np.int64(3)) == '3'


def test_descriptors_from_the_spec():
    d = descriptor_for(parameter_spec('alert_hysteresis'), 'alert_hysteresis')
    assert d.floating_point_range[0].from_value == 0.0
    assert d.floating_point_range[0].to_value == 1.0
    assert d.dynamic_typing
    d = descriptor_for(parameter_spec('stability_threshold'), 'stability_threshold')
    assert d.floating_point_range[0].to_value == parameter_spec('stability_threshold').maximum
    assert d.floating_point_range[0].to_value == 1e12  # issue #14: every number is bounded
    # a double that accepts +-inf beyond its bounds has no ROS range (rclpy would refuse .inf)
    d = descriptor_for(parameter_spec('contacts.f1.object_radius'), 'contacts.f1.object_radius')
    assert not d.floating_point_range
    d = descriptor_for(parameter_spec('tare_samples'), 'tare_samples')
    assert d.integer_range[0].from_value == 1
    d = descriptor_for(parameter_spec('fingers'), 'fingers')
    assert d.read_only and not d.floating_point_range and not d.integer_range
    d = descriptor_for(parameter_spec('contacts.f1.fingertip_radii'),
                       'contacts.f1.fingertip_radii')
    assert '[m]' in d.description and 'length 3' in d.additional_constraints


def test_coerce_parameter():
    p = coerce_parameter(Parameter('stability_threshold', value=1000))
    assert p.type_ == Parameter.Type.DOUBLE and p.value == 1000.0
    p = coerce_parameter(Parameter('contacts.f1.sensor_position', value=[0, 1, 0]))
    assert p.type_ == Parameter.Type.DOUBLE_ARRAY and list(p.value) == [0.0, 1.0, 0.0]
    p = coerce_parameter(Parameter('tare_samples', value=10))
    assert p.type_ == Parameter.Type.INTEGER
    p = coerce_parameter(Parameter('use_sim_time', value=True))
    assert p.value is True


def _rcl_overrides(args):
    """Parse args with rcl (no node, no DDS) and return the node's overrides."""
    context = Context()
    rclpy.init(args=args, context=context)
    try:
        node = rclpy.create_node('grasp_monitor', context=context,
                                 start_parameter_services=False)
        try:
            return {k: p.value for k, p in node._parameter_overrides.items()}
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_prepare_ros_args_rewrites_mixed_lists(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('/**:\n  ros__parameters:\n    stability_threshold: 1000\n'
                    '    sync_slop: 5e-4\n'
                    '    contacts:\n      f1:\n        sensor_position: [0, 0.05, 0]\n'
                    '        wrench_topic: "1e3"\n')
    prepared = prepare_ros_args(['prog', '--ros-args', '--params-file', str(path), '-p',
                                 'contacts.f2.sensor_position:=[1, 0.5, 0]', '--', 'x'])
    with prepared as args:
        assert len(prepared.files) == 1 and args[3] != str(path)
        rewritten = yaml.safe_load(Path(args[3]).read_text())
        overrides = _rcl_overrides(args)
    assert not any(Path(f).exists() for f in [args[3]])
    params = rewritten['/**']['ros__parameters']
    assert params['stability_threshold'] == 1000.0
    assert list(overrides['contacts.f1.sensor_position']) == [0.0, 0.05, 0.0]
    assert list(overrides['contacts.f2.sensor_position']) == [1.0, 0.5, 0.0]
    assert overrides['stability_threshold'] == 1000.0
    assert overrides['sync_slop'] == 0.0005
    assert overrides['contacts.f1.wrench_topic'] == '1e3'  # a quoted string stays a string
    assert args[-2:] == ['--', 'x']


def test_prepare_ros_args_leaves_clean_args_alone():
    prepared = prepare_ros_args(['prog', '--ros-args', '--params-file', str(CONFIG), '-p',
                                 'stability_threshold:=2.0'])
    assert prepared.files == [] and prepared.errors == []
    assert prepared.args == ['prog', '--ros-args', '--params-file', str(CONFIG), '-p',
                             'stability_threshold:=2.0']


def test_prepare_ros_args_reports_unreadable_files(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('a: [1\n')
    prepared = prepare_ros_args(['--ros-args', '--params-file', str(bad)])
    assert prepared.errors and 'not valid YAML' in prepared.errors[0]
    prepared = prepare_ros_args(['--ros-args', '--params-file', str(tmp_path / 'none.yaml')])
    assert prepared.errors and 'cannot read' in prepared.errors[0]


def test_launch_file_is_valid_python():
    source = (ROOT / 'launch' / 'grasp_monitor.launch.py').read_text()
    compile(source, 'grasp_monitor.launch.py', 'exec')


def test_launch_file_builds_a_description():
    pytest.importorskip('launch_ros')
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        'grasp_monitor_launch', ROOT / 'launch' / 'grasp_monitor.launch.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.parse_remappings('/f1/wrench:=/ft1/wrench, ', {'f2': '/ft2/wrench'}) == [
        ('/f1/wrench', '/ft1/wrench'), ('/f2/wrench', '/ft2/wrench')]
    assert module.generate_launch_description().entities
