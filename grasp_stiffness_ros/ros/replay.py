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
Publish a bag over DDS with its recorded timing, as ``ros2 bag play`` would.

Each message's serialized CDR bytes are published unchanged (``Publisher.publish(bytes)`` sends
them with ``publish_raw``) on the original topic with the original type. Timing follows the log
times: message ``i`` goes out at ``t0 + (log_i - log_0) / rate`` on a monotonic clock (each
deadline computed from the start, so errors do not accumulate). Publishers are reliable,
keep-last ``qos_depth`` (1000 by default: lossless for test replays). With ``clock`` the bag's
log time is also published on ``/clock`` (``rosgraph_msgs/msg/Clock``) at ``clock_rate`` Hz and
before each message that moves it on.

CLI: ``grasp-stiffness replay BAG [--rate R] [--loop] [--clock [HZ]] [--topics T ...]
[--wait-subscribers N]``.
"""
from __future__ import annotations

import argparse
import importlib
import logging
from pathlib import Path
import sys
import threading
import time
from typing import Any, Iterable, Sequence

from .usage import StopRequest
from ..bag.errors import BagError, BagTopicError, BagTruncatedError
from ..bag.reader import BagSource, normalize_msgtype

__all__ = ['replay', 'main', 'add_replay_arguments', 'run_replay', 'message_class']

_LOG = logging.getLogger(__name__)


def message_class(msgtype: str) -> Any:
    """
    Return the rclpy message class of ``pkg/msg/Type``.

    Raises
    ------
    ImportError
        If the message package is not installed.

    """
    msgtype = normalize_msgtype(msgtype)
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        pass
    else:
        return get_message(msgtype)
    pkg, kind, name = msgtype.split('/')
    module = importlib.import_module(f'{pkg}.{kind}')
    try:
        return getattr(module, name)
    except AttributeError:
        raise ImportError(f'{pkg}.{kind} has no message {name}') from None


class _Clock:
    """Publishes the bag time on /clock at a bounded rate."""

    def __init__(self, node: Any, qos: Any, hz: float) -> None:
        from rosgraph_msgs.msg import Clock
        self._cls = Clock
        self._pub = node.create_publisher(Clock, '/clock', qos)
        self._period = 1.0 / hz
        self._last_wall = -1e18
        self._last_ns: int | None = None

    @property
    def publisher(self) -> Any:
        return self._pub

    def next_due(self) -> float:
        return self._last_wall + self._period

    def publish(self, bag_ns: int, now: float) -> None:
        if self._last_ns is not None and bag_ns <= self._last_ns:
            return
        msg = self._cls()
        msg.clock.sec, msg.clock.nanosec = divmod(int(bag_ns), 1_000_000_000)
        self._pub.publish(msg)
        self._last_ns = int(bag_ns)
        self._last_wall = now


def _wait_for_subscribers(publishers: dict[str, Any], count: int, timeout: float,
                          stop: threading.Event) -> bool:
    deadline = time.monotonic() + timeout
    while True:
        if all(p.get_subscription_count() >= count for p in publishers.values()):
            return True
        if time.monotonic() >= deadline or stop.wait(0.01):
            return False


def replay(bag: str | Path, *, rate: float = 1.0, loop: bool = False, clock: bool = False,
           topics: Sequence[str] | None = None, qos_depth: int = 1000, context: Any = None,
           stop_event: threading.Event | None = None, wait_for_subscribers: int = 0,
           wait_timeout: float = 10.0, clock_rate: float = 40.0,
           node_name: str = 'grasp_stiffness_replay', flush_timeout: float = 5.0) -> int:
    """
    Publish a bag's messages with their recorded timing.

    Parameters
    ----------
    bag : str or Path
        A bag directory or bare storage file.
    rate : float
        Playback speed factor (> 0): log-time deltas are divided by it.
    loop : bool
        Start again at the end until stopped.
    clock : bool
        Also publish the bag's log time on ``/clock``.
    topics : sequence of str, optional
        Only these topics (default all whose message package is installed).
    qos_depth : int
        Keep-last depth of the reliable publishers.
    context : rclpy.context.Context, optional
        An initialised context to use; default: a private one, initialised and shut down here.
    stop_event : threading.Event, optional
        Set it to stop (between messages, also interrupts the waits).
    wait_for_subscribers : int
        Before the first message, wait until every publisher has at least this many matched
        subscriptions (at most ``wait_timeout`` seconds; a warning when it runs out).
    wait_timeout : float
        Seconds, see above.
    clock_rate : float
        ``/clock`` publication rate in Hz while waiting between messages.
    node_name : str
        Name of the replay node.
    flush_timeout : float
        Seconds to wait at the end, for all publishers together, for reliable subscribers to
        acknowledge everything.

    Returns
    -------
    int
        The number of messages published (``/clock`` not counted).

    Raises
    ------
    BagError
        The bag cannot be opened; BagTopicError if a requested topic is missing.
    BagTruncatedError
        The bag breaks part-way (after publishing what came before; ``.published`` holds the
        count).
    ValueError
        For a rate or depth out of range.

    """
    if not rate > 0:
        raise ValueError(f'rate must be > 0, got {rate}')
    if qos_depth < 1:
        raise ValueError(f'qos_depth must be >= 1, got {qos_depth}')
    stop = stop_event if stop_event is not None else threading.Event()
    with BagSource(bag) as source:
        chosen = list(source.topics) if topics is None else list(dict.fromkeys(topics))
        source.check_topics(chosen)
        classes = {}
        for topic in chosen:
            try:
                classes[topic] = message_class(source.topics[topic])
            except (ImportError, ValueError) as err:
                if topics is not None:
                    raise BagError(source.path, f'cannot publish {source.topics[topic]} '
                                                f'({err})', topic=topic) from err
                _LOG.warning('skipping %s: message type %s not available (%s)', topic,
                             source.topics[topic], err)
        if not classes:
            raise BagError(source.path, 'no topic to replay')
        return _run(source, classes, rate=rate, loop=loop, clock=clock, qos_depth=qos_depth,
                    context=context, stop=stop, wait_for_subscribers=wait_for_subscribers,
                    wait_timeout=wait_timeout, clock_rate=clock_rate, node_name=node_name,
                    flush_timeout=flush_timeout)


def _run(source: BagSource, classes: dict[str, Any], *, rate: float, loop: bool, clock: bool,
         qos_depth: int, context: Any, stop: threading.Event, wait_for_subscribers: int,
         wait_timeout: float, clock_rate: float, node_name: str, flush_timeout: float) -> int:
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    own = context is None
    if own:
        context = Context()
        rclpy.init(context=context)
    node = None
    published = 0
    try:
        node = Node(node_name, context=context)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=qos_depth,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        pubs = {t: node.create_publisher(cls, t, qos) for t, cls in classes.items()}
        ticker = _Clock(node, QoSProfile(depth=10), clock_rate) if clock else None
        if wait_for_subscribers > 0 and not _wait_for_subscribers(
                pubs, wait_for_subscribers, wait_timeout, stop):
            if not stop.is_set():
                _LOG.warning('not every topic has %d subscriber(s) after %.1f s; replaying '
                             'anyway', wait_for_subscribers, wait_timeout)
        try:
            while not stop.is_set() and context.ok():
                published += _one_pass(source, pubs, ticker, rate, stop, context)
                if not loop:
                    break
        except BagTruncatedError as err:
            err.published = published + getattr(err, 'published', 0)
            raise
        except KeyboardInterrupt:
            stop.set()
        finally:
            if context.ok():
                _flush(pubs.values(), flush_timeout)
    finally:
        if node is not None:
            try:
                node.destroy_node()
            except Exception:  # noqa: BLE001 - context already shut down
                pass
        if own:
            try:
                context.try_shutdown()
            except Exception:  # noqa: BLE001
                pass
    return published


def _flush(publishers: Iterable[Any], timeout: float) -> None:
    """Wait for reliable subscribers to acknowledge, ``timeout`` seconds for all together."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + max(timeout, 0.0)
    for pub in publishers:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        try:
            pub.wait_for_all_acked(Duration(seconds=left))
        except Exception:  # noqa: BLE001 - context torn down under us
            break


def _one_pass(source: BagSource, pubs: dict[str, Any], ticker: _Clock | None, rate: float,
              stop: threading.Event, context: Any) -> int:
    """Publish the bag once; returns the number of messages sent."""
    count = 0
    wall0 = time.monotonic()
    bag0: int | None = None
    try:
        for topic, log_ns, raw in source.iter_raw(list(pubs)):
            if bag0 is None:
                bag0 = log_ns
            target = wall0 + (log_ns - bag0) / 1e9 / rate
            while True:
                now = time.monotonic()
                if now >= target:
                    break
                wake = target
                if ticker is not None:
                    due = ticker.next_due()
                    if due <= now:
                        ticker.publish(bag0 + int((now - wall0) * rate * 1e9), now)
                        continue
                    wake = min(target, due)
                if stop.wait(wake - now):
                    return count
            if stop.is_set() or not context.ok():
                return count
            if ticker is not None:
                ticker.publish(log_ns, time.monotonic())
            pubs[topic].publish(raw)
            count += 1
    except BagTruncatedError as err:
        err.published = count
        raise
    return count


# -- command line ---------------------------------------------------------------------------
def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f'must be > 0, got {text}')
    return value


def add_replay_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``replay`` arguments to a (sub)parser; returns it."""
    parser.add_argument('bag', type=Path, help='bag directory or bare .mcap/.db3 file')
    parser.add_argument('--rate', type=_positive, default=1.0,
                        help='playback speed factor (default 1.0)')
    parser.add_argument('--loop', action='store_true', help='play again at the end, forever')
    parser.add_argument('--clock', type=_positive, nargs='?', const=40.0, default=None,
                        metavar='HZ', help='publish the bag time on /clock (default 40 Hz)')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC', help='replay only these topics')
    parser.add_argument('--wait-subscribers', type=int, default=0, metavar='N',
                        help='wait until each topic has N subscribers before starting')
    parser.add_argument('--wait-timeout', type=_positive, default=10.0, metavar='S',
                        help='longest wait for subscribers, seconds (default 10)')
    parser.add_argument('--qos-depth', type=int, default=1000, metavar='N',
                        help='keep-last depth of the reliable publishers (default 1000)')
    return parser


def run_replay(args: argparse.Namespace) -> int:
    """
    Run ``replay`` from parsed arguments; returns the exit status.

    0 on success (also when stopped by Ctrl-C or SIGTERM), 1 when the bag breaks part-way
    (what came before was published), 2 for a bag that cannot be opened or bad arguments.
    """
    if not logging.getLogger().handlers:
        logging.basicConfig(level=logging.INFO, format='%(message)s', stream=sys.stderr)
    # A signal sets the event through StopRequest's wakeup pipe: a handler calling
    # Event.set() while the main thread waits on that event can deadlock (ros/usage.py).
    with StopRequest() as stop:
        try:
            count = replay(args.bag, rate=args.rate, loop=args.loop,
                           clock=args.clock is not None, clock_rate=args.clock or 40.0,
                           topics=args.topics, qos_depth=args.qos_depth, stop_event=stop.event,
                           wait_for_subscribers=args.wait_subscribers,
                           wait_timeout=args.wait_timeout)
        except BagTruncatedError as err:
            print(f'grasp-stiffness replay: {err} (published {getattr(err, "published", 0)} '
                  f'messages before the break)', file=sys.stderr)
            return 1
        except (BagError, BagTopicError, ValueError) as err:
            print(f'grasp-stiffness replay: error: {err}', file=sys.stderr)
            return 2
        except KeyboardInterrupt:   # a second Ctrl-C while stopping
            return 0
    state = 'stopped' if stop.requested() else 'done'
    print(f'grasp-stiffness replay: {state}, published {count} messages', file=sys.stderr)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``grasp-stiffness replay`` arguments without the subcommand."""
    parser = add_replay_arguments(argparse.ArgumentParser(
        prog='grasp-stiffness replay', description='Publish a bag with its recorded timing.'))
    return run_replay(parser.parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())
