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
Limit surface of a Hertzian contact: gross slip under a combined tangential force and spin.

A contact slides as a rigid body about an instantaneous centre of rotation (COR). With Coulomb
friction every point of the contact carries the traction ``mu p(r)`` against its own sliding
velocity, so each COR gives one (force, spin moment) pair at gross slip; the COR sweep traces the
*limit surface* (Goyal, Ruina & Papadopoulos 1991, Wear 143:307; Howe & Cutkosky 1996, IJRR
15(6):557). Here the pressure is Hertz's, ``p(r) = p0 sqrt(1 - r^2/a^2)``,
``p0 = 3 P / (2 pi a^2)`` (Johnson 1985, eq. 4.22), and the surface is written in the
non-dimensional loads

* ``u_f = |f_t| / (mu P)`` (1 at pure sliding, Coulomb), and
* ``u_m = |tau| / ((3 pi / 16) mu P a)`` (1 at pure spin; Lubkin 1951, Johnson 1985 §7.3,
  docs/contact_mechanics.md §1.5).

The two closed-form ends are (1, 0) and (0, 1); in between the surface bulges outwards (it is
convex): force and spin share the friction, but far less than ``u_f + u_m = 1``. On the diagonal
gross slip starts at ``u_f = u_m = 0.66547`` (computed here), against the 1.0 of the separate
checks ``max(u_f, u_m)`` (the package's friction use before), which are therefore not
conservative under combined load (docs/contact_mechanics.md §1.9). The pipeline's friction use
(:func:`contact_stiffness.friction_use`, ``slip_risk``) is this measure.

**Friction use** (:func:`friction_use`) is the radial measure of a load point on this surface:
the ``s`` with ``(u_f / s, u_m / s)`` on the surface. It equals ``u_f`` for pure sliding, ``u_m``
for pure spin, is homogeneous of degree 1 and is exactly 1 at gross slip.

Computation (once, at import). For a COR at distance ``c a`` from the contact centre, with a, P
and mu scaled to 1, the traction direction depends only on the polar angle phi about the COR, so
the radial integrals along each ray are elementary (``int s^k sqrt(h^2 - s^2) ds``, k = 0, 1, 2)
and one periodic integral over phi is left (trapezoidal rule, spectrally accurate). For a COR
outside the contact (``c >= 1``) the rays that hit the disc cross it completely and, with
``sigma = c sin(phi)``:
``u_f = (3/4) int_-1^1 (1 - sigma^2) sqrt(1 - sigma^2/c^2) d sigma`` and
``u_m = (1/pi) int_-1^1 (1 - sigma^2)^2 / sqrt(c^2 - sigma^2) d sigma`` (Gauss-Legendre in
``sigma = sin(theta)``). The curve is tabulated as the radius ``r(theta)`` against the polar angle
``theta = atan2(u_m, u_f)`` on :data:`TABLE_INTERVALS` equal intervals of [0, pi/2], each node
placed on the curve by secant iterations on the COR parameter; between nodes ``r`` is linear in
``theta``.

**Accuracy.** The tabulated nodes are on the surface to ~1e-15. The interpolation error of
:func:`friction_use` (against the curve evaluated independently at the midpoints between table
nodes, and against a 2-D quadrature of the traction in ``test/test_limit_surface.py``) is below
:data:`INTERPOLATION_ERROR` = 2e-7 relative (measured maximum 5.4e-8 over 2e5 points).

Cost (ad-hoc timeit, on a heavily loaded shared 2-core machine where a bare ``math.hypot`` call
took 0.75 us): :func:`friction_use` 4 us per call (pure Python floats, about 5 ``math.hypot``
calls); :func:`friction_use_many` 0.3 us per element for 10^5 elements.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    'DIAGONAL_USE',
    'INTERPOLATION_ERROR',
    'TABLE_INTERVALS',
    'combined_friction_use',
    'friction_use',
    'friction_use_many',
    'surface_point',
]

#: Equal intervals of the polar angle in [0, pi/2] of the tabulated surface.
TABLE_INTERVALS = 2048
#: Bound on the relative error of :func:`friction_use` from the linear interpolation (measured).
INTERPOLATION_ERROR = 2e-7
#: Full-slip spin moment over mu P a: (3 pi / 16) (docs/contact_mechanics.md §1.5).
_SPIN = 3.0 * math.pi / 16.0
_P0 = 3.0 / (2.0 * math.pi)  # Hertz peak pressure for a = P = 1
_N_PHI = 64  # trapezoidal nodes in phi (COR inside the contact)
_N_SIGMA = 48  # Gauss-Legendre nodes in theta (COR outside the contact)
_INF = math.inf
_NAN = math.nan


def _inside(c: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return ``(u_f, u_m)`` at gross slip for CORs inside the contact, ``0 <= c < 1`` (shape (n,)).

    Rays from the COR at angle phi: ``r = C + rho e(phi)``, ``|C| = c``; with ``s = rho + g``,
    ``g = c cos(phi)``, ``h^2 = 1 - c^2 sin^2(phi)``: ``1 - r^2 = h^2 - s^2`` and the ray spans
    ``s in [g, h]``. The force is ``-p0 int e_perp (I1 - g I0) dphi`` and the moment about the
    centre ``-p0 int (I2 - g I1) dphi``, ``Ik = int_g^h s^k sqrt(h^2 - s^2) ds``.
    """
    phi = (np.arange(_N_PHI) + 0.5) * (2.0 * math.pi / _N_PHI)
    c = np.asarray(c, dtype=float)[:, None]
    g = c * np.cos(phi)
    h2 = 1.0 - (c * np.sin(phi)) ** 2
    w = np.sqrt(1.0 - c * c)  # sqrt(h^2 - g^2), the same on every ray
    asn = np.arcsin(g / np.sqrt(h2))
    i0 = 0.25 * math.pi * h2 - 0.5 * (g * w + h2 * asn)
    i1 = w ** 3 / 3.0
    i2 = math.pi * h2 * h2 / 16.0 - (0.125 * g * (2.0 * g * g - h2) * w + 0.125 * h2 * h2 * asn)
    dphi = 2.0 * math.pi / _N_PHI
    force = _P0 * dphi * np.abs(np.sum(np.cos(phi) * (i1 - g * i0), axis=1))
    moment = _P0 * dphi * np.abs(np.sum(i2 - g * i1, axis=1))
    return force, moment / _SPIN


_THETA_NODES, _THETA_WEIGHTS = np.polynomial.legendre.leggauss(_N_SIGMA)
_THETA_NODES = _THETA_NODES * (0.5 * math.pi)
_THETA_WEIGHTS = _THETA_WEIGHTS * (0.5 * math.pi)


def _outside(t: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return ``(u_f, u_m)`` at gross slip for CORs outside the contact, ``t = 1/c in [0, 1]``.

    ``u_f = (3/4) int (1-sigma^2) sqrt(1 - t^2 sigma^2) d sigma``,
    ``u_m = (t/pi) int (1-sigma^2)^2 / sqrt(1 - t^2 sigma^2) d sigma`` over [-1, 1], with
    ``sigma = sin(theta)`` (smooth integrands, Gauss-Legendre in theta). ``t = 0`` is pure sliding.
    """
    t = np.asarray(t, dtype=float)[:, None]
    sig = np.sin(_THETA_NODES)
    cos = np.cos(_THETA_NODES)
    q = np.sqrt(1.0 - (t * sig) ** 2)
    one = cos * cos  # 1 - sigma^2
    force = 0.75 * np.sum(_THETA_WEIGHTS * one * cos * q, axis=1)
    moment = (t[:, 0] / math.pi) * np.sum(_THETA_WEIGHTS * one * one * cos / q, axis=1)
    return force, moment


def surface_point(s: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return points ``(u_f, u_m)`` of the Hertzian limit surface, by COR parameter.

    Direct evaluation (not the table; see the module docstring for the integrals). The COR
    parameter ``s`` runs from pure spin to pure sliding: ``s in [0, 1)`` puts the COR inside the
    contact at distance ``s a`` from its centre; ``s in [1, 2]`` puts it outside at distance
    ``a / (2 - s)`` (``s = 2``: at infinity, pure sliding).

    Parameters
    ----------
    s : array_like, shape (n,)
        COR parameters in [0, 2] (dimensionless).

    Returns
    -------
    u_f, u_m : numpy.ndarray, shape (n,)
        ``|f_t| / (mu P)`` and ``|tau| / ((3 pi/16) mu P a)`` at gross slip (dimensionless).

    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    inside = s < 1.0
    u_f = np.empty_like(s)
    u_m = np.empty_like(s)
    if inside.any():
        u_f[inside], u_m[inside] = _inside(s[inside])
    if (~inside).any():
        u_f[~inside], u_m[~inside] = _outside(2.0 - s[~inside])
    return u_f, u_m


def _polar(s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    u_f, u_m = surface_point(s)
    return np.arctan2(u_m, u_f), np.hypot(u_f, u_m)


def _build_table(n: int = TABLE_INTERVALS) -> NDArray[np.float64]:
    """
    Return the surface radius at the polar angles ``theta_k = (pi/2) k / n``, k = 0..n.

    The COR parameter of each node is found from a coarse sweep (``np.interp``) and refined by
    secant iterations on ``theta(s) = theta_k`` (theta decreases monotonically with s) until
    every node is within 1e-14 rad of its angle (3-4 iterations).
    """
    theta = np.linspace(0.0, 0.5 * math.pi, n + 1)
    coarse = np.linspace(0.0, 2.0, 129)
    th_c, _ = _polar(coarse)
    if not np.all(np.diff(th_c) < 0.0):  # pragma: no cover - a build error
        raise RuntimeError('limit surface: polar angle is not monotone in the COR parameter')
    s = np.interp(theta, th_c[::-1], coarse[::-1])
    s_prev = th_prev = None
    for _ in range(8):
        th, r = _polar(s)
        miss = th - theta
        if np.max(np.abs(miss)) <= 1e-14:
            break
        if s_prev is None:  # first step: the slope of the coarse sweep
            slope = np.interp(s, coarse, np.gradient(th_c, coarse))
        else:
            ds = s - s_prev
            slope = np.where(ds != 0.0, (th - th_prev) / np.where(ds != 0.0, ds, 1.0), -1.0)
        s_prev, th_prev = s, th
        s = np.clip(s - np.where(miss != 0.0, miss / slope, 0.0), 0.0, 2.0)
    if np.max(np.abs(th - theta)) > 1e-12:  # pragma: no cover - a build error
        raise RuntimeError('limit surface: table nodes did not converge')
    r[0], r[-1] = 1.0, 1.0  # the closed-form ends: pure sliding and pure spin
    return r


_RADIUS = _build_table()
_RADIUS_LIST = _RADIUS.tolist()
_LAST = TABLE_INTERVALS - 1
_PER_RAD = TABLE_INTERVALS / (0.5 * math.pi)
_RADIUS_SLOPE = np.diff(_RADIUS)
#: Friction use at the gross-slip point with u_f = u_m (the diagonal of the surface).
DIAGONAL_USE = float(_RADIUS[TABLE_INTERVALS // 2] / math.sqrt(2.0))


def friction_use(u_f: float, u_m: float) -> float:
    """
    Return the friction use of a contact under a combined tangential force and spin.

    The radial measure on the Hertzian limit surface (module docstring; Goyal, Ruina &
    Papadopoulos 1991 for the limit-surface construction, Johnson 1985 eq. 4.22 for the
    pressure): ``s`` such that ``(u_f/s, u_m/s)`` lies on the surface. Pure-Python float path
    (a few us), the per-finger 1 kHz form. Signs are ignored; ``(0, 0)`` gives 0; NaN gives NaN;
    an infinite load gives ``inf``.

    Parameters
    ----------
    u_f : float
        ``|f_t| / (mu P)`` (dimensionless).
    u_m : float
        ``|tau| / ((3 pi/16) mu P a)`` (dimensionless).

    Returns
    -------
    float
        Friction use (dimensionless, >= 0; 1 at gross slip). Interpolation error <=
        :data:`INTERPOLATION_ERROR` relative.

    """
    x = abs(u_f)
    y = abs(u_m)
    r = math.hypot(x, y)
    if not r < _INF:
        return r if r == r else _NAN
    if r == 0.0:
        return 0.0
    g = math.atan2(y, x) * _PER_RAD
    i = int(g)
    if i > _LAST:
        i = _LAST
    r0 = _RADIUS_LIST[i]
    return r / (r0 + (g - i) * (_RADIUS_LIST[i + 1] - r0))


def friction_use_many(u_f: ArrayLike, u_m: ArrayLike) -> NDArray[np.float64]:
    """
    Return :func:`friction_use` for arrays (same table, same numbers to round-off).

    Parameters
    ----------
    u_f, u_m : array_like, shapes broadcastable
        Normalised force and spin loads (dimensionless; signs ignored).

    Returns
    -------
    numpy.ndarray, broadcast shape
        Friction use (dimensionless).

    """
    x = np.abs(np.asarray(u_f, dtype=float))
    y = np.abs(np.asarray(u_m, dtype=float))
    r = np.hypot(x, y)
    with np.errstate(invalid='ignore'):
        g = np.arctan2(y, x) * _PER_RAD
        g = np.where(np.isfinite(g), g, 0.0)
        i = np.minimum(g.astype(np.intp), _LAST)
        radius = _RADIUS[i] + (g - i) * _RADIUS_SLOPE[i]
        use = r / radius
    return np.where(r == 0.0, 0.0, np.where(np.isinf(r), _INF, use))


def combined_friction_use(Q, Mz, mu, P, a):
    """
    Return the limit-surface friction use of a Hertz contact from its loads.

    ``u_f = |Q| / (mu P)``, ``u_m = |Mz| / ((3 pi/16) mu P a)`` (docs/contact_mechanics.md
    §1.5) fed to :func:`friction_use` (floats) or :func:`friction_use_many` (arrays). No
    capacity (``mu P a <= 0``) with a non-zero load gives ``inf``; no load gives 0.

    Parameters
    ----------
    Q : float or array_like
        Tangential force magnitude, N.
    Mz : float or array_like
        Spin moment about the normal, N m.
    mu : float or array_like
        Friction coefficient (dimensionless).
    P : float or array_like
        Normal load, N.
    a : float or array_like
        Contact radius, m.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        Friction use (dimensionless; 1 at gross slip).

    """
    args = (Q, Mz, mu, P, a)
    if all(isinstance(v, (int, float)) for v in args):
        cap = mu * P
        if cap != cap or a != a:
            return _NAN
        if cap <= 0.0 or a <= 0.0:
            return 0.0 if Q == 0.0 and Mz == 0.0 else _INF
        return friction_use(Q / cap, Mz / (_SPIN * cap * a))
    Q, Mz, mu, P, a = (np.asarray(v, dtype=float) for v in args)
    cap = mu * P
    ok = (cap > 0.0) & (a > 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        safe = np.where(ok, cap, 1.0)
        use = friction_use_many(Q / safe, Mz / (_SPIN * safe * np.where(ok, a, 1.0)))
    none = np.where((Q == 0.0) & (Mz == 0.0), 0.0, _INF)
    out = np.where(ok, use, none)
    return np.where(np.isnan(cap) | np.isnan(a) | np.isnan(Q) | np.isnan(Mz), _NAN, out)
