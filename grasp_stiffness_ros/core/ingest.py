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
Per-finger message gate: the checks and corrections a wrench gets before synchronisation.

In order: finite and plausible (``bad_input``), expected ``frame_id`` (``wrong_frame``), stamp
not further ahead of the reference clock than ``max_stamp_lead`` (``stamp_ahead``: the caller's
clock, or the newest accepted stamp; such a stamp never becomes the finger's last stamp), stamp
newer than the finger's previous one (``out_of_order``); then the correction
``w = wrench_sign * (w_raw - bias)`` (bias from ``~/tare``) and an optional first-order low-pass on
the stamps (``wrench_filter_cutoff``). Rejected messages are counted and dropped; nothing here
raises on bad data.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Sequence

import numpy as np

from .conventions import NS_PER_S

Wrench = tuple[float, float, float, float, float, float]
#: A reference of ``admit_many`` that means "no check for this message".
_NO_REF = np.iinfo(np.int64).min


def wrench_problem(wrench: Sequence[float], max_force: float, max_torque: float) -> str | None:
    """
    Return ``'bad_input'`` when a raw wrench is not finite or absurdly large, else None.

    Parameters
    ----------
    wrench : sequence of 6 floats
        ``[fx, fy, fz, tx, ty, tz]`` in N and N*m.
    max_force, max_torque : float
        Plausibility limits on ``|f|`` (N) and ``|m|`` (N*m).

    """
    fx, fy, fz, tx, ty, tz = wrench
    f2 = fx * fx + fy * fy + fz * fz
    m2 = tx * tx + ty * ty + tz * tz
    # NaN fails every comparison, Inf exceeds every limit: one test covers both.
    if not (f2 <= max_force * max_force and m2 <= max_torque * max_torque):
        return 'bad_input'
    return None


@dataclass
class FingerGate:
    """
    State of one finger's input gate.

    Parameters
    ----------
    expected_frame : str
        Required ``header.frame_id``; '' accepts any.
    wrench_sign : float
        +1.0 when the driver reports the object-on-fingertip wrench, -1.0 for the reaction.

    """

    expected_frame: str = ''
    wrench_sign: float = 1.0
    max_force: float = 2000.0
    max_torque: float = 200.0
    filter_cutoff_hz: float = 0.0
    #: ``max_stamp_lead`` [ns]: a stamp further ahead of the reference is ``stamp_ahead``
    max_lead_ns: int = NS_PER_S
    bias: Wrench = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    last_stamp_ns: int | None = None
    rejected: dict[str, int] = field(default_factory=dict)
    accepted: int = 0
    _filtered: list[float] | None = None
    _filter_stamp: int | None = None
    _tare_left: int = 0
    _tare_sum: list[float] = field(default_factory=lambda: [0.0] * 6)
    _tare_count: int = 0
    last_batch_rejections: dict[str, int] = field(default_factory=dict)
    #: the ``stamp_ahead`` rows of the last :meth:`admit_many`
    last_batch_ahead: np.ndarray | None = None

    def admit(self, stamp_ns: int, frame_id: str, wrench: Sequence[float],
              reference_ns: int | None = None) -> str | None:
        """
        Check one raw message; return the rejection reason, or None when it is accepted.

        ``reference_ns``: the stamp-plausibility reference (the receive clock, or the newest
        accepted stamp; None = no check). An accepted message advances the finger's last stamp
        (and feeds a running tare).
        """
        reason = wrench_problem(wrench, self.max_force, self.max_torque)
        if reason is None and self.expected_frame and frame_id != self.expected_frame:
            reason = 'wrong_frame'
        if reason is None and reference_ns is not None \
                and stamp_ns - reference_ns > self.max_lead_ns:
            reason = 'stamp_ahead'
        if reason is None and self.last_stamp_ns is not None and stamp_ns <= self.last_stamp_ns:
            reason = 'out_of_order'
        if reason is not None:
            self.rejected[reason] = self.rejected.get(reason, 0) + 1
            return reason
        self.last_stamp_ns = stamp_ns
        self.accepted += 1
        if self._tare_left:
            self._collect_tare(wrench)
        return None

    def admit_many(self, stamps: np.ndarray, frame_ok: np.ndarray, wrenches: np.ndarray,
                   references: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """
        :meth:`admit` then :meth:`correct` for many messages of this finger, in arrival order.

        Parameters
        ----------
        stamps : ndarray int64 (n,)
            Header stamps [ns].
        frame_ok : ndarray bool (n,)
            The message's frame_id is the expected one (ignored when none is expected).
        wrenches : ndarray (n, 6)
            Raw wrenches.
        references : ndarray int64 (n,), optional
            Each message's stamp-plausibility reference [ns] (as ``reference_ns`` of
            :meth:`admit`; the minimum int64 = no check for that message).

        Returns
        -------
        accepted : ndarray bool (n,)
        corrected : ndarray (n, 6)
            Corrected wrenches (NaN rows where rejected). Counts by reason are in
            ``last_batch_rejections`` and added to ``rejected``; the gate's state (last stamp,
            tare, filter) advances exactly as ``n`` single calls would.

        """
        w = np.asarray(wrenches, dtype=float)
        n = len(stamps)
        f2 = np.einsum('ij,ij->i', w[:, :3], w[:, :3])
        m2 = np.einsum('ij,ij->i', w[:, 3:], w[:, 3:])
        with np.errstate(invalid='ignore'):
            fine = (f2 <= self.max_force ** 2) & (m2 <= self.max_torque ** 2)
        bad = ~fine
        wrong = fine & ~np.asarray(frame_ok, dtype=bool) if self.expected_frame else \
            np.zeros(n, dtype=bool)
        candidate = fine & ~wrong
        if references is not None:
            lead = np.asarray(stamps, dtype=np.int64) - np.asarray(references, dtype=np.int64)
            # a reference of int64 min (no check) makes the difference wrap negative: accepted
            ahead = candidate & (lead > self.max_lead_ns) & (np.asarray(references) != _NO_REF)
            candidate = candidate & ~ahead
        else:
            ahead = np.zeros(n, dtype=bool)
        # Accepted iff newer than every earlier candidate (equivalently: than the last accepted).
        floor = np.iinfo(np.int64).min if self.last_stamp_ns is None else self.last_stamp_ns
        cand_stamps = np.where(candidate, stamps, np.iinfo(np.int64).min)
        before = np.maximum.accumulate(np.r_[floor, cand_stamps[:-1]]) if n else cand_stamps
        before = np.maximum(before, floor)
        accepted = candidate & (stamps > before)
        ooo = candidate & ~accepted
        self.last_batch_ahead = ahead
        counts = {'bad_input': int(bad.sum()), 'wrong_frame': int(wrong.sum()),
                  'stamp_ahead': int(ahead.sum()), 'out_of_order': int(ooo.sum())}
        self.last_batch_rejections = counts
        for reason, count in counts.items():
            if count:
                self.rejected[reason] = self.rejected.get(reason, 0) + count
        rows = np.flatnonzero(accepted)
        self.accepted += len(rows)
        if len(rows):
            self.last_stamp_ns = int(stamps[rows[-1]])
        accepted_w = w if len(rows) == n else w[rows]
        bias = np.asarray(self.bias, dtype=float)
        switch = None  # first row that uses a bias completed in this batch
        if self._tare_left and len(rows):
            take = min(self._tare_left, len(rows))
            raw = accepted_w[:take]
            # Summed one after the other, as the per-message path does: the same bias
            # whatever batches (windows of a recording) the tare spans.
            total = np.cumsum(np.vstack([np.asarray(self._tare_sum, dtype=float), raw]),
                              axis=0)[-1]
            self._tare_count += take
            self._tare_left -= take
            self._tare_sum = total.tolist()
            if self._tare_left == 0:
                self.bias = tuple((total / self._tare_count).tolist())  # type: ignore[assignment]
                switch = take - 1  # the completing message already uses it
        if switch is None:
            out = accepted_w - bias
        else:
            out = accepted_w - np.asarray(self.bias, dtype=float)
            out[:switch] = accepted_w[:switch] - bias
        out = self.wrench_sign * out
        if self.filter_cutoff_hz > 0.0:
            acc_stamps = stamps[rows].tolist()
            out = np.array([self._low_pass(t, list(v)) for t, v in zip(acc_stamps,
                                                                       out.tolist())]
                           ).reshape(-1, 6)
        if len(rows) == n:
            return accepted, out
        corrected = np.full((n, 6), np.nan)
        corrected[rows] = out
        return accepted, corrected

    def correct(self, stamp_ns: int, wrench: Sequence[float]) -> Wrench:
        """
        Apply tare, wrench_sign and the low-pass filter to an admitted raw wrench.

        Returns the wrench the object applies on the fingertip (sensor frame, N and N*m).
        """
        b = self.bias
        s = self.wrench_sign
        w = [s * (wrench[i] - b[i]) for i in range(6)]
        if self.filter_cutoff_hz > 0.0:
            w = self._low_pass(stamp_ns, w)
        return (w[0], w[1], w[2], w[3], w[4], w[5])

    def start_tare(self, samples: int) -> None:
        """Average the next ``samples`` admitted raw wrenches and use the mean as bias."""
        self._tare_left = int(samples)
        self._tare_sum = [0.0] * 6
        self._tare_count = 0

    @property
    def taring(self) -> bool:
        """Whether a tare is collecting samples."""
        return self._tare_left > 0

    def _collect_tare(self, wrench: Sequence[float]) -> None:
        for i in range(6):
            self._tare_sum[i] += wrench[i]
        self._tare_count += 1
        self._tare_left -= 1
        if self._tare_left == 0:
            n = self._tare_count
            self.bias = tuple(v / n for v in self._tare_sum)  # type: ignore[assignment]

    def _low_pass(self, stamp_ns: int, w: list[float]) -> list[float]:
        # Exact discretisation of a first-order low-pass for the actual stamp step:
        # y += (1 - exp(-2 pi fc dt)) (x - y).
        if self._filtered is None or self._filter_stamp is None:
            self._filtered = list(w)
        else:
            dt = (stamp_ns - self._filter_stamp) / NS_PER_S
            alpha = 1.0 - math.exp(-2.0 * math.pi * self.filter_cutoff_hz * dt)
            y = self._filtered
            for i in range(6):
                y[i] += alpha * (w[i] - y[i])
        self._filter_stamp = stamp_ns
        return list(self._filtered)


def newest_references(gates: Sequence[FingerGate], stamps: Sequence[np.ndarray],
                      frame_ok: Sequence[np.ndarray], wrenches: Sequence[np.ndarray],
                      order_finger: np.ndarray, order_index: np.ndarray,
                      clocks: Sequence[np.ndarray] | None, newest: int | None
                      ) -> list[np.ndarray]:
    """
    Return each message's stamp-plausibility reference, as per-message ingestion takes it.

    The later of the message's clock (where it has one, non-zero) and the newest stamp
    accepted before it (any finger; ``newest`` = the newest before these messages, None for
    none), as :meth:`MonitorCore.ingest <.monitor.MonitorCore.ingest>` takes it.
    The second needs the messages one after the other in arrival order (the acceptance of
    each depends on the newest before it), so it runs in Python: offline the clocks (a bag's
    log times) are always there, this is the fallback of callers that give none.

    Returns per finger an int64 array (n_j,) for :meth:`FingerGate.admit_many`; ``_NO_REF``
    where there is no reference.
    """
    F = len(gates)
    if clocks is not None and all(
            np.all(np.asarray(c) != 0)
            and np.all(np.asarray(t, dtype=np.int64) - np.asarray(c, dtype=np.int64)
                       <= g.max_lead_ns) for c, t, g in zip(clocks, stamps, gates)):
        # no stamp leads its clock: max(clock, newest) decides as the clock alone
        return [np.asarray(c, dtype=np.int64) for c in clocks]
    refs = [np.full(len(s), _NO_REF, dtype=np.int64) for s in stamps]
    st = [np.asarray(s, dtype=np.int64).tolist() for s in stamps]
    ck = [None if clocks is None else np.asarray(c, dtype=np.int64).tolist() for c in
          (clocks if clocks is not None else [None] * F)]
    fine = []
    for g, w, ok in zip(gates, wrenches, frame_ok):
        w = np.asarray(w, dtype=float).reshape(-1, 6)
        f2 = np.einsum('ij,ij->i', w[:, :3], w[:, :3])
        m2 = np.einsum('ij,ij->i', w[:, 3:], w[:, 3:])
        with np.errstate(invalid='ignore'):
            good = (f2 <= g.max_force ** 2) & (m2 <= g.max_torque ** 2)
        if g.expected_frame:
            good &= np.asarray(ok, dtype=bool)
        fine.append(good.tolist())
    last = [g.last_stamp_ns for g in gates]
    lead = [g.max_lead_ns for g in gates]
    for j, k in zip(np.asarray(order_finger).tolist(), np.asarray(order_index).tolist()):
        t = st[j][k]
        clock = ck[j][k] if ck[j] is not None else 0
        ref = (clock or None) if newest is None else (max(clock, newest) if clock else newest)
        if ref is not None:
            refs[j][k] = ref
        if not fine[j][k] or (ref is not None and t - ref > lead[j]):
            continue
        if last[j] is not None and t <= last[j]:
            continue
        last[j] = t
        if newest is None or t > newest:
            newest = t
    return refs
