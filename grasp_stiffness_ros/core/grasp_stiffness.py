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
r"""
Contact stiffness matrices and the grasp stiffness matrix.

Paper eq. (19), (60), (A-31): parallel contacts add, ``K = sum_i Ad_i K_c,i Ad_i^T`` about the
grasp frame origin, with ``Ad = [[R, 0], [[p]x R, R]]`` (eq. 10). Each contact stiffness is
diagonal in its contact frame, so every contact is a set of independent springs along unit
screws: a translation spring along axis ``u`` through point ``p`` has the unit wrench screw
``g = [u; p x u]`` (the column ``Ad e_j``), a torsion spring about ``u`` has ``g = [0; u]``.
Hence

.. math:: K = \sum_j k_j g_j g_j^T = W \, \mathrm{diag}(k) \, W^T.

The hot paths evaluate each contact's 21 independent entries from these closed forms
(:func:`soft_finger_terms`, :func:`paper_terms`), for floats (per sample) or arrays (batch);
:func:`grasp_stiffness` is the literal 6x6 congruence they are tested against. The two contact
models (docs/design.md §3):

* ``soft_finger`` (default): ``K_c = diag(kt, kt, kn, 0, 0, ktau)``, isotropic tangential
  stiffness.
* ``paper``: eq. (20) literally, ``K_c = J diag(kn, kt, ktau) J^T`` with one tangent axis (x). It
  makes every planar grasp singular (docs/contact_mechanics.md §4.2).
"""
from __future__ import annotations

from operator import itemgetter
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .spatial import adjoint, transform_stiffness

MODELS = ('soft_finger', 'paper')


def contact_stiffness_matrix(kn: ArrayLike, kt: ArrayLike, ktau: ArrayLike,
                             model: str = 'soft_finger') -> NDArray[np.float64]:
    """
    Contact stiffness in the contact frame (paper eq. 20 and its soft-finger correction).

    Parameters
    ----------
    kn, kt : array-like, shape (...)
        Normal and tangential stiffness, N/m.
    ktau : array-like, shape (...)
        Torsional stiffness, N*m/rad.
    model : {'soft_finger', 'paper'}
        ``soft_finger``: diag(kt, kt, kn, 0, 0, ktau); ``paper``: J diag(kn, kt, ktau) J^T.

    Returns
    -------
    K_c : ndarray, shape (..., 6, 6)
        Maps a contact-frame twist [translation; rotation] to a wrench [f; m].

    """
    kn, kt, ktau = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (kn, kt, ktau)))
    Kc = np.zeros(kn.shape + (6, 6))
    if model == 'soft_finger':
        Kc[..., 0, 0] = kt
        Kc[..., 1, 1] = kt
    elif model == 'paper':
        Kc[..., 0, 0] = kt
    else:
        raise ValueError(f'model must be one of {MODELS}, got {model!r}')
    Kc[..., 2, 2] = kn
    Kc[..., 5, 5] = ktau
    return Kc


def grasp_stiffness(R_contacts: ArrayLike, p_contacts: ArrayLike,
                    Kc: ArrayLike) -> NDArray[np.float64]:
    """
    Grasp stiffness about the grasp-frame origin, ``K = sum_i Ad_i K_c,i Ad_i^T`` (eq. 19, A-31).

    Parameters
    ----------
    R_contacts : array-like, shape (..., F, 3, 3)
        Contact-frame orientations in the grasp frame (columns x, y, z).
    p_contacts : array-like, shape (..., F, 3)
        Contact points in the grasp frame, m.
    Kc : array-like, shape (..., F, 6, 6)
        Contact stiffness matrices in their contact frames.

    Returns
    -------
    K : ndarray, shape (..., 6, 6)
        Grasp stiffness, blocks N/m, N/rad, N and N*m/rad.

    """
    Ad = adjoint(np.asarray(R_contacts, dtype=float), np.asarray(p_contacts, dtype=float))
    return transform_stiffness(Ad, np.asarray(Kc, dtype=float)).sum(axis=-3)


def cross3(a: Sequence, b: Sequence) -> tuple:
    """Return ``a x b`` for 3-sequences of floats or of arrays (both hot paths)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


#: The 21 independent entries (i, j >= i) of a symmetric 6x6 matrix, row-major upper triangle.
UPPER = [(i, j) for i in range(6) for j in range(i, 6)]
#: Position in ``UPPER`` of each of the 36 entries of the full matrix, row-major.
_FULL_INDEX = [UPPER.index((min(i, j), max(i, j))) for i in range(6) for j in range(6)]
#: ``full_entries(terms)``: the 36 row-major entries of the full matrix from the 21 terms.
full_entries = itemgetter(*_FULL_INDEX)


def soft_finger_terms(kn, kt, ktau, p: Sequence, z: Sequence) -> tuple:
    """
    Upper triangle (``UPPER`` order) of one soft-finger contact's ``Ad K_c Ad^T`` (eq. 19, A-31).

    ``K_c = diag(kt, kt, kn, 0, 0, ktau)``: springs kt along x and y and kn along z through the
    contact point p, and ktau about z. As ``kt (x x^T + y y^T) = kt (I - z z^T)``, with
    ``d = kn - kt`` and ``q = p x z``:
    ``K_tt = kt I + d z z^T``, ``K_tr = -kt [p]x + d z q^T`` and
    ``K_rr = kt (|p|^2 I - p p^T) + d q q^T + ktau z z^T``.
    Floats (per-sample path) or arrays (batch path), with the same operations.
    """
    px, py, pz = p
    zx, zy, zz = z
    qx, qy, qz = cross3(p, z)
    d = kn - kt
    ax, ay, az = d * zx, d * zy, d * zz
    bx, by, bz = d * qx, d * qy, d * qz
    cx, cy, cz = kt * px, kt * py, kt * pz
    wx, wy, wz = ktau * zx, ktau * zy, ktau * zz
    pp = cx * px + cy * py + cz * pz
    return (kt + ax * zx, ax * zy, ax * zz, ax * qx, ax * qy + cz, ax * qz - cy,
            kt + ay * zy, ay * zz, ay * qx - cz, ay * qy, ay * qz + cx,
            kt + az * zz, az * qx + cy, az * qy - cx, az * qz,
            pp - cx * px + bx * qx + wx * zx, bx * qy - cx * py + wx * zy,
            bx * qz - cx * pz + wx * zz,
            pp - cy * py + by * qy + wy * zy, by * qz - cy * pz + wy * zz,
            pp - cz * pz + bz * qz + wz * zz)


def paper_terms(kn, kt, ktau, p: Sequence, x: Sequence, z: Sequence) -> tuple:
    """
    Upper triangle (``UPPER`` order) of one paper-model contact's ``Ad K_c Ad^T`` (eq. 19, 20).

    ``K_c = J diag(kn, kt, ktau) J^T``: a spring kt along x and kn along z through p, with unit
    screws ``g = [x; p x x]`` and ``h = [z; p x z]``, and ktau about z (screw ``[0; z]``):
    ``K = kt g g^T + kn h h^T + ktau [0; z][0; z]^T``. Floats or arrays, as above.
    """
    g = tuple(x) + cross3(p, x)
    h = tuple(z) + cross3(p, z)
    kg = [kt * v for v in g]
    kh = [kn * v for v in h]
    w = (ktau * z[0], ktau * z[1], ktau * z[2])
    return tuple(kg[i] * g[j] + kh[i] * h[j] + w[i - 3] * z[j - 3] if i >= 3
                 else kg[i] * g[j] + kh[i] * h[j] for i, j in UPPER)
