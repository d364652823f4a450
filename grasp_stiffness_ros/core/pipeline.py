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
2. contact stiffness from Hertz, Mindlin and Lubkin (:mod:`contact_stiffness`, eq. 29-59), for
   an ellipsoidal fingertip from the exact elliptical Hertz contact at the point's principal
   radii and directions (:mod:`elliptic_stiffness`, docs/contact_mechanics.md §1.9); friction use
   on the Hertzian limit surface (:mod:`limit_surface`);
3. contact frame from vectors (:mod:`contact_frame`) and the fingertip pose into the grasp frame;
4. grasp stiffness ``K = W diag(k) W^T`` (:mod:`grasp_stiffness`, eq. 19/A-31), optionally plus the
   geometric term (:mod:`geometric_stiffness`);
5. indices (:mod:`indices`) and alert conditions (:mod:`alerts`); the Hertz-validity caveat,
   an alert only with ``hertz_validity_alert`` (docs/design.md §5).

:meth:`GraspPipeline.update` is the scalar fast path the node runs at 1 kHz; it evaluates the
per-finger parts and K (from its closed-form blocks) in pure Python floats, and only the
eigenvalues with LAPACK. Its batch twin :meth:`GraspPipeline.update_many` (:mod:`batch`)
evaluates N samples at once with numpy, with the same formulas, so the same numbers
(``test/test_pipeline.py``); the offline analysis uses it. The per-finger constants and the
results are the types of :mod:`state`.
"""
from __future__ import annotations

from functools import partial
import math
from operator import add
from typing import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dsyevd

from . import contact_stiffness as cs
from . import elliptic_stiffness as es
from .alerts import alert_level, AlertKey, AlertTracker
from .batch import BatchPath
from .config import GraspConfig
from .contact_frame import contact_frame, TANGENT_EPS
from .contact_sensing import sense_contact
from .conventions import Level, MISSING, STALE
from .dynamics import signed_frequency
from .geometric_stiffness import geometric_stiffness
from .grasp_stiffness import cross3, full_entries, paper_terms, soft_finger_terms
from .indices import PD_RTOL, rms_contact_distance, scaling_outer
from .measures import alert_index, measure_setup, Measures, sample_index_std, state_epsilon
from .state import FingerModel, FingerState, GraspState

_UNSTABLE: AlertKey = ('unstable', '')
_NOT_PD: AlertKey = ('not_positive_definite', '')
_ABSENT = (STALE, MISSING)
_BAD_STATUSES = ('bad_input', 'inconsistent')
_NO_EXTRA: dict = {}


class GraspPipeline(BatchPath):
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
        self._pose_keys = tuple(('pose_stale', name) for name in self.names)
        self._level_of: tuple[AlertKey, ...] | None = None  # active set of the cached level
        self._level = Level.OK
        # Per finger the Hertz caveat's state, as AlertTracker keeps a key's: -1 inactive, else
        # the consecutive release samples so far.
        self._caveat = [-1] * len(self.fingers)
        #: (stamp_ns, epsilon) of the last :meth:`epsilon_of`, None before the first.
        self.last_epsilon: tuple[int, float] | None = None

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
        # name, R1 (0.0 for an ellipsoid), R2, E*, S, G*, sensor rotation (rows), position;
        # an ellipsoid's elliptical constants apart (None for a sphere: the fast path).
        self._finger_constants = [
            (fm.name, fm.sphere_radius, fm.object_radius, fm.contact_modulus,
             fm.tangential_compliance, fm.torsional_modulus) + sum(fm.rotation, ())
            + fm.position for fm in self.fingers]
        self._elastic = [fm.elastic for fm in self.fingers]
        self._measures: Measures | None = measure_setup(config)  # None: all off

    def update(self, stamp_ns: int, wrenches: Sequence[Sequence[float] | None],
               stale: Sequence[bool] | None = None,
               rejected: Sequence[bool] | None = None,
               poses: Sequence[tuple[float, ...] | None] | None = None,
               pose_stale: Sequence[bool] | None = None) -> GraspState:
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
        poses : sequence of F (12-tuple or None), optional
            Per finger this sample's sensor pose in grasp_frame (:mod:`poses`: the rows of R,
            then p), None for the parameter pose.
        pose_stale : sequence of F bool, optional
            Per finger: raise ``pose_stale`` (:mod:`poses`); None = released for none.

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
             o0, o1, o2) = (self._finger_constants[j] if poses is None or poses[j] is None
                            else self._finger_constants[j][:6] + tuple(poses[j]))
            fx, fy, fz = ft
            Q = math.sqrt(fx * fx + fy * fy + fz * fz)
            elastic = self._elastic[j]
            if elastic is None:
                # Hertz, Mindlin and Lubkin coefficients (eq. 29-59), circular contact.
                a, kn, kt, ktau, use, hertz = cs.contact_coefficients_float(
                    P, Q, tau, R1, R2, Estar, S, Gstar, mu, slip, normal_kind)
                b = a
            else:
                # Elliptical Hertz contact at the point's principal radii (§1.9).
                R1M, R1m, d1 = fm.fingertip.principal_frame_float(point)
                a, b, kn, kt_major, kt, ktau, use, hertz = es.elliptic_coefficients_float(
                    P, Q, tau, R1M, R1m, R2, elastic, mu, slip, normal_kind)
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
            if elastic is not None:
                # kt_major d1 d1^T + kt_minor d2 d2^T in the tangent plane: kt_minor everywhere
                # plus a spring dk along d1; kt reported (and the paper model's spring) along x.
                dk = kt_major - kt
                c = x0 * d1[0] + x1 * d1[1] + x2 * d1[2]
                kt_minor, kt = kt, kt + dk * c * c
                dg = (r00 * d1[0] + r01 * d1[1] + r02 * d1[2],
                      r10 * d1[0] + r11 * d1[1] + r12 * d1[2],
                      r20 * d1[0] + r21 * d1[1] + r22 * d1[2])
            c0, c1, c2 = point
            pg = (o0 + (r00 * c0 + r01 * c1 + r02 * c2), o1 + (r10 * c0 + r11 * c1 + r12 * c2),
                  o2 + (r20 * c0 + r21 * c1 + r22 * c2))
            st = FingerState(name, 'ok', True, False, point, normal, P, ft, Q, tau, use, a,
                             hertz, kn, kt, ktau, pg, ((xg[0], y0, zg[0]), (xg[1], y1, zg[1]),
                                                       (xg[2], y2, zg[2])), b)
            states.append(st)
            contacts.append(st)
            # The contact's springs in K = W diag(k) W^T (eq. 19).
            if paper:
                t = paper_terms(kn, kt, ktau, pg, xg, zg)
            elif elastic is None:
                t = soft_finger_terms(kn, kt, ktau, pg, zg)
            else:
                t = tuple(map(add, soft_finger_terms(kn, kt_minor, ktau, pg, zg),
                              paper_terms(0.0, dk, 0.0, pg, dg, zg)))
            terms = t if terms is None else tuple(map(add, terms, t))
        if terms is None:
            K = np.zeros((6, 6))
        else:
            K = np.fromiter(full_entries(terms), float, 36).reshape(6, 6)
            if cfg.geometric_stiffness:
                K = K + self._geometric(contacts)
        L = cfg.characteristic_length
        if L <= 0.0:
            L = rms_contact_distance(sum(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]
                                         for p in (c.point_grasp for c in contacts)),
                                     len(contacts))
        raw = cfg.index == 'raw'
        M = K if raw else K * self._scale_outer(L)
        measures = self._measures
        if measures is not None and measures.frequency_index:
            M = measures.reduce(K)
        # np.linalg.eigvalsh (the batch path's) is LAPACK dsyevd on the lower triangle; called
        # directly it costs a few microseconds less, with the same eigenvalues.
        eig, _, info = dsyevd(M, 0, 1)
        if info:
            eig = np.linalg.eigvalsh(M)
        lo, hi = float(eig[0]), float(eig[5])
        pd = hi > 0.0 and lo > PD_RTOL * hi
        index = alert_value = lo
        extra = _NO_EXTRA
        if measures is not None:
            index, alert_value, extra = self._sample_measures(measures, K, M, lo, L, states,
                                                              wrenches)
        raised, released = self._conditions(alert_value, pd, states, bool(contacts), rejected)
        if pose_stale is not None:
            for key, flag in zip(self._pose_keys, pose_stale):
                (raised if flag else released).append(key)
        changed = self.tracker.step(raised, released)
        active = self.tracker.active
        if active is not self._level_of:
            self._level_of, self._level = active, alert_level(active)
        return GraspState(stamp_ns, states, K, index, eig, M, pd, L, active, changed,
                          self._level, raw, **extra)

    # -- optional measures (core/measures.py)
    def _sample_measures(self, measures: Measures, K: NDArray[np.float64],
                         M: NDArray[np.float64], lo: float, L: float,
                         states: list[FingerState], wrenches: Sequence
                         ) -> tuple[float, float, dict]:
        """
        Return the index, the value the unstable alert compares and the state's extra fields.

        ``index: frequency`` turns ``lambda_min`` of ``M = L_M^-1 K L_M^-T`` into Hz; the
        index std is computed here with ``alert_confidence`` (the alert needs it), else on
        first read of :attr:`GraspState.index_std`.
        """
        index = lo
        extra: dict = {}
        if measures.inverse_factor is not None:
            if measures.frequency_index:
                index = nf = signed_frequency(lo)
                extra['mode_transform'] = measures.inverse_factor.T
            else:
                nf = signed_frequency(float(np.linalg.eigvalsh(measures.reduce(K))[0]))
            extra['natural_frequency_min'] = nf
        alert_value = index
        if measures.sigma is not None:
            source = partial(sample_index_std, self, M, L, states,
                             tuple(None if w is None else tuple(w) for w in wrenches))
            if measures.confidence:
                std = source()
                extra['std_source'] = partial(float, std)
                alert_value = float(alert_index(index, std, measures.confidence))
            else:
                extra['std_source'] = source
        return index, alert_value, extra

    def epsilon_of(self, state: GraspState) -> float:
        """
        Return (and set in ``state``) the Ferrari-Canny epsilon of a sample's contacts.

        :func:`measures.state_epsilon` (tens of ms: the node calls it at ``ferrari_canny_rate``
        on its latest sample); also kept as :attr:`last_epsilon`.
        """
        eps = state_epsilon(self.config, state)
        state.epsilon = eps
        self.last_epsilon = (state.stamp_ns, eps)
        return eps

    def _geometric(self, contacts: list[FingerState]) -> NDArray[np.float64]:
        by_name = {f.name: f for f in self.fingers}
        total = np.zeros((6, 6))
        for st in contacts:
            fm = by_name[st.name]
            z = np.array([row[2] for row in st.frame_grasp])
            total += geometric_stiffness(st.normal_force, z, np.array(st.point_grasp),
                                         fm.fingertip_radius(st.point), fm.object_radius)
        return total

    def _scale_outer(self, L: float) -> NDArray[np.float64]:
        """:func:`indices.scaling_outer`, cached per L."""
        cached = self._scale_cache
        if cached is not None and cached[0] == L:
            return cached[1]
        outer = scaling_outer(L)
        self._scale_cache = (L, outer)
        return outer

    def _conditions(self, index: float, pd: bool, states: Sequence[FingerState],
                    any_contact: bool, rejected: Sequence[bool] | None
                    ) -> tuple[list[AlertKey], list[AlertKey]]:
        """
        Return the raise and release conditions of every alert key at one sample.

        The table of :mod:`alerts`; also advances the consecutive in-contact counts and the
        Hertz caveats (``FingerState.hertz_caveat``).
        """
        # A contact counts as established (and its loss as `contact_lost`) after
        # alert_clear_samples consecutive in-contact samples: noise around min_contact_force
        # at touch-down is not a lost contact. Stale/missing fingers keep their count.
        cfg = self.config
        h = cfg.alert_hysteresis
        threshold = cfg.stability_threshold
        slip, hvr = cfg.slip_warning_ratio, cfg.hertz_validity_ratio
        hertz_alert = cfg.hertz_validity_alert
        established = self.tracker.clear_samples
        caveat = self._caveat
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
                hz = s.hertz_ratio
                hertz = 1 if hz > hvr else (-1 if hz < hvr * (1.0 - h) else 0)
                released.append(lost_key)
                runs[j] += 1
            else:
                released.append(slip_key)
                hertz = -1
                if status not in _ABSENT:
                    # Another finger holds exactly when any does (this one does not).
                    if runs[j] >= established and any_contact:
                        raised.append(lost_key)
                    elif not any_contact:
                        released.append(lost_key)
                    runs[j] = 0
            # The Hertz caveat: AlertTracker.step's rule for one key (raise at once, clear
            # after clear_samples release samples); an alert too with hertz_validity_alert.
            if hertz > 0:
                caveat[j] = 0
            elif caveat[j] >= 0:
                caveat[j] = caveat[j] + 1 if hertz else 0
                if caveat[j] >= established:
                    caveat[j] = -1
            s.hertz_caveat = caveat[j] >= 0
            if hertz_alert:
                if hertz > 0:
                    raised.append(hertz_key)
                elif hertz:
                    released.append(hertz_key)
            elif hertz_key in self.tracker.active:  # after switching the alert off
                released.append(hertz_key)
            (raised if s.stale else released).append(stale_key)
            bad = status in _BAD_STATUSES or bool(rejected and rejected[j])
            (raised if bad else released).append(bad_key)
            if status == 'sign_inverted':
                raised.append(sign_key)
            elif status == 'ok':
                released.append(sign_key)
        return raised, released
