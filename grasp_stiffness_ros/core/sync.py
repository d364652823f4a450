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
Stamp-only grouping of one wrench per finger into grasp samples.

The rule (docs/design.md §5) depends on header stamps only, never on arrival order, so the live
node and the offline analysis produce the same samples:

* The reference stamp ``r`` of the next sample is the earliest stamp waiting in any finger's queue.
* A finger is *present* when its earliest waiting stamp lies within ``r + sync_slop`` (stamps older
  than ``r`` cannot wait: ``r`` is the minimum). That wrench is the one nearest ``r``.
* A finger is *stale* when it has no stamp in ``[r - stale_timeout, r + sync_slop]``: it counts as
  not in contact and raises the ``stale`` alert.
* Otherwise the finger is *missing* (a recent stamp exists, but none in the window): the sample is
  incomplete, its wrenches are dropped and counted as ``unmatched``.

A sample is emitted once every finger's situation is known: it has a wrench waiting (present, or
a later stamp proves it absent), or it is silent and its last stamp is more than ``stale_timeout``
behind the newest stamp of any finger; while a finger is silent, a window is also held back
until the newest stamp is ``stale_timeout / 2`` past it, so that the result does not depend on
how the topics' deliveries interleave. :meth:`StampSynchronizer.flush` settles the rest at the end
of a recording. A stamp not newer than its finger's previous stamp, or older than the last emitted
sample, is dropped as ``out_of_order``.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any, NamedTuple, Sequence

import numpy as np


class Sample(NamedTuple):
    """
    One synchronised grasp sample.

    Attributes
    ----------
    stamp_ns : int
        The latest input stamp in the sample (docs/design.md §5).
    reference_ns : int
        The earliest stamp, which defined the window.
    wrenches : tuple
        Per finger (in ``fingers`` order) the payload pushed with the stamp, or None when absent.
    stale : tuple of bool
        Per finger: silent for longer than ``stale_timeout`` at this sample.

    """

    stamp_ns: int
    reference_ns: int
    wrenches: tuple[Any, ...]
    stale: tuple[bool, ...]


@dataclass(frozen=True)
class SampleArrays:
    """
    Many samples as arrays (what :meth:`StampSynchronizer.push_many` returns).

    N samples, F fingers.

    Attributes
    ----------
    stamp_ns, reference_ns : ndarray int64 (N,)
        As :class:`Sample`.
    index : ndarray int64 (N, F)
        Per finger the position of its wrench in that finger's input, -1 when absent.
    stale : ndarray bool (N, F)

    """

    stamp_ns: np.ndarray
    reference_ns: np.ndarray
    index: np.ndarray
    stale: np.ndarray

    def __len__(self) -> int:
        return len(self.stamp_ns)

    @classmethod
    def from_samples(cls, samples: Sequence[Sample], finger_count: int) -> 'SampleArrays':
        """Arrays of :class:`Sample` objects whose payloads are integer positions (or None)."""
        n = len(samples)
        index = np.array([[-1 if w is None else w for w in s.wrenches] for s in samples],
                         dtype=np.int64).reshape(n, finger_count)
        return cls(np.array([s.stamp_ns for s in samples], dtype=np.int64),
                   np.array([s.reference_ns for s in samples], dtype=np.int64), index,
                   np.array([s.stale for s in samples], dtype=bool).reshape(n, finger_count))

    @classmethod
    def concatenate(cls, parts: Sequence['SampleArrays'], finger_count: int) -> 'SampleArrays':
        if not parts:
            return cls(np.zeros(0, np.int64), np.zeros(0, np.int64),
                       np.zeros((0, finger_count), np.int64), np.zeros((0, finger_count), bool))
        return cls(*(np.concatenate([getattr(p, name) for p in parts])
                     for name in ('stamp_ns', 'reference_ns', 'index', 'stale')))


# Sample(...) goes through a Python-level __new__; the tuple constructor is the same object,
# built without it (this runs once per sample, 1000 times a second).
_new_sample = tuple.__new__


class StampSynchronizer:
    """
    Group per-finger stamped payloads into samples, by stamps only.

    Parameters
    ----------
    finger_count : int
        Number of fingers F.
    sync_slop_ns : int
        Window half-width in nanoseconds (``sync_slop``).
    stale_timeout_ns : int
        Silence after which a finger is stale, in nanoseconds (``stale_timeout``).
    wait_timeout_ns : int, optional
        With arrival times: how long nothing of a finger must arrive before the others go on
        without it (``sync_wait_timeout``, at least ``stale_timeout``; 0 = stamps only).

    """

    def __init__(self, finger_count: int, sync_slop_ns: int, stale_timeout_ns: int,
                 wait_timeout_ns: int | None = None) -> None:
        if finger_count < 1:
            raise ValueError('finger_count must be >= 1')
        self._count = finger_count
        self.sync_slop_ns = int(sync_slop_ns)
        self.stale_timeout_ns = int(stale_timeout_ns)
        self.wait_timeout_ns = self._wait(stale_timeout_ns, wait_timeout_ns)
        self._stamps: list[deque[int]] = [deque() for _ in range(finger_count)]
        self._payloads: list[deque[Any]] = [deque() for _ in range(finger_count)]
        self._last_pushed: list[int | None] = [None] * finger_count
        self._last_consumed: list[int | None] = [None] * finger_count
        self._newest: int | None = None  # newest stamp of any finger
        self._first: int | None = None  # first stamp of any finger
        self._emitted_reference: int | None = None
        self._arrived: list[int | None] = [None] * finger_count
        self._latest_arrival: int | None = None
        self._first_arrival: int | None = None
        self.out_of_order = [0] * finger_count
        self.unmatched = [0] * finger_count

    def set_timing(self, sync_slop_ns: int, stale_timeout_ns: int,
                   wait_timeout_ns: int | None = None) -> None:
        """Change the window and the timeouts (applies to samples not yet emitted)."""
        self.sync_slop_ns = int(sync_slop_ns)
        self.stale_timeout_ns = int(stale_timeout_ns)
        self.wait_timeout_ns = self._wait(stale_timeout_ns, wait_timeout_ns)

    @staticmethod
    def _wait(stale_timeout_ns: int, wait_timeout_ns: int | None) -> int:
        # 0 (or None) = stamps only: never wait on arrival times
        if not wait_timeout_ns:
            return 0
        return int(max(wait_timeout_ns, stale_timeout_ns))

    def push(self, finger: int, stamp_ns: int, payload: Any,
             arrival_ns: int | None = None) -> list[Sample] | None:
        """
        Add one stamped payload of finger ``finger``; return the samples it completes.

        ``arrival_ns`` is when the message arrived (any monotonic clock: the node's steady
        clock, a bag's log time). A finger counts as silent only when it is behind on the
        stamps *and* nothing of it has arrived for ``stale_timeout``: a finger whose messages
        are merely delivered late (a busy executor serving the topics in turn) is waited for.

        Returns None when the stamp is rejected as ``out_of_order`` (counted), else a list
        (possibly empty) of completed samples in stamp order.
        """
        last = self._last_pushed[finger]
        if (last is not None and stamp_ns <= last) or (
                self._emitted_reference is not None and stamp_ns < self._emitted_reference):
            self.out_of_order[finger] += 1
            return None
        self._accept(finger, stamp_ns)
        if arrival_ns is not None:
            self._arrived[finger] = arrival_ns
            if self._latest_arrival is None or arrival_ns > self._latest_arrival:
                self._latest_arrival = arrival_ns
            if self._first_arrival is None:
                self._first_arrival = arrival_ns
        self._stamps[finger].append(stamp_ns)
        self._payloads[finger].append(payload)
        return self._drain(final=False)

    def _accept(self, finger: int, stamp_ns: int) -> None:
        self._last_pushed[finger] = stamp_ns
        if self._newest is None or stamp_ns > self._newest:
            self._newest = stamp_ns
        if self._first is None or stamp_ns < self._first:
            self._first = stamp_ns

    def flush(self) -> list[Sample]:
        """Emit every sample still waiting (end of a recording)."""
        return self._drain(final=True)

    def push_many(self, stamps: Sequence[np.ndarray], payloads: Sequence[np.ndarray] | None = None,
                  arrivals: Sequence[np.ndarray] | None = None, *,
                  final: bool = True) -> SampleArrays:
        """
        Push many stamps at once: the samples of :meth:`push` of every stamp (then :meth:`flush`).

        Valid when no finger falls silent while others publish (offline use; the caller checks
        it, :meth:`MonitorCore.ingest_window <.monitor.MonitorCore.ingest_window>`).

        Parameters
        ----------
        stamps : sequence of F ndarray int64
            Each finger's new stamps, strictly increasing and newer than its previous ones (the
            caller has gated them).
        payloads : sequence of F ndarray int64, optional
            An integer per stamp, returned in the samples' ``index`` (default: the positions in
            ``stamps``). Payloads already queued (by an earlier ``final=False`` call) must be
            integers too.
        arrivals : sequence of F ndarray int64, optional
            Arrival times of the stamps (as ``arrival_ns`` of :meth:`push`), for later pushes.
        final : bool, optional
            True: then flush (every stamp is decided). False: decide only the samples that no
            later stamp can change and keep the rest queued, exactly as :meth:`push` of each
            stamp leaves them (see below).

        Notes
        -----
        Why ``final=False`` decides exactly the samples :meth:`push` would have emitted: while no
        finger is silent, :meth:`_drain` takes a step (reference ``r`` = the earliest waiting
        stamp) only when every finger has a stamp waiting, and stops at the first step where a
        finger's queue is empty. Such a step is final: every later stamp of a finger is newer
        than that finger's waiting head (stamps increase per finger), so ``r`` stays the
        minimum, a head within ``r + sync_slop`` stays the finger's earliest stamp in the
        window, and a head beyond it keeps every later stamp beyond it too; staleness looks
        back at consumed stamps only. A step at which some finger has nothing waiting is not
        final (that finger's next stamp may lie in the window, or even set a smaller ``r``), so
        it stays queued, as live. (A silent finger, which live goes on without after
        ``stale_timeout``, is excluded by the caller; those stretches are pushed one by one.)

        While every finger's next stamp lies within ``sync_slop`` of the earliest (the usual
        case), each step of the rule takes one wrench of every finger, so runs of such steps
        are found with array operations; elsewhere the rule itself (:meth:`_take`) runs on the
        few stamps concerned.

        """
        F = self._count
        s = [np.asarray(a, dtype=np.int64) for a in stamps]
        pl = ([np.arange(len(a), dtype=np.int64) for a in s] if payloads is None
              else [np.asarray(p, dtype=np.int64) for p in payloads])
        for j, a in enumerate(s):
            if len(a):
                self._accept(j, int(a[0]))
                self._accept(j, int(a[-1]))
        if arrivals is not None:
            self._note_arrivals(arrivals)
        if self.pending():  # carried from an earlier call: they come first
            s = [np.concatenate([np.array(q, dtype=np.int64), a])
                 for q, a in zip(self._stamps, s)]
            pl = [np.concatenate([np.array(q, dtype=np.int64), p])
                  for q, p in zip(self._payloads, pl)]
            for j in range(F):
                self._stamps[j].clear()
                self._payloads[j].clear()
        sizes = [len(a) for a in s]
        pos = [0] * F
        parts: list[SampleArrays] = []
        run = 64  # lockstep steps tried at once; doubles while they succeed

        def more() -> bool:
            left = [p < n for p, n in zip(pos, sizes)]
            return any(left) if final else all(left)
        while more():
            steps = min(n - p for p, n in zip(pos, sizes))
            if steps > 0:
                steps = min(steps, run)
                heads = np.stack([a[p:p + steps] for a, p in zip(s, pos)])
                ref = heads.min(axis=0)
                latest = heads.max(axis=0)
                together = latest - ref <= self.sync_slop_ns
                k = steps if together.all() else int(np.argmin(together))
                if k:
                    index = np.stack([p[q:q + k] for p, q in zip(pl, pos)], axis=1)
                    parts.append(SampleArrays(latest[:k], ref[:k], index,
                                              np.zeros((k, F), dtype=bool)))
                    for j in range(F):
                        pos[j] += k
                        self._last_consumed[j] = int(s[j][pos[j] - 1])
                    self._emitted_reference = int(ref[k - 1])
                if k == steps:
                    run = min(2 * run, 1 << 16)
                    continue
                run = 64
            taken = self._rule_steps(s, pl, pos, sizes, final)
            parts.append(SampleArrays.from_samples(taken, F))
        if not final:
            for j in range(F):
                self._stamps[j].extend(s[j][pos[j]:].tolist())
                self._payloads[j].extend(pl[j][pos[j]:].tolist())
        return SampleArrays.concatenate(parts, F)

    def _note_arrivals(self, arrivals: Sequence[np.ndarray]) -> None:
        """Record arrival times as :meth:`push` of each would (arrays in arrival order)."""
        firsts = [int(a[0]) for a in arrivals if len(a)]
        if not firsts:
            return
        if self._first_arrival is None:
            self._first_arrival = min(firsts)
        for j, a in enumerate(arrivals):
            if len(a):
                self._arrived[j] = int(a[-1])
        latest = max(int(a.max()) for a in arrivals if len(a))
        if self._latest_arrival is None or latest > self._latest_arrival:
            self._latest_arrival = latest

    def _rule_steps(self, s: list[np.ndarray], pl: list[np.ndarray], pos: list[int],
                    sizes: list[int], final: bool = True, steps: int = 32) -> list[Sample]:
        """
        Apply the rule (:meth:`_take`) for about ``steps`` steps from ``pos`` (advanced).

        Queues get every stamp up to a bound T; a step at reference r is decided by the stamps
        up to r + sync_slop alone, so it runs while r + sync_slop <= T (or nothing lies beyond T).
        Not ``final``: a step also needs every finger to have a stamp left (see
        :meth:`push_many`); the first step always has (the caller checks).
        """
        F = self._count
        before = sum(pos)
        while True:
            # T: the steps-th next stamp of the fingers that have more than that left
            ahead = [int(s[j][pos[j] + steps - 1]) for j in range(F) if pos[j] + steps < sizes[j]]
            bound = min(ahead) if ahead else None
            loaded = []
            for j in range(F):
                stop = sizes[j] if bound is None else max(
                    pos[j], int(np.searchsorted(s[j], bound, side='right')))
                self._stamps[j].extend(s[j][pos[j]:stop].tolist())
                self._payloads[j].extend(pl[j][pos[j]:stop].tolist())
                loaded.append(stop)
            exhausted = [loaded[j] == sizes[j] for j in range(F)]
            beyond = not all(exhausted)
            out: list[Sample] = []
            queues = self._stamps
            while any(queues):
                if not final and any(not q and done for q, done in zip(queues, exhausted)):
                    break  # a finger with nothing left: its next stamp may change this step
                ref = min(q[0] for q in queues if q)
                if beyond and ref + self.sync_slop_ns > bound:
                    break
                sample = self._take(ref)
                if sample is not None:
                    out.append(sample)
            for j in range(F):
                pos[j] = loaded[j] - len(queues[j])
                queues[j].clear()
                self._payloads[j].clear()
            if sum(pos) > before:
                return out
            steps *= 2  # r + sync_slop passed T before any step: look further ahead

    def pending(self) -> int:
        """Return the number of payloads waiting in the queues."""
        return sum(len(q) for q in self._stamps)

    def _drain(self, final: bool) -> list[Sample]:
        out: list[Sample] = []
        queues = self._stamps
        fingers = range(self._count)
        while True:
            ref = None
            silent_empty = False
            for j in fingers:
                q = queues[j]
                if q:
                    head = q[0]
                    if ref is None or head < ref:
                        ref = head
                elif not final:
                    if not self._silent(j):
                        return out  # finger j may still deliver a wrench for this window
                    silent_empty = True
            if ref is None:
                return out
            if silent_empty and self._newest - ref < self.stale_timeout_ns // 2:
                # Going on without a silent finger: hold the window back long enough that a
                # late message of it (topics are delivered independently) is not dropped.
                return out
            sample = self._take(ref)
            if sample is not None:
                out.append(sample)

    def _silent(self, finger: int) -> bool:
        # A finger that never published is silent once the others have run for stale_timeout.
        last = self._last_pushed[finger]
        if last is None:
            last = self._first
        if self._newest - last <= self.stale_timeout_ns:
            return False
        if self._latest_arrival is None or not self.wait_timeout_ns:
            return True
        arrived = self._arrived[finger]
        if arrived is None:
            arrived = self._first_arrival
        return self._latest_arrival - arrived > self.wait_timeout_ns

    def _take(self, ref: int) -> Sample | None:
        window_end = ref + self.sync_slop_ns
        stale_before = ref - self.stale_timeout_ns
        queues = self._stamps
        consumed = self._last_consumed
        wrenches = []
        stale = []
        complete = True
        latest = ref
        for j in range(self._count):
            q = queues[j]
            if q and q[0] <= window_end:
                stamp = q.popleft()
                consumed[j] = stamp
                wrenches.append(self._payloads[j].popleft())
                stale.append(False)
                if stamp > latest:
                    latest = stamp
                continue
            wrenches.append(None)
            previous = consumed[j]
            if previous is None:
                previous = self._first  # the recording's start counts as a stamp of every finger
            if previous is None or previous < stale_before:
                stale.append(True)
            else:
                stale.append(False)
                complete = False
        self._emitted_reference = ref
        if not complete:
            for j, payload in enumerate(wrenches):
                if payload is not None:
                    self.unmatched[j] += 1
            return None
        return _new_sample(Sample, (latest, ref, tuple(wrenches), tuple(stale)))
