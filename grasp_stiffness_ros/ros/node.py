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
The ``grasp_monitor`` node: a thin rclpy shell around :class:`~..core.monitor.MonitorCore`.

Inputs: one ``geometry_msgs/WrenchStamped`` subscription per finger on its ``wrench_topic``,
sensor-data QoS (best effort, depth 5) with QoS overrides enabled, e.g.
``qos_overrides./f1/wrench.subscription.reliability: reliable`` and ``...depth: 1000``.
The subscriptions are raw: a callback reads the serialized message with :mod:`struct`
(:func:`conversions.wrench_from_cdr`, a tenth of rclpy's deserialisation) and calls
:meth:`MonitorCore.on_wrench`; each sample that completes is published (docs/design.md §5).
A finger with ``contacts.<f>.pose_topic`` also has a ``geometry_msgs/PoseStamped``
subscription (best effort, volatile, depth 10, overridable) feeding
:meth:`MonitorCore.on_pose`: its sensor pose per sample (:mod:`~..core.poses`).


==========================  =======================================  =========================
topic                       type                                     QoS
==========================  =======================================  =========================
``~/stability_index``       std_msgs/Float64                         reliable, depth 10
``~/stiffness``             std_msgs/Float64MultiArray (6x6 K, SI)   reliable, depth 10
``~/contact_points``        geometry_msgs/PoseArray                  reliable, depth 10
``~/markers``               visualization_msgs/MarkerArray           reliable, depth 1,
                                                                     <= marker_rate on stamps
``~/alert``                 diagnostic_msgs/DiagnosticStatus         reliable, transient local,
                                                                     depth 1, on every change
``/diagnostics``            diagnostic_msgs/DiagnosticArray          reliable, depth 1,
                                                                     every diagnostic_period
                                                                     and on every change
==========================  =======================================  =========================

The optional measures (core/measures.py) are reported in the ``grasp`` status of
``/diagnostics`` only (no topic of their own: a per-sample ``index_std`` would cost the 1 kHz
path ~10x an update): ``index_std``, ``natural_frequency_min`` and ``epsilon`` with
``epsilon_stamp_ns``, the sample it was computed on (``nan`` / 0 when off). Epsilon is computed
at ``ferrari_canny_rate`` on the latest sample, on a worker thread.

Service ``~/tare`` (std_srvs/Trigger) starts :meth:`MonitorCore.tare`. A watchdog on the node's
clock (sim time aware) raises ``stale`` for every finger when all of them have been silent for
``stale_timeout``, and clears it on the next message. Each message is given to the core with the
node's clock at reception (the reference of ``max_stamp_lead``), and the watchdog's timer gives
the core the clock between messages (:meth:`MonitorCore.tick`): the monitor's own alerts
(``bad_input`` while rejections happen, ``not_monitored`` while messages arrive but nothing is
computed, ``clock_jump``; core/input_watch.py) join the samples' alerts in ``~/alert`` and
``/diagnostics`` as they change, so neither reads OK while the node is blind. The outputs'
history, depth and reliability can be overridden too
(``qos_overrides./grasp_monitor/alert.publisher.depth``), e.g. by a test that must see every
alert transition. Bad input never stops the node: the core counts and drops it, the node
reports the counts in ``/diagnostics`` and in throttled warnings.
"""
from __future__ import annotations

from collections import Counter
from concurrent.futures import Future, ThreadPoolExecutor
import gc
import sys
import time
from typing import Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseArray, PoseStamped, WrenchStamped
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
# Imported here, at start-up: the convex hulls (grasp area with four fingers or more,
# Ferrari-Canny epsilon) import it lazily, which in a callback would stall the input
# ~0.3 s (the offline commands keep it lazy).
import scipy.spatial  # noqa: F401
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .conversions import (
    contact_points_cdr, diagnostic_status, index_cdr, stiffness_message, wrench_from_cdr)
from .diagnostics import diagnostic_array_cdr, merge_alerts, RateMeter
from .markers import markers_message
from .params import NodeParameters, prepare_ros_args
from .usage import answer_info_flags, StopRequest
from ..core.alerts import alert_level, alert_message, AlertKey
from ..core.config import GraspConfig
from ..core.conventions import Level, NS_PER_S
from ..core.errors import GraspConfigError
from ..core.monitor import MonitorCore
from ..core.state import GraspState

__all__ = ['GraspMonitorNode', 'main', 'NODE_NAME', 'input_qos', 'pose_qos', 'data_qos',
           'latest_qos', 'alert_qos']

NODE_NAME = 'grasp_monitor'


def _profile(depth: int, reliability: ReliabilityPolicy,
             durability: DurabilityPolicy = DurabilityPolicy.VOLATILE) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability,
                      durability=durability)


# Factories, not shared objects: rclpy applies QoS overrides by mutating the profile it is
# given, so a module-level profile (rclpy's own qos_profile_sensor_data included) would carry
# one node's overrides into the next node created in the same process.
def input_qos() -> QoSProfile:
    """Each wrench input: ``qos_profile_sensor_data`` (KEEP_LAST 5, best effort; REP 2003)."""
    return _profile(5, ReliabilityPolicy.BEST_EFFORT)


def pose_qos() -> QoSProfile:
    """
    Each ``pose_topic`` input: best effort, volatile, keep last 10.

    Best effort matches both reliable and best-effort publishers (a TF bridge, a driver).
    """
    return _profile(10, ReliabilityPolicy.BEST_EFFORT)


def data_qos() -> QoSProfile:
    """``~/stability_index``, ``~/stiffness``, ``~/contact_points``: reliable, depth 10."""
    return _profile(10, ReliabilityPolicy.RELIABLE)


def latest_qos() -> QoSProfile:
    """``~/markers`` and ``/diagnostics`` (as diagnostic_updater): reliable, depth 1."""
    return _profile(1, ReliabilityPolicy.RELIABLE)


def alert_qos() -> QoSProfile:
    """``~/alert``: reliable, transient local, depth 1 (latched, like SCHUNK's ``~/state``)."""
    return _profile(1, ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL)


#: Seconds between two warnings about rejected input.
WARN_THROTTLE_S = 5.0
_WARN_THROTTLE_NS = int(WARN_THROTTLE_S * NS_PER_S)
#: Rejection reasons that are normal operation, not worth a warning.
QUIET_REASONS = frozenset({'no_contact'})


def _period_ns(seconds: float) -> int:
    return max(1, int(round(seconds * NS_PER_S)))


class GraspMonitorNode(Node):
    """
    The grasp stability monitor node.

    Parameters
    ----------
    node_name : str
        Default ``grasp_monitor``.
    **kwargs
        Passed to :class:`rclpy.node.Node` (``namespace``, ``context``, ``cli_args``,
        ``parameter_overrides``, ...).

    Raises
    ------
    GraspConfigError
        When a parameter is invalid (the node is destroyed before the error propagates).

    """

    def __init__(self, node_name: str = NODE_NAME, **kwargs) -> None:
        super().__init__(node_name, **kwargs)
        try:
            self._setup()
        except BaseException:
            self.destroy_node()
            raise

    def destroy_node(self) -> None:
        """Stop the epsilon worker (if any), then destroy the node."""
        pool = getattr(self, '_epsilon_pool', None)
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        super().destroy_node()

    # ------------------------------------------------------------------ set-up
    def _setup(self) -> None:
        self._params = NodeParameters(self, self._apply_config)
        config = self._params.declare()
        self.config: GraspConfig = config
        self.monitor = MonitorCore(config)
        self._names = tuple(config.fingers)
        self._frame = config.grasp_frame
        self._status_name = f'{self.get_name()}: grasp'
        self._rate = RateMeter(len(self._names), self.get_clock().now().nanoseconds)
        self._alerts: tuple[AlertKey, ...] = ()
        self._watchdog = False
        self._flushed = False
        self._wd_counts: list[int] | None = None
        self._wd_last_ns = self.get_clock().now().nanoseconds
        # The reference clock of each message: the wall clock (cheap) unless sim time is on.
        self._sim_time = bool(self.get_clock().ros_time_is_active)
        self._watch_version = self.monitor.watch.version
        self._tare_pending = False
        self._marker_period_ns = _period_ns(1.0 / config.marker_rate)
        self._next_marker_ns: int | None = None
        self._warned: Counter[tuple[str, str]] = Counter()
        self._last_warn_ns: dict[str, int] = {}
        self._rejected_total = 0
        self.internal_errors = 0
        self.alerts_published = 0

        def publisher(msg_type, topic: str, qos: QoSProfile):
            return self.create_publisher(
                msg_type, topic, qos,
                qos_overriding_options=QoSOverridingOptions.with_default_policies())

        self._index_pub = publisher(Float64, '~/stability_index', data_qos())
        self._stiffness_pub = publisher(Float64MultiArray, '~/stiffness', data_qos())
        self._points_pub = publisher(PoseArray, '~/contact_points', data_qos())
        self._markers_pub = publisher(MarkerArray, '~/markers', latest_qos())
        self._alert_pub = publisher(DiagnosticStatus, '~/alert', alert_qos())
        self._diag_pub = publisher(DiagnosticArray, '/diagnostics', latest_qos())

        self._subscriptions_by_finger = []
        for j, finger in enumerate(config.contacts):
            sub = self.create_subscription(
                WrenchStamped, finger.wrench_topic, self._wrench_callback(j), input_qos(),
                qos_overriding_options=QoSOverridingOptions.with_default_policies(), raw=True)
            self._subscriptions_by_finger.append(sub)
        self.topics = tuple(sub.topic_name for sub in self._subscriptions_by_finger)
        # Live fingertip poses (contacts.<f>.pose_topic, core/poses.py): message objects, as
        # they come at some 100 Hz.
        self._pose_subscriptions = {
            j: self.create_subscription(
                PoseStamped, finger.pose_topic, self._pose_callback(j), pose_qos(),
                qos_overriding_options=QoSOverridingOptions.with_default_policies())
            for j, finger in enumerate(config.contacts) if finger.pose_topic}
        #: Resolved pose topic per finger ('' = none).
        self.pose_topics = tuple(
            self._pose_subscriptions[j].topic_name if j in self._pose_subscriptions else ''
            for j in range(len(config.contacts)))

        self._tare_srv = self.create_service(Trigger, '~/tare', self._on_tare)
        self._diag_timer = self.create_timer(config.diagnostic_period, self._on_diagnostics_timer)
        self._watchdog_timer = self.create_timer(self._watchdog_period(config),
                                                 self._on_watchdog)
        self._epsilon_timer = None
        self._epsilon_pool: ThreadPoolExecutor | None = None
        self._epsilon_job: Future | None = None
        self._set_epsilon_timer(config)
        self._publish_alert(source='startup')
        self.get_logger().info(
            f'monitoring {len(self._names)} fingers '
            + ', '.join(f'{n} <- {t}' + (f' (pose <- {pt})' if pt else '')
                        for n, t, pt in zip(self._names, self.topics, self.pose_topics))
            + f'; index {config.index}, threshold {config.stability_threshold:g}, '
            f'grasp_frame {config.grasp_frame}')

    @staticmethod
    def _watchdog_period(config: GraspConfig) -> float:
        return max(config.stale_timeout / 4.0, 0.001)

    def _wrench_callback(self, j: int):
        def callback(data: bytes) -> None:
            self._on_wrench(j, data)
        return callback

    def _pose_callback(self, j: int):
        def callback(msg: PoseStamped) -> None:
            self._on_pose(j, msg)
        return callback

    # ------------------------------------------------------------------ input
    def _on_pose(self, j: int, msg: PoseStamped) -> None:
        stamp = msg.header.stamp
        p, q = msg.pose.position, msg.pose.orientation
        try:
            reason = self.monitor.on_pose(j, stamp.sec * NS_PER_S + stamp.nanosec,
                                          msg.header.frame_id, (p.x, p.y, p.z),
                                          (q.x, q.y, q.z, q.w))
        except Exception as err:  # the node never dies of its input
            self.internal_errors += 1
            if self._throttle('internal'):
                self.get_logger().error(f'{self._names[j]}: pose dropped: {err!r}')
            return
        if reason is not None and self._throttle(f'pose_{reason}'):
            self.get_logger().warning(
                f'{self._names[j]}: pose rejected ({reason}): frame '
                f'{msg.header.frame_id!r} (expected {self._frame!r}), quaternion '
                f'[{q.x:g}, {q.y:g}, {q.z:g}, {q.w:g}]')

    def _on_wrench(self, j: int, data: bytes) -> None:
        self._rate.counts[j] += 1
        self._flushed = False
        resumed = self._watchdog
        if resumed:
            # Cleared in the alert published after the core has seen this message: a first
            # message after silence that is rejected never shows a moment of OK.
            self._watchdog = False
            self._wd_counts = None
            self.get_logger().info(f'{self._names[j]}: data resumed')
        monitor = self.monitor
        try:
            stamp_ns, frame_id, wrench = wrench_from_cdr(data)
        except Exception as err:  # a payload not even rclpy can deserialise
            monitor.reject_undecodable(j)
            if self._throttle('undecodable'):
                self.get_logger().warning(
                    f'{self._names[j]}: undecodable message dropped: {err!r}')
            if resumed or monitor.watch.version != self._watch_version:
                self._update_alerts('watchdog' if resumed else 'input')
            return
        # The node's clock at reception, the reference of max_stamp_lead (0 = sim time not
        # started: no clock, the core then compares with the newest accepted stamp).
        clock_ns = self.get_clock().now().nanoseconds if self._sim_time else time.time_ns()
        try:
            states = monitor.on_wrench(j, stamp_ns, frame_id, wrench, time.monotonic_ns(),
                                       clock_ns)
        except Exception as err:  # the node never dies of its input
            self.internal_errors += 1
            if self._throttle('internal'):
                self.get_logger().error(f'{self._names[j]}: message dropped: {err!r}')
            states = []
        if resumed:
            self._update_alerts('watchdog')
        for state in states:
            self._publish_state(state)
        if monitor.watch.version != self._watch_version:  # the monitor's own alerts changed
            self._update_alerts('input', states[-1] if states else None)
        total = sum(self.monitor.rejected.values())
        if total != self._rejected_total:
            self._rejected_total = total
            self._warn_rejected()
        if self._tare_pending and not self.monitor.taring:
            self._tare_pending = False
            biases = '; '.join(f'{n}: [' + ', '.join(f'{v:.6g}' for v in g.bias) + ']'
                               for n, g in zip(self._names, self.monitor.gates))
            self.get_logger().info(f'tare done: bias {biases}')

    def _warn_rejected(self) -> None:
        new = []
        for name, counts in zip(self._names, self.monitor.finger_rejected):
            for reason, count in counts.items():
                if reason in QUIET_REASONS:
                    continue
                key = (name, reason)
                if count > self._warned[key]:
                    self._warned[key] = count
                    new.append(key)
        if not new or not self._throttle('rejected'):
            return
        totals = ', '.join(
            f'{name} {reason}: {count}' for (name, reason), count in sorted(self._warned.items())
            if count)
        self.get_logger().warning(f'rejected input messages (totals): {totals}')

    def _throttle(self, key: str) -> bool:
        """
        Tell whether a throttled message of ``key`` may be logged now (then start its period).

        The throttle of rclpy's logger (``throttle_duration_sec``) costs about 3 ms per call, even
        when it suppresses the message (it looks up the caller's source line): in an input
        callback at 1 kHz that stalls the node past a depth-5 queue (lost input, more
        rejections, more calls). Same rule, on the steady clock: at most one message per
        :data:`WARN_THROTTLE_S`, the first at once.
        """
        now = time.monotonic_ns()
        last = self._last_warn_ns.get(key)
        if last is not None and now - last < _WARN_THROTTLE_NS:
            return False
        self._last_warn_ns[key] = now
        return True

    # ------------------------------------------------------------------ output
    def _publish_state(self, state: GraspState) -> None:
        # The per-sample outputs go out serialized by struct (rclpy publishes bytes as they
        # are), and the larger ones only for someone listening (1 kHz budget).
        self._index_pub.publish(index_cdr(state))
        if self._stiffness_pub.get_subscription_count():
            self._stiffness_pub.publish(stiffness_message(state))
        if self._points_pub.get_subscription_count():
            self._points_pub.publish(contact_points_cdr(state, self._frame))
        stamp = state.stamp_ns
        if self._next_marker_ns is None or stamp >= self._next_marker_ns:
            self._next_marker_ns = stamp + self._marker_period_ns
            if self._markers_pub.get_subscription_count():
                self._markers_pub.publish(markers_message(state, self._frame))
        if state.alerts_changed:
            # published even when the monitor's own alerts already showed the change (a
            # rejection's bad_input): every change of the samples' alerts is a 'sample' alert
            self._update_alerts('sample', state, force=True)

    def _effective_alerts(self) -> tuple[AlertKey, ...]:
        last = self.monitor.last_state
        core = last.alerts if last is not None else ()
        extra = list(self.monitor.watch.keys())
        if self._watchdog:
            extra += [('stale', n) for n in self._names]
        if not extra:
            return core
        return merge_alerts(core, extra, self._names)

    def _update_alerts(self, source: str, state: GraspState | None = None,
                       force: bool = False) -> None:
        self._watch_version = self.monitor.watch.version
        alerts = self._effective_alerts()
        if alerts == self._alerts and not force:
            return
        self._alerts = alerts
        self._publish_alert(source, state)
        self._publish_diagnostics()

    def _publish_alert(self, source: str, state: GraspState | None = None) -> None:
        alerts = self._alerts
        message = alert_message(alerts)
        level = alert_level(alerts)
        values: list[tuple[str, object]] = [('alerts', message), ('level', Level(level).name),
                                            ('source', source)]
        if state is not None:
            # sample_alerts: the sample's own active set (what analyze records), without the
            # monitor's alerts merged into `alerts` (a rejection's bad_input, not_monitored)
            values += [('stamp_ns', state.stamp_ns), ('index', state.index),
                       ('sample_alerts', alert_message(state.alerts))]
        self._alert_pub.publish(
            diagnostic_status(self._status_name, self._frame, level, message, values))
        self.alerts_published += 1

    def _publish_diagnostics(self) -> None:
        # Serialized by struct: message objects cost some 3 ms here, a stall of the input.
        data = diagnostic_array_cdr(
            self.get_clock().now().nanoseconds, self.get_name(), self.config, self.monitor,
            self.monitor.last_state, self._alerts, self._rate.rates, self._rate.counts,
            self.topics, self._watchdog)
        self._diag_pub.publish(data)

    # ------------------------------------------------------------------ timers and service
    def _on_diagnostics_timer(self) -> None:
        self._rate.update(self.get_clock().now().nanoseconds)
        self._publish_diagnostics()

    def _on_watchdog(self) -> None:
        clock = self.get_clock()
        now = clock.now().nanoseconds
        self._sim_time = bool(clock.ros_time_is_active)
        # The clock between messages: not_monitored while messages arrive but nothing is
        # computed (the core's rule, core/input_watch.py).
        self.monitor.tick(now)
        if self.monitor.watch.version != self._watch_version:
            self._update_alerts('monitor')
        counts = self._rate.counts
        if self._wd_counts != counts or now < self._wd_last_ns:
            self._wd_counts = list(counts)
            self._wd_last_ns = now
            return
        if not self._watchdog and now - self._wd_last_ns >= _period_ns(self.config.stale_timeout):
            self._watchdog = True
            self.get_logger().warning(
                f'no wrench from any finger for {self.config.stale_timeout:g} s: stale')
            self._update_alerts('watchdog')
        if (self._watchdog and not self._flushed
                and now - self._wd_last_ns >= _period_ns(max(1.0, 5 * self.config.stale_timeout))):
            # The stream has stopped (not merely paused): evaluate the samples still waiting
            # for a partner, as the offline analysis does at the end of a bag.
            self._flushed = True
            for state in self.monitor.flush():
                self._publish_state(state)

    def _set_epsilon_timer(self, config: GraspConfig) -> None:
        """(Re)start the Ferrari-Canny timer at ``ferrari_canny_rate`` when it is on."""
        if self._epsilon_timer is not None:
            self.destroy_timer(self._epsilon_timer)
            self._epsilon_timer = None
        if config.ferrari_canny:
            self._epsilon_timer = self.create_timer(1.0 / config.ferrari_canny_rate,
                                                    self._on_epsilon_timer)

    def _on_epsilon_timer(self) -> None:
        # Epsilon of the latest sample (tens of ms of Qhull) on a worker thread, one at a time:
        # the input callbacks go on meanwhile; /diagnostics reports the last value.
        state = self.monitor.last_state
        last = self.monitor.pipeline.last_epsilon
        if state is None or (last is not None and last[0] == state.stamp_ns):
            return
        if self._epsilon_job is not None and not self._epsilon_job.done():
            return
        if self._epsilon_pool is None:
            self._epsilon_pool = ThreadPoolExecutor(1, thread_name_prefix='grasp_epsilon')
        self._epsilon_job = self._epsilon_pool.submit(self.monitor.pipeline.epsilon_of, state)

    def _on_tare(self, request: Trigger.Request, response: Trigger.Response
                 ) -> Trigger.Response:
        n = self.config.tare_samples
        self.monitor.tare(n)
        self._tare_pending = True
        response.success = True
        response.message = (f'tare started: averaging the next {n} messages of each finger '
                            'as its bias (keep the fingers free of contact)')
        self.get_logger().info(response.message)
        return response

    # ------------------------------------------------------------------ parameters
    def _apply_config(self, config: GraspConfig) -> None:
        """Apply a validated run-time configuration (called by the post-set callback)."""
        old = self.config
        self.monitor.reconfigure(config)
        self.config = config
        self._marker_period_ns = _period_ns(1.0 / config.marker_rate)
        if config.diagnostic_period != old.diagnostic_period:
            self._diag_timer.timer_period_ns = _period_ns(config.diagnostic_period)
        if config.stale_timeout != old.stale_timeout:
            self._watchdog_timer.timer_period_ns = _period_ns(self._watchdog_period(config))
        if (config.ferrari_canny, config.ferrari_canny_rate) != (old.ferrari_canny,
                                                                 old.ferrari_canny_rate):
            self._set_epsilon_timer(config)
        self.get_logger().info('parameters updated')


def spin(node: Node, executor: str = 'events', stop: StopRequest | None = None) -> None:
    """
    Spin ``node`` until shutdown or until ``stop`` is requested.

    ``events``: :class:`rclpy.experimental.EventsExecutor` (C++ event queue, about half the
    per-message cost of the default executor); ``single_threaded`` (or where this rclpy has no
    EventsExecutor): :class:`rclpy.executors.SingleThreadedExecutor`. Both are spun with a
    finite timeout (waiting without one never returns in the manylinux rclpy wheels, the
    deadline overflows), so that a stop request (SIGINT/SIGTERM, :class:`~.usage.StopRequest`)
    is seen within :data:`STOP_POLL_S` even without input; the signal handler itself only sets
    the flag, so nothing is raised inside a callback. Without ``stop`` a KeyboardInterrupt or
    an external shutdown ends the spin, as with :func:`rclpy.spin`.

    Before spinning, the objects of the set-up (some 60 000: modules, message types, the
    configuration) are moved out of the garbage collector's reach (:func:`gc.freeze`): a full
    collection then scans only what was made since, instead of stalling the input callbacks
    for some 50 ms (150 lost messages at 3 x 1 kHz and the default depth 5).
    """
    gc.collect()
    gc.freeze()
    spinner = None
    if executor == 'events':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            node.get_logger().info('no rclpy.experimental.EventsExecutor: single_threaded')
        else:
            spinner = EventsExecutor(context=node.context)
    if spinner is None:
        spinner = SingleThreadedExecutor(context=node.context)
    spinner.add_node(node)
    try:
        while rclpy.ok(context=node.context) and not (stop is not None and stop.requested()):
            spinner.spin_once(timeout_sec=STOP_POLL_S)
    finally:
        spinner.shutdown()


#: Longest time a stop request waits for the spin loop to see it [s].
STOP_POLL_S = 0.1


def main(args: Sequence[str] | None = None) -> int:
    """
    Run the node (console script ``grasp_monitor``, ``grasp-stiffness monitor``).

    Returns 0 after a clean shutdown (SIGINT or SIGTERM, also under load and during start-up:
    the handlers of :class:`~.usage.StopRequest` replace rclpy's, so no exception is raised
    inside a callback), 2 for invalid parameters or arguments (one line on stderr naming the
    parameter and the problem).
    """
    early = answer_info_flags((sys.argv if args is None else list(args))[1:])
    if early is not None:  # --help / --version (console scripts answer them before rclpy)
        return early
    with StopRequest() as stop:
        return _run(args, stop)


def _run(args: Sequence[str] | None, stop: StopRequest) -> int:
    """Start rclpy without its signal handlers, run the node until ``stop``, shut down."""
    prepared = prepare_ros_args(args)
    if prepared.errors:
        prepared.cleanup()
        print(f'[FATAL] [{NODE_NAME}]: invalid parameter file {prepared.errors[0]}',
              file=sys.stderr)
        return 2
    try:
        rclpy.init(args=prepared.args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as err:  # rcl: unreadable params file, bad --ros-args
        text = ' '.join(str(err).split())
        print(f'[FATAL] [{NODE_NAME}]: invalid arguments: {text}', file=sys.stderr)
        return 2
    finally:
        prepared.cleanup()
    node = None
    status = 0
    try:
        if not stop.requested():
            node = GraspMonitorNode()
        if not stop.requested():
            spin(node, node.config.executor, stop)
    except GraspConfigError as err:
        rclpy.logging.get_logger(NODE_NAME).fatal(f'invalid parameter {err}')
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass  # a second SIGINT while stopping, or rclpy shut down from outside: a clean exit
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
