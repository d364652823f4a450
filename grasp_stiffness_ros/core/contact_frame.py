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
Contact frame from vectors, and Z-Y-Z angles by atan2 (paper eq. 13-18, corrected).

The contact frame ``R = [x y z]`` (columns, expressed in the sensor frame) has ``z`` along the
outward fingertip normal (pointing into the object) and ``x`` along the tangential force when it is
well defined. It is built from vectors, never from the paper's eq. (18) Euler angles, which lose
quadrants, are 0/0 at ``n_z = +-1`` and undefined at ``f_t = 0`` (docs/contact_mechanics.md §3):

1. ``z = n / |n|``;
2. ``x`` = the tangential force projected on the tangent plane, normalised, when that projection
   is longer than ``eps`` [N] and resolved above round-off (longer than ``64 ulp |f_t|``): a
   *well-defined* tangential direction; else the projection of
   ``previous_x`` (the last well-defined tangential direction, normalised) when it is longer than
   0.1; else the sensor axis least aligned with ``z`` (first one on ties), Gram-Schmidt;
3. ``y = z x x``; ``R`` is a proper rotation (``det R = +1``) for every finite non-zero normal.

An invalid normal (zero or not finite) gives an all-NaN ``R`` (any finite non-zero normal is
valid: it is scaled before normalising); a tangential force whose squared norm overflows counts as
undefined. Nothing
here raises for a float input. Projections are done twice (Gram-Schmidt, "twice is enough"), so
``x`` is orthogonal to ``z`` to round-off even for a force nearly along the normal.

Angles, when needed, are extracted by :func:`zyz_angles` with atan2 and rebuilt by
:func:`rotation_from_zyz` (``Rz(phi) Ry(psi) Rz(gamma)``, paper eq. 13 with the typo of its
middle factor fixed).
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

__all__ = [
    'contact_frame', 'contact_frames', 'zyz_angles', 'rotation_from_zyz', 'PREVIOUS_MIN_NORM',
    'GIMBAL_LOCK_EPS', 'TANGENT_EPS',
]

#: |f_t| (N) at or below which the tangential force leaves ``x`` to the fallbacks (the default
#: ``eps``; the pipeline's ``previous_x`` memory uses it too).
TANGENT_EPS = 1e-6
#: Minimum norm of the projected ``previous_x`` (unit vector) for it to be used as ``x``.
PREVIOUS_MIN_NORM = 0.1
#: ``sin(psi)`` below which :func:`zyz_angles` treats the frame as gimbal-locked (gamma = 0).
GIMBAL_LOCK_EPS = 1e-12

#: Tangential part shorter than this fraction of ``|f_t|`` is round-off (f_t along the normal).
_RESOLVED = 64.0 * 2.0 ** -52
_INF = math.inf
_NAN = math.nan
_NAN_R = ((_NAN, _NAN, _NAN), (_NAN, _NAN, _NAN), (_NAN, _NAN, _NAN))
_Rows = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def contact_frame(normal: Sequence[float], tangential_force: Sequence[float],
                  previous_x: Sequence[float] | None = None, eps: float = TANGENT_EPS) -> _Rows:
    """
    Contact frame ``R = [x y z]`` from the normal and the tangential force (paper eq. 13-17).

    Replaces the Euler-angle construction of paper eq. (13)-(18) (Bicchi, Salisbury & Brock 1993,
    IJRR 12(3) for the sensed contact) by the vector construction of docs/contact_mechanics.md
    section 3; see the module docstring for the exact rule. Pure Python floats (scalar path).

    Parameters
    ----------
    normal : sequence of float, shape (3,)
        Outward fingertip normal in the sensor frame (any non-zero length).
    tangential_force : sequence of float, shape (3,)
        Tangential force ``f_t`` in the sensor frame [N]; its component along the normal is
        removed.
    previous_x : sequence of float, shape (3,), optional
        Last well-defined tangential direction (sensor frame, normalised here), used when
        ``|f_t| <= eps``. Pass the last direction obtained from a force, not a previous fallback.
    eps : float, optional
        Threshold on the projected ``|f_t|`` [N] (absolute); default 1e-6.

    Returns
    -------
    tuple of tuple of float, shape (3, 3)
        Rows of ``R``; its columns are ``x``, ``y``, ``z`` in the sensor frame. All NaN when the
        normal is zero or not finite.

    """
    nx, ny, nz = normal
    nx = float(nx)
    ny = float(ny)
    nz = float(nz)
    # Scale by the largest component first: no under/overflow in the norm.
    nm = max(abs(nx), abs(ny), abs(nz))
    if not (0.0 < nm < _INF) or nx - nx + ny - ny + nz - nz != 0.0:
        return _NAN_R
    nx = nx / nm
    ny = ny / nm
    nz = nz / nm
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    zx = nx / nn
    zy = ny / nn
    zz = nz / nn
    tx, ty, tz = tangential_force
    tx = float(tx)
    ty = float(ty)
    tz = float(tz)
    tn = _RESOLVED * math.sqrt(tx * tx + ty * ty + tz * tz)
    d = tx * zx + ty * zy + tz * zz
    px = tx - d * zx
    py = ty - d * zy
    pz = tz - d * zz
    d = px * zx + py * zy + pz * zz  # second Gram-Schmidt pass ("twice is enough")
    px = px - d * zx
    py = py - d * zy
    pz = pz - d * zz
    pn = math.sqrt(px * px + py * py + pz * pz)
    if not (eps < pn < _INF and pn > tn):
        pn = 0.0
        if previous_x is not None:
            vx, vy, vz = previous_x
            vx = float(vx)
            vy = float(vy)
            vz = float(vz)
            vn = math.sqrt(vx * vx + vy * vy + vz * vz)
            if 0.0 < vn < _INF:
                vx = vx / vn
                vy = vy / vn
                vz = vz / vn
                d = vx * zx + vy * zy + vz * zz
                px = vx - d * zx
                py = vy - d * zy
                pz = vz - d * zz
                d = px * zx + py * zy + pz * zz
                px = px - d * zx
                py = py - d * zy
                pz = pz - d * zz
                pn = math.sqrt(px * px + py * py + pz * pz)
                if not (pn > PREVIOUS_MIN_NORM):
                    pn = 0.0
        if pn == 0.0:
            ax = abs(zx)
            ay = abs(zy)
            az = abs(zz)
            if ax <= ay and ax <= az:
                px = 1.0 - zx * zx
                py = 0.0 - zx * zy
                pz = 0.0 - zx * zz
            elif ay <= az:
                px = 0.0 - zy * zx
                py = 1.0 - zy * zy
                pz = 0.0 - zy * zz
            else:
                px = 0.0 - zz * zx
                py = 0.0 - zz * zy
                pz = 1.0 - zz * zz
            pn = math.sqrt(px * px + py * py + pz * pz)
    xx = px / pn
    xy = py / pn
    xz = pz / pn
    yx = zy * xz - zz * xy
    yy = zz * xx - zx * xz
    yz = zx * xy - zy * xx
    return ((xx, yx, zx), (xy, yy, zy), (xz, yz, zz))


def contact_frames(normals: Any, tangential_forces: Any, eps: float = TANGENT_EPS,
                   previous_x: Sequence[float] | None = None, *, return_last: bool = False
                   ) -> np.ndarray | tuple[np.ndarray, tuple[float, float, float] | None]:
    """
    Contact frames of N samples, vectorised (paper eq. 13-17, corrected).

    The same rule and the same floating-point operations as :func:`contact_frame` called
    sequentially, where ``previous_x`` of sample ``i`` is the last well-defined tangential
    direction among samples ``< i`` (forward fill, vectorised; docs/contact_mechanics.md §3,
    replacing the Euler angles of paper eq. 18; Bicchi, Salisbury & Brock 1993, IJRR 12(3) for
    the sensed contact).

    Parameters
    ----------
    normals : array_like, shape (N, 3)
        Outward fingertip normals in the sensor frame.
    tangential_forces : array_like, shape (N, 3)
        Tangential forces in the sensor frame [N].
    eps : float, optional
        Threshold on the projected ``|f_t|`` [N]; default 1e-6.
    previous_x : sequence of float, shape (3,), optional
        Tangential direction known before sample 0 (e.g. from a previous chunk).
    return_last : bool, optional
        Also return the last well-defined tangential direction (the ``previous_x`` a following
        chunk needs to continue exactly as one call would), or ``previous_x`` if there is none.

    Returns
    -------
    numpy.ndarray, shape (N, 3, 3)
        ``R[i]`` with columns ``x``, ``y``, ``z``; NaN rows for invalid normals. With
        ``return_last``, the tuple ``(R, last_x)``.

    Raises
    ------
    ValueError
        If the inputs are not both of shape (N, 3).

    """
    n_all = np.asarray(normals, dtype=float)
    t_all = np.asarray(tangential_forces, dtype=float)
    if n_all.ndim != 2 or n_all.shape[1] != 3 or n_all.shape != t_all.shape:
        raise ValueError('normals and tangential_forces must both have shape (N, 3) '
                         f'(got {n_all.shape} and {t_all.shape})')
    count = n_all.shape[0]
    v0 = None
    if previous_x is not None:
        v0 = np.asarray(previous_x, dtype=float)
        if v0.shape != (3,):
            raise ValueError(f'previous_x: expected shape (3,) (got {v0.shape})')
        v0 = tuple(float(v) for v in v0)
    with np.errstate(all='ignore'):
        nx, ny, nz = np.ascontiguousarray(n_all.T)
        nm = np.maximum(np.maximum(np.abs(nx), np.abs(ny)), np.abs(nz))
        valid = (nm > 0.0) & (nm < _INF)
        nx = nx / nm
        ny = ny / nm
        nz = nz / nm
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        zx = nx / nn
        zy = ny / nn
        zz = nz / nn
        tx, ty, tz = np.ascontiguousarray(t_all.T)
        tn = _RESOLVED * np.sqrt(tx * tx + ty * ty + tz * tz)
        d = tx * zx + ty * zy + tz * zz
        px = tx - d * zx
        py = ty - d * zy
        pz = tz - d * zz
        d = px * zx + py * zy + pz * zz
        px = px - d * zx
        py = py - d * zy
        pz = pz - d * zz
        pn = np.sqrt(px * px + py * py + pz * pz)
        defined = valid & (pn > eps) & (pn < _INF) & (pn > tn)
        px = px / pn
        py = py / pn
        pz = pz / pn

        xx, xy, xz = px, py, pz
        # The other valid samples fall back on the memory or on a sensor axis.
        fallback = np.flatnonzero(valid & ~defined)
        if fallback.size:
            xx, xy, xz = px.copy(), py.copy(), pz.copy()
            # Forward fill of the last well-defined direction strictly before each sample.
            last = np.maximum.accumulate(np.where(defined, np.arange(count), -1))
            prev = np.where(fallback > 0, last[fallback - 1], -1)
            has_prev = prev >= 0
            vx = px[prev]
            vy = py[prev]
            vz = pz[prev]
            if v0 is not None:
                vx[~has_prev], vy[~has_prev], vz[~has_prev] = v0
                has_prev[:] = True
            fx, fy, fz = zx[fallback], zy[fallback], zz[fallback]
            vn = np.sqrt(vx * vx + vy * vy + vz * vz)
            has_prev &= (vn > 0.0) & (vn < _INF)
            vx = vx / vn
            vy = vy / vn
            vz = vz / vn
            d = vx * fx + vy * fy + vz * fz
            qx = vx - d * fx
            qy = vy - d * fy
            qz = vz - d * fz
            d = qx * fx + qy * fy + qz * fz
            qx = qx - d * fx
            qy = qy - d * fy
            qz = qz - d * fz
            qn = np.sqrt(qx * qx + qy * qy + qz * qz)
            use_prev = has_prev & (qn > PREVIOUS_MIN_NORM)

            ax = np.abs(fx)
            ay = np.abs(fy)
            az = np.abs(fz)
            kx = (ax <= ay) & (ax <= az)
            ky = ~kx & (ay <= az)
            zk = np.where(kx, fx, np.where(ky, fy, fz))
            ex = np.where(kx, 1.0, 0.0)
            ey = np.where(ky, 1.0, 0.0)
            ez = np.where(~kx & ~ky, 1.0, 0.0)
            ax = ex - zk * fx
            ay = ey - zk * fy
            az = ez - zk * fz
            an = np.sqrt(ax * ax + ay * ay + az * az)
            xx[fallback] = np.where(use_prev, qx / qn, ax / an)
            xy[fallback] = np.where(use_prev, qy / qn, ay / an)
            xz[fallback] = np.where(use_prev, qz / qn, az / an)
        yx = zy * xz - zz * xy
        yy = zz * xx - zx * xz
        yz = zx * xy - zy * xx
        frames = np.empty((count, 3, 3))
        frames[:, 0, 0], frames[:, 1, 0], frames[:, 2, 0] = xx, xy, xz
        frames[:, 0, 1], frames[:, 1, 1], frames[:, 2, 1] = yx, yy, yz
        frames[:, 0, 2], frames[:, 1, 2], frames[:, 2, 2] = zx, zy, zz
        frames[~valid] = _NAN
    if not return_last:
        return frames
    i = np.flatnonzero(defined)
    if not i.size:
        return frames, previous_x
    i = i[-1]
    return frames, (float(px[i]), float(py[i]), float(pz[i]))


def _zyz_scalar(r: Sequence[Sequence[float]]) -> tuple[float, float, float]:
    """
    Z-Y-Z angles of one rotation matrix (pure Python).

    Parameters
    ----------
    r : sequence of sequence of float, shape (3, 3)
        Rotation matrix rows.

    Returns
    -------
    tuple of float
        ``(phi, psi, gamma)`` [rad].

    """
    r00, r01, r02 = (float(v) for v in r[0])
    r10, r11, r12 = (float(v) for v in r[1])
    r22 = float(r[2][2])
    s = math.hypot(r02, r12)
    psi = math.atan2(s, r22)
    if r22 >= 0.0:
        half = math.atan2(r10 - r01, r00 + r11)  # phi + gamma
    else:
        half = math.atan2(-(r10 + r01), r11 - r00)  # phi - gamma
    if not (s > GIMBAL_LOCK_EPS):
        return half, psi, 0.0
    phi = math.atan2(r12, r02)
    gamma = half - phi if r22 >= 0.0 else phi - half
    if gamma > math.pi:
        gamma -= 2.0 * math.pi
    elif gamma <= -math.pi:
        gamma += 2.0 * math.pi
    return phi, psi, gamma


def zyz_angles(rotation: Any) -> tuple[Any, Any, Any]:
    """
    Intrinsic Z-Y-Z Euler angles of ``R = Rz(phi) Ry(psi) Rz(gamma)`` by atan2 (paper eq. 16-18).

    docs/contact_mechanics.md §3 replaces the paper's eq. (18) (acos/atan, which lose the
    quadrant and are 0/0 at ``n_z = +-1``; Bicchi, Salisbury & Brock 1993, IJRR 12(3) for the
    sensed normal) by ``phi = atan2(R12, R02)``, ``psi = atan2(sqrt(R02^2 + R12^2), R22)`` and
    ``gamma = atan2(R21, -R20)`` (0-based indices). ``gamma`` is evaluated as the equal angle
    ``(phi + gamma) - phi`` with ``phi + gamma = atan2(R10 - R01, R00 + R11)`` (or from
    ``phi - gamma = atan2(-(R10 + R01), R11 - R00)`` when ``R22 < 0``), which stays exact near the
    gimbal lock. At the lock (``sin psi <= GIMBAL_LOCK_EPS``) ``gamma = 0`` and ``phi`` takes the
    whole in-plane angle (rebuild error <= ~2 GIMBAL_LOCK_EPS). Never NaN for a finite matrix.

    Parameters
    ----------
    rotation : array_like, shape (3, 3) or (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    tuple
        ``(phi, psi, gamma)`` [rad]: floats for one matrix, arrays of shape (...) otherwise;
        ``phi, gamma`` in ``(-pi, pi]``, ``psi`` in ``[0, pi]``.

    """
    if isinstance(rotation, (tuple, list)) and len(rotation) == 3 and all(
            isinstance(row, (tuple, list)) and len(row) == 3 for row in rotation):
        return _zyz_scalar(rotation)
    r = np.asarray(rotation, dtype=float)
    if r.shape[-2:] != (3, 3):
        raise ValueError(f'rotation: expected shape (..., 3, 3) (got {r.shape})')
    if r.ndim == 2:
        return _zyz_scalar(r.tolist())
    with np.errstate(all='ignore'):
        s = np.hypot(r[..., 0, 2], r[..., 1, 2])
        psi = np.arctan2(s, r[..., 2, 2])
        upper = r[..., 2, 2] >= 0.0
        r00, r01, r10, r11 = r[..., 0, 0], r[..., 0, 1], r[..., 1, 0], r[..., 1, 1]
        half = np.where(upper, np.arctan2(r10 - r01, r00 + r11),
                        np.arctan2(-(r10 + r01), r11 - r00))
        locked = ~(s > GIMBAL_LOCK_EPS)
        phi = np.arctan2(r[..., 1, 2], r[..., 0, 2])
        gamma = np.where(upper, half - phi, phi - half)
        gamma = np.where(gamma > np.pi, gamma - 2.0 * np.pi, gamma)
        gamma = np.where(gamma <= -np.pi, gamma + 2.0 * np.pi, gamma)
        phi = np.where(locked, half, phi)
        gamma = np.where(locked, 0.0, gamma)
    return phi, psi, gamma


def rotation_from_zyz(phi: Any, psi: Any, gamma: Any) -> np.ndarray:
    """
    Rotation ``Rz(phi) Ry(psi) Rz(gamma)`` (paper eq. 13, middle factor corrected to use psi).

    Paper eq. (13) prints ``c phi, s phi`` in the middle ``Ry`` factor; the Z-Y-Z composition it
    defines (for the contact frame of Bicchi, Salisbury & Brock 1993, IJRR 12(3)) uses ``psi``.

    Parameters
    ----------
    phi, psi, gamma : float or array_like, broadcastable shapes (...)
        Intrinsic Z-Y-Z angles [rad].

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        Rotation matrices.

    """
    phi, psi, gamma = np.broadcast_arrays(np.asarray(phi, dtype=float),
                                          np.asarray(psi, dtype=float),
                                          np.asarray(gamma, dtype=float))
    c1, s1 = np.cos(phi), np.sin(phi)
    c2, s2 = np.cos(psi), np.sin(psi)
    c3, s3 = np.cos(gamma), np.sin(gamma)
    r = np.empty(phi.shape + (3, 3))
    r[..., 0, 0] = c1 * c2 * c3 - s1 * s3
    r[..., 0, 1] = -c1 * c2 * s3 - s1 * c3
    r[..., 0, 2] = c1 * s2
    r[..., 1, 0] = s1 * c2 * c3 + c1 * s3
    r[..., 1, 1] = -s1 * c2 * s3 + c1 * c3
    r[..., 1, 2] = s1 * s2
    r[..., 2, 0] = -s2 * c3
    r[..., 2, 1] = s2 * s3
    r[..., 2, 2] = c2
    return r
