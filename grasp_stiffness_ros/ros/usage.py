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
The entry points' own business: ``--help`` / ``--version`` and SIGINT / SIGTERM.

``grasp_monitor --help`` and ``--version`` are answered before ROS is imported or initialised.
Only the arguments outside ``--ros-args ... [--]`` sections are the program's own, so
``--ros-args -p name:=--help`` still reaches rcl untouched.

:class:`StopRequest` turns SIGINT and SIGTERM into a request to stop (a flag the spin loop
reads) instead of an exception: Python runs a signal handler in the main thread between two
bytecodes, i.e. inside whatever callback is running, so a handler that raises
(``KeyboardInterrupt``, rclpy's default handling) raises inside a subscription callback, which
the executor logs as ``[FATAL] Exception in 'subscriptions' callback`` with a stack trace
(issue #14). The entry points start rclpy with ``SignalHandlerOptions.NO`` and install a
:class:`StopRequest` instead. No ROS import here.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
from types import FrameType
from typing import Callable, Sequence

__all__ = ['MONITOR_USAGE', 'user_arguments', 'answer_info_flags', 'StopRequest']

MONITOR_USAGE = """\
usage: grasp_monitor [-h] [--version] [--ros-args --params-file FILE [-p NAME:=VALUE ...]]

The grasp_monitor ROS 2 node: subscribes to one geometry_msgs/WrenchStamped topic per
fingertip F/T sensor, locates each contact (intrinsic contact sensing), builds the 6x6 grasp
stiffness from Hertz/Mindlin/torsional contact stiffness, and publishes ~/stability_index,
~/stiffness, ~/contact_points, ~/markers, ~/alert and /diagnostics; service ~/tare.

options:
  -h, --help       show this help and exit (ROS is not started)
  --version        print the version and exit (ROS is not started)
  --ros-args ...   ROS arguments, e.g. --ros-args --params-file config/three_finger_paper.yaml
                   (bundled configs: share/grasp_stiffness_ros/config/*.yaml), -p NAME:=VALUE,
                   -r FROM:=TO (remap a finger's wrench topic), -r __ns:=/NAMESPACE

Exit status: 0 after a clean shutdown (SIGINT/SIGTERM), 2 for invalid parameters or arguments.
Parameters, topics and QoS: docs/design.md (sections 4 and 5) and docs/node.md.
Also: ros2 launch grasp_stiffness_ros grasp_monitor.launch.py params_file:=FILE"""


def user_arguments(argv: Sequence[str]) -> list[str]:
    """Return the arguments outside ``--ros-args ... --`` sections (``argv`` without argv[0])."""
    out: list[str] = []
    in_ros = False
    for arg in argv:
        if arg == '--ros-args':
            in_ros = True
        elif in_ros and arg == '--':
            in_ros = False
        elif not in_ros:
            out.append(arg)
    return out


def answer_info_flags(argv: Sequence[str], prog: str = 'grasp_monitor') -> int | None:
    """
    Print the usage for ``-h``/``--help`` or the version for ``--version``; return 0 if done.

    ``argv`` is ``sys.argv``-style without the program name. Returns None when neither flag is
    among the program's own arguments (the caller then starts the node).
    """
    own = user_arguments(argv)
    if '-h' in own or '--help' in own:
        print(MONITOR_USAGE)
        return 0
    if '--version' in own:
        from .. import __version__
        print(f'{prog} {__version__}')
        sys.stdout.flush()
        return 0
    return None


class StopRequest:
    """
    SIGINT / SIGTERM as a request to stop: handlers that set a flag and never raise.

    Use as a context manager around the program's run (it restores the previous handlers on
    exit); the run polls :meth:`requested` or waits on :attr:`event`, from any thread. The
    first signal sets the flag and puts the previous handlers back, so that a second Ctrl-C
    interrupts a stop that hangs (Python's ``KeyboardInterrupt``; SIGTERM's default:
    terminate). Outside the main thread (where Python cannot install handlers) nothing is
    installed.

    The Python handler does not set :attr:`event` itself: it runs in the main thread between
    two bytecodes, possibly inside ``event.wait()`` while that holds the event's lock, and
    ``Event.set()`` would then wait for the lock forever (the replay hung so: in CI, and 3
    times in ~250 signals under load here). Python's C-level handler writes the signal number
    to a wakeup pipe (:func:`signal.set_wakeup_fd`) and a thread reading the pipe calls
    :meth:`request`.

    Parameters
    ----------
    on_stop : callable or None
        Called after the flag is set (on the pipe's reading thread for a signal), e.g. to wake
        a waiting loop; it must not raise.

    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, on_stop: Callable[[], None] | None = None) -> None:
        self.event = threading.Event()
        self.signum: int | None = None
        self._on_stop = on_stop
        self._previous: dict[int, object] = {}
        self._wakeup: tuple[int, int] | None = None   # (write end, the previous wakeup fd)

    def requested(self) -> bool:
        """Tell whether a stop has been asked for (by a signal or by :meth:`request`)."""
        return self.event.is_set()

    def request(self, signum: int | None = None) -> None:
        """Request the stop (what a signal does); not from a signal handler."""
        if self.signum is None:
            self.signum = signum
        self.event.set()
        if self._on_stop is not None:
            self._on_stop()

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        self.restore()  # a second signal takes the previous way; the pipe has the number

    def _relay(self, read_fd: int) -> None:
        try:
            while True:
                data = os.read(read_fd, 64)
                if not data:            # the write end closed: restore() ran
                    return
                for signum in data:
                    if signum in self.SIGNALS:
                        self.request(signum)
        finally:
            os.close(read_fd)

    def install(self) -> StopRequest:
        """Install the handlers (main thread only); return self."""
        if threading.current_thread() is not threading.main_thread() or self._previous:
            return self
        read_fd, write_fd = os.pipe()
        os.set_blocking(write_fd, False)
        try:
            previous_fd = signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)
        except ValueError:  # not the main interpreter
            os.close(read_fd)
            os.close(write_fd)
            return self
        self._wakeup = (write_fd, previous_fd)
        relay = threading.Thread(target=self._relay, args=(read_fd,), name='stop-request',
                                 daemon=True)
        try:
            # The handlers before the relay: the pipe keeps a signal's number until it reads.
            for sig in self.SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
            relay.start()
        except BaseException:   # a Ctrl-C before the handlers were in place
            self.restore()
            if relay.ident is None:   # never started: its read end is still ours to close
                os.close(read_fd)
            raise
        return self

    def restore(self) -> None:
        """Put the previous handlers back (idempotent)."""
        # The wakeup fd first: a signal in between finds this handler, whose restore() is a
        # no-op by then, rather than the default one raising inside this method.
        wakeup, self._wakeup = self._wakeup, None
        if wakeup is not None:
            write_fd, previous_fd = wakeup
            signal.set_wakeup_fd(previous_fd)
            os.close(write_fd)   # the relay reads what is left, then ends
        previous, self._previous = self._previous, {}
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)

    def __enter__(self) -> StopRequest:
        return self.install()

    def __exit__(self, *exc: object) -> None:
        self.restore()
