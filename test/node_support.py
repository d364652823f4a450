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
Shared helpers of the node tests (test_node*.py): a forward model and an in-process harness.

Import it only after setting ``ROS_DOMAIN_ID`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (each test
module takes its own domain from :func:`domains.module_domain`, the run's domain plus an offset,
so that modules, and runs, never see each other's traffic).
"""
from __future__ import annotations

import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Callable, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseArray, WrenchStamped
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.param_file import load_parameters
from grasp_stiffness_ros.ros.conversions import level_from_byte, ns_to_stamp, stamp_to_ns
from grasp_stiffness_ros.ros.node import GraspMonitorNode
from grasp_stiffness_ros.ros.params import prepare_ros_args
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64, Float64MultiArray
from visualization_msgs.msg import MarkerArray

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'three_finger_paper.yaml'
NODE = '/grasp_monitor'
T0_NS = 1_700_000_000 * 1_000_000_000
DT_NS = 1_000_000  # 1 kHz
TIMEOUT = 20.0


def base_parameters(path: Path = CONFIG) -> dict[str, object]:
    """Read the flat parameters of a config file."""
    return load_parameters(path)


def reliable_input_overrides(topics: Sequence[str], depth: int = 2000) -> dict[str, object]:
    """Give QoS overrides: reliable deep inputs, deep outputs (counting tests cannot flake)."""
    out: dict[str, object] = {}
    for topic in topics:
        prefix = f'qos_overrides.{topic}.subscription'
        out[f'{prefix}.reliability'] = 'reliable'
        out[f'{prefix}.history'] = 'keep_last'
        out[f'{prefix}.depth'] = depth
    for name, d in (('stability_index', 10000), ('stiffness', 10000),
                    ('contact_points', 10000), ('alert', 200), ('markers', 100)):
        out[f'qos_overrides.{NODE}/{name}.publisher.depth'] = d
    out['qos_overrides./diagnostics.publisher.depth'] = 100
    return out


def contact_geometry(finger) -> tuple[np.ndarray, np.ndarray]:
    """Give the contact point and normal (sensor frame) at the facing pole of a spherical tip."""
    n = np.asarray(finger.facing, dtype=float)
    r = float(finger.fingertip_radii[0])
    c = np.asarray(finger.fingertip_center, dtype=float) + r * n
    return c, n


def forward_wrench(finger, P: float, Q: float = 0.0, tau: float = 0.0,
                   sign: float = 1.0) -> tuple[float, ...]:
    """
    Measured wrench of a known contact: f = -P n + f_t, m = c x f + tau n (sensor frame).

    The tangential force ``f_t`` (magnitude ``Q``) lies along the sensor x axis projected onto
    the tangent plane; ``sign`` multiplies the whole wrench (-1: a sign-inverted driver).
    """
    c, n = contact_geometry(finger)
    t = np.array([1.0, 0.0, 0.0]) - n * n[0]
    if np.linalg.norm(t) < 1e-9:
        t = np.array([0.0, 1.0, 0.0]) - n * n[1]
    t = t / np.linalg.norm(t)
    f = -P * n + Q * t
    m = np.cross(c, f) + tau * n
    return tuple(float(v) * sign for v in np.concatenate([f, m]))


def wrench_msg(stamp_ns: int, wrench: Sequence[float], frame_id: str = '') -> WrenchStamped:
    """Build a WrenchStamped with the given stamp, frame and [f; m]."""
    msg = WrenchStamped()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(v) for v in wrench)
    return msg


def diag_values(status: DiagnosticStatus) -> dict[str, str]:
    """Give the KeyValues of a status as a dict."""
    return {kv.key: kv.value for kv in status.values}


class Harness:
    """
    The node under test and a helper node in one context and one executor.

    Parameters
    ----------
    params : dict
        Flat parameters handed as ``parameter_overrides`` (may hold qos_overrides.*).
    params_file : Path or None
        A parameter file given to the context as ``--ros-args --params-file``.
    input_qos : QoSProfile
        QoS of the helper's wrench publishers.
    reliable_inputs : bool
        Override the node's input QoS to reliable with a deep queue (and deepen its outputs).

    """

    def __init__(self, params: dict[str, object] | None = None, params_file: Path | None = None,
                 input_qos: QoSProfile | None = None, reliable_inputs: bool = True) -> None:
        self.context = Context()
        args = ['--ros-args', '--params-file', str(params_file)] if params_file else []
        prepared = prepare_ros_args(args)
        try:
            rclpy.init(args=prepared.args, context=self.context)
        finally:
            prepared.cleanup()
        params = dict(params or {})
        #: Every parameter the node gets (file + overrides), for reference computations.
        self.parameters = {**(load_parameters(params_file) if params_file else {}), **params}
        self.node = None
        self.io = None
        self.executor = None
        try:
            probe = config_from_parameters(
                {k: v for k, v in self.parameters.items() if not k.startswith('qos_overrides.')})
            topics = [t if t.startswith('/') else '/' + t
                      for t in (f.wrench_topic for f in probe.contacts)]
            if reliable_inputs:
                params = {**reliable_input_overrides(topics), **params}
            overrides = [Parameter(k, value=list(v) if isinstance(v, tuple) else v)
                         for k, v in params.items()]
            self.node = GraspMonitorNode(context=self.context, parameter_overrides=overrides)
            self.config = self.node.config
            self.io = rclpy.create_node('grasp_test_io', context=self.context)
            self.executor = SingleThreadedExecutor(context=self.context)
            self.executor.add_node(self.node)
            self.executor.add_node(self.io)
            qos = input_qos or QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000,
                                          reliability=ReliabilityPolicy.RELIABLE)
            self.pubs = [self.io.create_publisher(WrenchStamped, t, qos)
                         for t in self.node.topics]
            deep = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
            latched = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.index: list[float] = []
            self.stiffness: list[Float64MultiArray] = []
            self.points: list[PoseArray] = []
            self.alerts: list[DiagnosticStatus] = []
            self.diagnostics: list[DiagnosticArray] = []
            self.markers: list[MarkerArray] = []
            io = self.io
            self._subs = [
                io.create_subscription(Float64, f'{NODE}/stability_index',
                                       lambda m: self.index.append(m.data), deep),
                io.create_subscription(Float64MultiArray, f'{NODE}/stiffness',
                                       self.stiffness.append, deep),
                io.create_subscription(PoseArray, f'{NODE}/contact_points',
                                       self.points.append, deep),
                io.create_subscription(DiagnosticStatus, f'{NODE}/alert', self.alerts.append,
                                       latched),
                io.create_subscription(DiagnosticArray, '/diagnostics',
                                       self.diagnostics.append,
                                       QoSProfile(depth=100,
                                                  reliability=ReliabilityPolicy.RELIABLE)),
                io.create_subscription(MarkerArray, f'{NODE}/markers', self.markers.append,
                                       QoSProfile(depth=100,
                                                  reliability=ReliabilityPolicy.RELIABLE)),
            ]
            ok = self.spin_until(
                lambda: all(p.get_subscription_count() >= 1 for p in self.pubs)
                and all(s.get_publisher_count() >= 1 for s in self._subs)
                and bool(self.alerts))
            assert ok, 'discovery between the test node and grasp_monitor timed out'
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ driving
    def spin_until(self, predicate: Callable[[], bool], timeout: float = TIMEOUT) -> bool:
        """Spin both nodes until ``predicate()`` holds or ``timeout`` s pass."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return predicate()

    def spin_for(self, seconds: float) -> None:
        """Spin for a while (to let late messages arrive)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def settle(self, received: Sequence[int] | None = None) -> None:
        """
        Spin until the node has handled every input and its outputs have arrived here.

        ``received``: the number of messages published per finger (default: do not check).
        """
        node = self.node
        if received is not None:
            assert self.spin_until(lambda: node._rate.counts == list(received)), (
                node._rate.counts, received)
        assert self.spin_until(lambda: len(self.index) == node.monitor.samples
                               and len(self.points) == node.monitor.samples
                               and len(self.alerts) == node.alerts_published), (
            len(self.index), node.monitor.samples, len(self.alerts), node.alerts_published)

    def publish(self, j: int, stamp_ns: int, wrench: Sequence[float], frame_id: str = '') -> None:
        """Publish one wrench on finger j's topic."""
        self.pubs[j].publish(wrench_msg(stamp_ns, wrench, frame_id))

    def publish_samples(self, rows: Sequence[tuple[int, Sequence[Sequence[float] | None]]],
                        frames: Sequence[str] | None = None, chunk: int = 50) -> None:
        """
        Publish samples: rows of (stamp_ns, [wrench or None per finger]), spinning in between.

        Messages are published finger by finger within a sample.
        """
        for i, (stamp, wrenches) in enumerate(rows):
            for j, w in enumerate(wrenches):
                if w is not None:
                    self.publish(j, stamp, w, frames[j] if frames else '')
            if i % chunk == chunk - 1:
                for _ in range(chunk):
                    self.executor.spin_once(timeout_sec=0.0)

    def sample_alerts(self) -> list[DiagnosticStatus]:
        """Select the ~/alert messages published on a sample (not start-up or watchdog)."""
        return [a for a in self.alerts if diag_values(a).get('source') == 'sample']

    def last_diagnostics(self) -> DiagnosticArray | None:
        """Give the newest /diagnostics message."""
        return self.diagnostics[-1] if self.diagnostics else None

    def grasp_diag(self) -> dict[str, str]:
        """Give the KeyValues of the grasp status of the newest /diagnostics."""
        msg = self.last_diagnostics()
        assert msg is not None
        return diag_values(msg.status[0])

    def finger_diag(self, j: int) -> tuple[DiagnosticStatus, dict[str, str]]:
        """Give the status and KeyValues of finger j in the newest /diagnostics."""
        msg = self.last_diagnostics()
        assert msg is not None
        status = msg.status[1 + j]
        return status, diag_values(status)

    def close(self) -> None:
        """Destroy everything and shut the context down."""
        if self.executor is not None:
            self.executor.shutdown(timeout_sec=1.0)
        for n in (self.io, self.node):
            if n is not None:
                n.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> Harness:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def reference_states(params: dict[str, object], rows, frames: Sequence[str] | None = None):
    """Compute with MonitorCore on the same messages (published finger by finger)."""
    core = MonitorCore(config_from_parameters(
        {k: v for k, v in params.items() if not k.startswith('qos_overrides.')}))
    states = []
    for stamp, wrenches in rows:
        for j, w in enumerate(wrenches):
            if w is not None:
                states += core.on_wrench(j, stamp, frames[j] if frames else '', tuple(w))
    return core, states


def level_of(status: DiagnosticStatus):
    """Give the Level of a DiagnosticStatus."""
    return level_from_byte(status.level)


def points_stamps(points: Sequence[PoseArray]) -> list[int]:
    """Give the header stamps of PoseArrays, in ns."""
    return [stamp_to_ns(p.header.stamp) for p in points]


# ---------------------------------------------------------------------------- subprocesses
def node_env(domain: int) -> dict[str, str]:
    """Give the environment of a node subprocess in the test's domain."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    env['PYTHONPATH'] = str(ROOT) + os.pathsep + env.get('PYTHONPATH', '')
    return env


def node_command(*ros_args: str) -> list[str]:
    """``python -m grasp_stiffness_ros monitor --ros-args ...``."""
    return [sys.executable, '-m', 'grasp_stiffness_ros', 'monitor', '--ros-args', *ros_args]


def run_node(domain: int, *ros_args: str, timeout: float = 30.0) -> subprocess.CompletedProcess:
    """Run the node to completion (for start-up failures)."""
    return subprocess.run(node_command(*ros_args), env=node_env(domain), capture_output=True,
                          text=True, timeout=timeout)


def start_node(domain: int, *ros_args: str) -> subprocess.Popen:
    """Start the node in its own process group."""
    return subprocess.Popen(node_command(*ros_args), env=node_env(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def read_until(proc: subprocess.Popen, text: str, timeout: float = 30.0) -> list[str]:
    """Read the node's output lines until one contains ``text`` (or EOF, or ``timeout`` s)."""
    lines: list[str] = []
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            break
    return lines


def stop_node(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout: float = 15.0
              ) -> tuple[int, str]:
    """Send ``sig`` to the node, wait, return (returncode, output); kill on timeout."""
    if proc.poll() is None:
        os.killpg(proc.pid, sig)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return -9, out
    return proc.returncode, out


def finite(values) -> bool:
    """Check that all values are finite."""
    return all(math.isfinite(v) for v in values)
