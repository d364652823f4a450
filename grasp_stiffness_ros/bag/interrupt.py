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
Stopping a long run cleanly: SIGTERM as Ctrl-C, and the exit status of a stopped run.

``analyze`` and ``analyze-many`` run under :func:`sigterm_as_interrupt`, so SIGTERM (a service
manager, ``kill``, a batch scheduler) raises :class:`Terminated`, a ``KeyboardInterrupt``, in
the main thread: every ``except KeyboardInterrupt`` clean-up (the ``.partial`` outputs, the
interrupted summary.json) runs for both. Exit status 128 + the signal number: 130 for Ctrl-C,
143 for SIGTERM (docs/design.md §6). :func:`deferred_signals` holds them back while a window is
written, so a stopped run's files hold whole windows and summary.json counts exactly them.
"""
from __future__ import annotations

from contextlib import contextmanager
import signal
import threading
from typing import Any, Iterator

__all__ = ['deferred_signals', 'EXIT_INTERRUPTED', 'interrupt_exit_status', 'interrupt_reason',
           'sigterm_as_interrupt', 'Terminated']

#: The signals that stop a run.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's KeyboardInterrupt (:func:`sigterm_as_interrupt`)."""


#: Exit status of ``analyze`` / ``analyze-many`` stopped by SIGINT (Ctrl-C) or SIGTERM (128 + n).
EXIT_INTERRUPTED = {signal.SIGINT: 130, signal.SIGTERM: 143}


def interrupt_exit_status(err: KeyboardInterrupt) -> int:
    """Return the exit status of a run stopped by ``err``: 143 for SIGTERM, else 130."""
    return EXIT_INTERRUPTED[signal.SIGTERM if isinstance(err, Terminated) else signal.SIGINT]


def interrupt_reason(err: BaseException) -> str:
    """Return the ``error`` text of an interrupted run (``interrupted: KeyboardInterrupt``...)."""
    return 'interrupted: SIGTERM' if isinstance(err, Terminated) else (
        f'interrupted: {type(err).__name__}')


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """
    Raise :class:`Terminated` in the main thread on SIGTERM while the block runs.

    So SIGTERM stops an analysis as Ctrl-C does (the outputs stay ``.partial``, summary.json
    says ``interrupted``); a second SIGTERM during that clean-up is ignored. Nothing is changed
    off the main thread or when SIGTERM was ignored on entry (``nohup``-style).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGTERM)
    if previous == signal.SIG_IGN:
        yield
        return
    raised = []

    def handler(signum: int, frame: Any) -> None:
        if not raised:
            raised.append(signum)
            raise Terminated()

    signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def deferred_signals() -> Iterator[None]:
    """
    Hold SIGINT and SIGTERM back while the block runs; act on them when it ends.

    A signal that arrives inside is recorded and raised again, to this process, with the
    handlers of before, once the block is done (so Ctrl-C raises KeyboardInterrupt after it,
    not inside). Only in the main thread; a signal that was ignored stays ignored.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    previous = {}
    for signum in STOP_SIGNALS:
        handler = signal.getsignal(signum)
        if handler in (signal.SIG_IGN, None):
            continue
        previous[signum] = handler
        signal.signal(signum, lambda n, frame: pending.append(n))
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        for signum in dict.fromkeys(pending):
            signal.raise_signal(signum)
