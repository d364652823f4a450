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
The grasp_monitor node over real DDS (loopback): outputs equal MonitorCore's, stamps, alerts.

A helper node publishes the wrenches of a known grasp, built with a forward model (contact on
the facing pole of each 10 mm spherical tip, f = -P n + f_t, m = c x f + tau n, in each sensor
frame of config/three_finger_paper.yaml). Input QoS is overridden to reliable with a deep
queue, so the counts are exact.
"""
from __future__ import annotations

import math
import os
import sys

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(1)  # this run's domain + 1, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from grasp_stiffness_ros.core.spatial import quaternion_from_rotation  # noqa: E402
from grasp_stiffness_ros.ros import markers as markers_module  # noqa: E402
from node_support import (  # noqa: E402
    base_parameters, CONFIG, diag_values, DT_NS, forward_wrench, Harness, level_of,
    points_stamps, reference_states, T0_NS)
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from rviz_check import marker_array_problems, pose_array_problems  # noqa: E402
from visualization_msgs.msg import Marker  # noqa: E402

#: Stamp offsets of f2, f3 relative to f1 inside one sample (within sync_slop = 0.5 ms).
OFFSETS_NS = (0, 100_000, 200_000)


def ramp_rows(config, forces, q=0.3, tau=0.0, start=0):
    """Build rows (stamp_ns, [wrench per finger]) of per-sample normal forces, on every finger."""
    rows = []
    for i, P in enumerate(forces):
        base = T0_NS + (start + i) * DT_NS
        rows.append((base, [forward_wrench(f, P, q, tau) for f in config.contacts]))
    return rows


def squeeze_profile():
    """Give forces: 4 N down to 0.8 N (below the 9000 N/m threshold at ~1.4 N), hold, up, hold."""
    down = np.linspace(4.0, 0.8, 200)
    up = np.linspace(0.8, 4.0, 200)
    return list(down) + [0.8] * 50 + list(up) + [4.0] * 50


@pytest.fixture(scope='class')
def run():
    """Feed one node the squeeze profile through a params file; give outputs and reference."""
    params = {'diagnostic_period': 0.2}
    with Harness(params, params_file=CONFIG) as h:
        config = h.config
        forces = squeeze_profile()
        rows = []
        for i, P in enumerate(forces):
            base = T0_NS + i * DT_NS
            rows.append((base, [forward_wrench(f, P, 0.3, 0.001) for f in config.contacts]))
        # per-finger stamps: f1 at base, f2 at +0.1 ms, f3 at +0.2 ms
        published = []
        for base, wrenches in rows:
            for j, w in enumerate(wrenches):
                published.append((j, base + OFFSETS_NS[j], w))
        for k, (j, stamp, w) in enumerate(published):
            h.publish(j, stamp, w)
            if k % 150 == 149:
                for _ in range(100):
                    h.executor.spin_once(timeout_sec=0.0)
        h.settle([len(rows)] * 3)
        h.spin_for(0.3)  # markers and diagnostics
        core, reference = reference_from(h.parameters, published)
        yield h, rows, reference, core


def reference_from(params, published):
    """Run MonitorCore on the same messages, in the same per-finger order."""
    from grasp_stiffness_ros.core.config import config_from_parameters
    from grasp_stiffness_ros.core.monitor import MonitorCore
    core = MonitorCore(config_from_parameters(
        {k: v for k, v in params.items() if not k.startswith('qos_overrides.')}))
    states = []
    for j, stamp, w in published:
        states += core.on_wrench(j, stamp, '', w)
    return core, states


class TestSqueeze:
    """One node fed the squeeze profile (the node lives for this class only)."""

    def test_one_output_per_complete_sample(self, run):
        h, rows, reference, core = run
        assert len(reference) == len(rows)
        assert len(h.index) == len(rows)
        assert len(h.stiffness) == len(rows)
        assert len(h.points) == len(rows)
        assert h.node.monitor.samples == len(rows)
        assert sum(h.node.monitor.rejected.values()) == 0

    def test_index_equals_monitor_core(self, run):
        h, rows, reference, core = run
        expected = np.array([s.index for s in reference])
        got = np.array(h.index)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
        assert expected.min() < h.config.stability_threshold < expected.max()

    def test_stiffness_layout_and_values(self, run):
        h, rows, reference, core = run
        msg = h.stiffness[123]
        dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
        assert dims == [('row', 6, 36), ('col', 6, 6)]
        assert msg.layout.data_offset == 0
        K = np.array(msg.data).reshape(6, 6)
        np.testing.assert_allclose(K, reference[123].stiffness, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(K, K.T, atol=1e-6)

    def test_output_stamps_are_input_stamps(self, run):
        h, rows, reference, core = run
        expected = [base + max(OFFSETS_NS) for base, _ in rows]
        assert points_stamps(h.points) == expected
        assert [s.stamp_ns for s in reference] == expected
        for msg in h.points:
            assert msg.header.frame_id == 'object'
        marker_stamps = {m.markers[0].header.stamp.sec * 10**9 + m.markers[0].header.stamp.nanosec
                         for m in h.markers}
        assert marker_stamps <= set(expected)

    def test_contact_points_poses(self, run):
        h, rows, reference, core = run
        msg, state = h.points[300], reference[300]
        assert len(msg.poses) == 3
        for pose, finger in zip(msg.poses, state.fingers):
            assert finger.in_contact
            p = (pose.position.x, pose.position.y, pose.position.z)
            np.testing.assert_allclose(p, finger.point_grasp, atol=1e-12)
            q = (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w)
            expected = quaternion_from_rotation(np.array(finger.frame_grasp))
            np.testing.assert_allclose(q, expected, atol=1e-12)
        # the contact of f1 lies on the object at (0.04, 0, 0) (three_finger_paper.yaml)
        f1 = msg.poses[0].position
        np.testing.assert_allclose((f1.x, f1.y, f1.z), (0.04, 0.0, 0.0), atol=1e-9)

    def test_markers_throttled_and_laid_out(self, run):
        h, rows, reference, core = run
        duration_s = len(rows) * DT_NS / 1e9
        assert 1 <= len(h.markers) <= math.floor(duration_s * h.config.marker_rate) + 1
        msg = h.markers[-1]
        by_key = {(m.ns, m.id): m for m in msg.markers}
        for j in range(3):
            assert by_key[(markers_module.NS_CONTACT, j)].type == Marker.SPHERE
            assert by_key[(markers_module.NS_NORMAL, j)].type == Marker.ARROW
            assert by_key[(markers_module.NS_FORCE, j)].action == Marker.ADD
        assert (markers_module.NS_WEAKEST, 0) in by_key
        assert all(m.header.frame_id == 'object' for m in msg.markers)

    def test_unstable_raised_and_cleared_at_the_right_samples(self, run):
        h, rows, reference, core = run
        config = h.config
        threshold = config.stability_threshold
        clear_above = threshold * (1.0 + config.alert_hysteresis)
        index = [s.index for s in reference]
        stamps = [s.stamp_ns for s in reference]
        # independent of the core's tracker: first sample below the threshold raises ...
        raise_i = next(i for i, x in enumerate(index) if x < threshold)
        # ... and alert_clear_samples consecutive samples above threshold (1 + h) clear it
        run_length = 0
        clear_i = None
        for i in range(raise_i + 1, len(index)):
            run_length = run_length + 1 if index[i] > clear_above else 0
            if index[i] < threshold:
                run_length = 0
            if run_length >= config.alert_clear_samples:
                clear_i = i
                break
        assert clear_i is not None
        alerts = h.sample_alerts()
        with_unstable = [(int(diag_values(a)['stamp_ns']), 'unstable' in a.message)
                         for a in alerts]
        raised = [s for (s, on), (_, before) in zip(with_unstable[1:], with_unstable[:-1])
                  if on and not before]
        cleared = [s for (s, on), (_, before) in zip(with_unstable[1:], with_unstable[:-1])
                   if before and not on]
        if with_unstable and with_unstable[0][1]:
            raised.insert(0, with_unstable[0][0])
        assert raised == [stamps[raise_i]]
        assert cleared == [stamps[clear_i]]
        # every published alert equals the core's alert changes, same stamps and messages
        expected = [(s.stamp_ns, s.message, int(s.level)) for s in reference if s.alerts_changed]
        got = [(int(diag_values(a)['stamp_ns']), a.message, int(level_of(a))) for a in alerts]
        assert got == expected

    def test_alert_message_level_and_values(self, run):
        h, rows, reference, core = run
        unstable = [a for a in h.sample_alerts() if a.message.startswith('unstable')]
        assert unstable
        a = unstable[0]
        assert a.name == 'grasp_monitor: grasp'
        assert a.hardware_id == 'object'
        values = diag_values(a)
        assert values['alerts'] == a.message
        assert int(level_of(a)) >= 1  # unstable is WARN
        # latched: the last ~/alert is the current state (all clear or hertz warnings only)
        assert 'unstable' not in h.alerts[-1].message

    def test_diagnostics_content(self, run):
        h, rows, reference, core = run
        assert h.spin_until(lambda: h.last_diagnostics() is not None)
        msg = h.last_diagnostics()
        names = [s.name for s in msg.status]
        assert names == ['grasp_monitor: grasp', 'grasp_monitor: finger f1',
                         'grasp_monitor: finger f2', 'grasp_monitor: finger f3']
        grasp = diag_values(msg.status[0])
        for key in ('index', 'raw_min_eigenvalue', 'eigenvalues', 'positive_definite', 'k_trans',
                    'k_rot', 'grasp_area', 'characteristic_length', 'samples', 'alerts',
                    'rejected.bad_input', 'rejected.wrong_frame', 'rejected.out_of_order',
                    'rejected.no_contact', 'rejected.inconsistent', 'rejected.sign_inverted'):
            assert key in grasp, key
        assert int(grasp['samples']) == len(rows)
        assert float(grasp['index']) == pytest.approx(reference[-1].index, rel=1e-12)
        assert len(grasp['eigenvalues'].split()) == 6
        assert msg.status[0].hardware_id == 'object'
        for j in range(3):
            status = msg.status[1 + j]
            values = diag_values(status)
            assert status.hardware_id == 'none'  # frame_id '' in three_finger_paper.yaml
            for key in ('status', 'in_contact', 'normal_force', 'tangential_force', 'torsion',
                        'friction_use', 'contact_point', 'message_rate_hz', 'bias',
                        'rejected.bad_input', 'rejected.out_of_order'):
                assert key in values, key
            assert values['status'] == 'ok'
            assert float(values['normal_force']) == pytest.approx(4.0, rel=1e-9)
            assert int(values['received']) == len(rows)
        # after one full diagnostics period the rate was measured (the burst: > 0 in some period)
        rates = [float(diag_values(m.status[1])['message_rate_hz']) for m in h.diagnostics]
        assert any(r > 0.0 for r in rates if r == r)

    def test_diagnostics_are_the_message_builders(self, run):
        """The struct-built /diagnostics equal diagnostic_array of the node's state."""
        from grasp_stiffness_ros.ros.diagnostics import diagnostic_array
        h, rows, reference, core = run
        node = h.node
        # The timers run in the spin below: the diagnostics timer would close a rate period
        # (and publish its own array) between the node's publication and the reference.
        node._diag_timer.cancel()
        try:
            h.spin_for(0.3)  # an array the timer published before it stopped arrives first
            n = len(h.diagnostics)
            node._publish_diagnostics()
            expected = diagnostic_array(
                node.get_clock().now().to_msg(), node.get_name(), node.config, node.monitor,
                node.monitor.last_state, node._alerts, node._rate.rates, node._rate.counts,
                node.topics, node._watchdog)
            assert h.spin_until(lambda: len(h.diagnostics) > n)
        finally:
            node._diag_timer.reset()
        assert len(h.diagnostics) == n + 1
        got = h.diagnostics[-1]

        def fields(msg):
            return [(s.level, s.name, s.message, s.hardware_id,
                     [(kv.key, kv.value) for kv in s.values]) for s in msg.status]
        assert fields(got) == fields(expected)
        assert got.header.frame_id == ''

    def test_warning_throttle(self, run):
        """At most one throttled warning per key and WARN_THROTTLE_S, the first at once."""
        from grasp_stiffness_ros.ros import node as node_module
        node = run[0].node
        assert node._throttle('test_key') is True
        assert node._throttle('test_key') is False
        assert node._throttle('other_key') is True
        node._last_warn_ns['test_key'] -= node_module._WARN_THROTTLE_NS
        assert node._throttle('test_key') is True

    def test_parameters_from_the_params_file(self, run):
        h, rows, reference, core = run
        node = h.node
        assert node.get_parameter('stability_threshold').value == 9000.0
        assert list(node.get_parameter('contacts.f1.sensor_position').value) == [0.05, 0.0, 0.0]
        assert node.get_parameter('fingers').value == ['f1', 'f2', 'f3']
        assert node.get_parameter('diagnostic_period').value == 0.2


def test_contact_loss_leaves_the_finger_out_without_nan():
    params = {**base_parameters(), 'alert_clear_samples': 3, 'marker_rate': 30.0}
    with Harness(params) as h:
        config = h.config
        rows = ramp_rows(config, [3.0] * 60)
        lost = []
        for i in range(60, 140):
            stamp = T0_NS + i * DT_NS
            w = [forward_wrench(f, 3.0, 0.3) for f in config.contacts]
            w[2] = (0.0,) * 6
            lost.append((stamp, w))
        h.publish_samples(rows + lost)
        h.settle([len(rows) + len(lost)] * 3)
        h.spin_for(0.3)  # markers
        # f3 lifted: its pose is left out, the other two keep fingers order; RViz accepts all
        assert [len(m.poses) for m in h.points[-len(lost):]] == [2] * len(lost)
        for msg in h.points:
            assert pose_array_problems(msg) == []
        for msg in h.markers:
            assert marker_array_problems(msg) == []
        assert len(h.stiffness) == len(h.index) == len(rows) + len(lost)
        for msg in h.stiffness:
            assert all(math.isfinite(v) for v in msg.data)
        assert all(math.isfinite(v) for v in h.index)
        last = h.points[-1]
        core, reference = reference_states(h.parameters, rows + lost)
        for pose, finger in zip(last.poses, reference[-1].fingers[:2]):
            np.testing.assert_allclose(
                (pose.position.x, pose.position.y, pose.position.z), finger.point_grasp,
                atol=1e-12)
        messages = [a.message for a in h.sample_alerts()]
        assert any('contact_lost: f3' in m for m in messages)
        assert int(level_of([a for a in h.sample_alerts()
                             if 'contact_lost' in a.message][0])) == 2  # ERROR
        marker = {(m.ns, m.id): m for m in h.markers[-1].markers}
        assert marker[('contact', 2)].action == Marker.DELETE
        assert marker[('normal', 2)].action == Marker.DELETE
        assert marker[('force', 2)].action == Marker.DELETE
        assert marker[('contact', 0)].action == Marker.ADD
        _, values = h.finger_diag(2)
        assert values['status'] == 'no_contact'
        assert values['contact_points_slot'] == '-1'
        assert int(values['rejected.no_contact']) == len(lost)
        assert [h.finger_diag(j)[1]['contact_points_slot'] for j in (0, 1)] == ['0', '1']
        np.testing.assert_allclose(h.index, [s.index for s in reference], rtol=1e-9, atol=1e-9)
