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
The per-sample grasp pipeline and its vectorised batch twin.

For one synchronised sample (one corrected wrench per finger, or none):

1. intrinsic contact sensing per finger (:mod:`contact_sensing`, paper eq. 1-8);
2. contact stiffness from Hertz, Mindlin and Lubkin (:mod:`contact_stiffness`, eq. 29-59);
3. contact frame from vectors (:mod:`contact_frame`) and the fingertip pose into the grasp frame;
4. grasp stiffness ``K = W diag(k) W^T`` (:mod:`grasp_stiffness`, eq. 19/A-31), optionally plus the
   geometric term (:mod:`geometric_stiffness`);
5. indices (:mod:`indices`) and alert conditions (:mod:`alerts`).

:meth:`GraspPipeline.update` is the scalar fast path the node runs at 1 kHz; it evaluates the
per-finger parts and K (from its closed-form blocks) in pure Python floats, and only the
eigenvalues with LAPACK. :meth:`GraspPipeline.update_batch` evaluates N samples at once with numpy,
in blocks of :data:`BATCH_CHUNK` samples, with the same formulas, so the same numbers
(``test/test_pipeline.py``); the offline analysis uses it.
"""
from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from functools import cached_property, partial
import math
from operator import add
import os
import threading
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dsyevd

from . import contact_stiffness as cs
from .alerts import alert_level, alert_message, AlertKey, AlertTracker, track_batch
from .config import FingerConfig, GraspConfig
from .contact_frame import contact_frame, contact_frames
from .contact_sensing import sense_contact, sense_contacts
from .conventions import ALERT_KINDS, ALERT_LEVELS, Level, STATUS_CODES, STATUS_NAMES
from .fingertip import Fingertip
from .geometric_stiffness import geometric_stiffness
from .grasp_stiffness import cross3, full_entries, paper_terms, soft_finger_terms
from .indices import grasp_area, invariant_pair, positive_definite, PD_RTOL

_NAN3 = (math.nan, math.nan, math.nan)
#: |f_t| below this (N) leaves the contact x axis to the continuity fallback.
TANGENT_EPS = 1e-6
#: Extra finger statuses besides the sensing ones.
STALE = 'stale'
MISSING = 'missing'
#: Samples per block of :meth:`GraspPipeline.update_batch` (its temporaries stay in cache).
BATCH_CHUNK = 4096


@dataclass(frozen=True)
class FingerModel:
    """Per-finger constants derived from the configuration (materials, geometry, pose)."""

    name: str
    fingertip: Fingertip
    sphere_radius: float  # > 0 for a spherical tip (R1 constant), 0.0 for an ellipsoid
    object_radius: float
    contact_modulus: float
    tangential_compliance: float
    torsional_modulus: float
    rotation: tuple[tuple[float, float, float], ...]  # sensor -> grasp, rows
    position: tuple[float, float, float]
    facing: tuple[float, float, float]
    half_angle: float

    @classmethod
    def from_config(cls, finger: FingerConfig, config: GraspConfig) -> 'FingerModel':
        """Derive the constants of one finger."""
        tip = finger.fingertip_material
        obj = config.object_material
        radii = tuple(float(r) for r in finger.fingertip_radii)
        sphere = radii[0] if radii[0] == radii[1] == radii[2] else 0.0
        R = np.asarray(finger.sensor_rotation, dtype=float)
        return cls(
            name=finger.name,
            fingertip=Fingertip(np.asarray(finger.fingertip_center, dtype=float),
                                np.asarray(radii, dtype=float)),
            sphere_radius=sphere,
            object_radius=float(finger.object_radius),
            contact_modulus=cs.contact_modulus(tip.youngs_modulus, tip.poisson_ratio,
                                               obj.youngs_modulus, obj.poisson_ratio),
            tangential_compliance=cs.tangential_compliance(
                tip.shear_modulus, tip.poisson_ratio, obj.shear_modulus, obj.poisson_ratio),
            torsional_modulus=cs.torsional_modulus(tip.shear_modulus, obj.shear_modulus),
            rotation=tuple(tuple(float(v) for v in row) for row in R),
            position=tuple(float(v) for v in finger.sensor_position),
            facing=tuple(float(v) for v in finger.facing),
            half_angle=float(finger.half_angle),
        )

    def fingertip_radius(self, point: Sequence[float]) -> float:
        """R1 at a sensed point: the sphere radius, or the ellipsoid's geometric-mean radius."""
        if self.sphere_radius > 0.0:
            return self.sphere_radius
        return float(self.fingertip.mean_radius_of_curvature(np.asarray(point, dtype=float)))


@dataclass(slots=True)
class FingerState:
    """
    One finger's reading at a sample.

    Geometry (``point``, ``normal``, ``tangential``) is in the finger's sensor frame and NaN when
    the finger is not in contact; ``point_grasp`` and ``frame_grasp`` (columns x, y, z) are in the
    grasp frame. Forces in N, torsion in N*m (signed about the outward normal), stiffness in N/m
    and N*m/rad.
    """

    name: str
    status: str
    in_contact: bool
    stale: bool
    point: tuple[float, float, float] = _NAN3
    normal: tuple[float, float, float] = _NAN3
    normal_force: float = 0.0
    tangential: tuple[float, float, float] = _NAN3
    tangential_force: float = math.nan
    torsion: float = math.nan
    friction_use: float = math.nan
    contact_radius: float = math.nan
    hertz_ratio: float = math.nan
    normal_stiffness: float = 0.0
    tangential_stiffness: float = 0.0
    torsional_stiffness: float = 0.0
    point_grasp: tuple[float, float, float] = _NAN3
    frame_grasp: tuple[tuple[float, float, float], ...] | None = None


@dataclass
class GraspState:
    """
    Everything computed for one sample.

    ``index`` is the configured index (scaled N/m or raw SI); ``eigenvalues`` (ascending, 6) and
    ``weakest`` (unit eigenvector of the smallest) belong to ``decomposed``, the matrix that index
    decomposes (``S K S``, or ``K`` itself for the raw index). ``stiffness`` is K in SI, about the
    grasp-frame origin.
    """

    stamp_ns: int
    fingers: list[FingerState]
    stiffness: NDArray[np.float64]
    index: float
    eigenvalues: NDArray[np.float64]
    decomposed: NDArray[np.float64]
    positive_definite: bool
    characteristic_length: float
    alerts: tuple[AlertKey, ...] = ()
    alerts_changed: bool = False
    level: Level = Level.OK
    raw_is_index: bool = False

    @cached_property
    def weakest(self) -> NDArray[np.float64]:
        """Unit eigenvector of the smallest eigenvalue, largest-magnitude component positive."""
        # On demand: the node reads it for markers and diagnostics only, far below 1 kHz.
        return _canonical_sign(np.linalg.eigh(self.decomposed)[1][:, 0])

    @cached_property
    def raw_min_eigenvalue(self) -> float:
        """lambda_min(K) in SI units (the paper's index)."""
        if self.raw_is_index:
            return self.index
        return float(np.linalg.eigvalsh(self.stiffness)[0])

    @cached_property
    def invariant_pair(self) -> tuple[float, float]:
        """(k_trans N/m, k_rot N*m/rad), independent of the reference point."""
        kt, kr = invariant_pair(self.stiffness)
        return float(kt), float(kr)

    @cached_property
    def grasp_area(self) -> float:
        """Area of the polygon of the in-contact contact points, m^2 (index of [28])."""
        pts = [f.point_grasp for f in self.fingers if f.in_contact]
        return grasp_area(np.asarray(pts, dtype=float).reshape(-1, 3))

    @property
    def message(self) -> str:
        """Alert message naming every active kind with its fingers ('' when OK)."""
        return alert_message(self.alerts)


@dataclass
class BatchResult:
    """
    Arrays for N samples and F fingers (same meaning as :class:`GraspState` fields).

    Per-finger arrays have shape (N, F) or (N, F, 3); ``status`` holds
    :data:`conventions.STATUS_CODES` plus 5 = stale and 6 = missing.
    """

    stamp_ns: NDArray[np.int64]
    stiffness: NDArray[np.float64]
    index: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    positive_definite: NDArray[np.bool_]
    characteristic_length: NDArray[np.float64]
    status: NDArray[np.int8]
    in_contact: NDArray[np.bool_]
    stale: NDArray[np.bool_]
    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    normal_force: NDArray[np.float64]
    tangential_force: NDArray[np.float64]
    torsion: NDArray[np.float64]
    friction_use: NDArray[np.float64]
    hertz_ratio: NDArray[np.float64]
    point_grasp: NDArray[np.float64]
    frame_grasp: NDArray[np.float64]
    level: NDArray[np.int8]
    alerts: list[tuple[AlertKey, ...]]
    alerts_changed: NDArray[np.bool_]
    raw_is_index: bool = False
    #: lambda_min(K), filled with the batch (``update_batch(raw_min_eigenvalue=True)``) or
    #: on the first read of :attr:`raw_min_eigenvalue`
    raw_min: NDArray[np.float64] | None = None

    @cached_property
    def raw_min_eigenvalue(self) -> NDArray[np.float64]:
        """(N,) lambda_min(K) in SI (on demand, as :attr:`GraspState.raw_min_eigenvalue`)."""
        if self.raw_is_index:
            return self.index
        if self.raw_min is None:
            self.raw_min = np.empty(len(self.index))
            _in_blocks(len(self.index), partial(_decompose_raw, self))
        return self.raw_min

    @cached_property
    def weakest(self) -> NDArray[np.float64]:
        """(N, 6) unit eigenvectors of the smallest eigenvalues (as :attr:`GraspState.weakest`)."""
        M = self.stiffness
        if not self.raw_is_index:
            M = M * _scaling(self.characteristic_length)
        return _canonical_sign(np.linalg.eigh(M)[1][..., 0])


_POOL: ThreadPoolExecutor | None = None
_POOL_PID = 0
_POOL_LOCK = threading.Lock()


def _eigen_worker() -> ThreadPoolExecutor | None:
    """
    One background thread for the batch path's eigenvalue blocks, or None on a single core.

    numpy's ``eigvalsh`` releases the GIL while LAPACK runs, so a block of 4096 matrices
    (a few ms) is decomposed on the second core while this thread assembles the next block.
    """
    global _POOL, _POOL_PID
    if (os.cpu_count() or 1) < 2:
        return None
    with _POOL_LOCK:
        # A forked child inherits the pool but not its thread: it gets its own.
        if _POOL is None or _POOL_PID != os.getpid():
            _POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix='grasp_eigvalsh')
            _POOL_PID = os.getpid()
        return _POOL


def _in_blocks(n: int, job: Callable[[slice], None], size: int = BATCH_CHUNK) -> None:
    """Run ``job(rows)`` over blocks of ``range(n)``: the eigen worker from the first block,
    this thread from the last (:func:`_finish`)."""
    blocks = [slice(start, min(n, start + size)) for start in range(0, n, size)]
    pool = _eigen_worker() if len(blocks) > 1 else None
    if pool is None:
        for rows in blocks:
            job(rows)
        return
    _finish([(pool.submit(job, rows), partial(job, rows)) for rows in blocks])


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


STATUS_STALE = 5
STATUS_MISSING = 6
FINGER_STATUS_NAMES = STATUS_NAMES + (STALE, MISSING)


def _rotate(R: tuple[tuple[float, float, float], ...], v: Sequence) -> tuple:
    """``R v`` for floats or arrays of components (both paths use the same operations)."""
    r0, r1, r2 = R
    return (r0[0] * v[0] + r0[1] * v[1] + r0[2] * v[2],
            r1[0] * v[0] + r1[1] * v[1] + r1[2] * v[2],
            r2[0] * v[0] + r2[1] * v[1] + r2[2] * v[2])


def _scaling(L) -> NDArray[np.float64]:
    """Elementwise factor ``s s^T`` turning K into S K S, S = diag(I, I/L) (L float or (N,))."""
    L = np.asarray(L, dtype=float)
    s = np.ones(L.shape + (6,))
    s[..., 3:] = (1.0 / L)[..., None]
    return s[..., :, None] * s[..., None, :]


def _canonical_sign(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip eigenvectors (..., 6) so their largest-magnitude component is positive."""
    idx = np.argmax(np.abs(v), axis=-1)
    s = np.sign(np.take_along_axis(v, idx[..., None], axis=-1))
    s[s == 0] = 1.0
    return v * s


def _decompose(r: BatchResult, rows: slice, M: NDArray[np.float64]) -> None:
    """Eigenvalues (ascending) of the (n, 6, 6) ``M`` into ``r[rows]``: index and PD flag."""
    eig = np.linalg.eigvalsh(M)
    r.eigenvalues[rows] = eig
    r.index[rows] = eig[:, 0]
    r.positive_definite[rows] = positive_definite(eig)


def _decompose_raw(r: BatchResult, rows: slice) -> None:
    """lambda_min(K) of the stored ``r.stiffness[rows]`` into ``r.raw_min[rows]``."""
    r.raw_min[rows] = np.linalg.eigvalsh(r.stiffness[rows])[:, 0]


def _finish(jobs: list[tuple[Future, Callable[[], None]]]) -> None:
    """
    Wait for the worker's jobs, running those it has not started yet on this thread, last
    first: the worker takes them from the front, so both cores finish at about the same time.
    """
    for future, job in reversed(jobs):
        if future.cancel():
            job()
    for future, _ in jobs:
        if not future.cancelled():
            future.result()


class GatheredWrenches:
    """
    (N, F, 6) wrenches gathered block by block from per-finger arrays (for
    :meth:`GraspPipeline.update_batch`), so the whole (N, F, 6) array is never built.

    Parameters
    ----------
    per_finger : sequence of F ndarray (n_j, 6)
        Each finger's wrenches.
    index : ndarray int (N, F)
        Row of each sample's wrench in its finger's array, -1 when the finger is absent
        (the gathered row is NaN, as update_batch expects).
    """

    def __init__(self, per_finger: Sequence[NDArray[np.float64]], index: NDArray[np.int64]):
        self.per_finger = [np.asarray(w, dtype=float).reshape(-1, 6) for w in per_finger]
        self.index = np.asarray(index, dtype=np.int64)
        self.shape = self.index.shape + (6,)

    def __getitem__(self, rows: slice) -> NDArray[np.float64]:
        idx = self.index[rows]
        out = np.full(idx.shape + (6,), np.nan)
        for j, w in enumerate(self.per_finger):
            have = idx[:, j] >= 0
            out[have, j] = w[idx[have, j]]
        return out


_UNSTABLE: AlertKey = ('unstable', '')
_NOT_PD: AlertKey = ('not_positive_definite', '')
_ABSENT = (STALE, MISSING)
_BAD_STATUSES = ('bad_input', 'inconsistent')


class GraspPipeline:
    """
    Contact sensing -> contact stiffness -> grasp stiffness -> index -> alerts, per sample.

    Parameters
    ----------
    config : GraspConfig
        The validated configuration (:func:`config.load_config` or the node's parameters).
    """

    def __init__(self, config: GraspConfig) -> None:
        self.config = config
        self._set_fingers(config)
        self.names = tuple(f.name for f in self.fingers)
        self.tracker = AlertTracker(self.names, config.alert_clear_samples)
        self._previous_x: list[tuple[float, float, float] | None] = [None] * len(self.fingers)
        self._contact_run = [0] * len(self.fingers)  # consecutive in-contact samples
        self._scale_cache: tuple[float, NDArray[np.float64]] | None = None
        # Per finger: its slip_risk, hertz_validity, contact_lost, stale, bad_input and
        # sign_inverted keys.
        self._finger_keys = [tuple((kind, name) for kind in (
            'slip_risk', 'hertz_validity', 'contact_lost', 'stale', 'bad_input', 'sign_inverted'))
            for name in self.names]
        self._level_of: tuple[AlertKey, ...] | None = None  # active set of the cached level
        self._level = Level.OK

    def reconfigure(self, config: GraspConfig) -> None:
        """Apply a new configuration with the same fingers (keeps the alert and frame state)."""
        if tuple(f.name for f in config.contacts) != self.names:
            raise ValueError('reconfigure cannot change the fingers')
        self.config = config
        self._set_fingers(config)
        self.tracker.clear_samples = max(1, int(config.alert_clear_samples))

    def _set_fingers(self, config: GraspConfig) -> None:
        self.fingers = [FingerModel.from_config(f, config) for f in config.contacts]
        # The per-sample path's constants of each finger, unpacked once per finger:
        # name, R1 (0.0 for an ellipsoid), R2, E*, S, G*, sensor rotation (rows), position.
        self._finger_constants = [
            (fm.name, fm.sphere_radius, fm.object_radius, fm.contact_modulus,
             fm.tangential_compliance, fm.torsional_modulus) + sum(fm.rotation, ())
            + fm.position for fm in self.fingers]

    # ------------------------------------------------------------------ per-sample fast path
    def update(self, stamp_ns: int, wrenches: Sequence[Sequence[float] | None],
               stale: Sequence[bool] | None = None,
               rejected: Sequence[bool] | None = None) -> GraspState:
        """
        Evaluate one sample.

        Parameters
        ----------
        stamp_ns : int
            Sample stamp (latest input stamp), ns.
        wrenches : sequence of F (6-sequence or None)
            Per finger the corrected wrench ``[f; m]`` the object applies on the fingertip
            (sensor frame, N and N*m, moment about the sensor origin), None when absent.
        stale : sequence of F bool, optional
            Fingers silent for longer than ``stale_timeout``.
        rejected : sequence of F bool, optional
            Fingers with a message rejected since the previous sample (raises ``bad_input``).
        """
        cfg = self.config
        stale = stale or (False,) * len(self.fingers)
        paper = cfg.model == 'paper'
        min_force, max_force, max_torque = cfg.min_contact_force, cfg.max_force, cfg.max_torque
        mu, slip, normal_kind = cfg.friction_coefficient, cfg.partial_slip, cfg.normal_stiffness
        previous_x = self._previous_x
        states: list[FingerState] = []
        contacts: list[FingerState] = []
        terms = None  # upper triangle of K, summed over the contacts
        for j, fm in enumerate(self.fingers):
            w = wrenches[j]
            if w is None:
                states.append(FingerState(fm.name, STALE if stale[j] else MISSING, False,
                                          bool(stale[j])))
                continue
            # Intrinsic contact sensing (eq. 1-8).
            est = sense_contact(w[:3], w[3:], fm.fingertip, min_force=min_force,
                                facing=fm.facing, half_angle=fm.half_angle,
                                max_force=max_force, max_torque=max_torque)
            if est.status != 'ok':
                P = est.normal_force
                states.append(FingerState(fm.name, est.status, False, False,
                                          normal_force=P if P == P else 0.0))
                continue
            point, normal, P, ft, tau = (est.point, est.normal, est.normal_force,
                                         est.tangential_force, est.torsion)
            (name, R1, R2, Estar, S, Gstar, r00, r01, r02, r10, r11, r12, r20, r21, r22,
             o0, o1, o2) = self._finger_constants[j]
            R1 = R1 or fm.fingertip_radius(point)
            fx, fy, fz = ft
            Q = math.sqrt(fx * fx + fy * fy + fz * fz)
            # Hertz, Mindlin and Lubkin coefficients (eq. 29-59).
            a, kn, kt, ktau, use, hertz = cs.contact_coefficients_float(
                P, Q, tau, R1, R2, Estar, S, Gstar, mu, slip, normal_kind)
            # Contact frame (eq. 13-17); x, z and the point into the grasp frame (_rotate
            # inlined: the same operations as the batch path).
            (x0, _, z0), (x1, _, z1), (x2, _, z2) = contact_frame(
                normal, ft, previous_x=previous_x[j], eps=TANGENT_EPS)
            if Q > TANGENT_EPS:
                previous_x[j] = (fx / Q, fy / Q, fz / Q)
            xg = (r00 * x0 + r01 * x1 + r02 * x2, r10 * x0 + r11 * x1 + r12 * x2,
                  r20 * x0 + r21 * x1 + r22 * x2)
            zg = (r00 * z0 + r01 * z1 + r02 * z2, r10 * z0 + r11 * z1 + r12 * z2,
                  r20 * z0 + r21 * z1 + r22 * z2)
            y0, y1, y2 = cross3(zg, xg)
            c0, c1, c2 = point
            pg = (o0 + (r00 * c0 + r01 * c1 + r02 * c2), o1 + (r10 * c0 + r11 * c1 + r12 * c2),
                  o2 + (r20 * c0 + r21 * c1 + r22 * c2))
            st = FingerState(name, 'ok', True, False, point, normal, P, ft, Q, tau, use, a,
                             hertz, kn, kt, ktau, pg, ((xg[0], y0, zg[0]), (xg[1], y1, zg[1]),
                                                       (xg[2], y2, zg[2])))
            states.append(st)
            contacts.append(st)
            # The contact's springs in K = W diag(k) W^T (eq. 19).
            t = (paper_terms(kn, kt, ktau, pg, xg, zg) if paper
                 else soft_finger_terms(kn, kt, ktau, pg, zg))
            terms = t if terms is None else tuple(map(add, terms, t))
        if terms is None:
            K = np.zeros((6, 6))
        else:
            K = np.fromiter(full_entries(terms), float, 36).reshape(6, 6)
            if cfg.geometric_stiffness:
                K = K + self._geometric(contacts)
        L = cfg.characteristic_length
        if L <= 0.0:
            L = self._length([c.point_grasp for c in contacts])
        raw = cfg.index == 'raw'
        M = K if raw else K * self._scale_outer(L)
        # np.linalg.eigvalsh (the batch path's) is LAPACK dsyevd on the lower triangle; called
        # directly it costs a few microseconds less, with the same eigenvalues.
        eig, _, info = dsyevd(M, 0, 1)
        if info:
            eig = np.linalg.eigvalsh(M)
        lo, hi = float(eig[0]), float(eig[5])
        pd = hi > 0.0 and lo > PD_RTOL * hi
        raised, released = self._conditions(lo, pd, states, bool(contacts), rejected)
        changed = self.tracker.step(raised, released)
        active = self.tracker.active
        if active is not self._level_of:
            self._level_of, self._level = active, alert_level(active)
        return GraspState(stamp_ns, states, K, lo, eig, M, pd, L, active, changed, self._level,
                          raw)

    def _geometric(self, contacts: list[FingerState]) -> NDArray[np.float64]:
        by_name = {f.name: f for f in self.fingers}
        total = np.zeros((6, 6))
        for st in contacts:
            fm = by_name[st.name]
            z = np.array([row[2] for row in st.frame_grasp])
            total += geometric_stiffness(st.normal_force, z, np.array(st.point_grasp),
                                         fm.fingertip_radius(st.point), fm.object_radius)
        return total

    def _length(self, points: Sequence[Sequence[float]]) -> float:
        L = self.config.characteristic_length
        if L > 0.0:
            return L
        if not points:
            return 1.0
        return math.sqrt(sum(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] for p in points)
                         / len(points))

    def _scale_outer(self, L: float) -> NDArray[np.float64]:
        """:func:`_scaling`, cached per L."""
        cached = self._scale_cache
        if cached is not None and cached[0] == L:
            return cached[1]
        outer = _scaling(L)
        self._scale_cache = (L, outer)
        return outer

    def _conditions(self, index: float, pd: bool, states: Sequence[FingerState],
                    any_contact: bool, rejected: Sequence[bool] | None
                    ) -> tuple[list[AlertKey], list[AlertKey]]:
        """
        Raise and release conditions of every alert key (table of :mod:`alerts`) at one sample;
        also advances the consecutive in-contact counts.
        """
        # A contact counts as established (and its loss as `contact_lost`) after
        # alert_clear_samples consecutive in-contact samples: noise around min_contact_force
        # at touch-down is not a lost contact. Stale/missing fingers keep their count.
        cfg = self.config
        h = cfg.alert_hysteresis
        threshold = cfg.stability_threshold
        slip, hvr = cfg.slip_warning_ratio, cfg.hertz_validity_ratio
        established = self.tracker.clear_samples
        runs = self._contact_run
        raised: list[AlertKey] = []
        released: list[AlertKey] = []
        if index < threshold:
            raised.append(_UNSTABLE)
        elif index > threshold * (1.0 + h):
            released.append(_UNSTABLE)
        (released if pd else raised).append(_NOT_PD)
        for j, s in enumerate(states):
            slip_key, hertz_key, lost_key, stale_key, bad_key, sign_key = self._finger_keys[j]
            status = s.status
            if s.in_contact:
                use = s.friction_use
                if use > slip:
                    raised.append(slip_key)
                elif use < slip * (1.0 - h):
                    released.append(slip_key)
                if s.hertz_ratio > hvr:
                    raised.append(hertz_key)
                elif s.hertz_ratio < hvr * (1.0 - h):
                    released.append(hertz_key)
                released.append(lost_key)
                runs[j] += 1
            else:
                released.append(slip_key)
                released.append(hertz_key)
                if status not in _ABSENT:
                    # Another finger holds exactly when any does (this one does not).
                    if runs[j] >= established and any_contact:
                        raised.append(lost_key)
                    elif not any_contact:
                        released.append(lost_key)
                    runs[j] = 0
            (raised if s.stale else released).append(stale_key)
            bad = status in _BAD_STATUSES or bool(rejected and rejected[j])
            (raised if bad else released).append(bad_key)
            if status == 'sign_inverted':
                raised.append(sign_key)
            elif status == 'ok':
                released.append(sign_key)
        return raised, released

    # ------------------------------------------------------------------ batch path
    def update_batch(self, stamps_ns: Sequence[int],
                     wrenches: NDArray[np.float64] | GatheredWrenches,
                     stale: NDArray[np.bool_] | None = None,
                     rejected: NDArray[np.bool_] | None = None, *,
                     chunk_size: int = BATCH_CHUNK,
                     raw_min_eigenvalue: bool = False) -> BatchResult:
        """
        Evaluate N samples at once; same numbers as N calls of :meth:`update`.

        Continues from (and updates) the pipeline's state — alerts, contact counts and the
        contact-frame memory — so batches and per-sample updates can be mixed.

        Parameters
        ----------
        stamps_ns : array-like of int, shape (N,)
        wrenches : ndarray, shape (N, F, 6), or GatheredWrenches
            Corrected wrenches; a row of NaN marks an absent finger (stale or missing).
        stale : ndarray of bool, shape (N, F), optional
        rejected : ndarray of bool, shape (N, F), optional
        chunk_size : int, optional
            Samples evaluated together (a speed setting; the results do not depend on it).
        raw_min_eigenvalue : bool, optional
            Compute :attr:`BatchResult.raw_min_eigenvalue` with the batch (else on demand).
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
            raw_is_index=cfg.index == 'raw')
        if raw_min_eigenvalue and not r.raw_is_index:
            r.raw_min = np.empty(N)
        # Contact-frame memory: the batch carries contact_frames' own last direction from
        # block to block; self._previous_x keeps what the per-sample path would hold.
        carry = list(self._previous_x)
        rejected = None if rejected is None else np.asarray(rejected, dtype=bool)
        step = max(1, int(chunk_size))
        blocks = [slice(start, min(N, start + step)) for start in range(0, N, step)]
        pool = _eigen_worker() if N > step else None
        jobs: list[tuple[Future, Callable[[], None]]] = []
        for rows in blocks:
            M = self._batch_block(r, rows, wrenches[rows], carry)
            block_jobs = [partial(_decompose, r, rows, M)]
            if r.raw_min is not None:
                block_jobs.append(partial(_decompose_raw, r, rows))
            for job in block_jobs:
                if pool is None:
                    job()
                else:
                    jobs.append((pool.submit(job), job))
        _finish(jobs)
        # The alerts need the index: block after block, carrying their state.
        for rows in blocks:
            self._batch_alerts(r, rows, None if rejected is None else rejected[rows])
        return r

    def _batch_block(self, r: BatchResult, rows: slice, w: NDArray[np.float64],
                     carry: list) -> NDArray[np.float64]:
        """
        Fill ``r[rows]`` but the eigenvalues and the alerts from the wrenches ``w`` of those
        samples; return the (n, 6, 6) matrices whose eigenvalues are the index (:func:`_decompose`,
        which may run on another thread).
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
            if fm.sphere_radius > 0.0:
                R1 = fm.sphere_radius
            else:
                R1 = np.asarray(fm.fingertip.mean_radius_of_curvature(point), dtype=float)
            a, kn, kt, ktau, use, hertz = cs.contact_coefficients(
                P, Q, tau, R1, fm.object_radius, fm.contact_modulus, fm.tangential_compliance,
                fm.torsional_modulus, cfg.friction_coefficient, partial_slip=cfg.partial_slip,
                normal=cfg.normal_stiffness)
            frames, carry[j] = contact_frames(normal, ft, eps=TANGENT_EPS, previous_x=carry[j],
                                              return_last=True)
            moving = np.flatnonzero(ok & (Q > TANGENT_EPS))
            if moving.size:
                i = moving[-1]
                q = float(Q[i])
                self._previous_x[j] = (float(fx[i]) / q, float(fy[i]) / q, float(fz[i]) / q)
            rot = fm.rotation
            xg = _rotate(rot, frames[:, :, 0].T)
            zg = _rotate(rot, frames[:, :, 2].T)
            yg = cross3(zg, xg)
            c = _rotate(rot, point.T)
            pos = fm.position
            pg = (pos[0] + c[0], pos[1] + c[1], pos[2] + c[2])
            r.tangential_force[rows, j] = Q
            r.torsion[rows, j] = tau
            r.hertz_ratio[rows, j] = np.where(ok, hertz, np.nan)
            r.friction_use[rows, j] = np.where(ok, use, np.nan)
            r.point[rows, j] = point
            r.normal[rows, j] = normal
            _put(r.point_grasp[rows, j], pg)
            # [sample, component, column]
            _put(r.frame_grasp[rows, j], [v[i] for i in range(3) for v in (xg, yg, zg)])
            # Fingers out of contact add exact zeros (the per-sample path skips them).
            kn, kt, ktau = (np.where(ok, v, 0.0) for v in (kn, kt, ktau))
            p = tuple(np.where(ok, v, 0.0) for v in pg)
            z = tuple(np.where(ok, v, 0.0) for v in zg)
            if paper:
                t = paper_terms(kn, kt, ktau, p, tuple(np.where(ok, v, 0.0) for v in xg), z)
            else:
                t = soft_finger_terms(kn, kt, ktau, p, z)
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
            L = np.where(count > 0, np.sqrt(d2 / np.maximum(count, 1)), 1.0)
            outer = _scaling(L)
        r.characteristic_length[rows] = L
        K = r.stiffness[rows]
        _put(K, full_entries(terms))
        if geometric is not None:
            K += geometric
        return K if cfg.index == 'raw' else K * outer

    def _alert_keys(self) -> list[AlertKey]:
        """Every alert key in canonical order (kind order of DESIGN.md, then fingers)."""
        keys: list[AlertKey] = []
        for kind in ALERT_KINDS:
            if kind in ('unstable', 'not_positive_definite'):
                keys.append((kind, ''))
            else:
                keys.extend((kind, name) for name in self.names)
        return keys

    def _batch_alerts(self, r: BatchResult, rows: slice,
                      rejected: NDArray[np.bool_] | None) -> None:
        """
        The alert logic of :meth:`_conditions` and :class:`AlertTracker`, vectorised, for
        ``r[rows]``.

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
        per_kind = {
            'slip_risk': (ic & (use > ratio), ~ic | (use < ratio * (1.0 - h))),
            'contact_lost': (~ic & valid & established & others, ic | (valid & ~any_contact)),
            'stale': (stale, ~stale),
            'bad_input': (bad, ~bad),
            'sign_inverted': (st == STATUS_CODES['sign_inverted'], st == STATUS_CODES['ok']),
            'hertz_validity': (ic & (hz > hvr), ~ic | (hz < hvr * (1.0 - h))),
        }
        thr = cfg.stability_threshold
        index, pd = r.index[rows], r.positive_definite[rows]
        raised_rows, released_rows = [], []
        for kind in ALERT_KINDS:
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
        state = self.tracker.state()
        initial_run = np.array([state.get(k, -1) for k in keys])
        active, final = track_batch(np.concatenate(raised_rows).T,
                                    np.concatenate(released_rows).T, clear, initial_run)
        self.tracker.set_state({k: int(final[i]) for i, k in enumerate(keys) if final[i] >= 0})
        self._contact_run = [int(v) for v in run_after[:, -1]]
        # Only keys active at some point (or before) matter for the level and the changes.
        level, changed = r.level[rows], r.alerts_changed[rows]
        for i in np.flatnonzero(active.any(axis=0) | (initial_run >= 0)):
            on = active[:, i]
            np.maximum(level, np.where(on, np.int8(ALERT_LEVELS[keys[i][0]]), np.int8(0)),
                       out=level)
            changed[0] |= on[0] != (initial_run[i] >= 0)
            changed[1:] |= on[1:] != on[:-1]
        # One tuple per run of samples with the same active set.
        current: tuple[AlertKey, ...] = tuple(k for k in keys if state.get(k, -1) >= 0)
        bounds = np.flatnonzero(changed).tolist() + [N]
        alerts = r.alerts
        alerts += [current] * bounds[0]
        for start, stop in zip(bounds, bounds[1:]):
            current = tuple(k for k, on in zip(keys, active[start].tolist()) if on)
            alerts += [current] * (stop - start)
