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
Stability indices of a grasp stiffness matrix.

* Raw index: the minimum eigenvalue of K in SI units (the paper's criterion, section V). It mixes
  N/m and N*m/rad and depends on the reference point (docs/contact_mechanics.md §4.6).
* Scaled index (default): ``lambda_min(S K S)`` with ``S = diag(I, I/L)`` and a characteristic
  length L, in N/m (docs/contact_mechanics.md §4.6, recommendation 1).
* Reference-point-invariant pair: ``k_trans = lambda_min(K_tt)`` and
  ``k_rot = lambda_min(K_rr - K_rt K_tt^-1 K_tr) = 1 / lambda_max(C_rr)``.
* Grasp area index of the paper's reference [28]: the area of the contact polygon.

Positive definiteness is the same for K and S K S (Sylvester's law of inertia), so it is read off
whichever matrix was decomposed.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: K counts as positive definite when lambda_min > PD_RTOL * lambda_max (round-off floor).
PD_RTOL = 1e-9


def scaling_vector(L: ArrayLike) -> NDArray[np.float64]:
    """Return the diagonal of ``S = diag(I3, I3 / L)`` (shape (..., 6)) for length(s) L in m."""
    L = np.asarray(L, dtype=float)
    one = np.ones(L.shape + (3,))
    return np.concatenate([one, one / L[..., None]], axis=-1)


def scaling_outer(L: ArrayLike) -> NDArray[np.float64]:
    """
    Return the elementwise factor ``s s^T`` with ``S K S = K * (s s^T)``, ``s = diag(S)``.

    ``S = diag(I3, I3 / L)`` (docs/contact_mechanics.md §4.6). The per-sample path caches it
    per L; :func:`scaled_stiffness` applies it.

    Parameters
    ----------
    L : array-like, shape (...)
        Characteristic length, m (> 0).

    Returns
    -------
    ndarray, shape (..., 6, 6)
        1 on the translational block, 1/L on the coupling blocks, 1/L^2 on the rotational one.

    """
    s = scaling_vector(L)
    return s[..., :, None] * s[..., None, :]


def scaled_stiffness(K: ArrayLike, L: ArrayLike) -> NDArray[np.float64]:
    """
    ``S K S`` with ``S = diag(I3, I3 / L)`` (docs/contact_mechanics.md §4.6), all blocks in N/m.

    Parameters
    ----------
    K : array-like, shape (..., 6, 6)
        Grasp stiffness in SI units.
    L : array-like, shape (...)
        Characteristic length, m (> 0).

    """
    return np.asarray(K, dtype=float) * scaling_outer(L)


def rms_contact_distance(sum_sq, count):
    """
    Return the RMS distance ``sqrt(sum |p_i|^2 / n)`` of n contact points from the grasp origin.

    The characteristic length L when none is configured (``characteristic_length: 0.0``; one of
    the choices of docs/contact_mechanics.md §4.6), 1.0 m without a contact. A Python int
    ``count`` (one sample) takes a float path; arrays (one entry per sample) broadcast.

    Parameters
    ----------
    sum_sq : float or ndarray, shape (N,)
        ``sum_i |p_i|^2`` over the contacts, m^2.
    count : int or ndarray, shape (N,)
        Number of contacts n.

    Returns
    -------
    float or ndarray, shape (N,)
        L in m.

    """
    if isinstance(count, int):
        return math.sqrt(sum_sq / count) if count else 1.0
    count = np.asarray(count)
    return np.where(count > 0, np.sqrt(sum_sq / np.maximum(count, 1)), 1.0)


def positive_definite(eigenvalues: ArrayLike) -> NDArray[np.bool_]:
    """Return True where ascending eigenvalues (..., 6) have min > PD_RTOL * max > 0."""
    w = np.asarray(eigenvalues, dtype=float)
    top = w[..., -1]
    return (top > 0.0) & (w[..., 0] > PD_RTOL * top)


def invariant_pair(K: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Reference-point-invariant stiffness pair (docs/contact_mechanics.md §4.6, item 3).

    Parameters
    ----------
    K : array-like, shape (..., 6, 6)
        Grasp stiffness matrix (twist -> wrench, SI units), about the grasp origin.

    Returns
    -------
    k_trans : ndarray, shape (...)
        ``lambda_min(K_tt)``, N/m.
    k_rot : ndarray, shape (...)
        ``lambda_min`` of the Schur complement ``K_rr - K_rt K_tt^+ K_tr``, N*m/rad (the
        rotational stiffness when the object may translate freely; 1/lambda_max(C_rr)).

    """
    K = np.asarray(K, dtype=float)
    Ktt = K[..., :3, :3]
    Ktr = K[..., :3, 3:]
    Krr = K[..., 3:, 3:]
    k_trans = np.linalg.eigvalsh(Ktt)[..., 0]
    schur = Krr - np.swapaxes(Ktr, -1, -2) @ np.linalg.pinv(Ktt, hermitian=True) @ Ktr
    k_rot = np.linalg.eigvalsh(0.5 * (schur + np.swapaxes(schur, -1, -2)))[..., 0]
    return k_trans, k_rot


def grasp_area(points: ArrayLike) -> float:
    """
    Grasp area index of the paper's reference [28]: area of the contact polygon, m^2.

    Three contacts give the triangle area; n > 3 the area of the convex hull of the points
    projected on their best-fit plane; fewer than three give 0.

    Parameters
    ----------
    points : array-like, shape (n, 3)
        Contact points, m.

    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    if p.shape[0] < 3:
        return 0.0
    if p.shape[0] == 3:
        return 0.5 * float(np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0])))
    centred = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(centred)
    planar = centred @ vt[:2].T
    # imported here: scipy.spatial is ~0.3 s of every start, and only this area needs it
    from scipy.spatial import ConvexHull, QhullError

    try:
        return float(ConvexHull(planar).volume)  # in 2-D, 'volume' is the area
    except QhullError:
        return 0.0
