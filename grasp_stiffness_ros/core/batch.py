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
The batch path of :class:`~grasp_stiffness_ros.core.pipeline.GraspPipeline`: N samples at once.

:meth:`BatchPath.update_many` evaluates the per-sample path's formulas with numpy, in blocks of
:data:`eigen_worker.BATCH_CHUNK` samples, with the same operations, so the same numbers
(``test/test_pipeline.py``); the offline analysis uses it. The eigenvalues of a block run on the
eigen worker (:mod:`eigen_worker`) while the next block is assembled; the alerts follow, block
after block, vectorised (:meth:`BatchPath._batch_alerts`).
"""
from __future__ import annotations

from concurrent.futures import Future
import dataclasses
from functools import partial
from operator import add
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from . import contact_stiffness as cs
from . import elliptic_stiffness as es
from .alerts import AlertKey, track_many
from .contact_frame import contact_frames, TANGENT_EPS
from .contact_sensing import sense_contacts
from .conventions import (
    ALERT_LEVELS, SAMPLE_ALERT_KINDS, STATUS_CODES, STATUS_MISSING, STATUS_STALE)
from .dynamics import signed_frequency
from .eigen_worker import BATCH_CHUNK, eigen_worker, finish
from .geometric_stiffness import geometric_stiffness
from .grasp_stiffness import cross3, full_entries, paper_terms, soft_finger_terms
from .indices import rms_contact_distance, scaling_outer
from .measures import alert_index, batch_epsilon, batch_index_std, batch_natural_frequency
from .poses import SamplePoses
from .state import BatchResult, GatheredWrenches


def _rotate(R: tuple[tuple[float, float, float], ...], v: Sequence) -> tuple:
    """Return ``R v`` for arrays of components (the per-sample path inlines these operations)."""
    r0, r1, r2 = R
    return (r0[0] * v[0] + r0[1] * v[1] + r0[2] * v[2],
            r1[0] * v[0] + r1[1] * v[1] + r1[2] * v[2],
            r2[0] * v[0] + r2[1] * v[1] + r2[2] * v[2])


def _put(dest: NDArray[np.float64], columns: Sequence) -> None:
    """
    Write the (n,) ``columns`` into the trailing axes of ``dest`` (n, ...), row-major order.

    Column by column: stacking them and writing the transpose into place was ~4x slower
    (ad-hoc micro-benchmark, 4096 samples).
    """
    flat = dest.reshape(dest.shape[0], -1)
    if not np.may_share_memory(flat, dest):  # a copy: the writes would be lost
        raise ValueError('_put needs trailing axes that flatten without a copy')
    for k, column in enumerate(columns):
        flat[:, k] = column


def _elliptic_block(fm, P, Q, tau, point, cfg) -> tuple:
    """
    Return :func:`elliptic_stiffness.elliptic_coefficients` of one ellipsoidal finger's block.

    The principal radii and direction at the sensed points (:meth:`Fingertip.principal_frame`)
    feed the elliptical contact (docs/contact_mechanics.md §1.9), as the per-sample path does;
    the 8 coefficients are followed by the (n, 3) flatter principal directions.
    """
    R1M, R1m, d1 = fm.fingertip.principal_frame(point)
    return es.elliptic_coefficients(
        P, Q, tau, R1M, R1m, fm.object_radius, fm.elastic, cfg.friction_coefficient,
        partial_slip=cfg.partial_slip, normal=cfg.normal_stiffness) + (d1,)


@dataclasses.dataclass
class PendingBatch:
    """A batch begun by :meth:`BatchPath.begin_many`; :meth:`complete` it once."""

    pipeline: BatchPath
    result: BatchResult
    blocks: list[slice]
    jobs: list[tuple[Future, Callable[[], None]]]
    wrenches: NDArray[np.float64] | GatheredWrenches
    rejected: NDArray[np.bool_] | None
    poses: SamplePoses | None
    #: this batch's place among the pipeline's batches (they complete in that order)
    sequence: int
    done: bool = False

    def complete(self) -> BatchResult:
        """Wait for the eigenvalues, evaluate the measures and alerts; return the result."""
        if self.done:
            raise RuntimeError('this batch is already complete')
        completed = getattr(self.pipeline, '_batches_completed', 0)
        if self.sequence != completed + 1:
            raise RuntimeError('batches must complete in the order they began '
                               f'(batch {self.sequence}, {completed} completed)')
        self.done = True
        self.pipeline._batches_completed = self.sequence
        return self.pipeline._complete_many(self)

    def cancel(self) -> None:
        """
        Abandon the batch: the eigen worker skips its jobs not started; it cannot complete.

        The pipeline has carried its contact-frame memory past these samples, so no later batch
        of it completes either (they must complete in order).
        """
        for future, _ in self.jobs:
            future.cancel()
        self.done = True


class BatchPath:
    """
    The batch twin of the per-sample path, mixed into ``GraspPipeline``.

    Uses and updates the pipeline's configuration, finger constants and state: alerts
    (``tracker``), consecutive in-contact counts and the contact-frame memory.
    """

    def update_many(self, stamps_ns: Sequence[int],
                    wrenches: NDArray[np.float64] | GatheredWrenches,
                    stale: NDArray[np.bool_] | None = None,
                    rejected: NDArray[np.bool_] | None = None, *,
                    chunk_size: int = BATCH_CHUNK,
                    raw_min_eigenvalue: bool = False,
                    poses: SamplePoses | None = None) -> BatchResult:
        """
        Evaluate N samples at once; same numbers as N calls of :meth:`update`.

        :meth:`begin_many` then :meth:`PendingBatch.complete`; a caller with more work
        for this thread (the next window of a recording) may do it between the two.

        Continues from (and updates) the pipeline's state — alerts, contact counts and the
        contact-frame memory — so batches and per-sample updates can be mixed.

        Parameters
        ----------
        stamps_ns : array-like of int, shape (N,)
            The samples' stamps [ns].
        wrenches : ndarray, shape (N, F, 6), or GatheredWrenches
            Corrected wrenches; a row of NaN marks an absent finger (stale or missing).
        stale : ndarray of bool, shape (N, F), optional
            Fingers silent for longer than ``stale_timeout``.
        rejected : ndarray of bool, shape (N, F), optional
            Fingers with a message rejected since the previous sample (``bad_input``).
        chunk_size : int, optional
            Samples evaluated together (a speed setting; the results do not depend on it).
        raw_min_eigenvalue : bool, optional
            Compute :attr:`BatchResult.raw_min_eigenvalue` with the batch (else on demand).
        poses : SamplePoses, optional
            Per-sample sensor poses, pose_stale and rejected-pose flags (:mod:`poses`); without
            it every sample uses the parameter poses.

        """
        return self.begin_many(stamps_ns, wrenches, stale, rejected, chunk_size=chunk_size,
                               raw_min_eigenvalue=raw_min_eigenvalue, poses=poses).complete()

    def begin_many(self, stamps_ns: Sequence[int],
                   wrenches: NDArray[np.float64] | GatheredWrenches,
                   stale: NDArray[np.bool_] | None = None,
                   rejected: NDArray[np.bool_] | None = None, *,
                   chunk_size: int = BATCH_CHUNK,
                   raw_min_eigenvalue: bool = False,
                   poses: SamplePoses | None = None) -> PendingBatch:
        """
        Start :meth:`update_many` (same arguments): every block but eigenvalues and alerts.

        The eigenvalue jobs are queued on the eigen worker; :meth:`PendingBatch.complete`
        waits for them and evaluates the measures and the alerts. What the next batch's blocks
        use (contact-frame memory) is updated here, what they do not (alerts, contact counts,
        the Hertz caveat) by ``complete``: a second batch may begin before the first
        completes, as long as they complete in the order they began.
        """
        cfg = self.config
        if not isinstance(wrenches, GatheredWrenches):
            wrenches = np.asarray(wrenches, dtype=float)
        N, F = wrenches.shape[:2]
        stale = np.zeros((N, F), bool) if stale is None else np.asarray(stale, bool)

        def per_finger(*shape, dtype=float):
            return np.empty((N, F) + shape, dtype)

        r = BatchResult(
            stamp_ns=np.asarray(stamps_ns, dtype=np.int64), stiffness=np.empty((N, 6, 6)),
            index=np.empty(N), eigenvalues=np.empty((N, 6)),
            positive_definite=np.empty(N, bool), characteristic_length=np.empty(N),
            status=per_finger(dtype=np.int8), in_contact=per_finger(dtype=bool), stale=stale,
            point=per_finger(3), normal=per_finger(3), normal_force=per_finger(),
            tangential_force=per_finger(), torsion=per_finger(), friction_use=per_finger(),
            hertz_ratio=per_finger(), point_grasp=per_finger(3), frame_grasp=per_finger(3, 3),
            level=np.zeros(N, np.int8), alerts=[], alerts_changed=np.zeros(N, bool),
            normal_stiffness=per_finger(), contact_semi_major=per_finger(),
            contact_semi_minor=per_finger(), hertz_caveat=per_finger(dtype=bool),
            raw_is_index=cfg.index == 'raw')
        if raw_min_eigenvalue and not r.raw_is_index:
            r.raw_min = np.empty(N)
        measures = self._measures
        if measures is not None:
            self._allocate_measures(r, N)
        # Contact-frame memory: the batch carries contact_frames' own last direction from
        # block to block; self._previous_x keeps what the per-sample path would hold. A batch
        # that follows a batch (a recording evaluated window by window) continues from the
        # previous batch's own direction, exactly as one batch would; after per-sample updates
        # (which move self._previous_x), from self._previous_x.
        memory = getattr(self, '_batch_memory', None)
        if memory is not None and memory[0] == tuple(self._previous_x):
            carry = list(memory[1])
        else:
            carry = list(self._previous_x)
        rejected = None if rejected is None else np.asarray(rejected, dtype=bool)
        if poses is not None:
            rejected = poses.rejected if rejected is None else rejected | poses.rejected
        step = max(1, int(chunk_size))
        blocks = [slice(start, min(N, start + step)) for start in range(0, N, step)]
        pool = eigen_worker() if N > step else None
        jobs: list[tuple[Future, Callable[[], None]]] = []
        for rows in blocks:
            M = self._batch_block(r, rows, wrenches[rows], carry, poses)
            if measures is not None and measures.frequency_index:
                M = measures.reduce(r.stiffness[rows])
            block_jobs = [partial(r.fill_eigenvalues, rows, M)]
            if r.raw_min is not None:
                block_jobs.append(partial(r.fill_raw_min, rows))
            if measures is not None and r.natural_frequency_min is not None \
                    and not measures.frequency_index:
                block_jobs.append(partial(batch_natural_frequency, measures, r, rows))
            for job in block_jobs:
                if pool is None:
                    job()
                else:
                    jobs.append((pool.submit(job), job))
        self._batch_memory = (tuple(self._previous_x), tuple(carry))
        self._batches_begun = getattr(self, '_batches_begun', 0) + 1
        return PendingBatch(self, r, blocks, jobs, wrenches, rejected, poses,
                            self._batches_begun)

    def _complete_many(self, pending: PendingBatch) -> BatchResult:
        """Finish :meth:`update_many`: await the eigenvalues, evaluate measures and alerts."""
        r, blocks = pending.result, pending.blocks
        finish(pending.jobs)
        if self._measures is not None:
            self._batch_measures(r, blocks, pending.wrenches)
        # The alerts need the index: block after block, carrying their state.
        rejected, poses = pending.rejected, pending.poses
        for rows in blocks:
            self._batch_alerts(r, rows, None if rejected is None else rejected[rows],
                               None if poses is None else poses.stale[rows])
        return r

    # -- optional measures (core/measures.py)
    def _allocate_measures(self, r: BatchResult, N: int) -> None:
        """Give ``r`` the arrays of the measures the configuration turns on."""
        measures = self._measures
        if measures.sigma is not None:
            r.index_std = np.empty(N)
        if measures.inverse_factor is not None:
            r.natural_frequency_min = np.empty(N)
            if measures.frequency_index:
                r.mode_transform = measures.inverse_factor.T
        if measures.epsilon:
            r.epsilon = np.empty(N)

    def _batch_measures(self, r: BatchResult, blocks: list[slice],
                        wrenches: NDArray[np.float64] | GatheredWrenches) -> None:
        """Complete ``r`` after the eigenvalues: frequency index, index std, epsilon."""
        measures = self._measures
        if measures.frequency_index:  # eigenvalues omega^2 of L_M^-1 K L_M^-T -> Hz
            r.index[:] = signed_frequency(r.eigenvalues[:, 0])
            r.natural_frequency_min[:] = r.index
        if r.index_std is not None:
            for rows in blocks:
                batch_index_std(self, r, rows, wrenches[rows])
        if r.epsilon is not None:
            r.epsilon[:] = batch_epsilon(self.config, r)

    def _batch_block(self, r: BatchResult, rows: slice, w: NDArray[np.float64],
                     carry: list, poses: SamplePoses | None = None) -> NDArray[np.float64]:
        """
        Fill ``r[rows]`` but the eigenvalues and the alerts from those samples' wrenches ``w``.

        Return the (n, 6, 6) matrices whose eigenvalues are the index
        (:meth:`BatchResult.fill_eigenvalues`, which may run on another thread). With
        ``poses``, a finger with a pose topic uses its per-sample poses: the same operations
        on arrays of rotation entries instead of floats.
        """
        cfg = self.config
        n = w.shape[0]
        paper = cfg.model == 'paper'
        L_fixed = cfg.characteristic_length
        terms = None
        geometric = np.zeros((n, 6, 6)) if cfg.geometric_stiffness else None
        d2 = count = 0.0  # sum of |p|^2 over the contacts, and their number
        for j, fm in enumerate(self.fingers):
            est = sense_contacts(w[:, j, :3], w[:, j, 3:], fm.fingertip,
                                 min_force=cfg.min_contact_force, facing=fm.facing,
                                 half_angle=fm.half_angle, max_force=cfg.max_force,
                                 max_torque=cfg.max_torque)
            status = est.status
            # Absent (all-NaN) rows are among the 'bad_input' ones.
            bad = np.flatnonzero(status == STATUS_CODES['bad_input'])
            if bad.size:
                absent = bad[np.isnan(w[bad, j]).all(axis=1)]
                status[absent] = np.where(r.stale[rows][absent, j], STATUS_STALE, STATUS_MISSING)
            ok = status == STATUS_CODES['ok']
            r.status[rows, j] = status
            r.in_contact[rows, j] = ok
            P = est.normal_force
            r.normal_force[rows, j] = np.where(np.isnan(P), 0.0, P)
            point, normal, ft = est.point, est.normal, est.tangential_force  # NaN unless ok...
            ft[~ok] = np.nan  # ... but for the zero tangential force of 'no_contact'
            tau = np.where(ok, est.torsion, np.nan)
            fx, fy, fz = ft.T
            Q = np.sqrt(fx * fx + fy * fy + fz * fz)
            if fm.elastic is None:
                R1 = fm.sphere_radius
                a, kn, kt, ktau, use, hertz = cs.contact_coefficients(
                    P, Q, tau, R1, fm.object_radius, fm.contact_modulus,
                    fm.tangential_compliance, fm.torsional_modulus, cfg.friction_coefficient,
                    partial_slip=cfg.partial_slip, normal=cfg.normal_stiffness)
                b = a
            else:
                R1 = np.asarray(fm.fingertip.mean_radius_of_curvature(point), dtype=float)
                a, b, kn, kt_major, kt, ktau, use, hertz, d1 = _elliptic_block(
                    fm, P, Q, tau, point, cfg)
            frames, carry[j] = contact_frames(normal, ft, eps=TANGENT_EPS, previous_x=carry[j],
                                              return_last=True)
            moving = np.flatnonzero(ok & (Q > TANGENT_EPS))
            if moving.size:
                i = moving[-1]
                q = float(Q[i])
                self._previous_x[j] = (float(fx[i]) / q, float(fy[i]) / q, float(fz[i]) / q)
            posed = None if poses is None else poses.block(rows, j)
            rot, pos = (fm.rotation, fm.position) if posed is None else posed
            xg = _rotate(rot, frames[:, :, 0].T)
            zg = _rotate(rot, frames[:, :, 2].T)
            yg = cross3(zg, xg)
            if fm.elastic is not None:
                # As the per-sample path: kt_minor plus a spring dk along d1; kt along x.
                dk = kt_major - kt
                cos = (frames[:, 0, 0] * d1[:, 0] + frames[:, 1, 0] * d1[:, 1]
                       + frames[:, 2, 0] * d1[:, 2])
                kt_minor, kt = kt, kt + dk * cos * cos
                dg = _rotate(rot, d1.T)
            c = _rotate(rot, point.T)
            pg = (pos[0] + c[0], pos[1] + c[1], pos[2] + c[2])
            r.tangential_force[rows, j] = Q
            r.torsion[rows, j] = tau
            r.hertz_ratio[rows, j] = np.where(ok, hertz, np.nan)
            r.friction_use[rows, j] = np.where(ok, use, np.nan)
            r.contact_semi_major[rows, j] = np.where(ok, a, np.nan)
            r.contact_semi_minor[rows, j] = np.where(ok, b, np.nan)
            r.point[rows, j] = point
            r.normal[rows, j] = normal
            _put(r.point_grasp[rows, j], pg)
            # [sample, component, column]
            _put(r.frame_grasp[rows, j], [v[i] for i in range(3) for v in (xg, yg, zg)])
            # Fingers out of contact add exact zeros (the per-sample path skips them).
            kn, kt, ktau = (np.where(ok, v, 0.0) for v in (kn, kt, ktau))
            r.normal_stiffness[rows, j] = kn
            p = tuple(np.where(ok, v, 0.0) for v in pg)
            z = tuple(np.where(ok, v, 0.0) for v in zg)
            if paper:
                t = paper_terms(kn, kt, ktau, p, tuple(np.where(ok, v, 0.0) for v in xg), z)
            elif fm.elastic is None:
                t = soft_finger_terms(kn, kt, ktau, p, z)
            else:
                t = tuple(map(add, soft_finger_terms(kn, np.where(ok, kt_minor, 0.0), ktau, p, z),
                              paper_terms(0.0, np.where(ok, dk, 0.0), 0.0, p,
                                          tuple(np.where(ok, v, 0.0) for v in dg), z)))
            terms = t if terms is None else tuple(map(add, terms, t))
            if L_fixed <= 0.0:
                d2 = d2 + (p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
                count = count + ok
            if geometric is not None and ok.any():
                geometric[ok] += geometric_stiffness(
                    P[ok], np.stack(zg, axis=-1)[ok], np.stack(pg, axis=-1)[ok],
                    R1 if np.ndim(R1) == 0 else R1[ok], fm.object_radius)
        if L_fixed > 0.0:
            L = np.full(n, L_fixed)
            outer = self._scale_outer(L_fixed)
        else:
            L = rms_contact_distance(d2, count)
            outer = scaling_outer(L)
        r.characteristic_length[rows] = L
        K = r.stiffness[rows]
        _put(K, full_entries(terms))
        if geometric is not None:
            K += geometric
        return K if cfg.index == 'raw' else K * outer

    def _alert_keys(self) -> list[AlertKey]:
        """Every sample alert key in canonical order (kind order, then fingers)."""
        keys: list[AlertKey] = []
        for kind in SAMPLE_ALERT_KINDS:
            if kind in ('unstable', 'not_positive_definite'):
                keys.append((kind, ''))
            else:
                keys.extend((kind, name) for name in self.names)
        return keys

    def _batch_alerts(self, r: BatchResult, rows: slice,
                      rejected: NDArray[np.bool_] | None,
                      pose_stale: NDArray[np.bool_] | None = None) -> None:
        """
        Evaluate the alerts of ``r[rows]`` (:meth:`_conditions` and the tracker, vectorised).

        Continues from (and updates) the pipeline's alert and contact state, so consecutive
        blocks, batches and per-sample updates can be mixed.
        """
        cfg = self.config
        h = cfg.alert_hysteresis
        # Per-finger arrays as (F, N): each finger's samples contiguous for the scans.
        ic = np.ascontiguousarray(r.in_contact[rows].T)
        st = np.ascontiguousarray(r.status[rows].T)
        stale = r.stale[rows].T
        F, N = ic.shape
        valid = (st != STATUS_STALE) & (st != STATUS_MISSING)
        n_contact = ic.sum(axis=0)
        any_contact = n_contact > 0
        others = (n_contact - ic) > 0
        # Consecutive in-contact samples before each sample (stale/missing keep the count).
        clear = self.tracker.clear_samples
        counted = np.cumsum(valid & ic, axis=1)
        last_reset = np.maximum.accumulate(np.where(valid & ~ic, np.arange(N), -1), axis=1)
        initial = np.asarray(self._contact_run)
        base = np.where(last_reset >= 0,
                        np.take_along_axis(counted, np.maximum(last_reset, 0), axis=1),
                        -initial[:, None])
        run_after = counted - base
        established = np.hstack([initial[:, None], run_after[:, :-1]]) >= clear
        # NaN (not in contact) compares False, as in the per-sample path.
        use, hz = r.friction_use[rows].T, r.hertz_ratio[rows].T
        ratio, hvr = cfg.slip_warning_ratio, cfg.hertz_validity_ratio
        bad = (st == STATUS_CODES['bad_input']) | (st == STATUS_CODES['inconsistent'])
        if rejected is not None:
            bad = bad | rejected.T
        pose_stale = np.zeros((F, N), bool) if pose_stale is None else pose_stale.T
        per_kind = {
            'slip_risk': (ic & (use > ratio), ~ic | (use < ratio * (1.0 - h))),
            'contact_lost': (~ic & valid & established & others, ic | (valid & ~any_contact)),
            'stale': (stale, ~stale),
            'pose_stale': (pose_stale, ~pose_stale),
            'bad_input': (bad, ~bad),
            'sign_inverted': (st == STATUS_CODES['sign_inverted'], st == STATUS_CODES['ok']),
        }
        # The Hertz caveat, tracked as the per-sample path does; an alert only on request.
        hertz_up, hertz_down = ic & (hz > hvr), ~ic | (hz < hvr * (1.0 - h))
        caveat, final = track_many(hertz_up.T, hertz_down.T, clear, self._caveat)
        r.hertz_caveat[rows] = caveat
        self._caveat = [int(v) for v in final]
        per_kind['hertz_validity'] = ((hertz_up, hertz_down) if cfg.hertz_validity_alert
                                      else (np.zeros_like(ic), np.ones_like(ic)))
        thr = cfg.stability_threshold
        index, pd = r.index[rows], r.positive_definite[rows]
        if r.index_std is not None:  # alert_confidence (core/measures.py)
            index = alert_index(index, r.index_std[rows], self._measures.confidence)
        raised_rows, released_rows = [], []
        for kind in SAMPLE_ALERT_KINDS:
            if kind == 'unstable':
                raised_rows.append((index < thr)[None])
                released_rows.append((index > thr * (1.0 + h))[None])
            elif kind == 'not_positive_definite':
                raised_rows.append(~pd[None])
                released_rows.append(pd[None])
            else:
                raised_rows.append(per_kind[kind][0])
                released_rows.append(per_kind[kind][1])
        keys = self._alert_keys()
        before = set(self.tracker.active)
        was = np.array([k in before for k in keys])
        active = self.tracker.step_many(keys, np.concatenate(raised_rows).T,
                                        np.concatenate(released_rows).T)
        self._contact_run = [int(v) for v in run_after[:, -1]]
        # Only keys active at some point (or before) matter for the level and the changes.
        level, changed = r.level[rows], r.alerts_changed[rows]
        for i in np.flatnonzero(active.any(axis=0) | was):
            on = active[:, i]
            np.maximum(level, np.where(on, np.int8(ALERT_LEVELS[keys[i][0]]), np.int8(0)),
                       out=level)
            changed[0] |= on[0] != was[i]
            changed[1:] |= on[1:] != on[:-1]
        # One tuple per run of samples with the same active set.
        current: tuple[AlertKey, ...] = tuple(k for k in keys if k in before)
        bounds = np.flatnonzero(changed).tolist() + [N]
        alerts = r.alerts
        alerts += [current] * bounds[0]
        for start, stop in zip(bounds, bounds[1:]):
            current = tuple(k for k, on in zip(keys, active[start].tolist()) if on)
            alerts += [current] * (stop - start)


def concatenate_results(parts: Sequence[BatchResult]) -> BatchResult:
    """
    Join consecutive batches (e.g. the windows of a recording) into one :class:`BatchResult`.

    Arrays are concatenated along the samples, the ``alerts`` lists joined; ``raw_min`` is
    kept when every part has it. ``parts`` must not be empty.
    """
    if not parts:
        raise ValueError('concatenate_results needs at least one part')
    values = {}
    for f in dataclasses.fields(BatchResult):
        items = [getattr(p, f.name) for p in parts]
        first = items[0]
        if isinstance(first, np.ndarray):
            values[f.name] = np.concatenate(items)
        elif isinstance(first, list):
            values[f.name] = [a for item in items for a in item]
        elif f.name == 'raw_min':
            values[f.name] = (None if any(v is None for v in items)
                              else np.concatenate(items))
        else:
            values[f.name] = first
    return BatchResult(**values)
