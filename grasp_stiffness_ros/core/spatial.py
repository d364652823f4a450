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
Rigid-body spatial algebra: skew matrices, wrench adjoints, stiffness transforms, quaternions.

Conventions (see :mod:`grasp_stiffness_ros.core.conventions`): SI units, wrench ``[f; m]``
(force first), twist ``[translation; rotation]``, quaternions in ROS order ``(x, y, z, w)``.

For a frame B whose pose in frame A is ``(R, p)`` (``R`` rotates B-coordinates into
A-coordinates, ``p`` is B's origin in A), the wrench adjoint of paper eq. (10)

``Ad = [[R, 0], [[p]x R, R]]``

maps a wrench given in B (moment about B's origin) to A (moment about A's origin):
``w_A = Ad w_B``. Twists go the other way, ``T_B = Ad^T T_A``, so that the power ``w^T T`` is
frame independent, and a stiffness ``K_B`` (twist -> wrench) becomes ``K_A = Ad K_B Ad^T``
(paper eq. A-14, A-31). The identities ``Ad^T DELTA Ad = DELTA`` and ``Ad = DELTA Ad^-T DELTA``
hold; the paper's eq. (A-5) ``Ad = DELTA Ad^-1 DELTA`` does not (docs/contact_mechanics.md §0,
§4.1).

Note that the same block matrix is the *twist* adjoint of Modern Robotics in ``(omega, v)``
order; never mix libraries without re-deriving (docs/contact_mechanics.md §6, pitfall 17).
"""
from __future__ import annotations

import numpy as np

__all__ = [
    'DELTA',
    'adjoint',
    'adjoint_inverse',
    'is_rotation',
    'quaternion_from_rotation',
    'rotation_from_quaternion',
    'skew',
    'transform_stiffness',
]


def _delta() -> np.ndarray:
    d = np.zeros((6, 6))
    d[:3, 3:] = np.eye(3)
    d[3:, :3] = np.eye(3)
    d.setflags(write=False)
    return d


#: The 6x6 block swap ``[[0, I3], [I3, 0]]`` (paper eq. A-3); ``DELTA @ DELTA = I6`` (the paper's
#: eq. A-4 misprints it as I3). Read-only.
DELTA: np.ndarray = _delta()


def _as_vectors(v, n: int, name: str) -> np.ndarray:
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise ValueError(f'{name} must have shape [..., {n}] (got shape {arr.shape})')
    return arr


def _as_matrices(m, n: int, name: str) -> np.ndarray:
    arr = np.asarray(m, dtype=float)
    if arr.ndim < 2 or arr.shape[-2:] != (n, n):
        raise ValueError(f'{name} must have shape [..., {n}, {n}] (got shape {arr.shape})')
    return arr


def skew(v) -> np.ndarray:
    """
    Return the cross-product (skew-symmetric) matrix ``[v]x`` with ``[v]x w = v x w``.

    Parameters
    ----------
    v : array_like, shape [..., 3]
        Vector(s), any unit (the result carries the unit of ``v``).

    Returns
    -------
    numpy.ndarray, shape [..., 3, 3]
        ``[[0, -vz, vy], [vz, 0, -vx], [-vy, vx, 0]]`` for every leading index.

    Raises
    ------
    ValueError
        If the last axis of ``v`` is not of length 3 (the message names the shape).

    """
    v = _as_vectors(v, 3, 'v')
    out = np.zeros(v.shape + (3,))
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    out[..., 0, 1] = -z
    out[..., 0, 2] = y
    out[..., 1, 0] = z
    out[..., 1, 2] = -x
    out[..., 2, 0] = -y
    out[..., 2, 1] = x
    return out


def adjoint(R, p) -> np.ndarray:
    """
    Return the wrench adjoint ``Ad = [[R, 0], [[p]x R, R]]`` (paper eq. 10).

    ``Ad`` maps a wrench ``[f; m]`` given in frame B (moment about B's origin) to frame A
    (moment about A's origin), where ``(R, p)`` is the pose of B in A: ``f_A = R f_B`` and
    ``m_A = R m_B + p x (R f_B)``. Leading batch dimensions of ``R`` and ``p`` broadcast.

    Parameters
    ----------
    R : array_like, shape [..., 3, 3]
        Rotation of B in A (dimensionless): ``x_A = R x_B + p``.
    p : array_like, shape [..., 3]
        Origin of B expressed in A, in m.

    Returns
    -------
    numpy.ndarray, shape [..., 6, 6]
        The adjoint; the lower-left block carries the unit m.

    Raises
    ------
    ValueError
        For a wrongly shaped ``R`` or ``p`` (the message names the shape).

    """
    R = _as_matrices(R, 3, 'R')
    p = _as_vectors(p, 3, 'p')
    batch = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    out = np.zeros(batch + (6, 6))
    out[..., :3, :3] = R
    out[..., 3:, 3:] = R
    out[..., 3:, :3] = skew(p) @ R
    return out


def adjoint_inverse(R, p) -> np.ndarray:
    """
    Return ``Ad(R, p)^-1 = [[R^T, 0], [-R^T [p]x, R^T]]`` (paper eq. 10 for the inverse pose).

    This is the adjoint of the pose of A in B, ``(R^T, -R^T p)``: it maps a wrench given in A to
    frame B. ``R`` must be a rotation (``R^-1 = R^T`` is used). Batch dimensions broadcast.

    Parameters
    ----------
    R : array_like, shape [..., 3, 3]
        Rotation of B in A (dimensionless).
    p : array_like, shape [..., 3]
        Origin of B expressed in A, in m.

    Returns
    -------
    numpy.ndarray, shape [..., 6, 6]
        The inverse adjoint; the lower-left block carries the unit m.

    Raises
    ------
    ValueError
        For a wrongly shaped ``R`` or ``p`` (the message names the shape).

    """
    R = _as_matrices(R, 3, 'R')
    p = _as_vectors(p, 3, 'p')
    batch = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    Rt = np.swapaxes(R, -1, -2)
    out = np.zeros(batch + (6, 6))
    out[..., :3, :3] = Rt
    out[..., 3:, 3:] = Rt
    out[..., 3:, :3] = -(Rt @ skew(p))
    return out


def transform_stiffness(Ad, K) -> np.ndarray:
    """
    Transform a stiffness matrix between frames: ``K_A = Ad K_B Ad^T`` (paper eq. A-14).

    With ``T_B = Ad^T T_A`` and ``w_A = Ad w_B`` a stiffness ``w_B = K_B T_B`` becomes
    ``w_A = Ad K_B Ad^T T_A``. Leading batch dimensions of ``Ad`` and ``K`` broadcast.

    Parameters
    ----------
    Ad : array_like, shape [..., 6, 6]
        Wrench adjoint from B to A (see :func:`adjoint`).
    K : array_like, shape [..., 6, 6]
        Stiffness in B, mapping a twist ``[translation (m); rotation (rad)]`` to a wrench
        ``[f (N); m (N m)]``: blocks in N/m, N/rad, N and N m/rad.

    Returns
    -------
    numpy.ndarray, shape [..., 6, 6]
        Stiffness in A, same units.

    Raises
    ------
    ValueError
        If either argument is not [..., 6, 6] (the message names the shape).

    """
    Ad = _as_matrices(Ad, 6, 'Ad')
    K = _as_matrices(K, 6, 'K')
    return Ad @ K @ np.swapaxes(Ad, -1, -2)


def rotation_from_quaternion(q) -> np.ndarray:
    """
    Return the rotation matrix of a quaternion given in ROS order ``(x, y, z, w)``.

    The quaternion is normalised first, so any non-zero multiple gives the same rotation
    (Hamilton convention, active rotation: ``R v`` rotates ``v``).

    Parameters
    ----------
    q : array_like, shape [..., 4]
        Quaternion(s) ``(x, y, z, w)``, dimensionless, finite and non-zero.

    Returns
    -------
    numpy.ndarray, shape [..., 3, 3]
        Proper rotation matrices.

    Raises
    ------
    ValueError
        If the last axis is not of length 4 (the message names the shape), or a quaternion is
        zero or not finite.

    """
    arr = np.asarray(q, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 4:
        raise ValueError('quaternion must have shape [..., 4] in ROS order (x, y, z, w) '
                         f'(got shape {arr.shape})')
    n2 = np.sum(arr * arr, axis=-1)
    if not np.all(np.isfinite(n2) & (n2 > 0.0)):
        bad = np.argwhere(~(np.isfinite(n2) & (n2 > 0.0)))
        if arr.ndim > 1:
            where = f'entry {tuple(int(i) for i in bad[0])} of a batch of shape {arr.shape}'
        else:
            where = str(arr.tolist())
        raise ValueError(f'quaternion must be finite and non-zero (got {where})')
    s = 2.0 / n2
    x, y, z, w = arr[..., 0], arr[..., 1], arr[..., 2], arr[..., 3]
    out = np.empty(arr.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1.0 - s * (y * y + z * z)
    out[..., 0, 1] = s * (x * y - z * w)
    out[..., 0, 2] = s * (x * z + y * w)
    out[..., 1, 0] = s * (x * y + z * w)
    out[..., 1, 1] = 1.0 - s * (x * x + z * z)
    out[..., 1, 2] = s * (y * z - x * w)
    out[..., 2, 0] = s * (x * z - y * w)
    out[..., 2, 1] = s * (y * z + x * w)
    out[..., 2, 2] = 1.0 - s * (x * x + y * y)
    return out


def quaternion_from_rotation(R) -> np.ndarray:
    """
    Return the unit quaternion ``(x, y, z, w)`` (ROS order) of a rotation matrix.

    Shepperd's method: the largest of ``w, |x|, |y|, |z|`` is taken from the diagonal, the others
    from off-diagonal sums, so the result is accurate for every rotation (also 180 degrees).
    The sign is canonical: ``w >= 0``.

    Parameters
    ----------
    R : array_like, shape [..., 3, 3]
        Rotation matrices (dimensionless). A matrix that is not exactly orthonormal gives the
        quaternion of a nearby rotation; check with :func:`is_rotation` first.

    Returns
    -------
    numpy.ndarray, shape [..., 4]
        Unit quaternions ``(x, y, z, w)`` with ``w >= 0``.

    Raises
    ------
    ValueError
        If ``R`` is not [..., 3, 3] (the message names the shape).

    """
    R = _as_matrices(R, 3, 'R')
    r00, r01, r02 = R[..., 0, 0], R[..., 0, 1], R[..., 0, 2]
    r10, r11, r12 = R[..., 1, 0], R[..., 1, 1], R[..., 1, 2]
    r20, r21, r22 = R[..., 2, 0], R[..., 2, 1], R[..., 2, 2]
    trace = r00 + r11 + r22
    # Candidates (rows: x-, y-, z-, w-dominant), each scaled by 4 * (dominant component).
    cand = np.stack([
        np.stack([1.0 + r00 - r11 - r22, r01 + r10, r02 + r20, r21 - r12], axis=-1),
        np.stack([r01 + r10, 1.0 - r00 + r11 - r22, r12 + r21, r02 - r20], axis=-1),
        np.stack([r02 + r20, r12 + r21, 1.0 - r00 - r11 + r22, r10 - r01], axis=-1),
        np.stack([r21 - r12, r02 - r20, r10 - r01, 1.0 + trace], axis=-1),
    ], axis=-2)
    pick = np.argmax(np.stack([r00, r11, r22, trace], axis=-1), axis=-1)
    q = np.take_along_axis(cand, pick[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0.0, -q, q)


def is_rotation(R, tol: float = 1e-6):
    """
    Tell whether ``R`` is a proper rotation: ``R^T R = I`` and ``det R = +1`` within ``tol``.

    Parameters
    ----------
    R : array_like, shape [..., 3, 3]
        Candidate matrices (dimensionless).
    tol : float, optional
        Largest accepted absolute deviation of any entry of ``R^T R - I`` and of ``det R - 1``
        (dimensionless, default 1e-6).

    Returns
    -------
    bool or numpy.ndarray of bool, shape [...]
        A Python ``bool`` for a single matrix, else one flag per matrix. Non-finite entries give
        ``False``.

    Raises
    ------
    ValueError
        If ``R`` is not [..., 3, 3] (the message names the shape).

    """
    R = _as_matrices(R, 3, 'R')
    finite = np.all(np.isfinite(R), axis=(-2, -1))
    Rf = np.where(finite[..., None, None], R, 0.0)
    gram = np.swapaxes(Rf, -1, -2) @ Rf - np.eye(3)
    ok = (finite
          & (np.max(np.abs(gram), axis=(-2, -1)) <= tol)
          & (np.abs(np.linalg.det(Rf) - 1.0) <= tol))
    if ok.ndim == 0:
        return bool(ok)
    return ok
