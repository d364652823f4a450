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
Stiffness coefficients of an elliptical Hertz contact (ellipsoidal fingertip), per sample.

The counterpart of :func:`contact_stiffness.contact_coefficients` for a fingertip whose
principal radii ``R1' >= R1''`` differ at the contact (docs/contact_mechanics.md §1.9). Against
a sphere of signed radius ``R2`` the relative curvatures are ``A = (1/R1' + 1/R2)/2 <=
B = (1/R1'' + 1/R2)/2`` (Johnson 1985 eq. 4.19), the contact an ellipse with semi-axes
``a >= b``, ``a`` along the fingertip's flatter principal direction. Every coefficient is the
exact elliptical one where the literature has it:

* semi-axes and tangent normal stiffness ``kn = pi a E* / K(e)`` (Johnson 1985 eq. 4.39,
  :func:`elliptic_hertz.elliptic_contact_float`); the secant ``P / delta = kn / 1.5``;
* no-slip tangential stiffness along each axis (Mindlin 1949,
  :func:`elliptic_hertz.mindlin_tangential_stiffness`), reduced under partial slip by the
  circular Cattaneo-Mindlin factor ``(1 - |Q|/(mu P))^(1/3)`` (the stick zone is a similar
  ellipse, Johnson 1985 §7.2);
* no-slip torsional stiffness: the exact value of
  :func:`elliptic_hertz.torsional_stiffness_elliptic` (~3 ms a call) tabulated once per process
  (:func:`torsion_table`) against ``b/a`` at the pair's effective Poisson ratio, reduced under
  partial slip by the circular Lubkin factor ``x^3`` (:func:`contact_stiffness.
  stick_radius_ratio_torsion`) at ``|Mz| / Mz,max``;
* full-slip spin moment of the elliptical Hertz pressure, exact:
  ``Mz,max = mu int p(x, y) sqrt(x^2 + y^2) dA = (3/8) mu P a E(e)`` (derived here with
  ``x = a rho cos(phi)``, ``y = b rho sin(phi)``; ``(3 pi/16) mu P a`` for a circle, Lubkin
  1951); the friction use is the limit-surface measure (:func:`limit_surface.friction_use`) of
  ``u_f = |Q|/(mu P)`` and ``u_m = |Mz| / Mz,max`` -- the circular limit surface, exact at its
  ends (pure sliding, pure spin), an approximation in between for an ellipse;
* Hertz validity ``a / min(R1'', |R2|)``: the largest semi-axis over the smallest relevant
  radius (conservative).

For a circle (``R1' = R1''``) all of this is the circular formulas of
:mod:`contact_stiffness` (to the table error); the pipeline keeps those for a spherical
fingertip (exactly today's numbers and cost).

**Torsion table accuracy.** ``g(b/a) = ktau0 / ((16/3) G* a^3)`` (1 for a circle) is solved
exactly (:func:`elliptic_hertz.torsional_stiffness_elliptic`'s 2x2 system) on
:data:`TORSION_NODES` equal steps of ``sqrt(b/a)`` in ``[sqrt(TORSION_MIN_RATIO), 1]`` and
interpolated linearly: relative error below :data:`TORSION_TABLE_ERROR` = 2e-5 (measured
1.5e-5 at the midpoints, nu_eff = 0..0.5, ``test/test_elliptic_stiffness.py``). Below
``TORSION_MIN_RATIO`` the exact slow path is used. The table's Cerruti matrices are built on
first use (~0.15 s, once per process; a spherical-tip configuration never builds it).
"""
from __future__ import annotations

from dataclasses import dataclass
import functools
import math

import numpy as np
from numpy.typing import NDArray

from . import contact_stiffness as cs
from . import elliptic_hertz as eh
from . import limit_surface as ls

__all__ = [
    'ElasticPair',
    'TORSION_MIN_RATIO',
    'TORSION_NODES',
    'TORSION_TABLE_ERROR',
    'elliptic_coefficients',
    'elliptic_coefficients_float',
    'torsion_table',
]

#: Intervals of the torsion table in sqrt(b/a).
TORSION_NODES = 256
#: Smallest b/a in the torsion table; below it the exact (slow) solution is used.
TORSION_MIN_RATIO = 0.02
#: Bound on the relative error of the tabulated torsion factor (measured, module docstring).
TORSION_TABLE_ERROR = 2e-5
_U0 = math.sqrt(TORSION_MIN_RATIO)
_PER_U = TORSION_NODES / (1.0 - _U0)
_NAN = math.nan
_INF = math.inf
_THIRD = 1.0 / 3.0
_NORMAL_FACTOR = {'tangent': 1.0, 'secant': 1.0 / 1.5}


@functools.cache
def _cerruti_entries() -> NDArray[np.float64]:
    """Rows ``(M0_00, M0_11, M1_00, M1_01, M1_10, M1_11)`` at the table's nodes (N + 1, 6)."""
    u = np.linspace(_U0, 1.0, TORSION_NODES + 1)
    rows = []
    for y in (u * u).tolist():
        m0, m1 = eh._torsion_matrices(min(y, 1.0))
        rows.append((m0[0, 0], m0[1, 1], m1[0, 0], m1[0, 1], m1[1, 0], m1[1, 1]))
    return np.array(rows)


def _torsion_factor(entries: NDArray[np.float64], y: NDArray[np.float64],
                    nu: float) -> NDArray[np.float64]:
    """
    Return ``g = ktau0 / ((16/3) G* a^3)`` from the Cerruti matrices at ``b/a = y``.

    :func:`elliptic_hertz.torsional_stiffness_elliptic` with ``G*`` factored out: the matrix
    ``(M0 + nu M1) / G*``, solved for ``(A', B')`` against ``(-1, 1)`` in closed form, and
    ``ktau = (2 pi/3) y (B' + A' y^2) G* a^3``.
    """
    a11 = entries[:, 0] + nu * entries[:, 2]
    a12 = nu * entries[:, 3]
    a21 = nu * entries[:, 4]
    a22 = entries[:, 1] + nu * entries[:, 5]
    det = a11 * a22 - a12 * a21
    A_ = (-a22 - a12) / det
    B_ = (a11 + a21) / det
    return (2.0 * math.pi / 3.0) * y * (B_ + A_ * y * y) / (16.0 / 3.0)


@functools.cache
def torsion_table(nu_eff: float) -> tuple[float, ...]:
    """
    Return the torsion factor ``g(b/a)`` at the table nodes for one effective Poisson ratio.

    ``g = ktau0 / ((16/3) G* a^3)`` of the exact no-slip elliptical torsion
    (:func:`elliptic_hertz.torsional_stiffness_elliptic`; Lubkin 1951 ``g = 1`` for a circle,
    set exactly at the last node), on the nodes ``b/a = u^2``, ``u`` equally spaced in
    ``[sqrt(TORSION_MIN_RATIO), 1]``. The pair enters through ``G* = 1/(1/G1 + 1/G2)`` and
    ``nu_eff = (nu1/G1 + nu2/G2) G*`` only.

    Parameters
    ----------
    nu_eff : float
        Effective Poisson ratio of the pair (dimensionless, 0..0.5).

    Returns
    -------
    tuple of float, length TORSION_NODES + 1
        ``g`` at the nodes (dimensionless).

    """
    u = np.linspace(_U0, 1.0, TORSION_NODES + 1)
    g = _torsion_factor(_cerruti_entries(), u * u, float(nu_eff))
    g[-1] = 1.0
    return tuple(g.tolist())


@dataclass(frozen=True)
class ElasticPair:
    """
    Elastic constants of a fingertip/object material pair for the elliptical formulas.

    ``Estar`` contact modulus (Pa); ``c1 = 1/G1 + 1/G2`` and ``cnu = nu1/G1 + nu2/G2`` (1/Pa):
    Mindlin's compliances are ``K c1 - D cnu + ...`` combinations of them
    (:func:`elliptic_hertz.mindlin_tangential_stiffness`); ``Gstar = 1/c1`` (Pa); ``table`` the
    torsion factor of :func:`torsion_table` at ``nu_eff = cnu / c1``.
    """

    Estar: float
    c1: float
    cnu: float
    Gstar: float
    table: tuple[float, ...]

    @classmethod
    def of(cls, E1: float, nu1: float, G1: float, E2: float, nu2: float,
           G2: float) -> 'ElasticPair':
        """Build the constants from both bodies' Young's moduli, Poisson ratios, shear moduli."""
        c1 = 1.0 / G1 + 1.0 / G2
        cnu = nu1 / G1 + nu2 / G2
        return cls(float(cs.contact_modulus(E1, nu1, E2, nu2)), c1, cnu, 1.0 / c1,
                   torsion_table(round(cnu / c1, 15)))


def _torsion_g_float(table: tuple[float, ...], y: float, pair: ElasticPair) -> float:
    """Tabulated ``g(b/a)`` (linear in sqrt(b/a)); exact slow path below the table."""
    u = math.sqrt(y)
    if u < _U0:
        return _torsion_g_exact(y, pair)
    f = (u - _U0) * _PER_U
    if f >= TORSION_NODES:
        return table[-1]
    i = int(f)
    g0 = table[i]
    return g0 + (f - i) * (table[i + 1] - g0)


def _torsion_g_exact(y: float, pair: ElasticPair) -> float:
    m0, m1 = eh._torsion_matrices(y)
    entries = np.array([[m0[0, 0], m0[1, 1], m1[0, 0], m1[0, 1], m1[1, 0], m1[1, 1]]])
    return float(_torsion_factor(entries, np.array([y]), pair.cnu / pair.c1)[0])


def elliptic_coefficients_float(P: float, Q: float, Mz: float, R1_major: float,
                                R1_minor: float, R2: float, pair: ElasticPair, mu: float,
                                partial_slip: bool = True, normal: str = 'tangent'
                                ) -> tuple[float, ...]:
    """
    Return the coefficients of one elliptical contact in Python floats (per-sample path).

    The formulas of the module docstring (Johnson 1985 eq. 4.19, 4.39, §7.2; Mindlin 1949;
    Lubkin 1951; the limit surface of :mod:`limit_surface`). ``P <= 0`` gives zero size and
    stiffness; non-Hertzian geometry (``A <= 0``) or NaN gives NaN.

    Parameters
    ----------
    P, Q : float
        Normal load and tangential force magnitude, N.
    Mz : float
        Torsion about the normal, N m.
    R1_major, R1_minor : float
        Fingertip principal radii at the contact, m (``R1_major >= R1_minor``).
    R2 : float
        Signed object radius, m (``inf`` flat).
    pair : ElasticPair
        Material constants.
    mu : float
        Friction coefficient.
    partial_slip : bool
        Apply the partial-slip reductions.
    normal : {'tangent', 'secant'}
        Normal stiffness kind.

    Returns
    -------
    tuple of float
        ``(a m, b m, kn N/m, kt_major N/m, kt_minor N/m, ktau N m/rad, friction_use,
        hertz_ratio)``; ``kt_major`` for a force along the semi-major axis.

    """
    k2 = 1.0 / R2
    A = 0.5 * (1.0 / R1_major + k2)
    B = 0.5 * (1.0 / R1_minor + k2)
    a, b, e, _, kn, K, D = eh.elliptic_contact_float(P, A, B, pair.Estar)
    kn *= _NORMAL_FACTOR[normal]
    hertz = a / min(R1_minor, abs(R2))
    if not a > 0.0:  # no load (a = 0) or not Hertzian (NaN)
        if a != a:
            return a, b, kn, _NAN, _NAN, _NAN, _NAN, hertz
        return a, b, kn, 0.0, 0.0, 0.0, 0.0 if Q == 0.0 and Mz == 0.0 else _INF, hertz
    cnu = pair.cnu
    kt_major = 2.0 * math.pi * a / (K * (pair.c1 - cnu) + D * cnu)
    kt_minor = 2.0 * math.pi * a / (K * pair.c1 - D * cnu)
    y = b / a
    ktau = (16.0 / 3.0) * pair.Gstar * a * a * a * _torsion_g_float(pair.table, y, pair)
    spin_cap = 0.375 * mu * P * a * (K - D * e * e)  # (3/8) mu P a E(e)
    cap = mu * P
    if cap != cap:
        return a, b, kn, _NAN, _NAN, _NAN, _NAN, hertz
    if partial_slip:
        if cap <= 0.0:
            kt_major = kt_minor = ktau = 0.0
        else:
            ratio = abs(Q) / cap
            f = 0.0 if ratio >= 1.0 else (1.0 - ratio) ** _THIRD
            kt_major *= f
            kt_minor *= f
            x = cs._stick_ratio_float(abs(Mz) / spin_cap)
            ktau *= x * x * x
    if cap <= 0.0:
        use = 0.0 if (Q == 0.0 and Mz == 0.0) else _INF
    else:
        use = ls.friction_use(Q / cap, Mz / spin_cap)
    return a, b, kn, kt_major, kt_minor, ktau, use, hertz


def elliptic_coefficients(P, Q, Mz, R1_major, R1_minor, R2, pair: ElasticPair, mu, *,
                          partial_slip: bool = True, normal: str = 'tangent'
                          ) -> tuple[NDArray[np.float64], ...]:
    """
    Return :func:`elliptic_coefficients_float` for arrays (batch path), same formulas.

    Parameters
    ----------
    P, Q, Mz, R1_major, R1_minor : array_like, shape (n,)
        As :func:`elliptic_coefficients_float` (NaN rows give NaN).
    R2, mu : float
        Object radius (m) and friction coefficient.
    pair : ElasticPair
        Material constants.
    partial_slip : bool, optional
        As :func:`elliptic_coefficients_float` (default True).
    normal : {'tangent', 'secant'}, optional
        As :func:`elliptic_coefficients_float` (default ``'tangent'``).

    Returns
    -------
    tuple of numpy.ndarray, shape (n,)
        ``(a, b, kn, kt_major, kt_minor, ktau, friction_use, hertz_ratio)``.

    """
    P, Q, Mz, R1_major, R1_minor = (np.asarray(v, dtype=float)
                                    for v in (P, Q, Mz, R1_major, R1_minor))
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        k2 = 1.0 / R2
        A = 0.5 * (1.0 / R1_major + k2)
        B = 0.5 * (1.0 / R1_minor + k2)
        ell = eh.elliptic_contact(P, A, B, pair.Estar)
        a, b, e, K, D = ell.a, ell.b, ell.e, ell.K, ell.D
        kn = ell.kn * _NORMAL_FACTOR[normal]
        hertz = a / np.minimum(R1_minor, abs(R2))
        cnu = pair.cnu
        kt_major = 2.0 * math.pi * a / (K * (pair.c1 - cnu) + D * cnu)
        kt_minor = 2.0 * math.pi * a / (K * pair.c1 - D * cnu)
        y = b / a
        u = np.sqrt(y)
        table = np.asarray(pair.table)
        f = np.where(u >= _U0, (u - _U0) * _PER_U, 0.0)
        i = np.minimum(np.nan_to_num(f).astype(np.intp), TORSION_NODES - 1)
        g = table[i] + (f - i) * (table[i + 1] - table[i])
        g = np.where(f >= TORSION_NODES, table[-1], g)
        low = np.flatnonzero(u < _U0)
        for k in low.tolist():
            g[k] = _torsion_g_exact(float(y[k]), pair)
        ktau = (16.0 / 3.0) * pair.Gstar * a * a * a * g
        spin_cap = 0.375 * mu * P * a * (K - D * e * e)
        cap = mu * P
        if partial_slip:
            ratio = np.abs(Q) / cap
            fac = np.where(ratio >= 1.0, 0.0, np.cbrt(np.maximum(1.0 - ratio, 0.0)))
            fac = np.where(cap > 0.0, fac, 0.0)
            kt_major = kt_major * fac
            kt_minor = kt_minor * fac
            x = cs._stick_ratio(np.abs(Mz) / spin_cap)
            ktau = np.where(cap > 0.0, ktau * x * x * x, 0.0)
        use = ls.friction_use_many(Q / cap, Mz / spin_cap)
        no_cap = np.where((Q == 0.0) & (Mz == 0.0), 0.0, _INF)
        use = np.where(cap > 0.0, use, no_cap)
    contact = a > 0.0
    zero = np.where(a == 0.0, 0.0, _NAN)
    kt_major, kt_minor, ktau = (np.where(contact, v, zero) for v in (kt_major, kt_minor, ktau))
    use = np.where(contact | (a == 0.0), use, _NAN)
    bad = np.isnan(cap) | np.isnan(a)
    kt_major, kt_minor, ktau, use = (np.where(bad, _NAN, v)
                                     for v in (kt_major, kt_minor, ktau, use))
    return a, b, kn, kt_major, kt_minor, ktau, use, hertz
