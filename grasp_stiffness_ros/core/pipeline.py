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
per-finger parts in pure Python floats and only the 6x6 algebra in numpy.
:meth:`GraspPipeline.update_batch` evaluates N samples at once with numpy and gives the same
numbers (``test/test_pipeline.py``); the offline analysis uses it.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import math
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from . import contact_stiffness as cs
from .alerts import alert_level, alert_message, AlertKey, AlertTracker, track_batch
from .config import FingerConfig, GraspConfig
from .contact_frame import contact_frame, contact_frames
from .contact_sensing import sense_contact, sense_contacts
from .conventions import ALERT_KINDS, ALERT_LEVELS, Level, STATUS_CODES, STATUS_NAMES
from .fingertip import Fingertip
from .geometric_stiffness import geometric_stiffness
from .grasp_stiffness import stiffness_from_springs
from .indices import grasp_area, invariant_pair, positive_definite, PD_RTOL

_NAN3 = (math.nan, math.nan, math.nan)
#: |f_t| below this (N) leaves the contact x axis to the continuity fallback.
TANGENT_EPS = 1e-6
#: Extra finger statuses besides the sensing ones.
STALE = 'stale'
MISSING = 'missing'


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
    ``weakest`` (unit eigenvector of the smallest) belong to the matrix that index decomposes
    (``S K S`` or ``K``). ``stiffness`` is K in SI, about the grasp-frame origin.
    """

    stamp_ns: int
    fingers: list[FingerState]
    stiffness: NDArray[np.float64]
    index: float
    eigenvalues: NDArray[np.float64]
    weakest: NDArray[np.float64]
    positive_definite: bool
    characteristic_length: float
    alerts: tuple[AlertKey, ...] = ()
    alerts_changed: bool = False
    level: Level = Level.OK
    raw_is_index: bool = False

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
    raw_min_eigenvalue: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    weakest: NDArray[np.float64]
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


STATUS_STALE = 5
STATUS_MISSING = 6
FINGER_STATUS_NAMES = STATUS_NAMES + (STALE, MISSING)


def _rotate(R: tuple[tuple[float, float, float], ...], v: Sequence[float]
            ) -> tuple[float, float, float]:
    r0, r1, r2 = R
    return (r0[0] * v[0] + r0[1] * v[1] + r0[2] * v[2],
            r1[0] * v[0] + r1[1] * v[1] + r1[2] * v[2],
            r2[0] * v[0] + r2[1] * v[1] + r2[2] * v[2])


def _cross(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _canonical_sign(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip eigenvectors (..., 6) so their largest-magnitude component is positive."""
    idx = np.argmax(np.abs(v), axis=-1)
    s = np.sign(np.take_along_axis(v, idx[..., None], axis=-1))
    s[s == 0] = 1.0
    return v * s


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
        self.fingers = [FingerModel.from_config(f, config) for f in config.contacts]
        self.names = tuple(f.name for f in self.fingers)
        self.tracker = AlertTracker(self.names, config.alert_clear_samples)
        self._previous_x: list[tuple[float, float, float] | None] = [None] * len(self.fingers)
        self._contact_run = [0] * len(self.fingers)  # consecutive in-contact samples
        self._scale_cache: tuple[float, NDArray[np.float64]] | None = None

    def reconfigure(self, config: GraspConfig) -> None:
        """Apply a new configuration with the same fingers (keeps the alert and frame state)."""
        if tuple(f.name for f in config.contacts) != self.names:
            raise ValueError('reconfigure cannot change the fingers')
        self.config = config
        self.fingers = [FingerModel.from_config(f, config) for f in config.contacts]
        self.tracker.clear_samples = max(1, int(config.alert_clear_samples))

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
        count = len(self.fingers)
        stale = stale or (False,) * count
        states: list[FingerState] = []
        cols: list[tuple[float, ...]] = []
        ks: list[float] = []
        contacts = []
        paper = cfg.model == 'paper'
        for j, fm in enumerate(self.fingers):
            w = wrenches[j]
            if w is None:
                states.append(FingerState(fm.name, STALE if stale[j] else MISSING, False,
                                          bool(stale[j])))
                continue
            est = sense_contact(w[:3], w[3:], fm.fingertip, min_force=cfg.min_contact_force,
                                facing=fm.facing, half_angle=fm.half_angle,
                                max_force=cfg.max_force, max_torque=cfg.max_torque)
            if est.status != 'ok':
                P = est.normal_force
                states.append(FingerState(fm.name, est.status, False, False,
                                          normal_force=P if P == P else 0.0))
                continue
            st = self._finger_state(j, fm, est.point, est.normal, est.normal_force,
                                    est.tangential_force, est.torsion)
            states.append(st)
            xg, yg, zg = zip(*st.frame_grasp)  # columns
            p = st.point_grasp
            kn, kt, ktau = st.normal_stiffness, st.tangential_stiffness, st.torsional_stiffness
            axes = ((xg, kt), (zg, kn)) if paper else ((xg, kt), (yg, kt), (zg, kn))
            for u, k in axes:
                cols.append(u + _cross(p, u))
                ks.append(k)
            cols.append((0.0, 0.0, 0.0) + zg)
            ks.append(ktau)
            contacts.append(st)
        if cols:
            W = np.array(cols)  # (springs, 6): K = W^T diag(k) W
            K = (W.T * np.array(ks)) @ W
            if cfg.geometric_stiffness:
                K = K + self._geometric(contacts)
        else:
            K = np.zeros((6, 6))
        L = self._length([c.point_grasp for c in contacts])
        raw = cfg.index == 'raw'
        M = K if raw else K * self._scale_outer(L)
        w_, v_ = np.linalg.eigh(M)
        weakest = v_[:, 0]
        comps = weakest.tolist()
        big = max(comps, key=abs)
        if big < 0.0:
            weakest = -weakest
        lo, hi = float(w_[0]), float(w_[-1])
        pd = hi > 0.0 and lo > PD_RTOL * hi
        index = lo
        raised, released = self._conditions(index, pd, states, rejected)
        changed = self.tracker.step(raised, released)
        active = self.tracker.active
        self._count_contacts(states)
        return GraspState(stamp_ns, states, K, index, w_, weakest, pd, L, active, changed,
                          alert_level(active), raw)

    def _count_contacts(self, states: Sequence[FingerState]) -> None:
        # A contact counts as established (and its loss as `contact_lost`) after
        # alert_clear_samples consecutive in-contact samples: noise around min_contact_force
        # at touch-down is not a lost contact. Stale/missing fingers keep their count.
        for j, s in enumerate(states):
            if s.status in (STALE, MISSING):
                continue
            self._contact_run[j] = self._contact_run[j] + 1 if s.in_contact else 0

    def _finger_state(self, j: int, fm: FingerModel, point, normal, P: float, ft, tau: float
                      ) -> FingerState:
        cfg = self.config
        R1 = fm.sphere_radius or fm.fingertip_radius(point)
        Q = math.sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2])
        a, kn, kt, ktau, use, hertz = cs.contact_coefficients(
            P, Q, tau, R1, fm.object_radius, fm.contact_modulus, fm.tangential_compliance,
            fm.torsional_modulus, cfg.friction_coefficient, partial_slip=cfg.partial_slip,
            normal=cfg.normal_stiffness)
        R = contact_frame(normal, ft, previous_x=self._previous_x[j], eps=TANGENT_EPS)
        if Q > TANGENT_EPS:
            self._previous_x[j] = (ft[0] / Q, ft[1] / Q, ft[2] / Q)
        xg = _rotate(fm.rotation, (R[0][0], R[1][0], R[2][0]))
        zg = _rotate(fm.rotation, (R[0][2], R[1][2], R[2][2]))
        yg = _cross(zg, xg)
        c = _rotate(fm.rotation, point)
        pos = fm.position
        pg = (pos[0] + c[0], pos[1] + c[1], pos[2] + c[2])
        return FingerState(fm.name, 'ok', True, False, point, normal, P, ft, Q, tau, use, a,
                           hertz, kn, kt, ktau, pg, tuple(zip(xg, yg, zg)))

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
        """Elementwise factor turning K into S K S, S = diag(I, I/L) (cached per L)."""
        cached = self._scale_cache
        if cached is not None and cached[0] == L:
            return cached[1]
        s = np.array([1.0, 1.0, 1.0, 1.0 / L, 1.0 / L, 1.0 / L])
        outer = np.outer(s, s)
        self._scale_cache = (L, outer)
        return outer

    def _conditions(self, index: float, pd: bool, states: Sequence[FingerState],
                    rejected: Sequence[bool] | None
                    ) -> tuple[list[AlertKey], list[AlertKey]]:
        cfg = self.config
        h = cfg.alert_hysteresis
        raised: list[AlertKey] = []
        released: list[AlertKey] = []
        (raised if index < cfg.stability_threshold else released
         if index > cfg.stability_threshold * (1.0 + h) else []).append(('unstable', ''))
        (released if pd else raised).append(('not_positive_definite', ''))
        any_contact = any(s.in_contact for s in states)
        for j, s in enumerate(states):
            name = s.name
            if s.in_contact:
                use = s.friction_use
                if use > cfg.slip_warning_ratio:
                    raised.append(('slip_risk', name))
                elif use < cfg.slip_warning_ratio * (1.0 - h):
                    released.append(('slip_risk', name))
                if s.hertz_ratio > cfg.hertz_validity_ratio:
                    raised.append(('hertz_validity', name))
                elif s.hertz_ratio < cfg.hertz_validity_ratio * (1.0 - h):
                    released.append(('hertz_validity', name))
                released.append(('contact_lost', name))
            else:
                released.append(('slip_risk', name))
                released.append(('hertz_validity', name))
                if s.status not in (STALE, MISSING):
                    others = any(o.in_contact for i, o in enumerate(states) if i != j)
                    established = self._contact_run[j] >= self.tracker.clear_samples
                    if established and others:
                        raised.append(('contact_lost', name))
                    elif not any_contact:
                        released.append(('contact_lost', name))
            (raised if s.stale else released).append(('stale', name))
            bad = s.status in ('bad_input', 'inconsistent') or bool(rejected and rejected[j])
            (raised if bad else released).append(('bad_input', name))
            if s.status == 'sign_inverted':
                raised.append(('sign_inverted', name))
            elif s.status == 'ok':
                released.append(('sign_inverted', name))
        return raised, released

    # ------------------------------------------------------------------ batch path
    def update_batch(self, stamps_ns: Sequence[int], wrenches: NDArray[np.float64],
                     stale: NDArray[np.bool_] | None = None,
                     rejected: NDArray[np.bool_] | None = None) -> BatchResult:
        """
        Evaluate N samples at once; same numbers as N calls of :meth:`update`.

        Parameters
        ----------
        stamps_ns : array-like of int, shape (N,)
        wrenches : ndarray, shape (N, F, 6)
            Corrected wrenches; a row of NaN marks an absent finger (stale or missing).
        stale : ndarray of bool, shape (N, F), optional
        rejected : ndarray of bool, shape (N, F), optional
        """
        cfg = self.config
        wrenches = np.asarray(wrenches, dtype=float)
        N, F = wrenches.shape[:2]
        stale = np.zeros((N, F), bool) if stale is None else np.asarray(stale, bool)
        absent = np.isnan(wrenches).all(axis=2)
        status = np.zeros((N, F), np.int8)
        point = np.full((N, F, 3), np.nan)
        normal = np.full((N, F, 3), np.nan)
        tangential = np.full((N, F, 3), np.nan)
        P = np.zeros((N, F))
        Q = np.full((N, F), np.nan)
        tau = np.full((N, F), np.nan)
        use = np.full((N, F), np.nan)
        hertz = np.full((N, F), np.nan)
        kn = np.zeros((N, F))
        kt = np.zeros((N, F))
        ktau = np.zeros((N, F))
        pg = np.full((N, F, 3), np.nan)
        Rg = np.full((N, F, 3, 3), np.nan)
        R1s = np.full((N, F), np.nan)
        for j, fm in enumerate(self.fingers):
            est = sense_contacts(wrenches[:, j, :3], wrenches[:, j, 3:], fm.fingertip,
                                 min_force=cfg.min_contact_force, facing=fm.facing,
                                 half_angle=fm.half_angle, max_force=cfg.max_force,
                                 max_torque=cfg.max_torque)
            st = est.status.astype(np.int8)
            st[absent[:, j]] = np.where(stale[absent[:, j], j], STATUS_STALE, STATUS_MISSING)
            status[:, j] = st
            ok = st == STATUS_CODES['ok']
            Pj = np.where(np.isnan(est.normal_force), 0.0, est.normal_force)
            P[:, j] = np.where(absent[:, j], 0.0, Pj)
            if not ok.any():
                continue
            c = est.point[ok]
            n = est.normal[ok]
            ft = est.tangential_force[ok]
            Pk = est.normal_force[ok]
            tk = est.torsion[ok]
            if fm.sphere_radius > 0.0:
                R1 = np.full(len(Pk), fm.sphere_radius)
            else:
                R1 = np.asarray(fm.fingertip.mean_radius_of_curvature(c), dtype=float)
            R1s[ok, j] = R1
            Qk = np.sqrt(np.sum(ft * ft, axis=1))
            coef = cs.contact_coefficients(
                Pk, Qk, tk, R1, fm.object_radius, fm.contact_modulus, fm.tangential_compliance,
                fm.torsional_modulus, cfg.friction_coefficient, partial_slip=cfg.partial_slip,
                normal=cfg.normal_stiffness)
            kn[ok, j] = coef.normal_stiffness
            kt[ok, j] = coef.tangential_stiffness
            ktau[ok, j] = coef.torsional_stiffness
            use[ok, j] = coef.friction_use
            hertz[ok, j] = coef.hertz_ratio
            frames = np.asarray(contact_frames(n, ft, eps=TANGENT_EPS))
            Rs = np.asarray(fm.rotation)
            Rg[ok, j] = Rs @ frames
            pg[ok, j] = np.asarray(fm.position) + c @ Rs.T
            point[ok, j], normal[ok, j], tangential[ok, j] = c, n, ft
            Q[ok, j], tau[ok, j] = Qk, tk
        in_contact = status == STATUS_CODES['ok']
        K = self._batch_stiffness(in_contact, Rg, pg, kn, kt, ktau, P, R1s)
        if cfg.characteristic_length > 0.0:
            L = np.full(N, cfg.characteristic_length)
        else:
            d2 = np.where(in_contact, np.nansum(pg * pg, axis=2), 0.0)
            cnt = in_contact.sum(axis=1)
            L = np.where(cnt > 0, np.sqrt(d2.sum(axis=1) / np.maximum(cnt, 1)), 1.0)
        raw_mode = cfg.index == 'raw'
        if raw_mode:
            M = K
        else:
            s = np.ones((N, 6))
            s[:, 3:] = 1.0 / L[:, None]
            M = K * s[:, :, None] * s[:, None, :]
        w_, v_ = np.linalg.eigh(M)
        raw_min = w_[:, 0] if raw_mode else np.linalg.eigvalsh(K)[:, 0]
        pd = positive_definite(w_)
        result = BatchResult(
            np.asarray(stamps_ns, dtype=np.int64), K, w_[:, 0].copy(), raw_min, w_,
            _canonical_sign(v_[:, :, 0]), pd, L, status, in_contact, stale, point, normal, P,
            Q, tau, use, hertz, pg, Rg, np.zeros(N, np.int8), [], np.zeros(N, bool))
        self._batch_alerts(result, rejected)
        return result

    def _batch_stiffness(self, in_contact, Rg, pg, kn, kt, ktau, P, R1
                         ) -> NDArray[np.float64]:
        cfg = self.config
        N, F = in_contact.shape
        R = np.where(in_contact[:, :, None, None], Rg, 0.0)
        p = np.where(in_contact[:, :, None], pg, 0.0)
        axes = (0, 2) if cfg.model == 'paper' else (0, 1, 2)
        gains = {0: kt, 1: kt, 2: kn}
        cols, ks = [], []
        for ax in axes:
            u = R[:, :, :, ax]
            cols.append(np.concatenate([u, np.cross(p, u)], axis=2))
            ks.append(gains[ax])
        z = R[:, :, :, 2]
        cols.append(np.concatenate([np.zeros_like(z), z], axis=2))
        ks.append(ktau)
        W = np.stack(cols, axis=2).reshape(N, -1, 6)  # (N, springs, 6), finger-major
        k = np.stack(ks, axis=2).reshape(N, -1) * np.repeat(in_contact, len(cols), axis=1)
        K = (W * k[..., None]).transpose(0, 2, 1) @ W  # W^T diag(k) W, eq. (19)
        if cfg.geometric_stiffness:
            for j, fm in enumerate(self.fingers):
                rows = in_contact[:, j]
                if rows.any():
                    K[rows] += geometric_stiffness(P[rows, j], R[rows, j, :, 2], p[rows, j],
                                                   R1[rows, j], fm.object_radius)
        return K

    def _alert_keys(self) -> list[AlertKey]:
        """Every alert key in canonical order (kind order of DESIGN.md, then fingers)."""
        keys: list[AlertKey] = []
        for kind in ALERT_KINDS:
            if kind in ('unstable', 'not_positive_definite'):
                keys.append((kind, ''))
            else:
                keys.extend((kind, name) for name in self.names)
        return keys

    def _batch_alerts(self, r: BatchResult, rejected: NDArray[np.bool_] | None) -> None:
        """
        The alert logic of :meth:`_conditions` and :class:`AlertTracker`, vectorised.

        Continues from (and updates) the pipeline's alert and contact state, so batches and
        per-sample updates can be mixed.
        """
        cfg = self.config
        h = cfg.alert_hysteresis
        N, F = r.in_contact.shape
        ic = r.in_contact
        st = r.status
        valid = (st != STATUS_STALE) & (st != STATUS_MISSING)
        any_contact = ic.any(axis=1, keepdims=True)
        others = (ic.sum(axis=1, keepdims=True) - ic) > 0
        # Consecutive in-contact samples before each sample (stale/missing keep the count).
        clear = self.tracker.clear_samples
        counted = valid & ic
        cs = np.cumsum(counted, axis=0)
        reset = valid & ~ic
        last_reset = np.maximum.accumulate(np.where(reset, np.arange(N)[:, None], -1), axis=0)
        initial = np.asarray(self._contact_run)
        base = np.where(last_reset >= 0,
                        np.take_along_axis(cs, np.maximum(last_reset, 0), axis=0), -initial)
        run_after = cs - base
        run_before = np.vstack([initial[None, :], run_after[:-1]]) if N else run_after
        established = run_before >= clear
        use = np.nan_to_num(r.friction_use, nan=0.0)
        hz = np.nan_to_num(r.hertz_ratio, nan=0.0)
        ratio, hvr = cfg.slip_warning_ratio, cfg.hertz_validity_ratio
        bad = (st == STATUS_CODES['bad_input']) | (st == STATUS_CODES['inconsistent'])
        if rejected is not None:
            bad = bad | np.asarray(rejected, dtype=bool)
        per_kind = {
            'slip_risk': (ic & (use > ratio), ~ic | (use < ratio * (1.0 - h))),
            'contact_lost': (~ic & valid & established & others, ic | (valid & ~any_contact)),
            'stale': (r.stale, ~r.stale),
            'bad_input': (bad, ~bad),
            'sign_inverted': (st == STATUS_CODES['sign_inverted'], st == STATUS_CODES['ok']),
            'hertz_validity': (ic & (hz > hvr), ~ic | (hz < hvr * (1.0 - h))),
        }
        thr = cfg.stability_threshold
        raised_cols, released_cols = [], []
        for kind in ALERT_KINDS:
            if kind == 'unstable':
                raised_cols.append(r.index[:, None] < thr)
                released_cols.append(r.index[:, None] > thr * (1.0 + h))
            elif kind == 'not_positive_definite':
                raised_cols.append(~r.positive_definite[:, None])
                released_cols.append(r.positive_definite[:, None])
            else:
                raised_cols.append(per_kind[kind][0])
                released_cols.append(per_kind[kind][1])
        keys = self._alert_keys()
        state = self.tracker.state()
        initial_run = np.array([state.get(k, -1) for k in keys])
        active, final = track_batch(np.hstack(raised_cols), np.hstack(released_cols), clear,
                                    initial_run)
        self.tracker.set_state({k: int(final[i]) for i, k in enumerate(keys) if final[i] >= 0})
        self._contact_run = [int(v) for v in (run_after[-1] if N else initial)]
        levels = np.array([int(ALERT_LEVELS[k]) for k, _ in keys])
        r.level[:] = np.where(active, levels, 0).max(axis=1) if N else 0
        previous = np.vstack([(initial_run >= 0)[None, :], active[:-1]]) if N else active
        r.alerts_changed[:] = (active != previous).any(axis=1)
        alerts: list[tuple[AlertKey, ...]] = []
        current: tuple[AlertKey, ...] = tuple(k for k in keys if state.get(k, -1) >= 0)
        changed = r.alerts_changed.tolist()
        for i in range(N):
            if changed[i]:
                current = tuple(k for k, on in zip(keys, active[i].tolist()) if on)
            alerts.append(current)
        r.alerts = alerts
