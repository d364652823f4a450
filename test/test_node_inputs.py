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
Bad and unusual input through real topics: the node stays up, counts, reports and alerts.

Covers NaN, Inf, zero wrench, 1e9 N, wrong frame_id, duplicated and reversed stamps, a wrench
no fingertip can produce, a sign-inverted wrench, random garbage, a stale finger, the watchdog
(every finger silent), contact loss, the tare service, QoS compatibility (reliable and
best-effort publishers against the default sensor-data subscription) and a clean exit of the
node process on SIGINT and SIGTERM, and the watchdog on sim time.
"""
from __future__ import annotations

import math
import os
import random
import signal
import sys
import time

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(3)  # this run's domain + 3, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from geometry_msgs.msg import WrenchStamped  # noqa: E402
from grasp_stiffness_ros.core.conventions import Level  # noqa: E402
from grasp_stiffness_ros.ros.conversions import ns_to_stamp  # noqa: E402
from node_support import (  # noqa: E402
    base_parameters, CONFIG, diag_values, DT_NS, forward_wrench, Harness, level_of, read_until,
    reference_states, reliable_input_overrides, start_node, stop_node, T0_NS)
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

NAN = float('nan')
INF = float('inf')
F1_FRAME = 'f1_ft_link'


class Feed:
    """Stamps and good wrenches of the three fingers; records everything published."""

    def __init__(self, h: Harness, P: float = 3.0) -> None:
        self.h = h
        self.good = [forward_wrench(f, P) for f in h.config.contacts]
        self.frames = [F1_FRAME if f.frame_id == F1_FRAME else '' for f in h.config.contacts]
        self.stamp = T0_NS
        self.sent: list[tuple[int, int, str, tuple]] = []

    def next_stamp(self) -> int:
        self.stamp += DT_NS
        return self.stamp

    def send(self, j: int, stamp: int, wrench, frame: str | None = None) -> None:
        frame = self.frames[j] if frame is None else frame
        self.h.publish(j, stamp, wrench, frame)
        self.sent.append((j, stamp, frame, tuple(wrench)))

    def samples(self, n: int, fingers=(0, 1, 2), override=None) -> None:
        """Send n samples of good wrenches; ``override(j)`` may replace finger j's wrench."""
        for _ in range(n):
            stamp = self.next_stamp()
            for j in fingers:
                w = override(j) if override else None
                self.send(j, stamp, self.good[j] if w is None else w)
            if len(self.sent) % 120 == 0:
                for _ in range(60):
                    self.h.executor.spin_once(timeout_sec=0.0)

    def settle(self) -> None:
        """Spin until the node has received everything sent."""
        self.h.settle([sum(1 for s in self.sent if s[0] == j) for j in range(3)])

    def reference(self):
        """Run MonitorCore on the same messages, in the order they were published."""
        from grasp_stiffness_ros.core.config import config_from_parameters
        from grasp_stiffness_ros.core.monitor import MonitorCore
        params = {k: v for k, v in self.h.parameters.items()
                  if not k.startswith('qos_overrides.')}
        core = MonitorCore(config_from_parameters(params))
        states = []
        for j, stamp, frame, w in self.sent:
            states += core.on_wrench(j, stamp, frame, w)
        return core, states


def alerts_seen(h: Harness) -> set[tuple[str, str]]:
    """(kind, finger) pairs named by any sample alert."""
    seen = set()
    for a in h.sample_alerts():
        for part in a.message.split(';'):
            kind, _, fingers = part.strip().partition(':')
            for f in fingers.split(','):
                if kind:
                    seen.add((kind.strip(), f.strip()))
    return seen


def fresh_diagnostics(h: Harness):
    """Wait for a /diagnostics newer than now and return it."""
    n = len(h.diagnostics)
    assert h.spin_until(lambda: len(h.diagnostics) > n)
    return h.diagnostics[-1]


@pytest.fixture(scope='class')
def bad_inputs():
    """One node fed a sequence of bad messages on f1 between good samples."""
    params = {**base_parameters(), 'contacts.f1.frame_id': F1_FRAME,
              'alert_clear_samples': 5, 'diagnostic_period': 0.2}
    with Harness(params) as h:
        feed = Feed(h)
        feed.samples(20)
        for bad in ((NAN, 0.0, 1.0, 0.0, 0.0, 0.0),            # NaN
                    (0.0, 0.0, INF, 0.0, 0.0, 0.0),             # Inf
                    (0.0, 0.0, 1e9, 0.0, 0.0, 0.0)):            # 1e9 N: absurd
            feed.samples(1, override=lambda j, bad=bad: bad if j == 0 else None)
            feed.samples(10)
        # wrong frame_id
        stamp = feed.next_stamp()
        feed.send(0, stamp, feed.good[0], frame='some_other_frame')
        feed.send(1, stamp, feed.good[1])
        feed.send(2, stamp, feed.good[2])
        feed.samples(10)
        # duplicated stamp on f1
        stamp = feed.next_stamp()
        for j in range(3):
            feed.send(j, stamp, feed.good[j])
        feed.send(0, stamp, feed.good[0])
        feed.samples(10)
        # reversed stamps on f1: s + 1 ms before s
        s1, s2 = feed.next_stamp(), feed.next_stamp()
        feed.send(0, s2, feed.good[0])
        feed.send(0, s1, feed.good[0])
        for s in (s1, s2):
            feed.send(1, s, feed.good[1])
            feed.send(2, s, feed.good[2])
        feed.samples(10)
        # zero wrench on f1 while f2, f3 hold: no_contact and contact_lost
        feed.samples(10, override=lambda j: (0.0,) * 6 if j == 0 else None)
        feed.samples(10)
        # a wrench no fingertip can produce: 0.25 N with a 0.5 N m moment (2 m lever arm)
        n = np.asarray(h.config.contacts[0].facing)
        tangent = np.cross(n, [0.0, 1.0, 0.0])
        impossible = tuple(np.concatenate([-0.25 * n, 0.5 * tangent / np.linalg.norm(tangent)]))
        feed.samples(3, override=lambda j: impossible if j == 0 else None)
        feed.samples(10)
        # sign-inverted wrench (a driver reporting the reaction)
        inverted = forward_wrench(h.config.contacts[0], 3.0, sign=-1.0)
        feed.samples(3, override=lambda j: inverted if j == 0 else None)
        feed.samples(10)
        feed.settle()
        yield h, feed


class TestBadInputs:
    """One node, many bad messages on f1 (the node lives for this class only)."""

    def test_node_stays_up_and_keeps_computing(self, bad_inputs):
        h, feed = bad_inputs
        assert h.node.internal_errors == 0
        core, reference = feed.reference()
        assert len(h.index) == len(reference) > 0
        np.testing.assert_allclose(h.index, [s.index for s in reference], rtol=1e-9, atol=1e-9)
        assert math.isfinite(h.index[-1])

    def test_each_bad_input_counted_under_its_reason(self, bad_inputs):
        h, feed = bad_inputs
        core, _ = feed.reference()
        counts = h.node.monitor.finger_rejected[0]
        assert counts['bad_input'] == 3          # NaN, Inf, 1e9 N
        assert counts['wrong_frame'] == 1
        assert counts['out_of_order'] == 2       # the duplicate and the reversed stamp
        assert counts['no_contact'] == 10
        assert counts['inconsistent'] == 3
        assert counts['sign_inverted'] == 3
        assert dict(counts) == dict(core.finger_rejected[0])
        assert dict(h.node.monitor.rejected) == dict(core.rejected)
        # ... and reported in /diagnostics, per finger and in total
        msg = fresh_diagnostics(h)
        f1 = diag_values(msg.status[1])
        grasp = diag_values(msg.status[0])
        for reason in ('bad_input', 'wrong_frame', 'out_of_order', 'no_contact', 'inconsistent',
                       'sign_inverted'):
            assert int(f1[f'rejected.{reason}']) == counts[reason], reason
            assert int(grasp[f'rejected.{reason}']) == h.node.monitor.rejected[reason], reason
        assert msg.status[1].hardware_id == F1_FRAME
        assert int(diag_values(msg.status[2])['rejected.bad_input']) == 0

    def test_bad_input_raises_the_right_alerts(self, bad_inputs):
        h, feed = bad_inputs
        seen = alerts_seen(h)
        assert ('bad_input', 'f1') in seen
        assert ('contact_lost', 'f1') in seen
        assert ('sign_inverted', 'f1') in seen
        assert not any(f in ('f2', 'f3') for kind, f in seen if kind == 'bad_input')
        levels = {a.message: level_of(a) for a in h.sample_alerts()}
        assert any(lv == Level.ERROR for m, lv in levels.items() if 'sign_inverted' in m)
        assert any(lv >= Level.WARN for m, lv in levels.items() if m == 'bad_input: f1')
        # every alert raised by the bad input was cleared again by the good samples at the end
        assert h.sample_alerts()[-1].message == ''
        # the node's alert sequence is the core's for the same messages
        _, reference = feed.reference()
        assert [a.message for a in h.sample_alerts()] == [
            s.message for s in reference if s.alerts_changed]


def test_random_garbage_never_kills_the_node():
    params = {**base_parameters(), 'alert_clear_samples': 3}
    rng = random.Random(7)
    specials = [NAN, INF, -INF, 0.0, 1e308, -1e308, 5e-324, 1e9, -3.0, 3.0]
    with Harness(params) as h:
        feed = Feed(h)
        feed.samples(10)
        feed.settle()
        garbage = [0, 0, 0]
        for _ in range(300):
            j = rng.randrange(3)
            w = tuple(rng.choice(specials) if rng.random() < 0.5 else rng.uniform(-50, 50)
                      for _ in range(6))
            stamp = feed.stamp + rng.randrange(-5, 6) * DT_NS
            msg = WrenchStamped()
            msg.header.stamp.sec = max(0, stamp // 10**9)
            msg.header.stamp.nanosec = stamp % 10**9
            msg.header.frame_id = rng.choice(['', 'x' * 300, 'f1_ft_link', '\u00e9'])
            f, t = msg.wrench.force, msg.wrench.torque
            f.x, f.y, f.z, t.x, t.y, t.z = w
            h.pubs[j].publish(msg)
            garbage[j] += 1
            if rng.random() < 0.3:
                feed.stamp += DT_NS
        n = len(h.index)
        feed.samples(20)
        expected = [30 + g for g in garbage]
        assert h.spin_until(lambda: h.node._rate.counts == expected)
        assert h.spin_until(lambda: len(h.index) >= n + 10)
        assert h.node.internal_errors == 0
        assert sum(h.node.monitor.rejected.values()) > 0
        assert math.isfinite(h.index[-1])


def test_stale_finger_and_watchdog():
    # The feed publishes faster than real time: decide on stamps only (sync_wait_timeout 0).
    params = {**base_parameters(), 'alert_clear_samples': 3, 'diagnostic_period': 0.2,
              'sync_wait_timeout': 0.0}
    with Harness(params) as h:
        stale_timeout_ns = int(h.config.stale_timeout * 1e9)
        feed = Feed(h)
        feed.samples(30)
        last_f3 = feed.stamp
        feed.samples(250, fingers=(0, 1))       # f3 silent for 250 ms of stamps
        feed.settle()
        raised = [int(diag_values(a)['stamp_ns']) for a in h.sample_alerts()
                  if 'stale: f3' in a.message]
        assert raised, [a.message for a in h.alerts]
        delay = raised[0] - last_f3
        assert stale_timeout_ns < delay <= stale_timeout_ns + 5 * DT_NS
        stale = [a for a in h.sample_alerts() if 'stale: f3' in a.message][0]
        assert level_of(stale) == Level.STALE
        _, values = h.finger_diag(2)
        feed.samples(20)                        # f3 back: stale clears
        feed.settle()
        assert 'stale' not in h.sample_alerts()[-1].message

        # every finger silent: the watchdog raises stale on the node's clock
        quiet_since = time.monotonic()
        first = len(h.alerts)

        def watchdog_alerts():
            return [a for a in h.alerts[first:] if diag_values(a).get('source') == 'watchdog']

        assert h.spin_until(lambda: bool(watchdog_alerts()), timeout=10.0)
        waited = time.monotonic() - quiet_since
        alert = watchdog_alerts()[0]
        assert alert.message == 'stale: f1, f2, f3'
        assert level_of(alert) == Level.STALE
        assert waited < h.config.stale_timeout + 5.0  # generous: shared CI cores
        assert h.spin_until(
            lambda: diag_values(h.last_diagnostics().status[0])['watchdog_stale'] == 'true')
        msg = h.last_diagnostics()
        assert level_of(msg.status[0]) == Level.STALE
        assert all(level_of(s) == Level.STALE for s in msg.status[1:])
        # data resumes: the watchdog clears
        n = len(h.alerts)
        feed.samples(5)
        assert h.spin_until(lambda: len(h.alerts) > n and 'stale: f1, f2, f3'
                            not in h.alerts[-1].message)
        assert diag_values(h.alerts[n])['source'] == 'watchdog'


def test_tare_service_removes_the_bias():
    params = {**base_parameters(), 'tare_samples': 10, 'diagnostic_period': 0.2}
    bias = (0.05, -0.03, 0.08, 0.0004, -0.0002, 0.0001)  # |f| < min_contact_force
    with Harness(params) as h:
        feed = Feed(h)
        feed.samples(20, override=lambda j: bias)
        feed.settle()
        _, values = h.finger_diag(0)
        assert values['status'] == 'no_contact'
        client = h.io.create_client(Trigger, '/grasp_monitor/tare')
        assert h.spin_until(lambda: client.service_is_ready())
        future = client.call_async(Trigger.Request())
        assert h.spin_until(future.done)
        assert future.result().success
        assert '10' in future.result().message
        assert h.node.monitor.taring
        feed.samples(15, override=lambda j: bias)
        feed.settle()
        assert not h.node.monitor.taring
        msg = fresh_diagnostics(h)
        for j in range(3):
            measured = [float(v) for v in diag_values(msg.status[1 + j])['bias'].split()]
            np.testing.assert_allclose(measured, bias, rtol=1e-12, atol=1e-15)
        # a grasp seen through the biased sensors: the index is the unbiased grasp's
        start = len(h.index)
        rows = []
        for _ in range(20):
            stamp = feed.next_stamp()
            rows.append((stamp, feed.good))
            for j in range(3):
                feed.send(j, stamp, tuple(g + b for g, b in zip(feed.good[j], bias)))
        feed.settle()
        _, reference = reference_states(h.parameters, rows)
        np.testing.assert_allclose(h.index[start:], [s.index for s in reference], rtol=1e-9)


def test_reliable_and_best_effort_publishers_reach_the_default_subscription():
    with Harness(base_parameters(), reliable_inputs=False) as h:
        best_effort = h.io.create_publisher(
            WrenchStamped, h.node.topics[1],
            QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        assert h.spin_until(lambda: best_effort.get_subscription_count() >= 1)
        h.io.destroy_publisher(h.pubs[1])
        h.pubs[1] = best_effort
        feed = Feed(h)
        for _ in range(40):                       # slowly: the sensor-data queue holds 5
            feed.samples(1)
            h.spin_for(0.01)
        assert h.spin_until(lambda: all(c > 0 for c in h.node._rate.counts))
        assert h.node._rate.counts[0] > 0        # from the RELIABLE publisher
        assert h.node._rate.counts[1] > 0        # from the BEST_EFFORT publisher
        assert h.spin_until(lambda: len(h.index) > 0)
        sub = h.node._subscriptions_by_finger[0]
        assert sub.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
        assert sub.qos_profile.depth == 5


@pytest.mark.parametrize('executor', ['events', 'single_threaded'])
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_stops_the_process_cleanly(sig, executor):
    proc = start_node(DOMAIN, '--params-file', str(CONFIG), '-p', f'executor:={executor}')
    lines = read_until(proc, 'monitoring 3 fingers')
    time.sleep(0.3)  # spinning
    code, out = stop_node(proc, sig)
    text = ''.join(lines) + out
    assert 'monitoring 3 fingers' in text, text
    assert code == 0, text
    assert 'Traceback' not in text


def test_watchdog_runs_on_sim_time():
    """With use_sim_time the watchdog follows /clock: no wall-clock stale, stale on sim time."""
    params = {**base_parameters(), 'use_sim_time': True}
    with Harness(params) as h:
        clock = h.io.create_publisher(Clock, '/clock', 10)
        assert h.spin_until(lambda: clock.get_subscription_count() >= 1)
        now = [T0_NS]

        def tick(ns: int) -> None:
            now[0] += ns
            clock.publish(Clock(clock=ns_to_stamp(now[0])))

        tick(0)
        feed = Feed(h)
        feed.samples(10)
        feed.settle()
        start = len(h.alerts)
        # wall time passes, sim time stands still: no watchdog
        for _ in range(10):
            tick(1_000_000)  # 1 ms of sim time per 50 ms of wall time
            h.spin_for(0.05)
        assert not [a for a in h.alerts[start:] if diag_values(a).get('source') == 'watchdog']
        # sim time runs past stale_timeout without data: the watchdog raises stale
        for _ in range(40):
            tick(10_000_000)
            h.spin_for(0.01)
        assert h.spin_until(lambda: any(diag_values(a).get('source') == 'watchdog'
                                        for a in h.alerts[start:]))
        alert = [a for a in h.alerts[start:] if diag_values(a).get('source') == 'watchdog'][0]
        assert alert.message.startswith('stale: f1, f2, f3')


def test_undecodable_payloads_are_counted_as_bad_input():
    """Serialized bytes that are no WrenchStamped (rclpy publishes bytes as they are)."""
    with Harness(base_parameters()) as h:
        feed = Feed(h)
        feed.samples(10)
        feed.settle()
        for payload in (b'\x00\x01\x00\x00', b'\x00\x01\x00\x00' + b'\xff' * 20):
            h.pubs[1].publish(payload)
        assert h.spin_until(lambda: h.node.monitor.finger_rejected[1]['bad_input'] == 2)
        n = len(h.index)
        feed.samples(10)
        assert h.spin_until(lambda: len(h.index) >= n + 10)
        assert h.node.internal_errors == 0
        msg = fresh_diagnostics(h)
        assert int(diag_values(msg.status[2])['rejected.bad_input']) == 2


@pytest.mark.parametrize('executor', ['events', 'single_threaded'])
def test_node_process_serves_topics_services_and_parameters(executor):
    """
    Run the node as a process under each executor.

    It computes from published wrenches, answers ~/tare and the parameter services, and its
    timers publish /diagnostics.
    """
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64
    from grasp_stiffness_ros.core.config import config_from_parameters

    config_fingers = config_from_parameters(base_parameters()).contacts
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config_fingers]
    overrides = reliable_input_overrides(topics)
    args = ['--params-file', str(CONFIG), '-p', f'executor:={executor}']
    for name, value in overrides.items():
        args += ['-p', f'{name}:={value}']
    proc = start_node(DOMAIN, *args)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)  # the child's domain, whatever the env says
    node = rclpy.create_node('process_probe', context=context)
    executor_ = SingleThreadedExecutor(context=context)
    executor_.add_node(node)
    try:
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        pubs = [node.create_publisher(WrenchStamped, t, qos) for t in topics]
        index, diagnostics = [], []
        node.create_subscription(Float64, '/grasp_monitor/stability_index',
                                 lambda m: index.append(m.data), 100)
        node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda m: diagnostics.append(m), 10)
        tare = node.create_client(Trigger, '/grasp_monitor/tare')
        set_params = node.create_client(SetParameters, '/grasp_monitor/set_parameters')
        get_params = node.create_client(GetParameters, '/grasp_monitor/get_parameters')

        def spin_until(predicate, timeout=30.0):
            end = time.monotonic() + timeout
            while time.monotonic() < end and not predicate():
                executor_.spin_once(timeout_sec=0.05)
            return predicate()

        assert spin_until(lambda: all(p.get_subscription_count() for p in pubs)
                          and tare.service_is_ready() and set_params.service_is_ready())
        stamp = 1_700_000_000_000_000_000
        for k in range(50):
            for j, (pub, finger) in enumerate(zip(pubs, config_fingers)):
                msg = WrenchStamped()
                msg.header.stamp = ns_to_stamp(stamp + k * 1_000_000)
                msg.header.frame_id = finger.frame_id
                f, t = msg.wrench.force, msg.wrench.torque
                f.x, f.y, f.z, t.x, t.y, t.z = forward_wrench(finger, 3.0)
                pub.publish(msg)
        assert spin_until(lambda: len(index) >= 49), len(index)
        assert all(math.isfinite(v) for v in index)
        assert spin_until(lambda: len(diagnostics) >= 1)  # the diagnostics timer
        future = tare.call_async(Trigger.Request())
        assert spin_until(future.done) and future.result().success
        request = SetParameters.Request(parameters=[Parameter(
            name='stability_threshold', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=1234.5))])
        future = set_params.call_async(request)
        assert spin_until(future.done) and future.result().results[0].successful
        future = get_params.call_async(GetParameters.Request(names=['stability_threshold',
                                                                    'executor']))
        assert spin_until(future.done)
        values = future.result().values
        assert values[0].double_value == 1234.5 and values[1].string_value == executor
    finally:
        code, out = stop_node(proc)
        node.destroy_node()
        executor_.shutdown()
        rclpy.try_shutdown(context=context)
    assert code == 0, out
