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
A recording gated and synchronised window by window, with every piece of state carried.

(Over 500 lines: the window's gating, grouping, emission model and clock-jump split share the
carried :class:`WindowState`; keeping them together keeps that state in one place.)

:meth:`MonitorCore.ingest_window <.monitor.MonitorCore.ingest_window>` and
:meth:`MonitorCore.finish <.monitor.MonitorCore.finish>` run this: the same samples, corrected
wrenches, ``bad_input`` flags and counters as :meth:`MonitorCore.ingest_recording
<.monitor.MonitorCore.ingest_recording>` on the whole recording (``test/test_streaming.py``),
with memory bounded by the window. What crosses a window boundary:

* each finger's gate (:class:`.ingest.FingerGate`: last stamp, tare, low-pass filter), which
  ``admit_many`` advances;
* the synchronizer (:class:`.sync.StampSynchronizer`): the stamps not yet decided stay queued,
  with an integer payload each, the finger's *global* message number;
* the corrected wrenches of those queued stamps (:attr:`WindowState.carry`);
* the rejected messages not yet attributed to a sample (they raise ``bad_input`` at the first
  sample evaluated after them whose reference is newer, :meth:`MonitorCore.take_rejected
  <.monitor.MonitorCore.take_rejected>`), with their global arrival position;
* for the emission model of the vectorised grouping: the accepted stamps newer than the last
  emitted reference, with their arrival positions, and the latest emission position.

The pipeline state (alerts, contact counts, contact-frame memory) lives in
:class:`.pipeline.GraspPipeline`, which :meth:`update_many <.batch.BatchPath.update_many>`
continues.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple, Sequence

import numpy as np

from .ingest import newest_references
from .sync import Sample, SampleArrays

_MIN = np.iinfo(np.int64).min
#: The pending stamp of a rejection whose stamp means nothing: the next sample takes it.
FIRST_SAMPLE = _MIN


class RecordingSamples(NamedTuple):
    """What ``MonitorCore.ingest_recording``, ``ingest_window`` and ``finish`` return."""

    samples: SampleArrays  # index = position in that finger's arrays, -1 absent
    corrected: list[np.ndarray]  # per finger (n_j, 6) corrected wrenches
    rejected: np.ndarray  # bool (N, F): bad_input flags of each sample, as live


@dataclass
class WindowState:
    """What one recording carries from window to window besides the gates and the sync."""

    finger_count: int
    #: messages of each finger seen so far (the next one's global number)
    seen: list[int] = field(default_factory=list)
    #: messages of the recording seen so far (the next one's global arrival position)
    position: int = 0
    #: per finger: global number of the first row of ``carry``, and the corrected rows from it
    carry_start: list[int] = field(default_factory=list)
    carry: list[np.ndarray] = field(default_factory=list)
    #: per finger: accepted stamps newer than the last emitted reference, and their positions
    recent_stamp: list[np.ndarray] = field(default_factory=list)
    recent_position: list[np.ndarray] = field(default_factory=list)
    recent_gid: list[np.ndarray] = field(default_factory=list)
    #: per finger: rejected messages (stamp, global position) not attributed to a sample yet
    events: list[list[tuple[int, int]]] = field(default_factory=list)
    #: the latest emission position of a sample so far (emission positions never decrease)
    emitted_floor: int = 0
    #: a window was pushed message by message (some finger fell silent)
    any_live: bool = False

    def __post_init__(self) -> None:
        F = self.finger_count
        self.seen = [0] * F
        self.carry_start = [0] * F
        self.carry = [np.zeros((0, 6)) for _ in range(F)]
        self.recent_stamp = [np.zeros(0, np.int64) for _ in range(F)]
        self.recent_position = [np.zeros(0, np.int64) for _ in range(F)]
        self.recent_gid = [np.zeros(0, np.int64) for _ in range(F)]
        self.events = [[] for _ in range(F)]


def ingest_window(core: Any, stamps: Sequence[np.ndarray], frame_ok: Sequence[np.ndarray],
                  wrenches: Sequence[np.ndarray], order_finger: np.ndarray,
                  order_index: np.ndarray, arrivals: Sequence[np.ndarray] | None,
                  clocks: Sequence[np.ndarray] | None = None) -> RecordingSamples:
    """
    Gate and group the next window of ``core``'s recording; return the samples decided.

    Arguments as :meth:`MonitorCore.ingest_recording <.monitor.MonitorCore.ingest_recording>`,
    for this window's messages (``order_index`` indexes the window's per-finger arrays).
    Returns :class:`RecordingSamples` whose ``index`` refers to its own
    ``corrected`` arrays (the queued rows carried from earlier windows, then this window's).
    A whole-stream clock jump in the window (:func:`jump_position`) splits it: the messages up
    to the one that completes the jump, the reset (:func:`_reset_window`), then the rest.
    """
    F = len(core.names)
    order_finger = np.asarray(order_finger, dtype=np.int64)
    order_index = np.asarray(order_index, dtype=np.int64)
    refs = newest_references(core.gates, stamps, frame_ok, wrenches, order_finger, order_index,
                             clocks, core.sync._newest)
    p = jump_position(core, stamps, frame_ok, wrenches, order_finger, order_index, refs, clocks)
    if p is None:
        return _ingest_part(core, stamps, frame_ok, wrenches, order_finger, order_index,
                            arrivals, clocks, refs)
    n = [int(np.count_nonzero(order_finger[:p + 1] == j)) for j in range(F)]

    def part(arrays, head):
        if arrays is None:
            return None
        return [a[:k] if head else a[k:] for a, k in zip(arrays, n)]
    shift = np.array(n, dtype=np.int64)[order_finger[p + 1:]]
    first = _ingest_part(core, part(stamps, True), part(frame_ok, True), part(wrenches, True),
                         order_finger[:p + 1], order_index[:p + 1], part(arrivals, True),
                         part(clocks, True), part(refs, True))
    clock = None if clocks is None else int(np.asarray(clocks[order_finger[p]])[order_index[p]])
    flushed = _reset_window(core, clock or None)
    rest = ingest_window(core, part(stamps, False), part(frame_ok, False), part(wrenches, False),
                         order_finger[p + 1:], order_index[p + 1:] - shift,
                         part(arrivals, False), part(clocks, False))
    return join_samples([first, flushed, rest], F)


def _ingest_part(core: Any, stamps, frame_ok, wrenches, order_finger: np.ndarray,
                 order_index: np.ndarray, arrivals, clocks, refs) -> RecordingSamples:
    """:func:`ingest_window` of messages without a clock jump (``refs``: their references)."""
    F = len(core.names)
    st: WindowState = core.window_state()
    M = len(order_finger)
    start = st.position
    corrected, acc_stamp, acc_gid, acc_pos, acc_arrival = [], [], [], [], []
    positions, accepted = [], []
    for j in range(F):
        s = np.asarray(stamps[j], dtype=np.int64)
        pos = np.empty(len(s), dtype=np.int64)
        sel = order_finger == j
        pos[order_index[sel]] = start + np.flatnonzero(sel)
        gate = core.gates[j]
        ok, w = gate.admit_many(s, np.asarray(frame_ok[j], dtype=bool),
                                np.asarray(wrenches[j], dtype=float), refs[j])
        for reason, count in gate.last_batch_rejections.items():
            if count:
                core._count(j, reason, count)
        rejected = ~ok
        # a stamp_ahead rejection goes to the next sample (its stamp means nothing)
        event_stamp = np.where(gate.last_batch_ahead, FIRST_SAMPLE, s)
        st.events[j].extend(zip(event_stamp[rejected].tolist(), pos[rejected].tolist()))
        positions.append(pos - start)
        accepted.append(ok)
        corrected.append(np.concatenate([st.carry[j], w]))
        gid = st.seen[j] + np.arange(len(s), dtype=np.int64)
        acc_stamp.append(s[ok])
        acc_gid.append(gid[ok])
        acc_pos.append(pos[ok])
        if arrivals is not None:
            acc_arrival.append(np.asarray(arrivals[j], dtype=np.int64)[ok])
    if _never_silent(core.sync, acc_stamp, acc_pos):
        grouped = core.sync.push_many(acc_stamp, acc_gid,
                                      acc_arrival if arrivals is not None else None, final=False)
        _remember(st, acc_stamp, acc_pos, acc_gid)
        emitted = _modelled_emission(st, grouped, start + M)
    else:
        st.any_live = True
        grouped, emitted = _push_live(core, st, stamps, frame_ok, acc_stamp, acc_gid, acc_pos,
                                      acc_arrival if arrivals is not None else None,
                                      order_finger, order_index, start)
        _remember(st, acc_stamp, acc_pos, acc_gid)
    core._collect_sync_counts()
    for j in range(F):
        st.seen[j] += len(stamps[j])
    st.position += M
    flags = _attribute(st, grouped.reference_ns, emitted)
    core._watch_offline(positions, accepted, clocks, emitted - start, M)
    index = _localise(st, grouped.index)
    _keep_queued(core, st, corrected)
    _prune(core, st)
    return RecordingSamples(SampleArrays(grouped.stamp_ns, grouped.reference_ns, index,
                                         grouped.stale), corrected, flags)


def jump_position(core: Any, stamps, frame_ok, wrenches, order_finger: np.ndarray,
                  order_index: np.ndarray, refs: list[np.ndarray], clocks) -> int | None:
    """
    Return the arrival position of the message that completes a whole-stream clock jump.

    The per-message rule of :meth:`MonitorCore._rejected_message
    <.monitor.MonitorCore._rejected_message>`, vectorised: a finger's state is -1 from a
    message stamped more than ``stale_timeout`` behind its last accepted stamp, +1 from a
    message without a clock ahead of the newest accepted stamp, 0 from an accepted one (other
    rejections keep it); the jump is complete at the first message after which every finger
    has the same non-zero state. None when there is none in these messages (the fingers'
    states are then left in ``core._jumped`` for the next ones).
    """
    F = len(core.names)
    stale = core._stale_ns
    codes, where = [], []
    any_jump = False
    for j, gate in enumerate(core.gates):
        s = np.asarray(stamps[j], dtype=np.int64)
        w = np.asarray(wrenches[j], dtype=float).reshape(-1, 6)
        with np.errstate(invalid='ignore'):
            fine = ((np.einsum('ij,ij->i', w[:, :3], w[:, :3]) <= gate.max_force ** 2)
                    & (np.einsum('ij,ij->i', w[:, 3:], w[:, 3:]) <= gate.max_torque ** 2))
        if gate.expected_frame:
            fine &= np.asarray(frame_ok[j], dtype=bool)
        ref = np.asarray(refs[j], dtype=np.int64)
        has_ref = ref != _MIN
        ahead = fine & has_ref & (s - np.where(has_ref, ref, 0) > gate.max_lead_ns)
        cand = fine & ~ahead
        floor = _MIN if gate.last_stamp_ns is None else gate.last_stamp_ns
        cs = np.where(cand, s, _MIN)
        before = np.maximum(np.maximum.accumulate(np.r_[floor, cs[:-1]]) if len(s) else cs,
                            floor)
        acc = cand & (s > before)
        back = cand & ~acc & (before != _MIN) & (before - s > stale)
        no_clock = np.ones(len(s), bool) if clocks is None else \
            np.asarray(clocks[j], dtype=np.int64) == 0
        fwd = ahead & no_clock
        code = np.full(len(s), 2, dtype=np.int8)  # 2: no change
        code[acc] = 0
        code[back] = -1
        code[fwd] = 1
        any_jump |= bool(back.any() or fwd.any() or core._jumped[j])
        codes.append(code)
        where.append(np.asarray(order_index)[np.asarray(order_finger) == j])
    M = len(order_finger)
    states = np.empty((F, M), dtype=np.int8)
    for j in range(F):
        sel = np.flatnonzero(np.asarray(order_finger) == j)
        change = np.full(M, -1, dtype=np.int64)
        c = codes[j][where[j]]
        changed = c != 2
        change[sel[changed]] = sel[changed]
        last = np.maximum.accumulate(change) if M else change
        value = np.full(M, core._jumped[j], dtype=np.int8)
        full = np.full(M, 2, dtype=np.int8)
        full[sel] = c
        value[last >= 0] = full[last[last >= 0]]
        states[j] = value
    if not any_jump:
        return None
    same = (states == states[0]).all(axis=0) & (states[0] != 0)
    hits = np.flatnonzero(same)
    if hits.size:
        return int(hits[0])
    core._jumped = [int(v) for v in states[:, -1]] if M else core._jumped
    return None


def _reset_window(core: Any, clock_ns: int | None) -> RecordingSamples:
    """
    Decide the queued samples and reset the ordering state at a clock jump (windowed).

    As :meth:`MonitorCore._clock_reset <.monitor.MonitorCore._clock_reset>` per message: the
    queued samples are flushed, the rejections not yet attributed go to the next sample
    evaluated (these first), then the gates and the synchronizer start afresh.
    """
    F = len(core.names)
    st: WindowState = core.window_state()
    corrected = list(st.carry)
    samples = core.sync.flush()
    core._collect_sync_counts()
    grouped = SampleArrays.from_samples(samples, F)
    for j in range(F):
        st.events[j] = [(FIRST_SAMPLE, q) for _, q in st.events[j]]
    core.reset_ordering(clock_ns)
    # evaluated right after the message that completed the jump (position st.position - 1)
    flags = _attribute(st, grouped.reference_ns, np.full(len(grouped), st.position, np.int64))
    core._watch_offline([np.zeros(0, np.int64)] * F, [np.zeros(0, bool)] * F, None,
                        np.zeros(len(grouped), dtype=np.int64), 0)
    index = _localise(st, grouped.index)
    for j in range(F):
        st.carry[j] = np.zeros((0, 6))
        st.carry_start[j] = st.seen[j]
        st.recent_stamp[j] = np.zeros(0, np.int64)
        st.recent_position[j] = np.zeros(0, np.int64)
        st.recent_gid[j] = np.zeros(0, np.int64)
    return RecordingSamples(SampleArrays(grouped.stamp_ns, grouped.reference_ns, index,
                                         grouped.stale), corrected, flags)


def join_samples(parts: Sequence[RecordingSamples], finger_count: int) -> RecordingSamples:
    """Join consecutive :class:`RecordingSamples` (each ``index`` into its own ``corrected``)."""
    F = finger_count
    index, corrected = [], [[] for _ in range(F)]
    offset = np.zeros(F, dtype=np.int64)
    for part in parts:
        idx = np.array(part.samples.index, dtype=np.int64, copy=True).reshape(-1, F)
        for j in range(F):
            have = idx[:, j] >= 0
            idx[have, j] += offset[j]
            rows = np.asarray(part.corrected[j]).reshape(-1, 6)
            corrected[j].append(rows)
            offset[j] += len(rows)
        index.append(idx)
    samples = SampleArrays.concatenate(
        [SampleArrays(p.samples.stamp_ns, p.samples.reference_ns, i, p.samples.stale)
         for p, i in zip(parts, index)], F)
    flags = np.concatenate([np.asarray(p.rejected, bool).reshape(-1, F) for p in parts])
    return RecordingSamples(samples, [np.concatenate(c) if c else np.zeros((0, 6))
                                      for c in corrected], flags)


def finish_windows(core: Any) -> RecordingSamples:
    """
    Decide every sample still queued at the end of ``core``'s windowed recording.

    The end of the recording, as :meth:`StampSynchronizer.flush <.sync.StampSynchronizer.flush>`
    (the whole-recording path flushes the same way); rejected messages left without a sample
    stay pending, as there.
    """
    F = len(core.names)
    st: WindowState = core.window_state()
    corrected = list(st.carry)
    samples: list[Sample] = core.sync.flush()
    core._collect_sync_counts()
    grouped = SampleArrays.from_samples(samples, F)
    if st.any_live:
        emitted = np.full(len(grouped), st.position, dtype=np.int64)
    else:
        emitted = _modelled_emission(st, grouped, st.position)
    flags = _attribute(st, grouped.reference_ns, emitted)
    core._watch_offline([np.zeros(0, np.int64)] * F, [np.zeros(0, bool)] * F, None,
                        np.zeros(len(grouped), dtype=np.int64), 0)
    index = _localise(st, grouped.index)
    for j in range(F):
        core._pending[j].extend(t for t, _ in st.events[j])
        st.events[j] = []
        st.carry[j] = np.zeros((0, 6))
        st.carry_start[j] = st.seen[j]
    return RecordingSamples(SampleArrays(grouped.stamp_ns, grouped.reference_ns, index,
                                         grouped.stale), corrected, flags)


def _never_silent(sync: Any, acc_stamp: list[np.ndarray], acc_pos: list[np.ndarray]) -> bool:
    """
    Return True when no finger falls silent in the window.

    That is: at every arrival of the window, every finger's last stamp is within
    ``stale_timeout`` of the newest stamp so far (then live never goes on without a finger);

    :meth:`MonitorCore._never_silent <.monitor.MonitorCore._never_silent>` continued from the
    synchronizer's state (newest, first and last stamps) instead of the recording's start.
    """
    F = len(acc_stamp)
    stamp = np.concatenate(acc_stamp)
    if not stamp.size:
        return True
    pos = np.concatenate(acc_pos)
    finger = np.concatenate([np.full(len(a), j) for j, a in enumerate(acc_stamp)])
    order = np.argsort(pos, kind='stable')
    stamp, finger = stamp[order], finger[order]
    newest0 = _MIN if sync._newest is None else sync._newest
    first0 = np.iinfo(np.int64).max if sync._first is None else sync._first
    newest = np.maximum.accumulate(np.maximum(stamp, newest0))
    first = np.minimum.accumulate(np.minimum(stamp, first0))
    timeout = sync.stale_timeout_ns
    for j in range(F):
        mine = finger == j
        last0 = sync._last_pushed[j]
        seen = np.maximum.accumulate(mine) | (last0 is not None)
        last = np.maximum.accumulate(np.where(mine, stamp, _MIN if last0 is None else last0))
        if np.any(newest - np.where(seen, last, first) > timeout):
            return False
    return True


def _push_live(core: Any, st: WindowState, stamps, frame_ok, acc_stamp, acc_gid, acc_pos,
               acc_arrival, order_finger, order_index, start: int
               ) -> tuple[SampleArrays, np.ndarray]:
    """Push the window's accepted messages one by one, as live (a finger fell silent)."""
    F = len(core.names)
    ok_at = []
    for j in range(F):
        k = np.full(len(stamps[j]), -1, dtype=np.int64)
        # the accepted messages' rank among the accepted ones, by their global numbers
        k[acc_gid[j] - st.seen[j]] = np.arange(len(acc_gid[j]))
        ok_at.append(k.tolist())
    st_list = [a.tolist() for a in acc_stamp]
    gid_list = [a.tolist() for a in acc_gid]
    at_list = [a.tolist() for a in acc_arrival] if acc_arrival else None
    samples: list[Sample] = []
    emitted: list[int] = []
    push = core.sync.push
    for m, (j, k) in enumerate(zip(order_finger.tolist(), order_index.tolist())):
        a = ok_at[j][k]
        if a < 0:
            continue
        t = st_list[j][a]
        out = push(j, t, gid_list[j][a], None if at_list is None else at_list[j][a])
        if out is None:  # older than a sample already emitted
            core._count(j, 'out_of_order')
            st.events[j].append((t, start + m))
        elif out:
            samples.extend(out)
            emitted.extend([start + m] * len(out))
    return SampleArrays.from_samples(samples, F), np.asarray(emitted, dtype=np.int64)


def _remember(st: WindowState, acc_stamp, acc_pos, acc_gid) -> None:
    for j in range(st.finger_count):
        st.recent_stamp[j] = np.concatenate([st.recent_stamp[j], acc_stamp[j]])
        st.recent_position[j] = np.concatenate([st.recent_position[j], acc_pos[j]])
        st.recent_gid[j] = np.concatenate([st.recent_gid[j], acc_gid[j]])


def emission_of(taken: np.ndarray, refs: np.ndarray, stamps: np.ndarray,
                positions: np.ndarray, end: int) -> np.ndarray:
    """
    Arrival position at which live could take each sample, as far as one finger is concerned.

    While no finger is silent, live takes the step at reference ``r`` once every finger's
    earliest waiting stamp (its *head*) has arrived. A present finger's head is the stamp the
    sample took (``taken``: its row in ``stamps``); a stale finger has no stamp in
    ``[r - stale_timeout, r + sync_slop]``, so its head is its first stamp at or after ``r``
    (``end`` when there is none yet). The sample's emission is the maximum over the fingers
    (and over the earlier samples).

    Parameters
    ----------
    taken : ndarray int (N,)
        Row in ``stamps`` of the finger's wrench in each sample, -1 when absent.
    refs : ndarray int64 (N,)
        The samples' reference stamps.
    stamps, positions : ndarray int64 (n,)
        The finger's accepted stamps (increasing) and their arrival positions.
    end : int
        Position returned when the finger has no stamp at or after ``r``.

    """
    n = len(stamps)
    if not n:
        return np.full(len(refs), end, dtype=np.int64)
    k = np.searchsorted(stamps, refs, side='left')
    k = np.where(taken >= 0, taken, k)
    return np.where(k < n, positions[np.minimum(k, n - 1)], end)


def _modelled_emission(st: WindowState, grouped: SampleArrays, end: int) -> np.ndarray:
    """
    When live would have emitted each sample of the vectorised grouping (arrival positions).

    :func:`emission_of` over the fingers, on the accepted stamps kept in ``recent_*`` (newer
    than the last reference emitted before: every stamp a later sample takes or waits for).
    """
    refs = grouped.reference_ns
    emitted = np.zeros(len(refs), dtype=np.int64)
    for j in range(st.finger_count):
        gid = grouped.index[:, j]
        rows = np.searchsorted(st.recent_gid[j], gid)
        taken = np.where(gid >= 0, rows, -1)
        emitted = np.maximum(emitted, emission_of(taken, refs, st.recent_stamp[j],
                                                  st.recent_position[j], end))
    if len(refs):
        emitted = np.maximum.accumulate(np.maximum(emitted, st.emitted_floor))
    return emitted


def _attribute(st: WindowState, refs: np.ndarray, emitted: np.ndarray) -> np.ndarray:
    """
    Return the ``bad_input`` flags (N, F) of the decided samples.

    Each pending rejection goes to the first sample emitted after it whose reference is newer
    than its stamp; the others stay pending.

    Equal to the whole-recording attribution: an event left pending had no such sample among
    the earlier windows' samples, and both ``refs`` and ``emitted`` keep increasing.
    """
    n = len(refs)
    flags = np.zeros((n, st.finger_count), dtype=bool)
    if n:
        st.emitted_floor = max(st.emitted_floor, int(emitted[-1]))
    for j in range(st.finger_count):
        left = []
        for t, q in st.events[j]:
            s0 = int(np.searchsorted(emitted, q, side='right'))
            s1 = max(s0, int(np.searchsorted(refs, t, side='right')))
            if s1 < n:
                flags[s1, j] = True
            else:
                left.append((t, q))
        st.events[j] = left
    return flags


def _localise(st: WindowState, gids: np.ndarray) -> np.ndarray:
    """Global message numbers -> rows of this window's ``corrected`` arrays (-1 stays)."""
    index = np.array(gids, dtype=np.int64, copy=True).reshape(-1, st.finger_count)
    for j in range(st.finger_count):
        have = index[:, j] >= 0
        index[have, j] -= st.carry_start[j]
    return index


def _keep_queued(core: Any, st: WindowState, corrected: list[np.ndarray]) -> None:
    """Carry the corrected rows of the stamps still queued in the synchronizer."""
    for j in range(st.finger_count):
        queued = core.sync._payloads[j]
        first = min(queued) if queued else st.seen[j]
        rows = corrected[j][first - st.carry_start[j]:]
        st.carry[j] = rows.copy()
        st.carry_start[j] = first


def _prune(core: Any, st: WindowState) -> None:
    """Forget the accepted stamps that no later reference can reach."""
    last = core.sync._emitted_reference
    if last is None:
        return
    for j in range(st.finger_count):
        keep = int(np.searchsorted(st.recent_stamp[j], last, side='right'))
        st.recent_stamp[j] = st.recent_stamp[j][keep:]
        st.recent_position[j] = st.recent_position[j][keep:]
        st.recent_gid[j] = st.recent_gid[j][keep:]
