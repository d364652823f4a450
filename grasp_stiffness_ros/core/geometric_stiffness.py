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
Geometric (preload / curvature) stiffness of a sphere-on-sphere contact.

See docs/contact_mechanics.md §5.

Model: rigid finger (fingertip centre of curvature ``c_f`` fixed), object centre of curvature
``c_o = p + rho z`` body-fixed. The normal contact then acts as a compressed strut of length
``l = R1 + rho`` between the two centres. The Hessian of the exact Hertz energy ``U(delta(q))``
in exponential coordinates ``q = (u, theta)`` of the object about the grasp origin is

``K_i = kn g g^T + P H_i``,  ``g = [z; p x z]``,

where ``kn g g^T`` is already in ``sum Ad K_c Ad^T`` and this module supplies the second term,
``K_geo = P H`` with

``H = -(1/l) B^T (I - z z^T) B + blkdiag(0, (z.c_o) I - (z c_o^T + c_o z^T)/2)``,
``B = [I, -[c_o]x]``.

The fixed-finger, sphere-on-sphere case of the curvature effect of Cutkosky & Kao (1989) and
Howard & Kumar (1996); derived from the strut/gap-function picture, not transcribed. Convex
objects destabilise (``-P/l`` per contact tangentially), flat and concave ones stabilise. No
tangential preload (terms ~Q/l are ignored) and no finger compliance.

Conventions: SI units; twist ``[translation (m); rotation (rad)]``, wrench ``[f (N); m (N m)]``,
both about the grasp origin; the result maps a twist to a wrench.
"""
from __future__ import annotations

import numpy as np

from .spatial import skew

__all__ = ['geometric_stiffness']


def geometric_stiffness(P, z, p, R1, rho) -> np.ndarray:
    """
    Return the geometric stiffness ``K_geo = P H`` of one contact (docs/contact_mechanics.md §5).

    Implemented in a form that is finite for every radius, including the flat limit: with
    ``w = 1/l``, ``s = rho/l = 1 - R1 w``, ``N = I - z z^T`` (expanding the §5 formula with
    ``c_o = p + rho z``, using ``N [z]x = [z]x N = [z]x`` and ``[z]x^2 = -N``)

    - ``H_tt = -w N``
    - ``H_tr = w N [p]x + s [z]x``, ``H_rt = H_tr^T``
    - ``H_rr = R1 s N + (s - 1/2)(z p^T + p z^T) + (1 - 2 s)(z.p) I + w [p]x N [p]x``.

    For ``rho = +-inf`` (flat object) ``w = 0`` and ``s = 1``: ``H_tt = 0``, ``H_tr = [z]x`` and
    ``H_rr = R1 N + (z p^T + p z^T)/2 - (z.p) I`` (``= (R1 + d) N`` for ``p = -d z``).
    A non-positive load means no contact and gives the zero matrix. Batch dimensions of all
    arguments broadcast.

    Parameters
    ----------
    P : float or array_like, shape [...]
        Normal preload, in N (``<= 0``: no contact).
    z : array_like, shape [..., 3]
        Outward fingertip normal at the contact = object-inward normal, in the grasp frame
        (dimensionless; normalised here).
    p : array_like, shape [..., 3]
        Contact point in the grasp frame, in m.
    R1 : float or array_like, shape [...]
        Fingertip radius of curvature at the contact, in m (> 0).
    rho : float or array_like, shape [...]
        Signed object radius ``R2`` at the contact, in m: convex > 0, concave < 0 (with
        ``|rho| > R1``), flat = ``inf``.

    Returns
    -------
    numpy.ndarray, shape [..., 6, 6]
        Symmetric ``K_geo``; blocks in N/m (tt), N/rad and N (tr, rt), N m/rad (rr).

    Raises
    ------
    ValueError
        If ``z`` or ``p`` do not have a last axis of length 3 (the message names the shape).

    """
    z = np.asarray(z, dtype=float)
    p = np.asarray(p, dtype=float)
    for name, vec in (('z', z), ('p', p)):
        if vec.ndim == 0 or vec.shape[-1] != 3:
            raise ValueError(f'{name} must have shape [..., 3] (got shape {vec.shape})')
    P = np.asarray(P, dtype=float)
    R1 = np.asarray(R1, dtype=float)
    rho = np.asarray(rho, dtype=float)
    with np.errstate(divide='ignore', invalid='ignore'):
        z = z / np.linalg.norm(z, axis=-1, keepdims=True)
        w = 1.0 / (R1 + rho)          # 0 for a flat object
    s = 1.0 - R1 * w                  # rho / (R1 + rho), 1 for a flat object
    z, p = np.broadcast_arrays(z, p)
    batch = np.broadcast_shapes(z.shape[:-1], P.shape, R1.shape, rho.shape)
    eye = np.eye(3)
    zzT = z[..., :, None] * z[..., None, :]
    N = eye - zzT
    zx = skew(z)
    px = skew(p)
    sym = z[..., :, None] * p[..., None, :] + p[..., :, None] * z[..., None, :]
    zp = np.sum(z * p, axis=-1)[..., None, None]
    w = w[..., None, None]
    s = s[..., None, None]
    R1m = R1[..., None, None]
    H = np.zeros(batch + (6, 6))
    H[..., :3, :3] = -w * N
    tr = w * (N @ px) + s * zx
    H[..., :3, 3:] = tr
    H[..., 3:, :3] = np.swapaxes(tr, -1, -2)
    H[..., 3:, 3:] = (R1m * s * N + (s - 0.5) * sym + (1.0 - 2.0 * s) * zp * eye
                      + w * (px @ N @ px))
    load = P[..., None, None]
    with np.errstate(invalid='ignore'):
        return np.where(load > 0.0, load * H, np.where(load <= 0.0, 0.0, np.nan))
