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
Ellipsoidal fingertip geometry in the sensor frame.

The fingertip surface is the ellipsoid ``S(x) = (x - o)^T A^2 (x - o) - 1 = 0`` with centre ``o``
and ``A = diag(1/r_x, 1/r_y, 1/r_z)``: semi-axes ``r`` along the sensor axes (a sphere has equal
radii). This is the quadric of paper eq. (7)-(8), ``x^T A^T A x = R^2`` with semi-axes
``R alpha, R beta, R gamma`` (Bicchi, Salisbury & Brock 1993, IJRR 12(3)), written with the scale
factor ``R`` folded into ``A``. Everything is in SI units (m) and ROS-free.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

__all__ = ['Fingertip']


def _vector3(value: Any, name: str) -> tuple[float, float, float]:
    """
    Validate a finite 3-vector.

    Parameters
    ----------
    value : array_like, shape (3,)
        Candidate vector.
    name : str
        Field name used in the error message.

    Returns
    -------
    tuple of float
        The three components as Python floats.

    Raises
    ------
    ValueError
        If ``value`` is not three finite numbers.

    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{name}: expected three numbers (got {value!r})') from exc
    if arr.shape != (3,):
        raise ValueError(f'{name}: expected shape (3,) (got {arr.shape})')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name}: every component must be finite (got {arr.tolist()})')
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass(frozen=True)
class Fingertip:
    """
    Ellipsoidal fingertip, axis-aligned in the sensor frame.

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre ``o`` of the ellipsoid in the sensor frame [m].
    radii : array_like, shape (3,)
        Semi-axes ``(r_x, r_y, r_z)`` along the sensor x, y, z axes [m]; all finite and > 0.
        Equal radii give a sphere.

    Raises
    ------
    ValueError
        If ``center`` is not three finite numbers or a radius is not finite and > 0.

    Notes
    -----
    Both fields are stored as tuples of three Python floats (hashable, immutable); use
    :attr:`center_array` / :attr:`radii_array` for read-only numpy views. The surface is the
    quadric of paper eq. (7)-(8) (Bicchi, Salisbury & Brock 1993, IJRR 12(3)).

    """

    center: tuple[float, float, float]
    radii: tuple[float, float, float]

    def __post_init__(self) -> None:
        """
        Validate and normalise the fields; cache the scalars of the contact-sensing fast path.

        Raises
        ------
        ValueError
            On a non-finite centre or a radius that is not finite and > 0.

        """
        center = _vector3(self.center, 'center')
        radii = _vector3(self.radii, 'radii')
        if not all(r > 0.0 for r in radii):
            raise ValueError(f'radii: every radius must be > 0 (got {list(radii)})')
        object.__setattr__(self, 'center', center)
        object.__setattr__(self, 'radii', radii)
        for name, value in (('_center_array', center), ('_radii_array', radii)):
            arr = np.array(value, dtype=float)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        ox, oy, oz = center
        a, b, c = radii
        # Cached scalars for grasp_stiffness_ros.core.contact_sensing (pure-Python fast path).
        object.__setattr__(self, '_scalars', (
            ox, oy, oz, a, b, c, b * c, a * c, a * b, 1.0 / a, 1.0 / b, 1.0 / c,
            max(radii), math.sqrt(ox * ox + oy * oy + oz * oz),
        ))

    @classmethod
    def sphere(cls, center: Any, radius: float) -> Fingertip:
        """
        Build a spherical fingertip.

        Parameters
        ----------
        center : array_like, shape (3,)
            Centre of the sphere in the sensor frame [m].
        radius : float
            Radius [m], finite and > 0.

        Returns
        -------
        Fingertip
            The sphere as an ellipsoid with three equal semi-axes.

        """
        r = float(radius)
        return cls(center, (r, r, r))

    @property
    def center_array(self) -> np.ndarray:
        """
        Centre as a read-only array.

        Returns
        -------
        numpy.ndarray, shape (3,)
            Centre ``o`` in the sensor frame [m].

        """
        return self._center_array

    @property
    def radii_array(self) -> np.ndarray:
        """
        Semi-axes as a read-only array.

        Returns
        -------
        numpy.ndarray, shape (3,)
            Semi-axes along the sensor axes [m].

        """
        return self._radii_array

    @property
    def is_sphere(self) -> bool:
        """
        Whether the three semi-axes are equal.

        Returns
        -------
        bool
            True for a sphere.

        """
        return self.radii[0] == self.radii[1] == self.radii[2]

    @property
    def size(self) -> float:
        """
        Largest semi-axis, the length scale of the fingertip.

        Returns
        -------
        float
            ``max(radii)`` [m].

        """
        return max(self.radii)

    def surface_value(self, x: Any) -> np.ndarray | float:
        """
        Evaluate the implicit surface function (paper eq. 2, 7).

        ``S(x) = (x - o)^T A^2 (x - o) - 1`` with ``A = diag(1/radii)`` (Bicchi, Salisbury &
        Brock 1993, IJRR 12(3)): negative inside, zero on the surface, positive outside.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m].

        Returns
        -------
        numpy.ndarray, shape (...) or float
            ``S(x)`` (dimensionless).

        """
        u = (np.asarray(x, dtype=float) - self.center_array) / self.radii_array
        return np.sum(u * u, axis=-1) - 1.0

    def outward_normal(self, x: Any) -> np.ndarray:
        """
        Outward unit normal ``grad S / |grad S|`` (paper eq. 3).

        ``grad S(x) = 2 A^2 (x - o)`` (Bicchi, Salisbury & Brock 1993, IJRR 12(3)). For a point
        off the surface this is the normal of the level set of ``S`` through it (the same as at
        its radial projection onto the surface).

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m]; the centre itself has no normal (NaN).

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Unit outward normals (dimensionless).

        """
        g = (np.asarray(x, dtype=float) - self.center_array) / self.radii_array ** 2
        with np.errstate(invalid='ignore', divide='ignore'):
            return g / np.linalg.norm(g, axis=-1, keepdims=True)

    def _on_surface(self, x: Any) -> np.ndarray:
        """
        Radially project points onto the surface and return them relative to the centre.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m].

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            ``d = (x - o) / sqrt(S(x) + 1)``, with ``d^T A^2 d = 1`` [m].

        """
        d = np.asarray(x, dtype=float) - self.center_array
        u = d / self.radii_array
        with np.errstate(invalid='ignore', divide='ignore'):
            return d / np.sqrt(np.sum(u * u, axis=-1, keepdims=True))

    def gaussian_curvature(self, x: Any) -> np.ndarray | float:
        """
        Gaussian curvature of the ellipsoid at a surface point.

        Closed form for ``x^2/a^2 + y^2/b^2 + z^2/c^2 = 1`` about the centre:
        ``K_G = 1 / (a^2 b^2 c^2 (x^2/a^4 + y^2/b^4 + z^2/c^4)^2)``; for the fingertip quadric of
        paper eq. (7)-(8) (Bicchi, Salisbury & Brock 1993, IJRR 12(3)). A point off the surface
        is first projected radially (along the ray from the centre) onto it.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m].

        Returns
        -------
        numpy.ndarray, shape (...) or float
            Gaussian curvature ``1/(R_1 R_2)`` [1/m^2].

        """
        d = self._on_surface(x)
        r = self.radii_array
        q = np.sum(d * d / r ** 4, axis=-1)
        return 1.0 / (float(np.prod(r)) ** 2 * q * q)

    def principal_radii_of_curvature(self, x: Any) -> np.ndarray:
        """
        Both principal radii of curvature at a surface point.

        The shape operator of the implicit surface is ``P H P / |grad S|`` with ``H = 2 A^2``,
        ``grad S = 2 A^2 d`` and ``P = I - n n^T``; its two non-zero eigenvalues are the principal
        curvatures (surface of paper eq. 7-8, Bicchi, Salisbury & Brock 1993, IJRR 12(3)).
        A point off the surface is first projected radially onto it.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Principal radii ``(R_min, R_max)`` in ascending order [m].

        """
        d = self._on_surface(x)
        w = 1.0 / self.radii_array ** 2
        g = d * w
        gn = np.linalg.norm(g, axis=-1)
        n = g / gn[..., None]
        proj = np.eye(3) - n[..., :, None] * n[..., None, :]
        shape_op = proj @ (w[:, None] * proj) / gn[..., None, None]
        kappa = np.linalg.eigvalsh(shape_op)[..., 1:]
        return (1.0 / kappa)[..., ::-1]

    def principal_frame(self, x: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return both principal radii and the direction of the larger one at surface points.

        Second fundamental form of the implicit quadric (surface of paper eq. 7-8, Bicchi,
        Salisbury & Brock 1993, IJRR 12(3); do Carmo 1976 §3.2): in an orthonormal tangent basis
        ``(t1, t2)`` of the normal ``n = W d / |W d|`` (``W = diag(1/r^2)``, ``d`` the point
        relative to the centre, radially projected onto the surface), the shape operator is
        ``m_ij = t_i^T W t_j / |W d|``; its eigenvalues are the principal curvatures
        ``k_min <= k_max`` (closed form of the symmetric 2x2), and the eigenvector of ``k_min``
        is the *flatter* principal direction, where an elliptical Hertz contact has its
        semi-major axis (docs/contact_mechanics.md §1.9). At an umbilic (a sphere) every
        tangent direction is principal; the one returned is then arbitrary but tangent.
        :meth:`principal_frame_float` is the same for one point in Python floats.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m].

        Returns
        -------
        R_major : numpy.ndarray, shape (...)
            ``1 / k_min``, the larger principal radius [m].
        R_minor : numpy.ndarray, shape (...)
            ``1 / k_max``, the smaller principal radius [m].
        direction : numpy.ndarray, shape (..., 3)
            Unit tangent along the principal direction of ``R_major`` (sign arbitrary).

        """
        d = self._on_surface(x)
        w = 1.0 / self.radii_array ** 2
        with np.errstate(invalid='ignore', divide='ignore'):
            g = d * w
            gn = np.sqrt(np.sum(g * g, axis=-1))
            nx, ny, nz = np.moveaxis(g / gn[..., None], -1, 0)
            zlike = np.abs(nz) >= 0.9
            s1 = np.sqrt(np.where(zlike, ny * ny + nz * nz, nx * nx + ny * ny))
            # t1 = n x e_z (or n x e_x near the z axis), normalised; t2 = n x t1.
            t1 = np.stack([np.where(zlike, 0.0, ny), np.where(zlike, nz, -nx),
                           np.where(zlike, -ny, 0.0)], axis=-1) / s1[..., None]
            n = np.stack([nx, ny, nz], axis=-1)
            t2 = np.cross(n, t1)
            m11 = np.sum(w * t1 * t1, axis=-1) / gn
            m12 = np.sum(w * t1 * t2, axis=-1) / gn
            m22 = np.sum(w * t2 * t2, axis=-1) / gn
            p = 0.5 * (m11 + m22)
            q = 0.5 * (m11 - m22)
            r = np.hypot(q, m12)
            theta = 0.5 * np.arctan2(m12, q)  # direction of k_max in (t1, t2)
            direction = (-np.sin(theta))[..., None] * t1 + np.cos(theta)[..., None] * t2
            return 1.0 / (p - r), 1.0 / (p + r), direction

    def principal_frame_float(self, x: Any) -> tuple[float, float, tuple[float, float, float]]:
        """
        Return :meth:`principal_frame` for one point, in Python floats (per-sample path).

        Same formulas, same operations (the numbers agree to round-off).

        Parameters
        ----------
        x : sequence of 3 float
            Point in the sensor frame [m].

        Returns
        -------
        tuple
            ``(R_major m, R_minor m, (dx, dy, dz))``.

        """
        ox, oy, oz = self._scalars[:3]
        ia, ib, ic = self._scalars[9:12]
        wx, wy, wz = ia * ia, ib * ib, ic * ic
        dx, dy, dz = x[0] - ox, x[1] - oy, x[2] - oz
        s = math.sqrt((dx * ia) ** 2 + (dy * ib) ** 2 + (dz * ic) ** 2)
        dx, dy, dz = dx / s, dy / s, dz / s
        gx, gy, gz = dx * wx, dy * wy, dz * wz
        gn = math.sqrt(gx * gx + gy * gy + gz * gz)
        nx, ny, nz = gx / gn, gy / gn, gz / gn
        if abs(nz) >= 0.9:
            s1 = math.sqrt(ny * ny + nz * nz)
            t1 = (0.0, nz / s1, -ny / s1)
        else:
            s1 = math.sqrt(nx * nx + ny * ny)
            t1 = (ny / s1, -nx / s1, 0.0)
        t2 = (ny * t1[2] - nz * t1[1], nz * t1[0] - nx * t1[2], nx * t1[1] - ny * t1[0])
        m11 = (wx * t1[0] * t1[0] + wy * t1[1] * t1[1] + wz * t1[2] * t1[2]) / gn
        m12 = (wx * t1[0] * t2[0] + wy * t1[1] * t2[1] + wz * t1[2] * t2[2]) / gn
        m22 = (wx * t2[0] * t2[0] + wy * t2[1] * t2[1] + wz * t2[2] * t2[2]) / gn
        p = 0.5 * (m11 + m22)
        q = 0.5 * (m11 - m22)
        r = math.hypot(q, m12)
        theta = 0.5 * math.atan2(m12, q)
        sn, cn = -math.sin(theta), math.cos(theta)
        return 1.0 / (p - r), 1.0 / (p + r), (sn * t1[0] + cn * t2[0], sn * t1[1] + cn * t2[1],
                                              sn * t1[2] + cn * t2[2])

    def mean_radius_of_curvature(self, x: Any) -> np.ndarray | float:
        """
        Geometric mean of the two principal radii, ``1 / sqrt(K_G)``.

        This is the fingertip radius ``R1`` used for Hertz contact with an ellipsoidal fingertip
        (docs/design.md §3); about the centre it equals ``a b c (x^2/a^4 + y^2/b^4 + z^2/c^4)``
        on the quadric of paper eq. (7)-(8) (Bicchi, Salisbury & Brock 1993, IJRR 12(3)). A point
        off the surface is first projected radially onto it.

        Parameters
        ----------
        x : array_like, shape (..., 3)
            Points in the sensor frame [m].

        Returns
        -------
        numpy.ndarray, shape (...) or float
            ``sqrt(R_1 R_2)`` [m].

        """
        d = self._on_surface(x)
        r = self.radii_array
        return float(np.prod(r)) * np.sum(d * d / r ** 4, axis=-1)

    def max_radius_of_curvature(self) -> float:
        """
        Largest principal radius of curvature anywhere on the ellipsoid.

        Reached at the end of the shortest semi-axis: ``max(r)^2 / min(r)`` (surface of paper
        eq. 7-8, Bicchi, Salisbury & Brock 1993, IJRR 12(3)).

        Returns
        -------
        float
            ``max(radii)^2 / min(radii)`` [m].

        """
        return max(self.radii) ** 2 / min(self.radii)

    def point_from_normal(self, n: Any) -> np.ndarray:
        """
        Surface point whose outward normal is along ``n``.

        From ``n ∝ A^2 d`` and ``d^T A^2 d = 1``: ``x = o + A^-2 n / |A^-1 n|`` (inverse of
        paper eq. 3 on the quadric of eq. 7-8, Bicchi, Salisbury & Brock 1993, IJRR 12(3)).

        Parameters
        ----------
        n : array_like, shape (..., 3)
            Normal directions (any non-zero length; dimensionless).

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Surface points in the sensor frame [m]; NaN for a zero direction.

        """
        v = np.asarray(n, dtype=float) * self.radii_array
        with np.errstate(invalid='ignore', divide='ignore'):
            return self.center_array + v * self.radii_array / np.linalg.norm(
                v, axis=-1, keepdims=True)

    def point_from_direction(self, u: Any) -> np.ndarray:
        """
        Surface point on the ray from the centre along ``u``.

        ``x = o + u / |A u|`` on the quadric of paper eq. (7)-(8) (Bicchi, Salisbury & Brock
        1993, IJRR 12(3)); used by the simulator to place contacts.

        Parameters
        ----------
        u : array_like, shape (..., 3)
            Directions from the centre (any non-zero length; dimensionless).

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Surface points in the sensor frame [m]; NaN for a zero direction.

        """
        u = np.asarray(u, dtype=float)
        with np.errstate(invalid='ignore', divide='ignore'):
            return self.center_array + u / np.linalg.norm(
                u / self.radii_array, axis=-1, keepdims=True)
