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
Ferrari-Canny grasp quality epsilon (L1 metric), from contact points, normals and friction.

Ferrari & Canny 1992 (ICRA, "Planning optimal grasps"): the quality of a force-closure grasp is
the radius of the largest origin-centred ball of wrenches inside the set the contacts can
resist with unit total normal force. In the L1 form each contact contributes its *primitive
wrenches* at unit normal force and the set is their convex hull (Miller & Allen 1999, ICRA, for
the linearised cones; review: Roa & Suarez 2015, Autonomous Robots 38:65)::

    W = ConvexHull(union_i {[f_ij; (p_i x f_ij) / L]}),  epsilon = min_facets dist(0, facet)

and ``epsilon = 0`` when the origin is outside or on the boundary of W (not force closure).

Choices made here (each a parameter):

* **Friction cone**: linearised with ``num_edges`` edges (default 8), inscribed in the Coulomb
  cone: ``f_ij = n_i + mu (cos(2 pi j/m) t1 + sin(2 pi j/m) t2)`` with unit normal force. The
  linearisation underestimates the true cone by ``cos(pi/m)`` in radius (0.924 for 8 edges).
* **Soft fingers (optional torsion)**: ``torsion[i] = gamma_i`` (m) is the largest spin moment per
  unit normal force; for a Hertz contact at its current load ``gamma = (3 pi/16) mu a``
  (docs/contact_mechanics.md §1.5, :func:`contact_stiffness.max_spin_moment` / P). Each soft
  contact adds the two pure-spin primitives ``[n_i; (p_i x n_i +- gamma_i n_i) / L]``. The
  contact's resistible set at unit normal force is then the convex hull of the cone edges and the
  two spin points, i.e. ``u_f + u_m <= 1`` in the normalised loads of
  :mod:`limit_surface`: a conservative inner approximation of the true Hertzian limit surface
  (which reaches ``u_f = u_m = 0.665`` on its diagonal, 0.5 here). ``torsion=None``: hard
  fingers (point contacts with friction).
* **Torque scale**: moments divided by the characteristic length ``L`` (m), so every coordinate
  of a wrench is in N per N of normal force (the package's L of the scaled index,
  docs/contact_mechanics.md §4.6).
* **Reference point**: the grasp-frame origin (points are given in the grasp frame).

Convex hull: ``scipy.spatial.ConvexHull`` (Qhull, Barber, Dobkin & Huhdanpaa 1996) in 6-D; a
primitive set that does not span 6-D (Qhull's "initial simplex is flat") is not force closure
and gives 0.

Cost (ad-hoc timeit, the paper's three-finger grasp, on a heavily loaded shared 2-core machine
where a bare ``math.hypot`` call took 0.6 us, ~10x its idle cost): 7 ms per grasp with 4 edges,
31 ms with 8 (24 points; 35 ms with torsion, 30 points), 216 ms with 16: Qhull's facet count
grows steeply with the points in 6-D. An offline or low-rate (~1-10 Hz) measure, not a 1 kHz one.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    'DEFAULT_EDGES',
    'epsilon_of_wrenches',
    'ferrari_canny',
    'ferrari_canny_many',
    'primitive_wrenches',
    'tangent_basis',
]

#: Default number of friction-cone edges.
DEFAULT_EDGES = 8


def tangent_basis(normals: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return a right-handed tangent basis ``(t1, t2)`` with ``t1 x t2 = n`` for each normal.

    ``t1`` is the world axis least aligned with n, Gram-Schmidt orthogonalised (the fallback of
    the contact frame, docs/contact_mechanics.md §3); ``t2 = n x t1``.

    Parameters
    ----------
    normals : array_like, shape (..., 3)
        Unit normals.

    Returns
    -------
    t1, t2 : numpy.ndarray, shape (..., 3)
        Unit tangents.

    """
    n = np.asarray(normals, dtype=float)
    axis = np.eye(3)[np.argmin(np.abs(n), axis=-1)]
    t1 = axis - np.sum(axis * n, axis=-1, keepdims=True) * n
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def primitive_wrenches(points: ArrayLike, normals: ArrayLike, mu: ArrayLike, *,
                       num_edges: int = DEFAULT_EDGES, length: float = 1.0,
                       torsion: ArrayLike | None = None,
                       tangents: ArrayLike | None = None) -> NDArray[np.float64]:
    """
    Return the primitive contact wrenches of the L1 Ferrari-Canny construction.

    Per contact i and cone edge j (unit normal force, Ferrari & Canny 1992):
    ``f_ij = n_i + mu_i (cos(2 pi j/m) t1_i + sin(2 pi j/m) t2_i)``,
    ``w_ij = [f_ij; (p_i x f_ij) / L]``; with ``torsion`` also
    ``[n_i; (p_i x n_i +- gamma_i n_i) / L]`` (module docstring).

    Parameters
    ----------
    points : array_like, shape (F, 3)
        Contact points in the grasp frame, m.
    normals : array_like, shape (F, 3)
        Unit normals along which each finger pushes on the object (into the object).
    mu : float or array_like, shape (F,)
        Friction coefficients.
    num_edges : int, optional
        Edges per friction cone (>= 3; default 8).
    length : float, optional
        Characteristic length L dividing the moments, m (default 1).
    torsion : float or array_like, shape (F,), optional
        Largest spin moment per unit normal force, m (soft fingers); None: hard fingers.
    tangents : array_like, shape (F, 3), optional
        First tangent direction of each cone (projected on the tangent plane); default
        :func:`tangent_basis`.

    Returns
    -------
    numpy.ndarray, shape (F * (num_edges [+ 2]), 6)
        Wrenches ``[f (N); m / L (N)]`` per unit normal force.

    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    if num_edges < 3:
        raise ValueError(f'num_edges must be >= 3 (got {num_edges})')
    if tangents is None:
        t1, t2 = tangent_basis(n)
    else:
        t1 = np.asarray(tangents, dtype=float).reshape(-1, 3)
        t1 = t1 - np.sum(t1 * n, axis=-1, keepdims=True) * n
        t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
        t2 = np.cross(n, t1)
    mu = np.broadcast_to(np.asarray(mu, dtype=float), (p.shape[0],))
    ang = 2.0 * math.pi * np.arange(num_edges) / num_edges
    tang = (np.cos(ang)[None, :, None] * t1[:, None, :]
            + np.sin(ang)[None, :, None] * t2[:, None, :])
    f = n[:, None, :] + mu[:, None, None] * tang  # (F, m, 3)
    m = np.cross(p[:, None, :], f) / length
    w = np.concatenate([f, m], axis=-1)
    if torsion is not None:
        g = np.broadcast_to(np.asarray(torsion, dtype=float), (p.shape[0],))
        base = np.cross(p, n)
        spin = (g[:, None] * n)[:, None, :] * np.array([1.0, -1.0])[None, :, None]
        ws = np.concatenate([np.broadcast_to(n[:, None, :], (p.shape[0], 2, 3)),
                             (base[:, None, :] + spin) / length], axis=-1)
        w = np.concatenate([w, ws], axis=1)
    return w.reshape(-1, 6)


def epsilon_of_wrenches(wrenches: ArrayLike) -> float:
    """
    Return the radius of the largest origin-centred ball inside the hull of the wrenches.

    With Qhull's facet equations ``a_k . x + b_k <= 0`` inside (``|a_k| = 1``), the distance of
    the origin to facet k is ``-b_k``; epsilon is their minimum if the origin is strictly inside
    every facet, else 0 (Ferrari & Canny 1992). A set that does not span 6-D gives 0.

    Parameters
    ----------
    wrenches : array_like, shape (n, 6)
        Primitive wrenches (:func:`primitive_wrenches`).

    Returns
    -------
    float
        epsilon, in the units of the wrench coordinates (N per N of normal force), >= 0.

    """
    w = np.asarray(wrenches, dtype=float)
    if w.shape[0] < 7 or not np.all(np.isfinite(w)):
        return 0.0
    # imported here: scipy.spatial is ~0.3 s of every start, and epsilon is off by default
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(w)
    except QhullError:
        return 0.0
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def ferrari_canny(points: ArrayLike, normals: ArrayLike, mu: ArrayLike, *,
                  num_edges: int = DEFAULT_EDGES, length: float = 1.0,
                  torsion: ArrayLike | None = None, tangents: ArrayLike | None = None) -> float:
    """
    Return the Ferrari-Canny epsilon (L1) of one grasp.

    :func:`epsilon_of_wrenches` of :func:`primitive_wrenches` (same parameters; Ferrari &
    Canny 1992). Fewer than two contacts give 0.

    Returns
    -------
    float
        epsilon (dimensionless: N of resisted wrench per N of total normal force; torques in
        units of L), 0 when the grasp is not force closure.

    """
    if np.asarray(points).reshape(-1, 3).shape[0] < 2:
        return 0.0
    return epsilon_of_wrenches(primitive_wrenches(
        points, normals, mu, num_edges=num_edges, length=length, torsion=torsion,
        tangents=tangents))


def ferrari_canny_many(points: ArrayLike, normals: ArrayLike, mu: ArrayLike,
                       in_contact: ArrayLike | None = None, *, num_edges: int = DEFAULT_EDGES,
                       length: ArrayLike = 1.0, torsion: ArrayLike | None = None
                       ) -> NDArray[np.float64]:
    """
    Return :func:`ferrari_canny` for N samples (a loop: one hull per sample).

    Parameters
    ----------
    points, normals : array_like, shape (N, F, 3)
        Contact points (m) and push normals per sample and finger, grasp frame.
    mu : float or array_like, shape (F,)
        Friction coefficients.
    in_contact : array_like of bool, shape (N, F), optional
        Fingers to include per sample (default all).
    num_edges : int, optional
        Edges per cone.
    length : float or array_like, shape (N,), optional
        Characteristic length per sample, m.
    torsion : array_like, shape (N, F), optional
        Spin moment per unit normal force per sample and finger, m; None: hard fingers.

    Returns
    -------
    numpy.ndarray, shape (N,)
        epsilon per sample.

    """
    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    N, F = p.shape[:2]
    use = np.ones((N, F), bool) if in_contact is None else np.asarray(in_contact, bool)
    mu = np.broadcast_to(np.asarray(mu, dtype=float), (F,))
    L = np.broadcast_to(np.asarray(length, dtype=float), (N,))
    out = np.zeros(N)
    for k in range(N):
        sel = use[k]
        if sel.sum() < 2:
            continue
        g = None if torsion is None else np.asarray(torsion, dtype=float)[k][sel]
        out[k] = ferrari_canny(p[k][sel], n[k][sel], mu[sel], num_edges=num_edges,
                               length=float(L[k]), torsion=g)
    return out
