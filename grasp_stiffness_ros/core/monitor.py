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
MonitorCore: the whole online logic without ROS (gate -> sync -> pipeline -> alerts).

(Over 500 lines: the per-message, whole-recording and windowed entry points share the gate,
synchronizer, rejection and stamp-plausibility state held here; the pieces that stand alone
live in :mod:`.windowed`, :mod:`.input_watch` and :mod:`.sync`.)

The node feeds it each received message; the offline analysis feeds it the bag's messages in
recorded order. Both therefore produce the same samples, numbers and alerts.

Stamp plausibility and clock jumps (one rule for both): a message stamped further ahead than
``max_stamp_lead`` of the reference clock (``clock_ns``: the node's clock at reception, a bag's
log time; without one, the newest accepted stamp) is rejected as ``stamp_ahead`` and never
reaches the gate's or the synchronizer's ordering state. When every finger's latest message is
behind its previous stamp by more than ``stale_timeout`` (the whole stream went back: an NTP
step, a switch to sim time; without a clock also: every finger ahead of the newest accepted
stamp), the ordering state is reset and ``clock_jump`` raised; a forward jump of every finger
(stamps advancing ``stale_timeout`` more than the clock) raises it too (forward stamps need no
reset). The alerts raised between samples are :mod:`.input_watch`'s.
"""
from __future__ import annotations

from collections import Counter
from typing import Sequence

import numpy as np

from .config import GraspConfig, QUATERNION_TOLERANCE
from .conventions import MISSING, NS_PER_S, STALE
from .ingest import FingerGate, newest_references
from .input_watch import CLOCK_JUMP, InputWatch, watch_recording
from .pipeline import GraspPipeline
from .poses import (
    check_pose, PoseHistory, recorded_poses, RecordedPoses, sample_pose_index, SamplePoses)
from .state import GraspState
from .sync import Sample, SampleArrays, StampSynchronizer
from .windowed import (emission_of, finish_windows, ingest_window, join_samples,
                       jump_position, RecordingSamples, WindowState)

__all__ = ['MonitorCore', 'RecordingSamples']


def _seconds_to_ns(seconds: float) -> int:
    return int(round(seconds * NS_PER_S))


#: The pending stamp of a rejection whose stamp means nothing (``stamp_ahead``, or from before
#: a clock jump): the next sample evaluated takes it.
_FIRST = -(1 << 63)


class MonitorCore:
    """
    Gate, synchronise and evaluate per-finger wrenches.

    Parameters
    ----------
    config : GraspConfig
        Validated configuration.

    """

    def __init__(self, config: GraspConfig) -> None:
        self.config = config
        self.names = tuple(config.fingers)
        self._index = {name: j for j, name in enumerate(self.names)}
        self.gates = [self._make_gate(f, config) for f in config.contacts]
        self.sync = self._make_sync(config)
        self.pipeline = GraspPipeline(config)
        self.rejected: Counter[str] = Counter()
        self.finger_rejected: list[Counter[str]] = [Counter() for _ in self.names]
        self.samples = 0
        self.last_state: GraspState | None = None
        # Stamps of rejected messages not yet attributed to a sample (raises bad_input).
        self._pending: list[list[int]] = [[] for _ in self.names]
        self._unmatched_seen = [0] * len(self.names)
        # Live fingertip poses (core/poses.py): a history per finger with a pose_topic.
        self.pose_histories: list[PoseHistory | None] = [
            PoseHistory() if f.pose_topic else None for f in config.contacts]
        self._posed = any(h is not None for h in self.pose_histories)
        self._pose_timeout_ns = _seconds_to_ns(config.pose_timeout)
        self._recorded_poses: list[RecordedPoses | None] = [None] * len(self.names)
        #: per finger, which recorded rejected poses have not flagged a sample yet
        self._pose_rejects_open: list[np.ndarray] = [np.zeros(0, bool) for _ in self.names]
        self._window: WindowState | None = None
        F = len(self.names)
        self._stale_ns = _seconds_to_ns(config.stale_timeout)
        #: the monitor's own alerts (bad_input while rejections happen, not_monitored,
        #: clock_jump) on the reference clock
        self.watch = InputWatch(self.names, self._stale_ns, config.alert_clear_samples)
        self.watch.wait_ns = self.sync.wait_timeout_ns
        self._bad_keys = tuple(('bad_input', name) for name in self.names)
        #: per finger: -1 its latest message is behind its previous stamp by > stale_timeout,
        #: +1 (no clock) ahead of the newest accepted stamp, 0 neither
        self._jumped = [0] * F
        #: per finger: clock of its last accepted message, and of its last forward jump
        self._accept_clock: list[int | None] = [None] * F
        self._forward_at: list[int | None] = [None] * F
        #: the reference clock of the message being ingested (None: none given)
        self._clock_now: int | None = None
        #: clock resets so far
        self.clock_resets = 0
        if config.tare_at_start:
            self.tare()

    @staticmethod
    def _make_gate(finger, config: GraspConfig) -> FingerGate:
        return FingerGate(expected_frame=finger.frame_id, wrench_sign=finger.wrench_sign,
                          max_force=config.max_force, max_torque=config.max_torque,
                          filter_cutoff_hz=config.wrench_filter_cutoff,
                          max_lead_ns=_seconds_to_ns(config.max_stamp_lead))

    def _make_sync(self, config: GraspConfig) -> StampSynchronizer:
        return StampSynchronizer(len(self.names), _seconds_to_ns(config.sync_slop),
                                 _seconds_to_ns(config.stale_timeout),
                                 _seconds_to_ns(config.sync_wait_timeout))

    def finger_index(self, finger: int | str) -> int:
        """Index of a finger given by name or index."""
        return finger if isinstance(finger, int) else self._index[finger]

    # -------------------------------------------------------------- streaming interface
    def ingest(self, finger: int | str, stamp_ns: int, frame_id: str,
               wrench: Sequence[float], arrival_ns: int | None = None,
               clock_ns: int | None = None) -> list[Sample]:
        """
        Gate one raw message and return the samples it completes (no evaluation).

        ``arrival_ns``: when it arrived (the node's steady clock; a bag's log time), see
        :meth:`StampSynchronizer.push`. ``clock_ns``: the reference clock at reception, in the
        stamps' time base (the node's clock, sim time aware; a bag's log time); None or 0 (sim
        time not started) = none. The reference is the later of the clock and the newest accepted
        stamp (a log time that lags the stamps does not reject a steady stream).
        """
        j = self.finger_index(finger)
        gate = self.gates[j]
        previous = gate.last_stamp_ns
        if clock_ns:
            self._clock_now = clock_ns
            newest = self.sync._newest  # a clock behind the stream's own stamps: those
            reason = gate.admit(stamp_ns, frame_id, wrench,
                                clock_ns if newest is None or newest < clock_ns else newest)
        else:
            clock_ns = self._clock_now = None
            reason = gate.admit(stamp_ns, frame_id, wrench, self.sync._newest)
        if reason is not None:
            return self._rejected_message(j, reason, stamp_ns, previous, clock_ns)
        samples = self.sync.push(j, stamp_ns, gate.correct(stamp_ns, wrench), arrival_ns)
        if samples is None:  # older than a sample already emitted
            return self._rejected_message(j, 'out_of_order', stamp_ns, previous, clock_ns)
        if self._jumped[j]:
            self._jumped[j] = 0
        if clock_ns is not None:
            watch = self.watch
            last = watch.last_clock
            if last is None or clock_ns - last > self._stale_ns:
                watch.since = clock_ns  # a new run of messages after a pause
            watch.last_clock = watch.last_accept = clock_ns
            if previous is not None and stamp_ns - previous > self._stale_ns:
                self._forward(j, stamp_ns - previous, clock_ns)
            self._accept_clock[j] = clock_ns
        self._collect_sync_counts()
        return samples

    def _rejected_message(self, j: int, reason: str, stamp_ns: int, previous: int | None,
                          clock_ns: int | None) -> list[Sample]:
        """Count a rejected message, raise bad_input now, detect a backward clock jump."""
        self._reject(j, reason, _FIRST if reason == 'stamp_ahead' else stamp_ns)
        watch = self.watch
        watch.raise_key(self._bad_keys[j], clock_ns)
        if clock_ns is not None:
            watch.on_message(clock_ns, False)
            watch.check_rejected(clock_ns)
        jumped = self._jumped
        if reason == 'out_of_order' and previous is not None \
                and previous - stamp_ns > self._stale_ns:
            jumped[j] = -1
        elif reason == 'stamp_ahead' and clock_ns is None:
            jumped[j] = 1
        else:
            return []
        if all(v == jumped[j] for v in jumped):
            return self._clock_reset(clock_ns)
        return []

    def _forward(self, j: int, stamp_gap: int, clock_ns: int) -> None:
        """Note a forward stamp jump of finger j; raise clock_jump when every finger made one."""
        before = self._accept_clock[j]
        if before is not None and stamp_gap - (clock_ns - before) <= self._stale_ns:
            return  # the clock moved as much: a pause, not a jump
        self._forward_at[j] = clock_ns
        times = self._forward_at
        if all(t is not None and clock_ns - t <= self._stale_ns for t in times):
            self._forward_at = [None] * len(times)
            self.clock_resets += 1
            self.watch.raise_key(CLOCK_JUMP, clock_ns)

    def _clock_reset(self, clock_ns: int | None) -> list[Sample]:
        """
        Reset the ordering state after a whole-stream clock jump; return the flushed samples.

        The samples still queued (the old time line) are decided as at the end of a recording;
        the gates and the synchronizer start afresh (biases, tare and counters kept); pending
        rejections go to the next sample; ``clock_jump`` is raised.
        """
        samples = self.sync.flush()
        self._collect_sync_counts()
        for pending in self._pending:
            if pending:
                pending[:] = [_FIRST]
        self.reset_ordering(clock_ns)
        return samples

    def reset_ordering(self, clock_ns: int | None) -> None:
        """Start the gates' and the synchronizer's ordering afresh; raise ``clock_jump``."""
        old = self.sync
        self.sync = StampSynchronizer(len(self.names), old.sync_slop_ns, old.stale_timeout_ns,
                                      old.wait_timeout_ns)
        self._unmatched_seen = [0] * len(self.names)
        for gate in self.gates:
            gate.last_stamp_ns = None
            gate._filtered = gate._filter_stamp = None
        self.pose_histories = [None if h is None else PoseHistory()
                               for h in self.pose_histories]
        F = len(self.names)
        self._jumped = [0] * F
        self._forward_at = [None] * F
        self._accept_clock = [None] * F
        self.clock_resets += 1
        self.watch.raise_key(CLOCK_JUMP, clock_ns)

    def tick(self, now_ns: int) -> bool:
        """
        Give the reference clock between messages (the node's timer); return True on a change.

        Raises ``not_monitored`` when messages arrive but nothing has been computed for
        ``stale_timeout`` (:meth:`.input_watch.InputWatch.check_clock`).
        """
        if not now_ns:
            return False
        return self.watch.check_clock(now_ns)

    def take_rejected(self, sample: Sample) -> list[bool]:
        """
        Return per finger whether a message rejected so far belongs to this sample.

        Consumes those messages.

        A rejected message raises ``bad_input`` at the first evaluated sample whose reference
        stamp is newer than its own. That sample needs a later message of the same finger (or
        its silence), which arrives after the rejected one, so the choice depends on stamps
        only, not on how the fingers' deliveries interleave. (A message older than samples
        already evaluated goes to the next one.)
        """
        flags = []
        ref = sample.reference_ns
        for j, pending in enumerate(self._pending):
            if pending and min(pending) < ref:
                pending[:] = [t for t in pending if t >= ref]
                flags.append(True)
                if not pending:  # the sample's own bad_input holds it from here
                    self.watch.release_key(self._bad_keys[j], self._clock_now)
            else:
                flags.append(False)
        return flags

    def evaluate(self, sample: Sample) -> GraspState:
        """Run the pipeline and alerts on one sample."""
        rejected = self.take_rejected(sample)
        poses, pose_stale = self._live_poses(sample) if self._posed else (None, None)
        state = self.pipeline.update(sample.stamp_ns, sample.wrenches, sample.stale, rejected,
                                     poses, pose_stale)
        for j, f in enumerate(state.fingers):
            if f.status not in ('ok', STALE, MISSING):
                self._count(j, f.status)
        self.samples += 1
        self.last_state = state
        watch = self.watch
        watch.last_sample = self._clock_now
        if watch.counting:
            watch.on_sample(self._clock_now)
        return state

    def on_wrench(self, finger: int | str, stamp_ns: int, frame_id: str,
                  wrench: Sequence[float], arrival_ns: int | None = None,
                  clock_ns: int | None = None) -> list[GraspState]:
        """Gate, synchronise and evaluate one raw message (arguments as :meth:`ingest`)."""
        return [self.evaluate(s)
                for s in self.ingest(finger, stamp_ns, frame_id, wrench, arrival_ns, clock_ns)]

    def flush(self) -> list[GraspState]:
        """Evaluate every sample still waiting (end of a recording)."""
        samples = self.sync.flush()
        self._collect_sync_counts()
        return [self.evaluate(s) for s in samples]

    # -------------------------------------------------------------- fingertip poses
    def on_pose(self, finger: int | str, stamp_ns: int, frame_id: str,
                position: Sequence[float], orientation: Sequence[float]) -> str | None:
        """
        Gate one received sensor pose and keep it for the samples of its stamp.

        Parameters
        ----------
        finger : int or str
            A finger with a ``pose_topic``.
        stamp_ns : int
            Header stamp.
        frame_id : str
            Header frame_id (must be ``grasp_frame``).
        position : 3 floats
            Sensor origin in grasp_frame [m].
        orientation : 4 floats
            Quaternion x y z w of the sensor frame in grasp_frame.

        Returns
        -------
        str or None
            The rejection reason (``wrong_frame``, ``bad_input``), None when accepted. See
            :mod:`poses` for the rule.

        """
        j = self.finger_index(finger)
        history = self.pose_histories[j]
        if history is None:
            raise ValueError(f'finger {self.names[j]!r} has no pose_topic')
        reason, pose = check_pose(frame_id, self.config.grasp_frame, position, orientation,
                                  QUATERNION_TOLERANCE)
        if reason is not None:
            self._reject(j, reason, stamp_ns)
            return reason
        history.add(int(stamp_ns), pose)
        return None

    def _live_poses(self, sample: Sample) -> tuple[list, list[bool]]:
        """Per finger the sample's pose (None = parameter pose) and its pose_stale flag."""
        stamp = sample.stamp_ns
        timeout = self._pose_timeout_ns
        poses: list = []
        stale: list[bool] = []
        for history in self.pose_histories:
            if history is None:
                poses.append(None)
                stale.append(False)
                continue
            pose, at = history.lookup(stamp)
            poses.append(pose)
            stale.append(at is None or stamp - at > timeout)
            history.prune(sample.reference_ns)
        return poses, stale

    def add_recorded_poses(self, finger: int | str, stamps: np.ndarray, frame_ok: np.ndarray,
                           positions: np.ndarray, orientations: np.ndarray) -> None:
        """
        Give a finger's recorded poses (offline), in recorded order; counts the rejected ones.

        Parameters
        ----------
        finger : int or str
            A finger with a ``pose_topic``.
        stamps : (m,) int64
            Header stamps.
        frame_ok : (m,) bool
            header.frame_id == grasp_frame.
        positions : (m, 3) float
            [m].
        orientations : (m, 4) float
            Quaternions x y z w.

        """
        j = self.finger_index(finger)
        if self.pose_histories[j] is None:
            raise ValueError(f'finger {self.names[j]!r} has no pose_topic')
        rec = recorded_poses(stamps, frame_ok, positions, orientations, QUATERNION_TOLERANCE)
        for reason, count in rec.rejections.items():
            if count:
                self._count(j, reason, count)
        self._recorded_poses[j] = rec
        self._pose_rejects_open[j] = np.ones(len(rec.rejected_stamps), bool)

    def sample_poses(self, samples: SampleArrays) -> SamplePoses | None:
        """
        Per-sample poses of a recording's samples, from :meth:`add_recorded_poses`.

        None when no finger has a pose_topic (the batch path then keeps its fixed poses). A
        finger with a pose_topic but no recorded pose uses its parameter pose and is
        ``pose_stale`` throughout. A rejected pose flags ``bad_input`` at the first sample
        whose reference stamp is newer than its own, as :meth:`take_rejected` does live.
        """
        if not self._posed:
            return None
        N, F = len(samples), len(self.names)
        index = np.full((N, F), -1, dtype=np.int64)
        stale = np.zeros((N, F), dtype=bool)
        rejected = np.zeros((N, F), dtype=bool)
        tables: list[np.ndarray | None] = []
        refs = np.asarray(samples.reference_ns, dtype=np.int64)
        for j, (history, fm) in enumerate(zip(self.pose_histories, self.pipeline.fingers)):
            if history is None:
                tables.append(None)
                continue
            rec = self._recorded_poses[j]
            if rec is None:
                rec = recorded_poses(np.zeros(0, np.int64), np.zeros(0, bool),
                                     np.zeros((0, 3)), np.zeros((0, 4)), QUATERNION_TOLERANCE)
            fixed = np.array(sum(fm.rotation, ()) + fm.position, dtype=float)
            tables.append(np.vstack([rec.poses, fixed[None]]))
            index[:, j], stale[:, j] = sample_pose_index(rec.stamps, samples.stamp_ns,
                                                         self._pose_timeout_ns)
            # Each rejected pose flags one sample, the first newer than it, in whichever batch
            # (window of a recording) that sample is: once flagged it is done.
            still = np.flatnonzero(self._pose_rejects_open[j])
            if still.size:
                s = np.searchsorted(refs, rec.rejected_stamps[still], side='right')
                hit = s < N
                rejected[s[hit], j] = True
                self._pose_rejects_open[j][still[hit]] = False
        return SamplePoses(tables, index, stale, rejected)

    # -------------------------------------------------------------- offline (whole recording)
    def ingest_recording(self, stamps: Sequence[np.ndarray], frame_ok: Sequence[np.ndarray],
                         wrenches: Sequence[np.ndarray], order_finger: np.ndarray,
                         order_index: np.ndarray,
                         arrivals: Sequence[np.ndarray] | None = None,
                         clocks: Sequence[np.ndarray] | None = None) -> RecordingSamples:
        """
        Gate and synchronise a whole recording; same samples as :meth:`ingest` per message.

        Parameters
        ----------
        stamps : per finger ndarray int64 (n_j,)
            Header stamps, in recorded (arrival) order.
        frame_ok : per finger ndarray bool (n_j,)
            Whether each message's frame_id is the expected one.
        wrenches : per finger ndarray (n_j, 6)
            Raw wrenches.
        order_finger, order_index : ndarray int (M,)
            The arrival order across fingers: message ``order_index[k]`` of finger
            ``order_finger[k]`` is the k-th message of the recording.
        arrivals : per finger ndarray int64 (n_j,), optional
            Arrival times (a bag's log times), as ``arrival_ns`` of :meth:`ingest`.
        clocks : per finger ndarray int64 (n_j,), optional
            Reference clocks (a bag's log times), as ``clock_ns`` of :meth:`ingest`.

        Notes
        -----
        The gate is vectorised (an accepted stamp is newer than every earlier candidate of
        its finger, which equals "newer than the last accepted one"). When no finger ever
        falls silent for ``stale_timeout`` while others publish, the streaming synchronizer
        waits for every finger before each sample, so grouping the whole recording at once
        with the same rule (:meth:`StampSynchronizer.push_many`) gives the same samples;
        otherwise the messages are pushed one by one exactly as live.

        """
        F = len(self.names)
        corrected, accepted = [], []
        order_finger = np.asarray(order_finger)
        order_index = np.asarray(order_index)
        position = []
        refs = newest_references(self.gates, stamps, frame_ok, wrenches, order_finger,
                                 order_index, clocks, self.sync._newest)
        if self._window is None and jump_position(self, stamps, frame_ok, wrenches,
                                                  order_finger, order_index, refs,
                                                  clocks) is not None:
            # A whole-stream clock jump: the windowed path resets between the two time
            # lines as per-message ingestion does; one window is the whole recording.
            return join_samples([
                self.ingest_window(stamps, frame_ok, wrenches, order_finger, order_index,
                                   arrivals, clocks), self.finish()], F)
        event_stamps = []
        for j in range(F):
            pos = np.empty(len(stamps[j]), dtype=np.int64)
            sel = order_finger == j
            pos[order_index[sel]] = np.flatnonzero(sel)
            position.append(pos)
            gate = self.gates[j]
            ok, w = gate.admit_many(np.asarray(stamps[j], dtype=np.int64),
                                    np.asarray(frame_ok[j], dtype=bool),
                                    np.asarray(wrenches[j], dtype=float), refs[j])
            for reason, count in gate.last_batch_rejections.items():
                if count:
                    self._count(j, reason, count)
            corrected.append(w)
            accepted.append(ok)
            event_stamps.append(np.where(gate.last_batch_ahead, _FIRST,
                                         np.asarray(stamps[j], dtype=np.int64)))
        samples, emitted_at, late = self._group(stamps, accepted, position, order_finger,
                                                order_index, arrivals)
        self._collect_sync_counts()
        flags = np.zeros((len(samples), F), dtype=bool)
        emitted = emitted_at
        refs = samples.reference_ns  # strictly increasing
        for j in range(F):
            rejected = ~accepted[j]
            events = list(zip(event_stamps[j][rejected].tolist(),
                              position[j][rejected].tolist())) + late[j]
            for t, q in events:
                # the first sample evaluated after the rejection whose reference is > t
                s0 = int(np.searchsorted(emitted, q, side='right'))
                s1 = max(s0, int(np.searchsorted(refs, t, side='right')))
                if s1 < len(samples):
                    flags[s1, j] = True
                else:
                    self._pending[j].append(int(t))
        self._watch_offline(position, accepted, clocks, emitted, len(order_finger))
        return RecordingSamples(samples, corrected, flags)

    def _watch_offline(self, position, accepted, clocks, emitted, M: int) -> None:
        """Advance the monitor's own alerts over messages gated in a batch (arrival order)."""
        order_clock = np.zeros(M, dtype=np.int64)
        order_ok = np.zeros(M, dtype=bool)
        for j in range(len(self.names)):
            if clocks is not None:
                order_clock[position[j]] = np.asarray(clocks[j], dtype=np.int64)
            order_ok[position[j]] = accepted[j]
        watch_recording(self.watch, order_clock, order_ok, emitted)

    # -------------------------------------------------------------- offline, window by window
    def ingest_window(self, stamps: Sequence[np.ndarray], frame_ok: Sequence[np.ndarray],
                      wrenches: Sequence[np.ndarray], order_finger: np.ndarray,
                      order_index: np.ndarray,
                      arrivals: Sequence[np.ndarray] | None = None,
                      clocks: Sequence[np.ndarray] | None = None) -> RecordingSamples:
        """
        Gate and synchronise the next window of a recording; return the samples decided.

        Arguments as :meth:`ingest_recording`, for the window's messages (consecutive windows
        of the recording, in recorded order). The samples no later message can change are
        returned (``index`` refers to the returned ``corrected`` arrays, which start with rows
        carried from earlier windows); the rest stays queued. After the last window,
        :meth:`finish` returns the remaining samples. Concatenated, the samples equal those of
        :meth:`ingest_recording` on the whole recording (``test/test_streaming.py``); what is
        carried is listed in :mod:`.windowed`.
        """
        return ingest_window(self, stamps, frame_ok, wrenches, order_finger, order_index,
                             arrivals, clocks)

    def finish(self) -> RecordingSamples:
        """Return the samples still queued after the last :meth:`ingest_window` (the end)."""
        return finish_windows(self)

    def window_state(self) -> WindowState:
        """Return the state a windowed recording carries besides the gates and the sync."""
        if self._window is None:
            self._window = WindowState(len(self.names))
        return self._window

    def _group(self, stamps, accepted, position, order_finger, order_index, arrivals
               ) -> tuple[SampleArrays, np.ndarray, list[list[tuple[int, int]]]]:
        F = len(self.names)
        M = len(order_finger)
        acc_stamps = [np.asarray(stamps[j])[accepted[j]] for j in range(F)]
        acc_index = [np.flatnonzero(accepted[j]) for j in range(F)]
        acc_position = [position[j][accepted[j]] for j in range(F)]
        if self._never_silent(acc_stamps, acc_position):
            grouped = self.sync.push_many(acc_stamps)
            index = np.full_like(grouped.index, -1)
            for j in range(F):
                have = grouped.index[:, j] >= 0
                index[have, j] = acc_index[j][grouped.index[have, j]]
            refs = grouped.reference_ns
            emitted = np.zeros(len(refs), dtype=np.int64)
            for j in range(F):
                emitted = np.maximum(emitted, emission_of(grouped.index[:, j], refs,
                                                          acc_stamps[j], acc_position[j], M))
            emitted_at = np.maximum.accumulate(emitted) if len(refs) else emitted
            return (SampleArrays(grouped.stamp_ns, refs, index, grouped.stale), emitted_at,
                    [[] for _ in range(F)])
        samples: list[Sample] = []
        emitted_at: list[int] = []
        late: list[list[tuple[int, int]]] = [[] for _ in range(F)]
        acc = [a.tolist() for a in accepted]
        st = [np.asarray(x).tolist() for x in stamps]
        at = ([np.asarray(x).tolist() for x in arrivals] if arrivals is not None
              else [[None] * len(x) for x in st])
        push = self.sync.push
        for m, (j, k) in enumerate(zip(order_finger.tolist(), order_index.tolist())):
            if acc[j][k]:
                out = push(j, st[j][k], k, at[j][k])
                if out is None:  # older than a sample already emitted
                    self._count(j, 'out_of_order')
                    late[j].append((st[j][k], m))
                elif out:
                    samples.extend(out)
                    emitted_at.extend([m] * len(out))
        tail = self.sync.flush()
        samples.extend(tail)
        emitted_at.extend([M] * len(tail))
        return (SampleArrays.from_samples(samples, F), np.asarray(emitted_at, dtype=np.int64),
                late)

    def _never_silent(self, acc_stamps, acc_position) -> bool:
        """
        Return True when no finger falls silent in the recording.

        That is: at every arrival, every finger's last stamp is within stale_timeout of the
        newest stamp so far (the streaming synchronizer then never stops waiting).
        """
        F = len(acc_stamps)
        if any(len(a) == 0 for a in acc_stamps) or self.sync.pending():
            return False
        pos = np.concatenate(acc_position)
        stamp = np.concatenate(acc_stamps)
        finger = np.concatenate([np.full(len(a), j) for j, a in enumerate(acc_stamps)])
        order = np.argsort(pos, kind='stable')
        stamp, finger = stamp[order], finger[order]
        newest = np.maximum.accumulate(stamp)
        first = np.minimum.accumulate(stamp)
        timeout = self.sync.stale_timeout_ns
        for j in range(F):
            mine = finger == j
            # last stamp of finger j at each arrival; before its first, the recording's start
            seen = np.maximum.accumulate(mine)
            last = np.maximum.accumulate(np.where(mine, stamp, np.iinfo(np.int64).min))
            if np.any(newest - np.where(seen, last, first) > timeout):
                return False
        return True

    # -------------------------------------------------------------- control
    def tare(self, samples: int | None = None) -> None:
        """Start averaging the next ``samples`` (default ``tare_samples``) raw wrenches."""
        n = self.config.tare_samples if samples is None else int(samples)
        for gate in self.gates:
            gate.start_tare(n)

    @property
    def taring(self) -> bool:
        """Whether any finger is still collecting its tare."""
        return any(g.taring for g in self.gates)

    def reconfigure(self, config: GraspConfig) -> None:
        """Apply a new configuration with the same fingers, keeping biases and state."""
        self.pipeline.reconfigure(config)
        self._stale_ns = _seconds_to_ns(config.stale_timeout)
        self.watch.set_timing(self._stale_ns, config.alert_clear_samples)
        for gate, finger in zip(self.gates, config.contacts):
            gate.max_lead_ns = _seconds_to_ns(config.max_stamp_lead)
            gate.wrench_sign = finger.wrench_sign
            gate.max_force = config.max_force
            gate.max_torque = config.max_torque
            gate.filter_cutoff_hz = config.wrench_filter_cutoff
        self._pose_timeout_ns = _seconds_to_ns(config.pose_timeout)
        self.sync.set_timing(_seconds_to_ns(config.sync_slop),
                             _seconds_to_ns(config.stale_timeout),
                             _seconds_to_ns(config.sync_wait_timeout))
        self.watch.wait_ns = self.sync.wait_timeout_ns
        self.config = config

    # -------------------------------------------------------------- counters
    def reject_undecodable(self, finger: int | str) -> None:
        """Count a message of ``finger`` that could not be decoded at all (``bad_input``)."""
        j = self.finger_index(finger)
        self._count(j, 'bad_input')
        self._pending[j].append(_FIRST)  # the next sample takes it
        self.watch.raise_key(self._bad_keys[j], self._clock_now)

    def _count(self, j: int, reason: str, n: int = 1) -> None:
        self.rejected[reason] += n
        self.finger_rejected[j][reason] += n

    def _reject(self, j: int, reason: str, stamp_ns: int) -> None:
        self._count(j, reason)
        self._pending[j].append(int(stamp_ns))

    def _collect_sync_counts(self) -> None:
        for j in range(len(self.names)):
            new = self.sync.unmatched[j] - self._unmatched_seen[j]
            if new:
                self._unmatched_seen[j] += new
                self._count(j, 'unmatched', new)

    def rejected_summary(self) -> dict[str, int]:
        """Rejection counts by reason (every reason present, zeros included)."""
        from .conventions import REJECT_REASONS
        return {reason: int(self.rejected.get(reason, 0)) for reason in REJECT_REASONS}
