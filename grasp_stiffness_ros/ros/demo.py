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
``grasp-stiffness demo [BAG] [--params FILE] [--rate R]``: a bag through the live node, watched.

1. Starts ``grasp_monitor`` as a subprocess (``python -m grasp_stiffness_ros monitor``) with the
   bag's ``grasp_monitor.yaml`` (or ``--params``) and QoS overrides: each wrench subscription
   reliable with a 1000-deep queue, so no sample is lost, and deep ``~/stability_index`` /
   ``~/alert`` publishers so that the demo sees every output (the bag time shown comes from
   the stamps of ``~/markers``).
2. Waits until the node's subscriptions and its outputs are matched.
3. Replays the bag's wrench topics with :func:`grasp_stiffness_ros.ros.replay.replay` (its
   timing scaled by ``--rate``), while printing a live line every 0.25 s (bag time, index,
   level, alert message) and every change of the alert set.
4. Stops the node with SIGINT and prints a summary: samples, index min / median / max, alerts.

Exit status 0 on success, 1 when the node or the replay failed, 2 for bad arguments or
parameters, 130 when interrupted (SIGINT or SIGTERM: the handlers of
:class:`~.usage.StopRequest` only set a flag, the demo then stops the replay and the node as at
the end of a run, and prints the summary of what it saw; nothing is raised inside a callback).
"""
from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import threading
import time

from .usage import StopRequest
from ..core.conventions import Level, NS_PER_S
from ..core.errors import GraspConfigError
from ..core.param_file import load_config
from ..share import bundled_bag

__all__ = ['add_demo_arguments', 'run_demo', 'DEFAULT_BAG', 'NODE_NAME']

NODE_NAME = 'grasp_monitor'
DEFAULT_BAG_NAME = 'three_finger_hold'


def _default_bag() -> Path:
    """Return the bundled bag (source tree, pip or colcon install), whatever the cwd."""
    try:
        return bundled_bag(DEFAULT_BAG_NAME)
    except FileNotFoundError:
        return Path('bags') / DEFAULT_BAG_NAME  # run_demo then reports it missing


DEFAULT_BAG = _default_bag()
#: Seconds between two live lines.
LIVE_PERIOD = 0.25
#: Input queue depth of the node's subscriptions during the demo.
INPUT_DEPTH = 1000
#: After the replay: stop waiting for outputs once none came for QUIET_S, or after DRAIN_S.
QUIET_S = 1.0
DRAIN_S = 30.0


def add_demo_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``grasp-stiffness demo``."""
    parser.add_argument('bag', nargs='?', default=str(DEFAULT_BAG),
                        help=f'rosbag2 directory (default: the bundled {DEFAULT_BAG_NAME}, '
                             f'{DEFAULT_BAG})')
    parser.add_argument('--params', metavar='FILE',
                        help="node parameters (default: the bag's grasp_monitor.yaml)")
    parser.add_argument('--rate', type=float, default=1.0,
                        help='replay speed factor (default 1.0)')
    parser.add_argument('--startup-timeout', type=float, default=30.0, metavar='S',
                        help='seconds to wait for the node to come up (default 30)')


def _params_for(bag: Path, params: str | None) -> Path | None:
    if params:
        return Path(params)
    preferred = bag / 'grasp_monitor.yaml'
    if preferred.exists():
        return preferred
    found = sorted(bag.glob('*.yaml')) if bag.is_dir() else []
    found = [p for p in found if p.name != 'metadata.yaml']
    return found[0] if found else None


def _resolve(topic: str) -> str:
    """Resolve a configured topic in the root namespace (the node runs there)."""
    return topic if topic.startswith('/') else '/' + topic


def _node_command(params: Path, topics: list[str]) -> list[str]:
    cmd = [sys.executable, '-m', 'grasp_stiffness_ros', 'monitor', '--ros-args',
           '--params-file', str(params)]
    for topic in topics:
        prefix = f'qos_overrides.{topic}.subscription'
        cmd += ['-p', f'{prefix}.reliability:=reliable', '-p', f'{prefix}.history:=keep_last',
                '-p', f'{prefix}.depth:={INPUT_DEPTH}']
    for topic, depth in ((f'/{NODE_NAME}/stability_index', 10000),
                         (f'/{NODE_NAME}/alert', 100)):
        cmd += ['-p', f'qos_overrides.{topic}.publisher.depth:={depth}']
    return cmd


_PRINT_LOCK = threading.Lock()


def _say(text: str) -> None:
    """Print one line atomically (the node's log thread prints too)."""
    with _PRINT_LOCK:
        sys.stdout.write(text + '\n')
        sys.stdout.flush()


class _NodeOutput(threading.Thread):
    """Collect the node's log lines; echo warnings and errors."""

    def __init__(self, stream) -> None:
        super().__init__(daemon=True)
        self.stream = stream
        self.lines: list[str] = []

    def run(self) -> None:
        for raw in iter(self.stream.readline, b''):
            line = raw.decode(errors='replace').rstrip()
            self.lines.append(line)
            if '[WARN]' in line or '[ERROR]' in line or '[FATAL]' in line:
                _say(f'  node: {line}')


class _View:
    """What the demo has seen of the node's outputs."""

    def __init__(self) -> None:
        self.indices: list[float] = []
        self.first_ns: int | None = None
        self.last_ns: int | None = None
        self.level = Level.OK
        self.message = ''
        self.alerts: list[tuple[float, str, str]] = []

    def bag_time(self, stamp_ns: int | None) -> float:
        if stamp_ns is None or self.first_ns is None:
            return math.nan
        return (stamp_ns - self.first_ns) / NS_PER_S


def _stop(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode


def run_demo(args: argparse.Namespace) -> int:
    """Run the demo (see the module docstring); returns the exit status."""
    bag = Path(args.bag)
    if not bag.exists():
        print(f'error: bag {bag} not found', file=sys.stderr)
        return 2
    if not args.rate > 0.0:
        print(f'error: --rate must be > 0 (got {args.rate})', file=sys.stderr)
        return 2
    params = _params_for(bag, args.params)
    if params is None:
        print(f'error: no parameter file in {bag}; pass --params FILE', file=sys.stderr)
        return 2
    try:
        config = load_config(params)
    except GraspConfigError as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    try:
        from .replay import replay
    except ImportError as err:
        print(f'error: bag replay unavailable: {err}', file=sys.stderr)
        return 2

    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    topics = [_resolve(f.wrench_topic) for f in config.contacts]
    print(f'demo: {bag} with {params}, {len(topics)} fingers ({", ".join(topics)}), '
          f'rate {args.rate:g}', flush=True)
    proc = subprocess.Popen(_node_command(params, topics), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)
    output = _NodeOutput(proc.stdout)
    output.start()
    context = Context()
    rclpy.init(args=[], context=context, signal_handler_options=SignalHandlerOptions.NO)
    status = 0
    try:
        with StopRequest() as interrupted:
            status = _watch(args, bag, topics, proc, output, context, replay, interrupted)
            code = _stop(proc)
    except KeyboardInterrupt:  # a second Ctrl-C while stopping
        status = INTERRUPTED
    finally:
        if status == INTERRUPTED:
            print('interrupted', flush=True)
        code = _stop(proc)
        output.join(timeout=2.0)
        rclpy.try_shutdown(context=context)
    if code not in (0, None) and status == 0:
        print(f'node exited with status {code}', file=sys.stderr)
        status = 1
    return status


#: Exit status of an interrupted demo (SIGINT or SIGTERM).
INTERRUPTED = 130


def _watch(args, bag: Path, topics: list[str], proc: subprocess.Popen, output: _NodeOutput,
           context, replay, interrupted: StopRequest) -> int:
    from diagnostic_msgs.msg import DiagnosticStatus
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    from visualization_msgs.msg import MarkerArray

    from .conversions import level_from_byte, stamp_to_ns

    node = rclpy.create_node('grasp_stiffness_demo', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    view = _View()
    reliable = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

    def on_index(msg: Float64) -> None:
        view.indices.append(msg.data)

    def on_markers(msg: MarkerArray) -> None:
        if not msg.markers:
            return
        stamp = stamp_to_ns(msg.markers[0].header.stamp)
        if view.first_ns is None:
            view.first_ns = stamp
        view.last_ns = stamp

    def on_alert(msg: DiagnosticStatus) -> None:
        view.level = level_from_byte(msg.level)
        view.message = msg.message
        values = {kv.key: kv.value for kv in msg.values}
        stamp = values.get('stamp_ns')
        if stamp and view.first_ns is None:
            view.first_ns = int(stamp)
        t = view.bag_time(int(stamp)) if stamp else view.bag_time(view.last_ns)
        if values.get('source') == 'startup' or view.first_ns is None:
            return  # the node's start-up state and its watchdog before any data
        view.alerts.append((t, view.level.name, msg.message))
        _say(f'  alert  t={_t(t)} s  {view.level.name:<5}  {msg.message or "(clear)"}')

    prefix = f'/{NODE_NAME}'
    node.create_subscription(Float64, f'{prefix}/stability_index', on_index, reliable)
    node.create_subscription(MarkerArray, f'{prefix}/markers', on_markers,
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    node.create_subscription(DiagnosticStatus, f'{prefix}/alert', on_alert, latched)
    try:
        deadline = time.monotonic() + args.startup_timeout
        while True:
            executor.spin_once(timeout_sec=0.1)
            if interrupted.requested():
                return INTERRUPTED
            if proc.poll() is not None:
                output.join(timeout=2.0)
                print('error: the node exited during start-up:\n  '
                      + '\n  '.join(output.lines[-10:]), file=sys.stderr)
                return 1 if proc.returncode != 2 else 2
            ready = (all(node.count_subscribers(t) >= 1 for t in topics)
                     and node.count_publishers(f'{prefix}/stability_index') >= 1
                     and node.count_publishers(f'{prefix}/alert') >= 1)
            if ready:
                break
            if time.monotonic() > deadline:
                print('error: the node did not come up in time', file=sys.stderr)
                return 1
        _say('node up; replaying')
        stop = threading.Event()
        result: dict[str, object] = {}

        def play() -> None:
            try:
                result['published'] = replay(
                    str(bag), rate=args.rate, topics=topics, context=context, stop_event=stop,
                    wait_for_subscribers=1, wait_timeout=10.0)
            except Exception as err:  # reported below
                result['error'] = err

        player = threading.Thread(target=play, daemon=True)
        player.start()
        next_line = time.monotonic()
        try:
            while player.is_alive() and not interrupted.requested():
                executor.spin_once(timeout_sec=0.02)
                if time.monotonic() >= next_line:
                    next_line += LIVE_PERIOD
                    _live_line(view)
            # let the node finish: until no new sample for QUIET_S (at most DRAIN_S)
            end = time.monotonic() + DRAIN_S
            seen, quiet_since = len(view.indices), time.monotonic()
            while (time.monotonic() < end and time.monotonic() - quiet_since < QUIET_S
                   and not interrupted.requested()):
                executor.spin_once(timeout_sec=0.05)
                if len(view.indices) != seen:
                    seen, quiet_since = len(view.indices), time.monotonic()
        finally:
            stop.set()
            player.join(timeout=5.0)
        _live_line(view)
        _summary(view, result.get('published'))
        if interrupted.requested():
            return INTERRUPTED
        if 'error' in result:
            print(f'error: replay failed: {result["error"]}', file=sys.stderr)
            return 1
        return 0
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()


def _fmt(x: float) -> str:
    return f'{x:12.1f}' if x == x else '         nan'


def _t(t: float) -> str:
    return f'{t:8.3f}' if t == t else '       -'


def _live_line(view: _View) -> None:
    index = view.indices[-1] if view.indices else math.nan
    t = view.bag_time(view.last_ns)
    _say(f't={_t(t)} s  samples {len(view.indices):6d}  index {_fmt(index)}  '
         f'{view.level.name:<5}  {view.message or "-"}')


def _summary(view: _View, published: object) -> None:
    finite = [x for x in view.indices if math.isfinite(x)]
    _say('summary:')
    if isinstance(published, int):
        _say(f'  messages replayed: {published}')
    _say(f'  samples: {len(view.indices)}')
    if finite:
        _say(f'  index: min {min(finite):.1f}  median {statistics.median(finite):.1f}  '
             f'max {max(finite):.1f}')
    else:
        _say('  index: no finite value')
    kinds = sorted({part.split(':')[0].strip() for _, _, m in view.alerts
                    for part in m.split(';') if part.strip()})
    _say(f'  alert changes: {len(view.alerts)}; kinds seen: {", ".join(kinds) or "none"}')
    for t, level, message in view.alerts:
        _say(f'    t={_t(t)} s  {level:<5}  {message or "(clear)"}')
