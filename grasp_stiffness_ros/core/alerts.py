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
Alert conditions, the active alert set with hysteresis, the level and the alert message.

Raising is immediate; clearing needs the release condition on ``alert_clear_samples`` consecutive
samples, and for the threshold kinds the release condition sits beyond a relative band
``alert_hysteresis`` (docs/design.md §5). Levels per kind: :data:`conventions.ALERT_LEVELS`.

=====================  ======  ==============================================================
kind                   level   raised when / released when
=====================  ======  ==============================================================
unstable               WARN    index < stability_threshold / index > threshold * (1 + h)
not_positive_definite  ERROR   K not positive definite / K positive definite
slip_risk (finger)     WARN    friction use (limit surface) > slip_warning_ratio / < ratio *
                               (1 - h) or no contact
contact_lost (finger)  ERROR   was in contact, now below min_contact_force while another finger
                               holds / back in contact, or no finger in contact
stale (finger)         STALE   silent for stale_timeout / publishing again
bad_input (finger)     WARN    a message rejected (NaN/Inf/absurd, wrong frame, out of order) or
                               an inconsistent reading since the last sample / none
sign_inverted (finger) ERROR   the wrench fits the fingertip only with the opposite sign / a
                               consistent reading
hertz_validity         WARN    a / min(R1, abs(R2)) > hertz_validity_ratio / below it * (1 - h)
(finger)                       or no contact; an alert only with hertz_validity_alert, else a
                               caveat shown apart (FingerState.hertz_caveat), level unchanged
=====================  ======  ==============================================================
"""
from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np

from .conventions import ALERT_KINDS, ALERT_LEVELS, Level

AlertKey = tuple[str, str]  # (kind, finger or '')

_KIND_ORDER = {kind: i for i, kind in enumerate(ALERT_KINDS)}


class AlertTracker:
    """
    Active alert set with clearing hysteresis.

    Parameters
    ----------
    fingers : sequence of str
        Finger names, for the canonical ordering of messages.
    clear_samples : int
        Consecutive release samples needed to clear an active alert.

    """

    def __init__(self, fingers: Iterable[str], clear_samples: int) -> None:
        self._finger_order = {name: i + 1 for i, name in enumerate(fingers)}
        self.clear_samples = max(1, int(clear_samples))
        self._active: dict[AlertKey, int] = {}  # key -> consecutive release samples
        self._sorted: tuple[AlertKey, ...] = ()

    @property
    def active(self) -> tuple[AlertKey, ...]:
        """Active alerts in canonical order (kind order of docs/design.md, then finger order)."""
        return self._sorted

    def step(self, raised: Iterable[AlertKey], released: Iterable[AlertKey]) -> bool:
        """
        Advance one sample; return True when the active set changed.

        Parameters
        ----------
        raised : iterable of (kind, finger)
            Conditions true at this sample.
        released : iterable of (kind, finger)
            Release conditions true at this sample (keys neither raised nor released hold).

        """
        raised = set(raised)
        changed = False
        active = self._active
        for key in raised:
            if key not in active:
                changed = True
            active[key] = 0
        if len(active) > len(raised):
            released = set(released)
            for key in [k for k in active if k not in raised]:
                if key in released:
                    active[key] += 1
                    if active[key] >= self.clear_samples:
                        del active[key]
                        changed = True
                else:
                    active[key] = 0
        if changed:
            self._sorted = tuple(sorted(active, key=self._order))
        return changed

    def step_many(self, keys: Sequence[AlertKey], raised: np.ndarray, released: np.ndarray
                  ) -> np.ndarray:
        """
        Advance N samples at once (:meth:`step` vectorised); return the active keys per sample.

        Parameters
        ----------
        keys : sequence of K (kind, finger)
            The key of each column; every currently active key must be among them.
        raised, released : ndarray of bool, shape (N, K)
            Raise and release conditions per sample (raising wins where both hold).

        Returns
        -------
        ndarray of bool, shape (N, K)
            Active after each sample. The tracker ends in the state N calls of :meth:`step`
            leave (``test/test_alerts.py``).

        """
        state = self._active
        missing = set(state).difference(keys)
        if missing:
            raise ValueError(f'step_many: active keys without a column: {sorted(missing)}')
        initial = np.array([state.get(k, -1) for k in keys], dtype=int)
        active, final = _track_many(raised, released, self.clear_samples, initial)
        self.set_state({k: int(final[i]) for i, k in enumerate(keys) if final[i] >= 0})
        return active

    def state(self) -> dict[AlertKey, int]:
        """Active keys with their current count of consecutive release samples."""
        return dict(self._active)

    def set_state(self, active: dict[AlertKey, int]) -> None:
        """Replace the active set (keys -> consecutive release samples so far)."""
        self._active = dict(active)
        self._sorted = tuple(sorted(self._active, key=self._order))

    def reset(self) -> None:
        """Forget every active alert."""
        self._active.clear()
        self._sorted = ()

    def _order(self, key: AlertKey) -> tuple[int, int]:
        return _KIND_ORDER[key[0]], self._finger_order.get(key[1], 0)


def alert_level(active: Iterable[AlertKey]) -> Level:
    """Highest level among the active alerts (OK when there are none)."""
    return max((ALERT_LEVELS[kind] for kind, _ in active), default=Level.OK)


def alert_message(active: Iterable[AlertKey]) -> str:
    """
    Return the alert message: every active kind verbatim with its fingers.

    E.g. ``'stale: f2; hertz_validity: f1, f3'``; grasp-level kinds stand alone
    (``'unstable'``).
    """
    parts: list[str] = []
    fingers_of: dict[str, list[str]] = {}
    for kind, finger in active:
        if kind not in fingers_of:
            fingers_of[kind] = []
            parts.append(kind)
        if finger:
            fingers_of[kind].append(finger)
    return '; '.join(f'{k}: {", ".join(fingers_of[k])}' if fingers_of[k] else k for k in parts)


def track_many(raised: np.ndarray, released: np.ndarray, clear_samples: int,
               initial_run: Sequence[int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the activity of keys tracked outside an :class:`AlertTracker` over N samples.

    :meth:`AlertTracker.step`'s rule (raise at once, clear after ``clear_samples`` consecutive
    release samples), vectorised, with the state explicit: the pipeline's Hertz caveat, shown
    without being an alert. Arguments and results as :func:`_track_many`.
    """
    return _track_many(raised, released, clear_samples,
                       None if initial_run is None else np.asarray(initial_run, dtype=int))


def _track_many(raised: np.ndarray, released: np.ndarray, clear_samples: int,
                initial_run: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """
    Return :meth:`AlertTracker.step` over N samples and K alert keys, vectorised, state explicit.

    Same semantics as :meth:`AlertTracker.step`: a key is active from a raising sample until its
    release condition has held on ``clear_samples`` consecutive samples; a sample that neither
    raises nor releases holds the alert and restarts the count.

    Parameters
    ----------
    raised, released : ndarray of bool, shape (N, K)
        Raise and release conditions (raising wins where both hold).
    clear_samples : int
        Consecutive release samples that clear an alert.
    initial_run : ndarray of int, shape (K,), optional
        State before the first sample: -1 for an inactive key, else the key's current count of
        consecutive release samples (what :class:`AlertTracker` holds).

    Returns
    -------
    active : ndarray of bool, shape (N, K)
    run : ndarray of int, shape (K,)
        The final state in the ``initial_run`` convention.

    """
    raised = np.asarray(raised, dtype=bool)
    released = np.asarray(released, dtype=bool)
    clear = max(1, int(clear_samples))
    n, k = raised.shape
    if initial_run is None:
        initial_run = np.full(k, -1)
    initial_run = np.asarray(initial_run, dtype=int)
    active = np.zeros((k, n), dtype=bool).T  # each key's samples contiguous
    if n == 0:
        return active, initial_run.copy()
    final = np.full(k, -1)
    # An inactive key that is never raised stays inactive: only the others need the scans,
    # done per key along contiguous rows (keys x samples).
    live = np.flatnonzero(raised.any(axis=0) | (initial_run >= 0))
    if live.size == 0:
        return active, final
    run0 = initial_run[live]
    dtype = np.int32 if max(n, int(run0.max())) < 2 ** 30 else np.int64
    none = np.iinfo(dtype).min
    up = np.ascontiguousarray(raised[:, live].T)
    down = np.ascontiguousarray(released[:, live].T) & ~up
    idx = np.arange(n, dtype=dtype)
    # An active key's history before the batch, as virtual samples: its raise at -1 - run0,
    # then run0 release samples.
    start = (-1 - np.maximum(run0, 0)).astype(dtype)[:, None]
    last_hold = np.maximum.accumulate(np.where(down, start, idx), axis=1)
    run = idx - last_hold  # consecutive release samples ending here
    first_raise = np.where(run0 >= 0, start[:, 0], none).astype(dtype)[:, None]
    last_raise = np.maximum.accumulate(np.where(up, idx, first_raise), axis=1)
    last_clear = np.maximum.accumulate(np.where(run >= clear, idx, none), axis=1)
    on = last_raise > last_clear
    active[:, live] = on.T
    final[live] = np.where(on[:, -1], run[:, -1], -1)
    return active, final
