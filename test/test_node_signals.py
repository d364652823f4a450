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
SIGINT and SIGTERM under load (issue #14 item 9): exit 0, no FATAL, no stack trace.

The real node runs as a subprocess (``python -m grasp_stiffness_ros monitor``) while a flood
publisher sends 3 fingers x 1 kHz of valid wrenches at sensor QoS; the signal is sent once the
node is computing (its ``~/stability_index`` is seen here), so that it lands while a
subscription callback runs (before the fix: ``[FATAL] Exception in 'subscriptions' callback``
with a KeyboardInterrupt raised inside LAPACK, 5 runs of 5). ``grasp-stiffness replay`` is
signalled the same way while it plays the bundled three-finger bag (3 x 1 kHz, reliable) into
a running node.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(31)  # this run's domain + 31, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from flood_support import start_flood, stop_flood  # noqa: E402
from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402
from grasp_stiffness_ros.share import bundled_bag  # noqa: E402
from node_support import (  # noqa: E402
    CONFIG, forward_wrench, node_env, read_until, start_node, stop_node)
import pytest  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

REPEATS = 3


class Probe:
    """Counts the node's ``~/stability_index`` messages (proof that it is computing)."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(args=[], context=self.context, domain_id=DOMAIN)
        self.node = rclpy.create_node('signal_probe', context=self.context)
        self.count = 0
        self.node.create_subscription(
            Float64, '/grasp_monitor/stability_index', self._on_index,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE), raw=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_index(self, _data: bytes) -> None:
        self.count += 1

    def wait_for(self, more: int, timeout: float = 30.0) -> bool:
        target = self.count + more
        end = time.monotonic() + timeout
        while self.count < target and time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)
        return self.count >= target

    def wait_quiet(self, quiet: float = 0.5, timeout: float = 30.0) -> bool:
        """Spin until no index message came for ``quiet`` s (the node's backlog is done)."""
        end = time.monotonic() + timeout
        last, since = self.count, time.monotonic()
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)
            if self.count != last:
                last, since = self.count, time.monotonic()
            elif time.monotonic() - since >= quiet:
                return True
        return False

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture(scope='module')
def probe():
    p = Probe()
    yield p
    p.close()


@pytest.fixture
def flood():
    """3 x 1 kHz valid squeezes at sensor QoS, for one test (not beside the replays)."""
    config = load_config(CONFIG)
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    wrenches = [forward_wrench(f, 3.0, 0.3, 1e-3) for f in config.contacts]
    proc = start_flood(node_env(DOMAIN), topics, wrenches)
    assert 'flooding' in proc.stdout.readline()
    yield proc
    stop_flood(proc)


def _assert_clean(code: int, text: str) -> None:
    assert code == 0, text
    assert 'FATAL' not in text, text
    assert 'Traceback' not in text, text
    assert 'Exception' not in text, text


@pytest.mark.parametrize('executor', ['events', 'single_threaded'])
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_under_a_flood_exits_0_without_a_trace(flood, probe, sig, executor):
    repeats = REPEATS if executor == 'events' else 1
    for _ in range(repeats):
        proc = start_node(DOMAIN, '--params-file', str(CONFIG), '-p', f'executor:={executor}')
        lines = read_until(proc, 'monitoring 3 fingers')
        try:
            assert probe.wait_for(300), 'the node computed no sample under the flood'
        except AssertionError:
            stop_node(proc, signal.SIGKILL)
            raise
        assert flood.poll() is None
        code, out = stop_node(proc, sig)
        _assert_clean(code, ''.join(lines) + out)


def _replay(*args: str) -> subprocess.Popen:
    env = node_env(DOMAIN)
    env['PYTHONFAULTHANDLER'] = '1'  # SIGABRT on a hang prints every thread's stack
    return subprocess.Popen(
        [sys.executable, '-m', 'grasp_stiffness_ros', 'replay', *args], env=env,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)


def _finish(proc: subprocess.Popen, timeout: float = 30.0) -> str:
    """Wait for ``proc``; on a hang, fail with its output and the stacks of its threads."""
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        try:
            out, _ = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, _ = proc.communicate()
        pytest.fail(f'still running {timeout:g} s after the signal:\n{out}')
    return out


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_replay_signalled_while_it_plays_into_the_node_exits_0(probe, sig):
    bag = bundled_bag('three_finger_hold')
    config = load_config(bag / 'grasp_monitor.yaml')
    # The node's topics only: the bag's ground-truth topics have no subscriber to wait for.
    wrenches = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    node = start_node(DOMAIN, '--params-file', str(bag / 'grasp_monitor.yaml'))
    lines = read_until(node, 'monitoring 3 fingers')
    try:
        for _ in range(REPEATS):
            # The node may still be computing the last replay's backlog: its index messages
            # must not count as this replay's (the signal would land in its start-up).
            assert probe.wait_quiet(), 'the node kept publishing with no input'
            replay = _replay(str(bag), '--loop', '--wait-subscribers', '1', '--topics',
                             *wrenches)
            try:
                computed = probe.wait_for(300)
            finally:
                replay.send_signal(sig)
                out = _finish(replay)
            assert computed, f'the node computed nothing from the replay:\n{out}'
            _assert_clean(replay.returncode, out)
            assert 'stopped' in out, out
            assert 'not every topic' not in out, out
    finally:
        code, out = stop_node(node, signal.SIGINT)
    _assert_clean(code, ''.join(lines) + out)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_demo_signalled_while_it_plays_stops_the_node_and_says_so(probe, sig):
    """The demo stops its replay and its node, prints its summary, exits 130 (interrupted)."""
    proc = subprocess.Popen(
        [sys.executable, '-m', 'grasp_stiffness_ros', 'demo', '--rate', '0.5'],
        env=node_env(DOMAIN), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True)
    try:
        lines = read_until(proc, 'node up; replaying', timeout=60)
        assert lines and 'node up; replaying' in lines[-1], ''.join(lines)
        assert probe.wait_for(300), 'the demo node computed nothing'
    finally:
        proc.send_signal(sig)
        out = _finish(proc, timeout=60.0)
    text = ''.join(lines) + out
    assert proc.returncode == 130, text
    assert 'Traceback' not in text and 'FATAL' not in text, text
    assert 'summary:' in text and 'interrupted' in text, text
    # its node is gone with it (it runs in a session of its own: a SIGTERM'd demo that did not
    # stop it would leave it running)
    end = time.monotonic() + 10.0
    while probe.node.count_publishers('/grasp_monitor/stability_index') and \
            time.monotonic() < end:
        probe.executor.spin_once(timeout_sec=0.1)
    assert probe.node.count_publishers('/grasp_monitor/stability_index') == 0
