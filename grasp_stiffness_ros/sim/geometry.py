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
Small rigid-body and ellipsoid geometry helpers of the simulator.

Written here on purpose rather than taken from ``grasp_stiffness_ros.core.spatial`` or
``core.fingertip``: the simulator is the independent ground truth the core is tested against.
Conventions (docs/design.md §2): quaternions ROS ``(x, y, z, w)``; ``R`` maps child-frame
vectors to the parent frame; ellipsoids are axis-aligned in their own frame (centre and
semi-axes) with SI lengths [m].
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Return the cross-product matrix ``[v]x`` (``[v]x w = v x w``).

    Parameters
    ----------
    v : ndarray, shape (3,)
        The vector.

    Returns
    -------
    ndarray, shape (3, 3)
        Skew-symmetric.

    """
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation_from_quaternion(q: tuple[float, ...] | NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Compute the rotation matrix of a unit quaternion.

    Parameters
    ----------
    q : array_like, shape (4,)
        ``(x, y, z, w)``; normalised here.

    Returns
    -------
    ndarray, shape (3, 3)
        R with ``v_parent = R v_child``.

    """
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion_from_rotation(rot: NDArray[np.float64]) -> Quat:
    """
    Convert a rotation matrix to a unit quaternion ``(x, y, z, w)`` with ``w >= 0``.

    Parameters
    ----------
    rot : ndarray, shape (3, 3)
        Proper rotation.

    Returns
    -------
    tuple of 4 float
        ``(x, y, z, w)``.

    """
    m = np.asarray(rot, dtype=np.float64)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s,
                      (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.empty(4)
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    q = q / np.linalg.norm(q)
    if q[3] < 0.0:
        q = -q
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def rotation_about_x(deg: float) -> NDArray[np.float64]:
    """
    Return the rotation by ``deg`` degrees about the x axis.

    Parameters
    ----------
    deg : float
        Angle [deg], right-handed.

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation matrix.

    """
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_about_z(deg: float) -> NDArray[np.float64]:
    """
    Return the rotation by ``deg`` degrees about the z axis.

    Parameters
    ----------
    deg : float
        Angle [deg], right-handed.

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation matrix.

    """
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ellipsoid_point_with_normal(center: tuple[float, ...] | NDArray[np.float64],
                                radii: tuple[float, ...] | NDArray[np.float64],
                                normal: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Find the point of an axis-aligned ellipsoid whose outward unit normal is ``normal``.

    Parameters
    ----------
    center : array_like, shape (3,)
        Ellipsoid centre [m].
    radii : array_like, shape (3,)
        Semi-axes [m].
    normal : ndarray, shape (3,)
        Unit outward normal, same frame.

    Returns
    -------
    ndarray, shape (3,)
        ``x = c + D^2 n / sqrt(n^T D^2 n)``, D = diag(radii): the gradient of
        ``(x - c)^T D^-2 (x - c) = 1`` is parallel to ``n`` there.

    """
    r2 = np.asarray(radii, dtype=np.float64) ** 2
    n = np.asarray(normal, dtype=np.float64)
    return np.asarray(center, dtype=np.float64) + r2 * n / math.sqrt(float(np.dot(r2, n * n)))


def ellipsoid_mean_radius(center: NDArray[np.float64], radii: NDArray[np.float64],
                          point: NDArray[np.float64]) -> float:
    """
    Return the geometric mean of the principal radii of curvature of an ellipsoid at a point.

    Parameters
    ----------
    center, radii : ndarray, shape (3,)
        Centre and semi-axes ``(a, b, c)`` [m] (axis-aligned).
    point : ndarray, shape (3,)
        A point on the surface [m].

    Returns
    -------
    float
        ``1 / sqrt(K)`` [m] with the Gaussian curvature
        ``K = 1 / (a^2 b^2 c^2 (x^2/a^4 + y^2/b^4 + z^2/c^4)^2)`` (x, y, z from the centre).

    """
    p = np.asarray(point) - np.asarray(center)
    r = np.asarray(radii, dtype=np.float64)
    return float(np.prod(r) * np.sum(p * p / r ** 4))
