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
Natural frequencies of the held object: the grasp stiffness against the object's inertia.

The object (mass m, inertia about the grasp-frame origin) on the grasp's springs K has the small
oscillations ``M q'' + K q = 0`` in the twist coordinates ``q = [translation; rotation]`` of the
grasp-frame origin (the same coordinates as K, docs/contact_mechanics.md §4.1). The squared
angular frequencies are the generalized eigenvalues ``K v = omega^2 M v``, i.e. the eigenvalues
of ``M^-1/2 K M^-1/2``; the lowest is the unit-free stability index recommended in
docs/contact_mechanics.md §4.6 (item 2), independent of units and, unlike ``lambda_min(K)``, of
the reference point (a change of reference point transforms K and M by the same congruence).

With the centre of mass at ``c`` (grasp frame), the kinetic energy
``T = (1/2) m |v + omega x c|^2 + (1/2) omega^T I_c omega`` gives the spatial inertia about the
origin (e.g. Featherstone 2008, *Rigid Body Dynamics Algorithms*, eq. 2.63, reordered to
[translation; rotation])

    ``M = [[m I3, -m [c]x], [m [c]x, I_o]]``, ``I_o = I_c - m [c]x^2``,

which is ``blockdiag(m I3, I_o)`` for ``c = 0`` (the grasp frame at the COM). ``I_o`` is given
here directly about the origin, as the six tensor entries ``[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`` (the
entries of the inertia matrix, as in URDF ``<inertia>`` and ``geometry_msgs/Inertia``: the
products enter with their sign in the matrix, ``I[0, 1] = Ixy``).

The eigenproblem is solved by Cholesky reduction, ``M = L L^T``:
``L^-1 K L^-T y = omega^2 y``, ``v = L^-T y`` (Golub & Van Loan 2013, §8.7.2; the same result as
``scipy.linalg.eigh(K, M)``), for one matrix or a batch with leading dimensions.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    'NaturalModes',
    'inertia_matrix',
    'natural_frequencies',
    'lowest_natural_frequency',
    'signed_frequency',
    'spatial_inertia',
]

_TWO_PI = 2.0 * math.pi


class NaturalModes(NamedTuple):
    """Natural frequencies and mode shapes of the held object (shapes with batch dims ``...``)."""

    #: Signed frequencies ``sign(omega^2) sqrt(|omega^2|) / (2 pi)``, ascending, Hz, (..., 6).
    #: A negative value is an unstable (divergent) mode of rate ``2 pi |f|`` 1/s.
    frequency: NDArray[np.float64]
    #: Generalized eigenvalues ``omega^2``, ascending, 1/s^2, (..., 6).
    omega_squared: NDArray[np.float64]
    #: Mode shapes: column j is the twist ``[translation m; rotation rad]`` of mode j, unit
    #: Euclidean norm, largest-magnitude component positive, (..., 6, 6).
    modes: NDArray[np.float64]


def inertia_matrix(inertia: ArrayLike) -> NDArray[np.float64]:
    """
    Return the 3x3 inertia tensor from ``[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]``.

    The entries are the tensor elements (URDF / ``geometry_msgs/Inertia`` convention):
    ``[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]``.

    Parameters
    ----------
    inertia : array_like, shape (..., 6)
        Inertia entries, kg m^2.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        The symmetric inertia tensor, kg m^2.

    """
    v = np.asarray(inertia, dtype=float)
    if v.shape[-1] != 6:
        raise ValueError(f'inertia: expected shape (..., 6), got {v.shape}')
    xx, yy, zz, xy, xz, yz = np.moveaxis(v, -1, 0)
    return np.stack([np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1),
                     np.stack([xz, yz, zz], -1)], -2)


def spatial_inertia(mass: ArrayLike, inertia: ArrayLike,
                    com: ArrayLike | None = None) -> NDArray[np.float64]:
    """
    Return the 6x6 spatial inertia M about the grasp-frame origin, twist order [transl; rot].

    ``M = [[m I3, -m [c]x], [m [c]x, I_o]]`` (module docstring; Featherstone 2008 eq. 2.63
    reordered); ``blockdiag(m I3, I_o)`` when ``com`` is None or zero.

    Parameters
    ----------
    mass : float or array_like, shape (...)
        Object mass, kg (> 0).
    inertia : array_like, shape (..., 6)
        ``[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`` about the grasp-frame origin (not the COM), kg m^2.
    com : array_like, shape (..., 3), optional
        Centre of mass in the grasp frame, m (default: at the origin).

    Returns
    -------
    numpy.ndarray, shape (..., 6, 6)
        Symmetric positive definite for a physical body; units kg, kg m, kg m^2.

    """
    m = np.asarray(mass, dtype=float)
    Io = inertia_matrix(inertia)
    shape = np.broadcast_shapes(m.shape, Io.shape[:-2])
    M = np.zeros(shape + (6, 6))
    M[..., :3, :3] = m[..., None, None] * np.eye(3)
    M[..., 3:, 3:] = Io
    if com is not None:
        c = np.asarray(com, dtype=float)
        cx = np.zeros(c.shape[:-1] + (3, 3))
        cx[..., 0, 1], cx[..., 0, 2], cx[..., 1, 2] = -c[..., 2], c[..., 1], -c[..., 0]
        cx = cx - np.swapaxes(cx, -1, -2)
        mc = m[..., None, None] * cx
        M[..., :3, 3:] = -mc
        M[..., 3:, :3] = mc
    return M


def signed_frequency(omega_squared: ArrayLike) -> NDArray[np.float64] | float:
    """
    Return ``sign(omega^2) sqrt(|omega^2|) / (2 pi)``, Hz, of generalized eigenvalues (1/s^2).

    A negative value is a divergent mode of rate ``2 pi |f|`` 1/s (:class:`NaturalModes`);
    a float in, a float out.
    """
    if isinstance(omega_squared, float):
        return math.copysign(math.sqrt(abs(omega_squared)), omega_squared) / _TWO_PI
    w = np.asarray(omega_squared, dtype=float)
    return np.sign(w) * np.sqrt(np.abs(w)) / _TWO_PI


def _canonical(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scale columns to unit norm with their largest-magnitude component positive."""
    v = v / np.linalg.norm(v, axis=-2, keepdims=True)
    idx = np.argmax(np.abs(v), axis=-2)[..., None, :]
    sign = np.sign(np.take_along_axis(v, idx, axis=-2))
    return v * np.where(sign == 0.0, 1.0, sign)


def natural_frequencies(K: ArrayLike, M: ArrayLike) -> NaturalModes:
    """
    Return all six natural frequencies and mode shapes of the object on the grasp springs.

    Generalized symmetric eigenproblem ``K v = omega^2 M v`` by Cholesky reduction (module
    docstring; Golub & Van Loan 2013 §8.7.2), ``f = sqrt(omega^2) / (2 pi)`` (signed for
    ``omega^2 < 0``). The mode shape is ``M^-1/2`` (here ``L^-T``) times the eigenvector of the
    reduced matrix, normalised: the twist direction in which the object oscillates.

    Parameters
    ----------
    K : array_like, shape (..., 6, 6)
        Grasp stiffness about the grasp-frame origin, SI (N/m, N, N m/rad).
    M : array_like, shape (..., 6, 6)
        Spatial inertia about the same origin (:func:`spatial_inertia`), SI; positive definite.

    Returns
    -------
    NaturalModes
        ``frequency`` Hz (..., 6), ``omega_squared`` 1/s^2 (..., 6), ``modes`` (..., 6, 6).

    Raises
    ------
    numpy.linalg.LinAlgError
        If M is not positive definite.

    """
    K = np.asarray(K, dtype=float)
    M = np.asarray(M, dtype=float)
    L = np.linalg.cholesky(M)
    shape = np.broadcast_shapes(K.shape, L.shape)
    L = np.broadcast_to(L, shape)
    # A = L^-1 K L^-T, symmetrised against round-off.
    X = np.linalg.solve(L, np.broadcast_to(K, shape))
    A = np.linalg.solve(L, np.swapaxes(X, -1, -2))
    A = 0.5 * (A + np.swapaxes(A, -1, -2))
    w, y = np.linalg.eigh(A)
    v = np.linalg.solve(np.swapaxes(L, -1, -2), y)
    return NaturalModes(signed_frequency(w), w, _canonical(v))


def lowest_natural_frequency(K: ArrayLike, M: ArrayLike
                             ) -> tuple[NDArray[np.float64] | float, NDArray[np.float64]]:
    """
    Return the lowest natural frequency and its mode shape (the weakest direction).

    ``f_min = sqrt(lambda_min(M^-1/2 K M^-1/2)) / (2 pi)`` (docs/contact_mechanics.md §4.6,
    item 2), signed when ``lambda_min < 0`` (an unstable grasp); see :func:`natural_frequencies`.

    Parameters
    ----------
    K : array_like, shape (..., 6, 6)
        Grasp stiffness, SI.
    M : array_like, shape (..., 6, 6)
        Spatial inertia about the same origin, SI.

    Returns
    -------
    f_min : float or numpy.ndarray, shape (...)
        Hz (a float for a single pair of matrices).
    mode : numpy.ndarray, shape (..., 6)
        Unit twist ``[translation; rotation]`` of the lowest mode, largest component positive.

    """
    modes = natural_frequencies(K, M)
    f = modes.frequency[..., 0]
    return (float(f) if f.ndim == 0 else f), modes.modes[..., :, 0]
