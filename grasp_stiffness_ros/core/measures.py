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
The pipeline's optional grasp measures: index uncertainty, natural frequency, Ferrari-Canny.

All three are off by default and then cost the pipeline one test per sample
(:func:`measure_setup` returns None); docs/contact_mechanics.md §4.6 for the indices.

* **index_std** (``contacts.<f>.force_noise_std`` / ``torque_noise_std`` > 0): the first-order
  standard deviation of the index from independent per-axis sensor noise,
  ``sigma^2 = sum_ij (u^T (d K_i / d w_ij) u)^2 sigma_ij^2`` (:mod:`uncertainty`: simple
  eigenvalue perturbation ``d lambda = v^T dK v``, GUM eq. 10), with ``u = T^T v`` for the index
  matrix ``T K T^T`` (``T = I`` raw, ``S = diag(I, I/L)`` scaled, ``L_M^-1`` frequency, ``M =
  L_M L_M^T``) and ``sigma_f = sigma_lambda / (4 pi sqrt|lambda|)`` for the frequency index.
  ``d K_i / d w_ij`` are central differences (step ``sigma_ij``) of the pipeline's own chain:
  sensing (eq. 1-8) -> Hertz/Mindlin/Lubkin (eq. 29-59) -> ``Ad K_c Ad^T`` (eq. 19) [+ the
  geometric term]. Held fixed: L (an automatic L is taken at its nominal value) and, for the
  paper model, the fallback tangent direction of a probe with ``|f_t| <= TANGENT_EPS`` (the
  sample's own x). Validity: :mod:`uncertainty` (a simple ``lambda_min``; loads well above the
  noise where partial slip is on).
* **natural_frequency_min** (``object.mass`` and ``object.inertia`` given): ``f_min =
  sqrt(lambda_min(L_M^-1 K L_M^-T)) / (2 pi)`` Hz, ``M = blockdiag(m I, I_o)``
  (:mod:`dynamics`, Cholesky reduction); ``index: frequency`` makes it the index, and its mode
  shape ``L_M^-T y`` the weakest direction.
* **epsilon** (``ferrari_canny: true``): the L1 Ferrari-Canny epsilon of the sensed contacts
  (:mod:`ferrari_canny`: hard fingers, 8-edge cones, moments / L, grasp-frame origin), with
  the contact points and the fingertip normals (the direction each finger pushes) in the
  grasp frame. It needs no load nor material: only where the contacts are.

Costs (``benchmarks/bench_core.py --measures``; measured on a shared 2-core machine some 15-30x
slower than idle, so as ratios to the default update / batch sample of the same run): index_std
~10x an update per sample read (3 x 12 probes of the scalar chain; with ``alert_confidence`` it
is computed for every sample, else on first read of :attr:`GraspState.index_std`, i.e. by
/diagnostics) and ~10x a batch sample; natural frequency about one more 6x6 eigenvalue problem
(+30-100 % of an update, a few % of a batch sample); epsilon ~25 ms per sample (Qhull in 6-D,
ferrari_canny.py), which is why the node runs it at ``ferrari_canny_rate`` only.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from operator import add
from typing import Sequence, TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from . import contact_stiffness as cs
from . import elliptic_stiffness as es
from .config import GraspConfig
from .contact_frame import contact_frame, contact_frames, TANGENT_EPS
from .contact_sensing import sense_contact, sense_contacts
from .dynamics import signed_frequency, spatial_inertia
from .ferrari_canny import ferrari_canny, ferrari_canny_many
from .geometric_stiffness import geometric_stiffness
from .grasp_stiffness import paper_terms, soft_finger_terms, UPPER
from .indices import scaling_outer, scaling_vector
from .state import BatchResult, FingerModel, FingerState, GraspState

if TYPE_CHECKING:  # the pipeline imports this module
    from .pipeline import GraspPipeline

__all__ = ['Measures', 'measure_setup', 'sample_index_std', 'batch_index_std',
           'state_epsilon', 'batch_epsilon', 'alert_index']

_FOUR_PI = 4.0 * math.pi
#: Weight of each ``UPPER`` term in a quadratic form ``u^T K u`` (off-diagonal twice).
_UPPER_WEIGHT = np.array([1.0 if i == j else 2.0 for i, j in UPPER])
_UI = np.array([i for i, _ in UPPER])
_UJ = np.array([j for _, j in UPPER])


@dataclass(frozen=True)
class Measures:
    """What the configuration turns on (:func:`measure_setup`); constants of the measures."""

    #: Per finger: the 6 noise std ``[f; m]`` (N, N m), or None when all are unknown.
    sigma: tuple[tuple[float, ...], ...] | None
    #: z of ``alert_confidence`` (0 = off); only with a known noise.
    confidence: float
    #: ``L_M^-1`` of ``M = L_M L_M^T`` (6x6), None without the object inertia.
    inverse_factor: NDArray[np.float64] | None
    #: ``index: frequency``.
    frequency_index: bool
    #: ``ferrari_canny``.
    epsilon: bool

    def reduce(self, K: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``L_M^-1 K L_M^-T`` (..., 6, 6), symmetrised (eigenvalues ``omega^2``)."""
        Li = self.inverse_factor
        A = Li @ K @ Li.T
        return 0.5 * (A + np.swapaxes(A, -1, -2))


def measure_setup(config: GraspConfig) -> Measures | None:
    """Return the measures' constants, or None when every measure is off (the default)."""
    sigma = tuple((f.force_noise_std,) * 3 + (f.torque_noise_std,) * 3 for f in config.contacts)
    if not any(v > 0.0 for row in sigma for v in row):
        sigma = None
    Li = None
    if config.object_mass > 0.0 and np.any(config.object_inertia != 0.0):
        M = spatial_inertia(config.object_mass, config.object_inertia)
        Li = np.linalg.inv(np.linalg.cholesky(M))
    freq = config.index == 'frequency'
    z = config.alert_confidence if sigma is not None else 0.0
    if sigma is None and Li is None and not config.ferrari_canny:
        return None
    return Measures(sigma, z, Li, freq, config.ferrari_canny)


def alert_index(index, std, z: float):
    """Return ``index + z std`` (std NaN counts 0): the value the unstable alert compares."""
    if not z:
        return index
    return index + z * np.nan_to_num(std, nan=0.0, posinf=0.0)


def _weights(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the 21 weights ``c_k`` with ``u^T K u = sum_k c_k t_k`` over the ``UPPER`` terms."""
    return u[..., _UI] * u[..., _UJ] * _UPPER_WEIGHT


def _index_direction(measures: Measures, index_kind: str, M: NDArray[np.float64],
                     L) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(lambda_min, u = T^T v)`` of the index matrices M (..., 6, 6)."""
    w, V = np.linalg.eigh(M)
    v = V[..., :, 0]
    if index_kind == 'raw':
        u = v
    elif index_kind == 'frequency':
        u = v @ measures.inverse_factor  # L_M^-T v
    else:
        u = v * scaling_vector(L)
    return w[..., 0], u


def _to_index_std(var, lam, index_kind: str):
    """Return the std of the index from the variance of ``lambda_min``."""
    std = np.sqrt(var)
    if index_kind == 'frequency':  # f = sqrt(lambda) / (2 pi): df = dlambda / (4 pi sqrt(lambda))
        with np.errstate(divide='ignore', invalid='ignore'):
            std = std / (_FOUR_PI * np.sqrt(np.abs(lam)))
    return std


# -------------------------------------------------------------------- per-sample path
def _finger_quadratic_float(pipeline: GraspPipeline, j: int, w: Sequence[float], u,
                            previous_x) -> float:
    """
    Return ``u^T K_j(w) u`` of one probe wrench through the per-sample chain (floats).

    The operations of :meth:`GraspPipeline.update` for one finger; 0 out of contact.
    """
    cfg = pipeline.config
    fm: FingerModel = pipeline.fingers[j]
    est = sense_contact(w[:3], w[3:], fm.fingertip, min_force=cfg.min_contact_force,
                        facing=fm.facing, half_angle=fm.half_angle,
                        max_force=cfg.max_force, max_torque=cfg.max_torque)
    if est.status != 'ok':
        return 0.0
    point, normal, P, ft, tau = (est.point, est.normal, est.normal_force,
                                 est.tangential_force, est.torsion)
    (_, R1, R2, Estar, S, Gstar, r00, r01, r02, r10, r11, r12, r20, r21, r22,
     o0, o1, o2) = pipeline._finger_constants[j]
    fx, fy, fz = ft
    Q = math.sqrt(fx * fx + fy * fy + fz * fz)
    elastic = pipeline._elastic[j]
    mu, slip, normal_kind = cfg.friction_coefficient, cfg.partial_slip, cfg.normal_stiffness
    if elastic is None:
        _, kn, kt, ktau, _, _ = cs.contact_coefficients_float(
            P, Q, tau, R1, R2, Estar, S, Gstar, mu, slip, normal_kind)
    else:  # the elliptical contact at the point's principal radii, as update() (§1.9)
        R1M, R1m, d1 = fm.fingertip.principal_frame_float(point)
        _, _, kn, kt_major, kt, ktau, _, _ = es.elliptic_coefficients_float(
            P, Q, tau, R1M, R1m, R2, elastic, mu, slip, normal_kind)
    (x0, _, z0), (x1, _, z1), (x2, _, z2) = contact_frame(normal, ft, previous_x=previous_x,
                                                          eps=TANGENT_EPS)
    xg = (r00 * x0 + r01 * x1 + r02 * x2, r10 * x0 + r11 * x1 + r12 * x2,
          r20 * x0 + r21 * x1 + r22 * x2)
    zg = (r00 * z0 + r01 * z1 + r02 * z2, r10 * z0 + r11 * z1 + r12 * z2,
          r20 * z0 + r21 * z1 + r22 * z2)
    if elastic is not None:  # kt_minor plus a spring dk along d1; kt along x (as update())
        dk = kt_major - kt
        c = x0 * d1[0] + x1 * d1[1] + x2 * d1[2]
        kt_minor, kt = kt, kt + dk * c * c
        dg = (r00 * d1[0] + r01 * d1[1] + r02 * d1[2], r10 * d1[0] + r11 * d1[1] + r12 * d1[2],
              r20 * d1[0] + r21 * d1[1] + r22 * d1[2])
    c0, c1, c2 = point
    pg = (o0 + (r00 * c0 + r01 * c1 + r02 * c2), o1 + (r10 * c0 + r11 * c1 + r12 * c2),
          o2 + (r20 * c0 + r21 * c1 + r22 * c2))
    if cfg.model == 'paper':
        t = paper_terms(kn, kt, ktau, pg, xg, zg)
    elif elastic is None:
        t = soft_finger_terms(kn, kt, ktau, pg, zg)
    else:
        t = tuple(map(add, soft_finger_terms(kn, kt_minor, ktau, pg, zg),
                      paper_terms(0.0, dk, 0.0, pg, dg, zg)))
    q = sum([a * b for a, b in zip(t, u)])
    if cfg.geometric_stiffness:
        G = geometric_stiffness(P, np.array(zg), np.array(pg), R1 or fm.fingertip_radius(point),
                                fm.object_radius)
        q += float(np.dot(_UPPER_WEIGHT * G[_UI, _UJ], u))
    return q


def sample_index_std(pipeline: GraspPipeline, decomposed: NDArray[np.float64], L: float,
                     fingers: Sequence[FingerState],
                     wrenches: Sequence[Sequence[float] | None]) -> float:
    """
    Return the first-order std of one sample's index from the fingers' noise (module docstring).

    Parameters
    ----------
    pipeline : GraspPipeline
        The pipeline that evaluated the sample (its configuration and finger constants).
    decomposed : numpy.ndarray, shape (6, 6)
        The sample's index matrix (:attr:`GraspState.decomposed`).
    L : float
        The sample's characteristic length, m.
    fingers : sequence of FingerState
        The sample's finger states (their contact frames).
    wrenches : sequence of F (6-sequence or None)
        The corrected wrenches the sample was evaluated from (N, N m).

    Returns
    -------
    float
        The index's std (its unit: N/m, SI or Hz); NaN when the noise is unknown.

    """
    measures: Measures | None = pipeline._measures
    if measures is None or measures.sigma is None:
        return math.nan
    kind = pipeline.config.index
    lam, u = _index_direction(measures, kind, decomposed, L)
    weights = tuple(_weights(u).tolist())

    # index_gradient's central differences, in floats (a fifth of its numpy cost per sample).
    var = 0.0
    for j, sig in enumerate(measures.sigma):
        w = wrenches[j]
        if w is None:
            continue
        frame = fingers[j].frame_grasp
        prev = None
        if frame is not None:  # the sample's own x, back in the sensor frame: R^T x_g
            r = pipeline.fingers[j].rotation
            xg = (frame[0][0], frame[1][0], frame[2][0])
            prev = tuple(r[0][k] * xg[0] + r[1][k] * xg[1] + r[2][k] * xg[2] for k in range(3))
        w = list(w)
        for k, h in enumerate(sig):
            if h <= 0.0:
                continue
            wk = w[k]
            w[k] = wk + h
            q_plus = _finger_quadratic_float(pipeline, j, w, weights, prev)
            w[k] = wk - h
            q_minus = _finger_quadratic_float(pipeline, j, w, weights, prev)
            w[k] = wk
            g = (q_plus - q_minus) / (2.0 * h)  # d lambda / d w_jk
            var += (g * h) ** 2
    return float(_to_index_std(var, float(lam), kind))


def state_epsilon(config: GraspConfig, state: GraspState) -> float:
    """Return the Ferrari-Canny epsilon of one sample's contacts (module docstring)."""
    contacts = [f for f in state.fingers if f.in_contact]
    if len(contacts) < 2:
        return 0.0
    points = np.array([f.point_grasp for f in contacts])
    normals = np.array([[row[2] for row in f.frame_grasp] for f in contacts])
    return ferrari_canny(points, normals, config.friction_coefficient,
                         length=float(state.characteristic_length))


# -------------------------------------------------------------------- batch path
def _finger_quadratic_batch(pipeline: GraspPipeline, j: int, w: NDArray[np.float64],
                            weights: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Return ``u^T K_j(w) u`` (n,) of probe wrenches w (n, 6) through the batch chain.

    The operations of :meth:`BatchPath._batch_block` for one finger; 0 out of contact.
    ``weights`` (n, 21): :func:`_weights` of each probe's u.
    """
    cfg = pipeline.config
    fm: FingerModel = pipeline.fingers[j]
    est = sense_contacts(w[:, :3], w[:, 3:], fm.fingertip, min_force=cfg.min_contact_force,
                         facing=fm.facing, half_angle=fm.half_angle, max_force=cfg.max_force,
                         max_torque=cfg.max_torque)
    ok = est.status == 0
    P = est.normal_force
    point, normal, ft = est.point, est.normal, est.tangential_force
    ft = np.where(ok[:, None], ft, np.nan)
    tau = np.where(ok, est.torsion, np.nan)
    Q = np.sqrt(np.sum(ft * ft, axis=1))
    mu, slip, normal_kind = cfg.friction_coefficient, cfg.partial_slip, cfg.normal_stiffness
    if fm.elastic is None:
        R1 = fm.sphere_radius
        _, kn, kt, ktau, _, _ = cs.contact_coefficients(
            P, Q, tau, R1, fm.object_radius, fm.contact_modulus, fm.tangential_compliance,
            fm.torsional_modulus, mu, partial_slip=slip, normal=normal_kind)
    else:  # the elliptical contact at the points' principal radii, as the batch path (§1.9)
        R1 = np.asarray(fm.fingertip.mean_radius_of_curvature(point), dtype=float)
        R1M, R1m, d1 = fm.fingertip.principal_frame(point)
        _, _, kn, kt_major, kt, ktau, _, _ = es.elliptic_coefficients(
            P, Q, tau, R1M, R1m, fm.object_radius, fm.elastic, mu, partial_slip=slip,
            normal=normal_kind)
    # Probe rows are unrelated samples: no forward fill of x across them matters here, as
    # the noise step keeps |f_t| far above TANGENT_EPS.
    frames = contact_frames(normal, ft, eps=TANGENT_EPS)
    R = np.array(fm.rotation)
    xg = frames[:, :, 0] @ R.T
    zg = frames[:, :, 2] @ R.T
    pg = point @ R.T + np.array(fm.position)
    if fm.elastic is not None:  # kt_minor plus a spring dk along d1; kt along x
        dk = kt_major - kt
        cos = np.sum(frames[:, :, 0] * d1, axis=1)
        kt_minor, kt = kt, kt + dk * cos * cos
        dk, kt_minor = np.where(ok, dk, 0.0), np.where(ok, kt_minor, 0.0)
        dg = tuple(np.where(ok, v, 0.0) for v in (d1 @ R.T).T)
    kn, kt, ktau = (np.where(ok, v, 0.0) for v in (kn, kt, ktau))
    p = tuple(np.where(ok, v, 0.0) for v in pg.T)
    z = tuple(np.where(ok, v, 0.0) for v in zg.T)
    if cfg.model == 'paper':
        t = paper_terms(kn, kt, ktau, p, tuple(np.where(ok, v, 0.0) for v in xg.T), z)
    elif fm.elastic is None:
        t = soft_finger_terms(kn, kt, ktau, p, z)
    else:
        t = tuple(map(add, soft_finger_terms(kn, kt_minor, ktau, p, z),
                      paper_terms(0.0, dk, 0.0, p, dg, z)))
    q = np.zeros(w.shape[0])
    for k, term in enumerate(t):
        q += term * weights[:, k]
    if cfg.geometric_stiffness and ok.any():
        G = geometric_stiffness(P[ok], zg[ok], pg[ok], R1 if np.ndim(R1) == 0 else R1[ok],
                                fm.object_radius)
        q[ok] += np.sum(G[:, _UI, _UJ] * weights[ok], axis=1)
    return q


def batch_index_std(pipeline: GraspPipeline, r: BatchResult, rows: slice,
                    w: NDArray[np.float64]) -> None:
    """
    Fill ``r.index_std[rows]`` from the block's wrenches ``w`` (n, F, 6) (module docstring).

    The index matrices are rebuilt from ``r.stiffness[rows]`` (the same ``S K S``, K or
    ``L_M^-1 K L_M^-T``); each finger's 2 x 6 probes of every sample go through the batch
    chain at once.
    """
    measures: Measures = pipeline._measures
    kind = pipeline.config.index
    K = r.stiffness[rows]
    L = r.characteristic_length[rows]
    if kind == 'raw':
        M = K
    elif kind == 'frequency':
        M = measures.reduce(K)
    else:
        M = K * scaling_outer(L)
    lam, u = _index_direction(measures, kind, M, L)
    weights = _weights(u)  # (n, 21)
    n = K.shape[0]
    var = np.zeros(n)
    for j, sig in enumerate(measures.sigma):
        comps = [k for k in range(6) if sig[k] > 0.0]
        if not comps:
            continue
        steps = np.zeros((2 * len(comps), 6))
        for m, k in enumerate(comps):
            steps[2 * m, k], steps[2 * m + 1, k] = sig[k], -sig[k]
        probes = (w[:, j, None, :] + steps[None]).reshape(-1, 6)
        q = _finger_quadratic_batch(pipeline, j, probes,
                                    np.repeat(weights, 2 * len(comps), axis=0))
        q = q.reshape(n, len(comps), 2)
        h = np.array([sig[k] for k in comps])
        g = (q[:, :, 0] - q[:, :, 1]) / (2.0 * h)
        g = np.where(np.isnan(w[:, j, :1]), 0.0, g)  # absent finger: no contribution
        var += np.sum((g * h) ** 2, axis=1)
    r.index_std[rows] = _to_index_std(var, lam, kind)


def batch_epsilon(config: GraspConfig, r: BatchResult) -> NDArray[np.float64]:
    """Return the Ferrari-Canny epsilon (N,) of every sample's contacts (a hull per sample)."""
    return ferrari_canny_many(r.point_grasp, r.frame_grasp[..., :, 2], config.friction_coefficient,
                              r.in_contact, length=r.characteristic_length)


def batch_natural_frequency(measures: Measures, r: BatchResult, rows: slice) -> None:
    """Fill ``r.natural_frequency_min[rows]`` (Hz) from ``r.stiffness[rows]``."""
    lam = np.linalg.eigvalsh(measures.reduce(r.stiffness[rows]))[:, 0]
    r.natural_frequency_min[rows] = signed_frequency(lam)
