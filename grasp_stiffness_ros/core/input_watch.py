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
The alerts the monitor raises itself, between samples: it never goes blind silently.

A sample's alerts (:mod:`alerts`) can only change when a sample is computed. These can change
without one, on the *reference clock* (the node's clock at reception and on its timer; offline
the log time of each message):

=====================  ======  ==============================================================
kind                   level   raised when / cleared when
=====================  ======  ==============================================================
bad_input (finger)     WARN    a message of the finger is rejected / the next sample takes the
                               rejection (the sample's own ``bad_input`` then holds it until
                               ``alert_clear_samples`` good samples)
not_monitored          ERROR   messages arrive but none has been accepted for longer than
                               ``stale_timeout`` (every finger's input rejected); live also
                               when no sample has been computed for that long (plus
                               ``sync_wait_timeout``, the synchronizer's designed wait for a
                               lagging finger) although messages arrive /
                               ``alert_clear_samples`` samples computed
clock_jump             WARN    every finger's stamps moved back (live also: forward) together
                               by more than ``stale_timeout``: the ordering state was reset /
                               ``alert_clear_samples`` samples computed after it
=====================  ======  ==============================================================

:class:`InputWatch` holds the active set, the counts towards clearing and the list of
raise/clear events (for ``analyze``); :class:`~.monitor.MonitorCore` drives it.
"""
from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from .alerts import AlertKey
from .conventions import ALERT_LEVELS

NOT_MONITORED: AlertKey = ('not_monitored', '')
CLOCK_JUMP: AlertKey = ('clock_jump', '')
#: The kinds cleared by computed samples (the others by the core's rejection bookkeeping).
_BY_SAMPLES = ('not_monitored', 'clock_jump')
#: Most events kept until :meth:`InputWatch.take_events` (a node that never takes them keeps
#: the latest only: memory stays bounded whatever the input).
EVENTS_KEPT = 10_000


class InputWatch:
    """
    The monitor's own alerts with their clearing counts and events.

    Parameters
    ----------
    fingers : sequence of str
        Finger names.
    stale_timeout_ns : int
        ``stale_timeout`` [ns].
    clear_samples : int
        ``alert_clear_samples``.

    """

    def __init__(self, fingers, stale_timeout_ns: int, clear_samples: int) -> None:
        self.names = tuple(fingers)
        self.stale_ns = int(stale_timeout_ns)
        #: longest the synchronizer may hold output by design (waiting for a lagging finger,
        #: ``sync_wait_timeout``): the clock rule allows it on top of ``stale_timeout``
        self.wait_ns = 0
        self.clear_samples = max(1, int(clear_samples))
        #: active key -> samples computed towards its clearing
        self.active: dict[AlertKey, int] = {}
        #: raise/clear events: dicts with stamp_ns (reference clock), kind, finger, level, event
        self.events: deque[dict[str, Any]] = deque(maxlen=EVENTS_KEPT)
        #: incremented on every change of the active set (the node republishes then)
        self.version = 0
        #: True while a key waits for samples to clear (the per-sample path checks only this)
        self.counting = False
        #: reference clock of the last message, of the last accepted one, of the last sample,
        #: and of the start of the current run of messages (after a pause longer than
        #: stale_timeout); None before the first
        self.last_clock: int | None = None
        self.last_accept: int | None = None
        self.last_sample: int | None = None
        self.since: int | None = None

    def set_timing(self, stale_timeout_ns: int, clear_samples: int) -> None:
        """Apply new ``stale_timeout`` / ``alert_clear_samples``."""
        self.stale_ns = int(stale_timeout_ns)
        self.clear_samples = max(1, int(clear_samples))

    def keys(self) -> tuple[AlertKey, ...]:
        """Return the active keys."""
        return tuple(self.active)

    def raise_key(self, key: AlertKey, clock_ns: int | None) -> None:
        """Raise ``key`` (restarts its clearing count when already active)."""
        if key in self.active:
            self.active[key] = 0
            return
        self.active[key] = 0
        self.version += 1
        self.counting = any(k[0] in _BY_SAMPLES for k in self.active)
        self._event(key, clock_ns, 'raised')

    def release_key(self, key: AlertKey, clock_ns: int | None) -> None:
        """Clear ``key`` now (no-op when inactive)."""
        if self.active.pop(key, None) is None:
            return
        self.version += 1
        self.counting = any(k[0] in _BY_SAMPLES for k in self.active)
        self._event(key, clock_ns, 'cleared')

    def on_message(self, clock_ns: int, accepted: bool) -> None:
        """Note a message at ``clock_ns`` (accepted or not) for the not-monitored rule."""
        last = self.last_clock
        if last is None or clock_ns - last > self.stale_ns:
            self.since = clock_ns  # a new run of messages after a pause
        self.last_clock = clock_ns
        if accepted:
            self.last_accept = clock_ns

    def check_rejected(self, clock_ns: int) -> bool:
        """
        Raise ``not_monitored`` when nothing was accepted for ``stale_timeout`` at ``clock_ns``.

        Called at each rejected message (live and offline alike); returns True when raised.
        """
        ref = self.since if self.last_accept is None else max(self.since, self.last_accept)
        if clock_ns - ref > self.stale_ns and NOT_MONITORED not in self.active:
            self.raise_key(NOT_MONITORED, clock_ns)
            return True
        return False

    def check_clock(self, now_ns: int) -> bool:
        """
        Raise ``not_monitored`` on the node's timer when it is blind at ``now_ns``.

        Blind: messages arrive (the last one within ``stale_timeout``) but no sample has been
        computed for longer than ``stale_timeout`` since the last one, plus :attr:`wait_ns`
        (the synchronizer holds the samples of a finger's dropout that long by design and
        then computes them; counted from the start of the current run of messages; before the
        first sample, only :meth:`check_rejected` applies). Returns True when raised.
        """
        last = self.last_clock
        if last is None or self.last_sample is None or NOT_MONITORED in self.active \
                or now_ns - last > self.stale_ns or now_ns < last:
            return False  # before the first sample the status says 'no sample yet'
        if now_ns - max(self.since, self.last_sample) > self.stale_ns + self.wait_ns:
            self.raise_key(NOT_MONITORED, now_ns)
            return True
        return False

    def on_sample(self, clock_ns: int | None) -> None:
        """Count one computed sample towards clearing the sample-cleared keys."""
        done = []
        for key, n in self.active.items():
            if key[0] in _BY_SAMPLES:
                n += 1
                self.active[key] = n
                if n >= self.clear_samples:
                    done.append(key)
        for key in done:
            self.release_key(key, clock_ns)

    def take_events(self) -> list[dict[str, Any]]:
        """Return the events so far and forget them."""
        events = list(self.events)
        self.events.clear()
        return events

    def _event(self, key: AlertKey, clock_ns: int | None, event: str) -> None:
        kind, finger = key
        self.events.append({'stamp_ns': int(clock_ns or 0), 'kind': kind, 'finger': finger,
                            'level': int(ALERT_LEVELS[kind]), 'message': kind, 'event': event})


def watch_recording(watch: InputWatch, clocks: np.ndarray, accepted: np.ndarray,
                    emitted: np.ndarray) -> None:
    """
    Advance ``watch`` over messages in arrival order, as :class:`~.monitor.MonitorCore` does.

    The offline twin of the per-message calls (:meth:`InputWatch.on_message`,
    :meth:`InputWatch.check_rejected` at each rejected message, :meth:`InputWatch.on_sample`
    at each evaluated sample) for the ``not_monitored`` rule; its events go to
    ``watch.events``.

    Parameters
    ----------
    watch : InputWatch
        The core's watch (advanced in place).
    clocks : ndarray int64 (M,)
        Each message's reference clock (a bag's log time) [ns]; 0 = none (skipped).
    accepted : ndarray bool (M,)
        Whether each message was accepted.
    emitted : ndarray int64 (N,)
        For each evaluated sample, the position of the message after which it was evaluated
        (nondecreasing; M for the samples decided at the end).

    """
    clocks = np.asarray(clocks, dtype=np.int64)
    accepted = np.asarray(accepted, dtype=bool)
    emitted = np.asarray(emitted, dtype=np.int64)
    has = clocks != 0
    pos = np.flatnonzero(has)
    candidates = pos[:0]
    if pos.size:
        c = clocks[pos]
        acc = accepted[pos]
        stale = watch.stale_ns
        low = np.iinfo(np.int64).min
        prev = np.r_[c[0] - stale - 1 if watch.last_clock is None else watch.last_clock, c[:-1]]
        # a new run of messages after a pause longer than stale_timeout
        since = np.maximum.accumulate(np.where(c - prev > stale, c, low))
        if watch.since is not None:
            since = np.maximum(since, watch.since)
        last0 = low if watch.last_accept is None else watch.last_accept
        # the last accepted clock before each message (a rejected one does not move it)
        last_acc = np.maximum.accumulate(np.r_[last0, np.where(acc, c, low)[:-1]])
        candidates = pos[~acc & (c - np.maximum(since, last_acc) > stale)]
    n_samples = len(emitted)

    def clock_at(k: int) -> int | None:
        stop = int(emitted[k])
        clock = int(clocks[min(stop, len(clocks) - 1)]) if len(clocks) else 0
        return clock or watch.last_clock

    if CLOCK_JUMP in watch.active:  # raised before these samples: cleared by their count
        need = watch.clear_samples - watch.active[CLOCK_JUMP]
        if need <= n_samples:
            watch.release_key(CLOCK_JUMP, clock_at(need - 1))
        else:
            watch.active[CLOCK_JUMP] += n_samples
    done = 0  # samples of this window already counted
    at = 0    # first position not yet processed
    while True:
        if NOT_MONITORED in watch.active:
            n_before = watch.active[NOT_MONITORED]
            need = watch.clear_samples - n_before
            # samples evaluated from position `at` on
            first = int(np.searchsorted(emitted, at, side='left'))
            first = max(first, done)
            k = first + need - 1
            if k >= len(emitted):
                watch.active[NOT_MONITORED] = n_before + (len(emitted) - first)
                break
            stop = int(emitted[k])
            watch.release_key(NOT_MONITORED, clock_at(k))
            done = k + 1
            at = stop + 1
            continue
        nxt = candidates[candidates >= at]
        if not nxt.size:
            break
        m = int(nxt[0])
        watch.raise_key(NOT_MONITORED, int(clocks[m]))
        at = m + 1
    if pos.size:
        watch.since = int(since[-1])
        watch.last_clock = int(c[-1])
        if acc.any():
            watch.last_accept = int(c[acc][-1])
