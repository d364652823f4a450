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
Contact mechanics of the simulator's ground truth: Hertz, Mindlin, Lubkin, the scaled index.

Deliberately re-implemented here rather than imported from ``grasp_stiffness_ros.core``
(``contact_stiffness``, ``grasp_stiffness``, ``indices``): the simulator is the independent
ground truth those modules are tested against. Formulas: docs/contact_mechanics.md §1.1-§1.6
(moduli, Hertz, Mindlin partial slip, torsion with partial slip), §1.9 (limit surface, by a
direct 2-D quadrature unlike the core's ray integrals), §4.3 (isotropic soft finger)
and §4.6 (scaled index); the model is the docs/design.md §3 default (soft finger, tangent
``kn``, partial slip, ``index: scaled``). SI units throughout.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.special import ellipe

from .geometry import skew
from .materials import MaterialProperties


def contact_moduli(tip: MaterialProperties, obj: MaterialProperties
                   ) -> tuple[float, float, float]:
    """
    Return the contact moduli of a fingertip / object material pair.

    Parameters
    ----------
    tip, obj : MaterialProperties
        Fingertip and object materials.

    Returns
    -------
    e_star : float
        ``1 / E* = (1 - nu1^2) / E1 + (1 - nu2^2) / E2`` [Pa] (Hertz, paper eq. 32).
    compliance : float
        ``S = (2 - nu1) / G1 + (2 - nu2) / G2`` [1/Pa] (Mindlin, paper eq. 48).
    g_star : float
        ``1 / G* = 1 / G1 + 1 / G2`` [Pa] (Lubkin, paper eq. 59).

    """
    e_star = 1.0 / ((1 - tip.poisson_ratio ** 2) / tip.youngs_modulus
                    + (1 - obj.poisson_ratio ** 2) / obj.youngs_modulus)
    compliance = ((2 - tip.poisson_ratio) / tip.shear_modulus
                  + (2 - obj.poisson_ratio) / obj.shear_modulus)
    g_star = 1.0 / (1.0 / tip.shear_modulus + 1.0 / obj.shear_modulus)
    return e_star, compliance, g_star


def hertz_contact_radius(normal_force: NDArray[np.float64], fingertip_radius: float,
                         object_radius: float, e_star: float) -> NDArray[np.float64]:
    """
    Return the Hertz contact radius (docs/contact_mechanics.md §1.2, paper eq. 37).

    Parameters
    ----------
    normal_force : ndarray, shape (T,)
        P [N], >= 0.
    fingertip_radius, object_radius : float
        R1 and R2 [m]; ``1 / Rc = 1 / R1 + 1 / R2`` (paper eq. 29).
    e_star : float
        E* [Pa].

    Returns
    -------
    ndarray, shape (T,)
        ``a = (3 P Rc / 4 E*)^(1/3)`` [m].

    """
    rc = 1.0 / (1.0 / fingertip_radius + 1.0 / object_radius)
    return np.cbrt(3.0 * normal_force * rc / (4.0 * e_star))


def _lubkin_table() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Tabulate M / M_max against the stick ratio x = b / a (docs/contact_mechanics.md §1.6)."""
    x = np.linspace(0.0, 1.0, 4001)
    integrand = x * x * ellipe(1.0 - x * x)        # scipy takes the parameter m = k^2
    seg = 0.5 * (integrand[1:] + integrand[:-1]) * np.diff(x)
    tail = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])   # integral from x to 1
    return x, tail / tail[0]


_LUBKIN_X, _LUBKIN_RATIO = _lubkin_table()


def torsional_stick_ratio(moment_ratio: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Return the stick radius ratio b / a under a spin moment (docs/contact_mechanics.md §1.6).

    Parameters
    ----------
    moment_ratio : ndarray
        ``|M| / M_max`` with ``M_max = (3 pi / 16) mu P a``, clipped to [0, 1].

    Returns
    -------
    ndarray
        b / a, from ``M / M_max = (64 / 3 pi^2) int_x^1 y^2 E(sqrt(1 - y^2)) dy``
        (Lubkin/Deresiewicz), same shape as ``moment_ratio``.

    """
    r = np.clip(moment_ratio, 0.0, 1.0)
    return np.interp(r, _LUBKIN_RATIO[::-1], _LUBKIN_X[::-1])


def soft_finger_coefficients(normal_force: NDArray[np.float64],
                             tangential_force: NDArray[np.float64],
                             torsion: NDArray[np.float64], contact_radius: NDArray[np.float64],
                             mu: float, e_star: float, compliance: float, g_star: float
                             ) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                        NDArray[np.float64]]:
    """
    Return the tangent contact stiffnesses of one contact under partial slip.

    Parameters
    ----------
    normal_force, tangential_force : ndarray, shape (T,)
        P and |Q| [N]; P = 0 where the finger does not count as touching.
    torsion : ndarray, shape (T,)
        Spin moment about the normal [N*m] (its sign does not matter).
    contact_radius : ndarray, shape (T,)
        Hertz a [m] (0 where P = 0).
    mu : float
        Friction coefficient.
    e_star, compliance, g_star : float
        From :func:`contact_moduli`.

    Returns
    -------
    kn : ndarray, shape (T,)
        Tangent normal stiffness ``2 a E*`` [N/m] (docs/contact_mechanics.md §1.3).
    kt : ndarray, shape (T,)
        ``8 a / S (1 - Q / mu P)^(1/3)`` [N/m] (Mindlin partial slip, §1.4, paper eq. 48).
    ktau : ndarray, shape (T,)
        ``(16/3) G* a^3 (b/a)^3`` [N*m/rad] with b / a from :func:`torsional_stick_ratio`
        (§1.5-§1.6, paper eq. 59).

    """
    p, ai = normal_force, contact_radius
    safe = np.where(p > 0.0, mu * p, 1.0)
    q_ratio = np.clip(tangential_force / safe, 0.0, 1.0)
    m_max = np.where(p > 0.0, max_spin_moment(mu, p, ai), 1.0)
    stick = torsional_stick_ratio(np.abs(torsion) / m_max)
    kn = 2.0 * ai * e_star
    kt = 8.0 * ai / compliance * (1.0 - q_ratio) ** (1.0 / 3.0)
    ktau = 16.0 / 3.0 * g_star * ai ** 3 * stick ** 3
    return kn, kt, ktau


def add_soft_finger_stiffness(stiffness: NDArray[np.float64], kn: NDArray[np.float64],
                              kt: NDArray[np.float64], ktau: NDArray[np.float64],
                              contact: NDArray[np.float64], normal: NDArray[np.float64]) -> None:
    """
    Add one isotropic soft-finger contact to a grasp stiffness, in place (paper eq. 19, 20).

    ``K += Ad K_c Ad^T`` with ``K_c = diag(kt, kt, kn, 0, 0, ktau)`` in the contact frame
    (docs/contact_mechanics.md §4.3), written in the grasp frame about its origin: translation
    block ``K_tt = kt I + (kn - kt) z z^T``, torsion ``ktau z z^T``, contact point ``c``.

    Parameters
    ----------
    stiffness : ndarray, shape (T, 6, 6)
        Accumulated K [N/m, N, N*m/rad], twist ``[translation; rotation]`` to wrench.
    kn, kt, ktau : ndarray, shape (T,)
        Normal [N/m], tangential [N/m] and torsional [N*m/rad] stiffness.
    contact : ndarray, shape (3,)
        Contact point c in the grasp frame [m].
    normal : ndarray, shape (3,)
        Unit contact normal z in the grasp frame.

    """
    zz = np.outer(normal, normal)
    k_tt = kt[:, None, None] * np.eye(3)[None] + (kn - kt)[:, None, None] * zz[None]
    k_rr_c = ktau[:, None, None] * zz[None]
    cross = skew(contact)
    stiffness[:, :3, :3] += k_tt
    stiffness[:, :3, 3:] += k_tt @ cross.T
    stiffness[:, 3:, :3] += cross @ k_tt
    stiffness[:, 3:, 3:] += cross @ k_tt @ cross.T + k_rr_c


def scaled_stiffness(stiffness: NDArray[np.float64], length: float) -> NDArray[np.float64]:
    """
    Return ``S K S`` with ``S = diag(I3, I3 / L)`` (docs/contact_mechanics.md §4.6).

    Deliberately written here and not taken from ``grasp_stiffness_ros.core.indices``: the
    simulator is the independent ground truth the core's index is tested against.

    Parameters
    ----------
    stiffness : ndarray, shape (T, 6, 6)
        K about the grasp origin [N/m, N, N*m/rad].
    length : float
        Characteristic length L [m].

    Returns
    -------
    ndarray, shape (T, 6, 6)
        ``S K S``, every block in N/m.

    """
    scale = np.diag([1.0, 1.0, 1.0] + [1.0 / length] * 3)
    return scale @ stiffness @ scale


def scaled_index(stiffness: NDArray[np.float64], length: float
                 ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """
    Return the scaled index ``lambda_min(S K S)`` and whether K is positive definite.

    Parameters
    ----------
    stiffness : ndarray, shape (T, 6, 6)
        K about the grasp origin [N/m, N, N*m/rad].
    length : float
        Characteristic length L [m] of :func:`scaled_stiffness`.

    Returns
    -------
    index : ndarray, shape (T,)
        ``max(lambda_min(S K S), 0)`` [N/m] (docs/contact_mechanics.md §4.6).
    positive_definite : ndarray, shape (T,), bool
        ``lambda_max > 0`` and ``lambda_min > 1e-9 lambda_max``.

    """
    eig = np.linalg.eigvalsh(scaled_stiffness(stiffness, length))
    lam_min, lam_max = eig[:, 0], eig[:, -1]
    positive = (lam_max > 0.0) & (lam_min > 1e-9 * lam_max)
    return np.maximum(lam_min, 0.0), positive


def max_spin_moment(mu: float, normal_force: NDArray[np.float64],
                    contact_radius: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Return the full-slip spin moment (docs/contact_mechanics.md §1.5).

    Parameters
    ----------
    mu : float
        Friction coefficient.
    normal_force, contact_radius : ndarray, shape (T,)
        P [N] and a [m].

    Returns
    -------
    ndarray, shape (T,)
        ``M_max = (3 pi / 16) mu P a`` [N*m].

    """
    return 3.0 * math.pi / 16.0 * mu * normal_force * contact_radius


def _limit_surface_curve(n_cor: int = 160, n_r: int = 100, n_phi: int = 128
                         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return the Hertzian limit surface as (polar angle, radius) in ``(u_f, u_m)``, sorted.

    Gross slip as a rigid rotation about a centre of rotation (COR) ``(0, c)`` (Goyal, Ruina &
    Papadopoulos 1991): every point carries ``mu p`` against its sliding direction, with the
    Hertz pressure ``p = (3 P / 2 pi a^2) sqrt(1 - r^2/a^2)`` (Johnson 1985 eq. 4.22). Force and
    moment by a midpoint rule on a polar grid of the unit disc (``P = a = mu = 1``),
    ``u_f = |F|``, ``u_m = |M| / (3 pi/16)``; the closed-form ends (1, 0) and (0, 1) are added.
    Accuracy ~1e-3 (quadrature of the direction field's kink at a COR inside the contact).
    """
    r = (np.arange(n_r) + 0.5) / n_r
    phi = (np.arange(n_phi) + 0.5) * (2.0 * math.pi / n_phi)
    rr, pp = np.meshgrid(r, phi, indexing='ij')
    x, y = (rr * np.cos(pp)).ravel(), (rr * np.sin(pp)).ravel()
    w = (1.5 / math.pi) * np.sqrt(1.0 - rr * rr).ravel() * rr.ravel() * (
        (1.0 / n_r) * (2.0 * math.pi / n_phi))
    cors = np.tan(0.5 * math.pi * (np.arange(1, n_cor) / n_cor) ** 1.5)
    u_f, u_m = [1.0, 0.0], [0.0, 1.0]
    for c in cors:
        vx, vy = -(y - c), x               # velocity of a rotation about (0, c)
        speed = np.hypot(vx, vy)
        tx, ty = -vx / speed * w, -vy / speed * w
        u_f.append(math.hypot(tx.sum(), ty.sum()))
        u_m.append(abs(float(np.sum(x * ty - y * tx))) / (3.0 * math.pi / 16.0))
    theta = np.arctan2(u_m, u_f)
    order = np.argsort(theta)
    return theta[order], np.hypot(u_f, u_m)[order]


_LIMIT_CURVE: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None


def limit_surface_use(u_f: NDArray[np.float64], u_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Return the friction use under combined force and spin: the radial measure to the surface.

    ``s`` with ``(u_f / s, u_m / s)`` on the Hertzian limit surface of
    :func:`_limit_surface_curve` (docs/contact_mechanics.md §1.9); ``u_f`` alone for pure
    sliding, ``u_m`` for pure spin, 1 at gross slip.

    Parameters
    ----------
    u_f, u_m : ndarray, shape (T,)
        ``|f_t| / (mu P)`` and ``|tau| / M_max`` (:func:`max_spin_moment`).

    Returns
    -------
    ndarray, shape (T,)
        Friction use (dimensionless).

    """
    global _LIMIT_CURVE
    if _LIMIT_CURVE is None:
        _LIMIT_CURVE = _limit_surface_curve()
    theta, radius = _LIMIT_CURVE
    u_f, u_m = np.abs(u_f), np.abs(u_m)
    r = np.hypot(u_f, u_m)
    return np.where(r > 0.0, r / np.interp(np.arctan2(u_m, u_f), theta, radius), 0.0)
