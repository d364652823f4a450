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
Elliptical Hertz contact: exact normal solution and Mindlin's no-slip tangential stiffness.

An ellipsoidal fingertip (principal radii ``R1' >= R1''`` at the contact) against a spherical
object of signed radius ``R2`` (convex > 0, concave < 0, flat ``inf``; principal axes aligned, as
everywhere in the package) has the gap ``h = A x^2 + B y^2`` with the relative curvatures
(Johnson 1985, *Contact Mechanics*, eq. 4.19)

    ``A = (1/R1' + 1/R2) / 2 <= B = (1/R1'' + 1/R2) / 2``.

The contact is an ellipse with semi-axes ``a >= b`` (``a`` along the flatter direction x),
eccentricity ``e^2 = 1 - b^2/a^2``, and (Johnson 1985 eq. 4.39, with ``p0 = 3 P / (2 pi a b)``):

* ``B / A = (E(e)/(1 - e^2) - K(e)) / (K(e) - E(e))`` -- e depends on ``B/A`` only;
* ``a^3 = 3 P (K - E) / (2 pi A E* e^2)``, ``b = a sqrt(1 - e^2)``;
* ``delta = 3 P K / (2 pi a E*)``.

K and E are complete elliptic integrals of modulus e (scipy's ``ellipk``/``ellipe`` take the
parameter ``m = e^2``). Since e does not depend on P, ``delta ~ P^(2/3)`` and the tangent normal
stiffness is ``kn = dP/d delta = 1.5 P / delta = pi a E* / K(e)``. For ``A = B`` all of this is the
circular Hertz solution (``a = (3 P Rc / 4 E*)^(1/3)``, ``kn = 2 a E*``, docs/contact_mechanics.md
§1.2-§1.3).

In terms of Johnson's equivalent radius ``Re = 1 / (2 sqrt(A B))`` and the circular
``c0 = (3 P Re / 4 E*)^(1/3)`` every result is ``c0`` (or ``c0^2/Re``, ``2 c0 E*``) times a
function of ``B/A`` only:
``a = c0 alpha``, ``b = c0 alpha sqrt(1 - e^2)``, ``delta = (c0^2/Re) 2 K / (pi alpha)``,
``kn = 2 c0 E* pi alpha / (2 K)``, with ``alpha^3 = (4/pi) sqrt(B/A) (K - E) / e^2``.

**Tangential (Mindlin 1949).** The no-slip traction ``q0 (1 - x^2/a^2 - y^2/b^2)^(-1/2)`` gives a
uniform tangential displacement. Integrating Cerruti's point-force solution
``u_x = Q (1 - nu + nu x^2/rho^2) / (2 pi G rho)`` (Johnson 1985 eq. 3.86a on the surface) over it,
with ``D = (K - E)/e^2``, per body:

* force along the major axis a: ``delta_x = Q ((1 - nu) K + nu D) / (2 pi G a)``;
* force along the minor axis b: ``delta_y = Q (K - nu D) / (2 pi G a)``.

Compliances of the two bodies add; ``kt = Q / delta``. For a circle both give Mindlin's
``kt0 = 8 a / S``, ``S = (2 - nu1)/G1 + (2 - nu2)/G2`` (paper eq. 48). Under partial slip with a
constant-direction force the Cattaneo-Mindlin stick zone is a similar ellipse scaled by
``(1 - Q/(mu P))^(1/3)`` (Johnson 1985 §7.2), so the circular reduction factor applies unchanged
(not applied here: these are no-slip values).

**Torsion (no slip).** The traction ``(q_x, q_y) = (-A' y, B' x) / w``,
``w = sqrt(1 - x^2/a^2 - y^2/b^2)``, gives displacements linear in x and y inside the ellipse
(Galin's theorem for polynomial-over-w densities, Galin 1953; the property behind Mindlin's
uniform tangential displacement), so two constants ``A'``, ``B'`` make the contact rotate
rigidly, ``u = beta (-y, x)``. For a circle this is Lubkin's ``q = (4 G* beta / pi) r /
sqrt(a^2 - r^2)`` and ``ktau0 = (16/3) G* a^3`` (docs/contact_mechanics.md §1.5).
:func:`torsional_stiffness_elliptic`
evaluates Cerruti's integrals (Johnson 1985 eq. 3.86) for ``A'``, ``B'`` by one periodic
quadrature over the ray angle (radial integrals in closed form), to ~1e-12, and
``ktau = M / beta`` with ``M = (2 pi / 3) a b (B' a^2 + A' b^2)`` (derived here, not
transcribed; checked against the circle, where the result must not depend on Poisson's ratio,
and against an independent nested quadrature at other points). It is a slow path (~3 ms on the
loaded test machine). The circle of the same area, :func:`torsional_stiffness_equivalent`
(``(16/3) G* (a b)^(3/2)``), underestimates it: by 0.4-0.6 % at ``b/a = 0.9``, 19-29 % at 0.5,
91-138 % at 0.25 and a factor 4.7-6.8 at 0.1 (range over nu = 0..0.5; one compliant body) --
roughly the ratio ``(a^2 + b^2) / (2 a b)`` of the polar moments of area.

**Evaluation.** The functions of ``B/A`` are tabulated once at import on
:data:`TABLE_NODES` equal steps of ``t = ln(B/A)`` in ``[0, ln(MAX_RATIO)]`` (each node solved to
round-off by bisection in ``b/a``) and interpolated linearly. The measured relative error of the
tabulated factors against the exact solution (:func:`eccentricity` + the formulas above) is below
:data:`TABLE_ERROR` = 2e-7 (``test/test_elliptic_hertz.py``). Ratios beyond ``MAX_RATIO`` use the
exact solver (slow path). Cost (ad-hoc timeit, on a heavily loaded shared 2-core machine where
a bare ``math.hypot`` call took 0.5 us): :func:`elliptic_contact_float` 8 us per call, about 16
``math.hypot`` calls.

**The circular approximation.** The package used to replace the ellipsoid by the
geometric-mean radius ``sqrt(R1' R1'')`` (it now uses this module, through
:mod:`elliptic_stiffness`; ``FingerModel.fingertip_radius`` remains for the geometric
stiffness term); for tip radii 10/40 mm that
underestimates kn by 2.6 % on a flat object and by 8.8 % on a concave one (``R2 = -80`` mm), see
:func:`circular_approximation_ratio`.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ellipe, ellipkm1

__all__ = [
    'EllipticContact',
    'MAX_RATIO',
    'TABLE_ERROR',
    'TABLE_NODES',
    'circular_approximation_ratio',
    'eccentricity',
    'elliptic_contact',
    'elliptic_contact_float',
    'mindlin_tangential_stiffness',
    'relative_curvatures',
    'torsional_stiffness_elliptic',
    'torsional_stiffness_equivalent',
]

#: Largest B/A in the table; beyond it the exact (slow) solver is used.
MAX_RATIO = 1.0e4
#: Intervals of the table in t = ln(B/A).
TABLE_NODES = 8192
#: Bound on the relative error of the tabulated factors (measured, see the module docstring).
TABLE_ERROR = 2e-7
_NAN = math.nan
_INF = math.inf


class EllipticContact(NamedTuple):
    """Elliptical Hertz contact (floats or arrays of one broadcast shape), SI units."""

    #: Semi-major axis a, m (along the direction of the smaller curvature A).
    a: float
    #: Semi-minor axis b, m.
    b: float
    #: Eccentricity e = sqrt(1 - b^2/a^2) (dimensionless).
    e: float
    #: Approach of distant points delta, m.
    delta: float
    #: Tangent normal stiffness dP/d delta, N/m.
    kn: float
    #: K(e), complete elliptic integral of the first kind (dimensionless).
    K: float
    #: (K(e) - E(e)) / e^2 (dimensionless; pi/4 for a circle).
    D: float


def relative_curvatures(R1_major, R1_minor, R2):
    """
    Return the relative curvatures ``(A, B)``, ``A <= B`` (Johnson 1985 eq. 4.19).

    ``A = (1/max(R1', R1'') + 1/R2) / 2``, ``B = (1/min(R1', R1'') + 1/R2) / 2``: fingertip
    principal radii against a sphere of signed radius R2, principal axes aligned. ``A <= 0``
    (a concave object no tighter than the flatter tip direction) is outside Hertz theory.

    Parameters
    ----------
    R1_major, R1_minor : float or array_like, shapes broadcastable
        Principal radii of curvature of the fingertip at the contact, m (> 0; any order).
    R2 : float or array_like
        Signed radius of the object, m (``inf`` flat).

    Returns
    -------
    A, B : float or numpy.ndarray, broadcast shape
        Relative curvatures, 1/m.

    """
    if all(isinstance(v, (int, float)) for v in (R1_major, R1_minor, R2)):
        lo, hi = (R1_major, R1_minor) if R1_major >= R1_minor else (R1_minor, R1_major)
        k2 = 1.0 / R2
        return 0.5 * (1.0 / lo + k2), 0.5 * (1.0 / hi + k2)
    R1_major, R1_minor, R2 = (np.asarray(v, dtype=float) for v in (R1_major, R1_minor, R2))
    k2 = 1.0 / R2
    return (0.5 * (1.0 / np.maximum(R1_major, R1_minor) + k2),
            0.5 * (1.0 / np.minimum(R1_major, R1_minor) + k2))


def _integrals(y: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """
    Return ``(K, E, D, B/A)`` at ``b/a = y`` (``m = 1 - y^2``), without cancellation.

    ``K = ellipkm1(y^2)`` keeps full precision as ``m -> 1``; for ``m < 1e-5`` the series
    ``D = (pi/4)(1 + 3m/8 + 15m^2/64)`` and ``B/A = (1 + 9m/8 + 75m^2/64)/(1 + 3m/8 + 15m^2/64)``
    (from the series of K and E, Abramowitz & Stegun 17.3.11-12) replace the differences.
    """
    p = y * y
    m = 1.0 - p
    K = ellipkm1(p)
    E = ellipe(m)
    small = m < 1e-5
    with np.errstate(divide='ignore', invalid='ignore'):
        D = np.where(small, 0.25 * math.pi * (1.0 + 0.375 * m + 15.0 / 64.0 * m * m),
                     (K - E) / np.where(small, 1.0, m))
        ratio = np.where(small, (1.0 + 1.125 * m + 75.0 / 64.0 * m * m)
                         / (1.0 + 0.375 * m + 15.0 / 64.0 * m * m),
                         (E / p - K) / np.where(small, 1.0, K - E))
    return K, E, D, ratio


def eccentricity(ratio: ArrayLike) -> NDArray[np.float64]:
    """
    Return the exact eccentricity e of the Hertz ellipse for ``B/A`` (Johnson 1985 eq. 4.39).

    Solves ``B/A = (E(e)/(1 - e^2) - K(e)) / (K(e) - E(e))`` by bisection in ``b/a`` (64 steps,
    to round-off; the right side decreases monotonically in ``b/a``). ``B/A < 1`` is read as
    ``A/B`` (the axes swap); NaN propagates.

    Parameters
    ----------
    ratio : array_like, shape (...)
        ``B / A`` (dimensionless, >= 1).

    Returns
    -------
    numpy.ndarray, shape (...)
        ``e`` in [0, 1).

    """
    r = np.asarray(ratio, dtype=float)
    r = np.where(r < 1.0, 1.0 / r, r)
    lo = np.zeros_like(r)  # b/a where B/A is largest (inf at 0)
    hi = np.ones_like(r)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        above = _integrals(mid)[3] > r
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    y = 0.5 * (lo + hi)
    y = np.where(r == 1.0, 1.0, y)
    return np.where(np.isnan(r), _NAN, np.sqrt(1.0 - y * y))


def _factors(y: NDArray[np.float64], ratio: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return rows ``(alpha, b/a, 2K/(pi alpha), K, D)`` at ``b/a = y``, shape (5, ...)."""
    K, _, D, _ = _integrals(y)
    alpha = np.cbrt((4.0 / math.pi) * np.sqrt(ratio) * D)
    return np.stack([alpha, y, 2.0 * K / (math.pi * alpha), K, D])


def _build_table() -> tuple[NDArray[np.float64], float]:
    t = np.linspace(0.0, math.log(MAX_RATIO), TABLE_NODES + 1)
    ratio = np.exp(t)
    e = eccentricity(ratio)
    y = np.sqrt(1.0 - e * e)
    table = _factors(y, ratio)
    table[:, 0] = (1.0, 1.0, 1.0, 0.5 * math.pi, 0.25 * math.pi)  # the circle, exactly
    return table, TABLE_NODES / math.log(MAX_RATIO)


_TABLE, _PER_T = _build_table()
_TABLE_T = _TABLE.T.tolist()  # per node: alpha, b/a, d, K, D
_SLOPE = np.diff(_TABLE, axis=1)
_LAST = TABLE_NODES - 1
_LOG_MAX = math.log(MAX_RATIO)


def _lookup_f(ratio: float) -> tuple[float, float, float, float, float]:
    """Tabulated ``(alpha, b/a, d, K, D)`` at ``B/A = ratio`` (float path)."""
    t = math.log(ratio)
    if t > _LOG_MAX:
        row = _factors(np.sqrt(1.0 - eccentricity(ratio) ** 2), np.asarray(ratio))
        return tuple(float(v) for v in row)
    g = t * _PER_T
    i = int(g)
    if i > _LAST:
        i = _LAST
    f = g - i
    n0 = _TABLE_T[i]
    n1 = _TABLE_T[i + 1]
    return (n0[0] + f * (n1[0] - n0[0]), n0[1] + f * (n1[1] - n0[1]),
            n0[2] + f * (n1[2] - n0[2]), n0[3] + f * (n1[3] - n0[3]),
            n0[4] + f * (n1[4] - n0[4]))


def _lookup_a(ratio: NDArray[np.float64]) -> NDArray[np.float64]:
    """Tabulated rows ``(alpha, b/a, d, K, D)`` at ``B/A = ratio``, shape (5, ...)."""
    with np.errstate(invalid='ignore', divide='ignore'):
        t = np.log(ratio)
        g = np.where(np.isfinite(t) & (t >= 0.0), t * _PER_T, 0.0)
    i = np.minimum(g.astype(np.intp), _LAST)
    rows = _TABLE[:, i] + (g - i) * _SLOPE[:, i]
    beyond = t > _LOG_MAX
    if np.any(beyond):
        y = np.sqrt(1.0 - eccentricity(ratio[beyond]) ** 2)
        rows[:, beyond] = _factors(y, ratio[beyond])
    return np.where(np.isnan(ratio) | (ratio < 1.0), _NAN, rows)


def elliptic_contact_float(P: float, A: float, B: float, Estar: float
                           ) -> tuple[float, float, float, float, float, float, float]:
    """
    Return :func:`elliptic_contact` for Python floats (the per-finger 1 kHz path).

    Same table and formulas; no numpy call inside the table range.

    Returns
    -------
    tuple of float
        The :class:`EllipticContact` fields ``(a, b, e, delta, kn, K, D)``.

    """
    if not (A > 0.0 and B > 0.0 and Estar > 0.0) or not P > 0.0:
        if P <= 0.0 and A > 0.0 and B > 0.0:
            return 0.0, 0.0, _NAN, 0.0, 0.0, _NAN, _NAN
        return (_NAN,) * 7
    if A > B:
        A, B = B, A
    alpha, y, d, K, D = _lookup_f(B / A)
    Re = 0.5 / math.sqrt(A * B)
    c0 = (0.75 * P * Re / Estar) ** (1.0 / 3.0)
    a = c0 * alpha
    return (a, a * y, math.sqrt(max(0.0, 1.0 - y * y)), c0 * c0 / Re * d, 2.0 * c0 * Estar / d,
            K, D)


def elliptic_contact(P, A, B, Estar) -> EllipticContact:
    """
    Return the exact elliptical Hertz contact for load P (Johnson 1985 §4.2, eq. 4.39).

    See the module docstring for the equations; ``kn = dP/d delta = 1.5 P / delta =
    pi a E* / K(e)`` is the tangent normal stiffness. A and B may come in either order (the
    semi-axis ``a`` lies along the smaller one). ``P <= 0`` gives zero size and stiffness;
    ``A <= 0`` or ``B <= 0`` (no Hertz contact) gives NaN.

    Parameters
    ----------
    P : float or array_like, shape broadcastable
        Normal load, N.
    A, B : float or array_like, shape broadcastable
        Relative curvatures (:func:`relative_curvatures`), 1/m.
    Estar : float or array_like, shape broadcastable
        Contact modulus, Pa.

    Returns
    -------
    EllipticContact
        ``(a m, b m, e, delta m, kn N/m, K, D)``; floats for float arguments, else arrays of the
        broadcast shape.

    """
    if all(isinstance(v, (int, float)) for v in (P, A, B, Estar)):
        return EllipticContact._make(elliptic_contact_float(float(P), float(A), float(B),
                                                            float(Estar)))
    P, A, B, Estar = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (P, A, B, Estar)))
    lo, hi = np.minimum(A, B), np.maximum(A, B)
    valid = (lo > 0.0) & (Estar > 0.0)
    with np.errstate(invalid='ignore', divide='ignore'):
        alpha, y, d, K, D = _lookup_a(np.where(valid, hi / lo, 1.0))
        Re = 0.5 / np.sqrt(lo * hi)
        c0 = np.cbrt(0.75 * np.maximum(P, 0.0) * Re / Estar)
        a = c0 * alpha
        out = [a, a * y, np.sqrt(np.maximum(0.0, 1.0 - y * y)), c0 * c0 / Re * d,
               2.0 * c0 * Estar / d, K, D]
    out = [np.where(valid, v, _NAN) for v in out]
    out = [np.where(np.isnan(P), _NAN, v) for v in out]
    return EllipticContact(*out)


def mindlin_tangential_stiffness(a, K, D, G1, nu1, G2, nu2):
    """
    Return Mindlin's no-slip tangential stiffnesses of an elliptical contact, both axes.

    Per body, a force Q along the major axis displaces ``Q ((1 - nu) K + nu D) / (2 pi G a)``
    and along the minor axis ``Q (K - nu D) / (2 pi G a)`` (Mindlin 1949; Cerruti's solution,
    Johnson 1985 eq. 3.86a, integrated over the no-slip traction, see the module docstring). The
    two bodies' compliances add. For a circle (``K = pi/2``, ``D = pi/4``) both are
    ``8 a / S`` (paper eq. 48).

    Parameters
    ----------
    a : float or array_like
        Semi-major axis, m.
    K, D : float or array_like
        ``K(e)`` and ``(K(e) - E(e))/e^2`` (:class:`EllipticContact` fields).
    G1, G2 : float or array_like
        Shear moduli of the two bodies, Pa (``inf`` rigid).
    nu1, nu2 : float or array_like
        Poisson's ratios.

    Returns
    -------
    kt_major, kt_minor : float or numpy.ndarray, broadcast shape
        Stiffness for a force along the major axis a and along the minor axis b, N/m.

    """
    cx = ((1.0 - nu1) * K + nu1 * D) / G1 + ((1.0 - nu2) * K + nu2 * D) / G2
    cy = (K - nu1 * D) / G1 + (K - nu2 * D) / G2
    return 2.0 * math.pi * a / cx, 2.0 * math.pi * a / cy


def torsional_stiffness_equivalent(a, b, Gstar):
    """
    Return the no-slip torsional stiffness of the circle with the ellipse's area.

    ``ktau0 = (16/3) G* (a b)^(3/2)`` (Lubkin 1951, paper eq. 59 corrected, with the radius
    ``sqrt(a b)``). Exact for ``a = b``; for an ellipse it underestimates the exact
    :func:`torsional_stiffness_elliptic` (by 19-29 % at ``b/a = 0.5``, module docstring).

    Parameters
    ----------
    a, b : float or array_like
        Semi-axes, m.
    Gstar : float or array_like
        Torsional modulus ``1/(1/G1 + 1/G2)``, Pa.

    Returns
    -------
    float or numpy.ndarray
        ``ktau0``, N m/rad.

    """
    ab = a * b
    return (16.0 / 3.0) * Gstar * ab * (ab ** 0.5)


def circular_approximation_ratio(R1_major, R1_minor, R2):
    """
    Return kn(circular approximation) / kn(exact ellipse) at the same load and modulus.

    The circular approximation takes the fingertip radius ``sqrt(R1' R1'')`` and
    ``Rc = 1/(1/sqrt(R1' R1'') + 1/R2)`` (paper eq. 29), ``kn = (6 P Rc E*^2)^(1/3)``; the exact
    elliptical ``kn = 2 c0 E* / d(B/A)`` (module docstring). The ratio depends on geometry only:
    ``(Rc / Re)^(1/3) d(B/A)``.

    Parameters
    ----------
    R1_major, R1_minor : float
        Fingertip principal radii, m.
    R2 : float
        Signed object radius, m.

    Returns
    -------
    float
        The ratio (dimensionless; < 1: the approximation is too soft).

    """
    A, B = relative_curvatures(float(R1_major), float(R1_minor), float(R2))
    Rc = 1.0 / (1.0 / math.sqrt(R1_major * R1_minor) + 1.0 / R2)
    Re = 0.5 / math.sqrt(A * B)
    return (Rc / Re) ** (1.0 / 3.0) * _lookup_f(B / A)[2]


def _ray_integrals(a: float, b: float, x0: float, y0: float, phi: NDArray[np.float64]):
    """
    Return ``cos, sin, int_0^r1 dr / w, int_0^r1 r dr / w`` along rays from (x0, y0) at phi.

    On the ray ``(x0, y0) + r (cos phi, sin phi)``, ``w^2 = q2 (r1 - r)(r - r2)`` with the two
    boundary crossings ``r2 < 0 < r1``; with ``r = m0 + r0 sin(theta)`` both integrals are
    elementary.
    """
    c, s = np.cos(phi), np.sin(phi)
    q2 = c * c / a ** 2 + s * s / b ** 2
    q1 = 2.0 * (x0 * c / a ** 2 + y0 * s / b ** 2)
    q0 = x0 ** 2 / a ** 2 + y0 ** 2 / b ** 2 - 1.0
    root = np.sqrt(q1 * q1 - 4.0 * q2 * q0)
    m0 = -q1 / (2.0 * q2)
    r0 = root / (2.0 * q2)
    th0 = np.arcsin(-m0 / r0)
    span = 0.5 * math.pi - th0
    sq = np.sqrt(q2)
    return c, s, span / sq, (m0 * span + r0 * np.cos(th0)) / sq


def _torsion_matrices(y: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return ``(M0, M1)``: the torsion equations' matrix is ``(M0 + nu M1) / G`` for ``a = 1``.

    Rows: ``u_x / y`` at ``(0, b/2)`` and ``u_y / x`` at ``(a/2, 0)``; columns: the traction
    constants ``A'`` (``q_x = -A' y / w``) and ``B'`` (``q_y = B' x / w``). Cerruti's kernel
    (Johnson 1985 eq. 3.86, surface): ``u_x = [q_x ((1 - nu) + nu cos^2) + q_y nu cos sin] /
    (2 pi G rho)`` with the ray angle measured at the field point. Trapezoidal rule in phi with
    ``max(64, 52 a/b)`` nodes (converged to ~1e-13 for b/a >= 0.005).
    """
    n = max(64, int(math.ceil(52.0 / y)))
    phi = (np.arange(n) + 0.5) * (2.0 * math.pi / n)
    k = 1.0 / n  # d phi / (2 pi)
    y0 = 0.5 * y
    c, s, i0, i1 = _ray_integrals(1.0, y, 0.0, y0, phi)
    ry, rx = y0 * i0 + s * i1, c * i1  # int (y / w) dr and int (x / w) dr along each ray
    xx0, xx1 = k * np.sum(ry) / y0, k * np.sum((c * c - 1.0) * ry) / y0
    xy1 = k * np.sum(c * s * rx) / y0
    x0 = 0.5
    c, s, i0, i1 = _ray_integrals(1.0, y, x0, 0.0, phi)
    rx, ry = x0 * i0 + c * i1, s * i1
    yy0, yy1 = k * np.sum(rx) / x0, k * np.sum((s * s - 1.0) * rx) / x0
    yx1 = k * np.sum(c * s * ry) / x0
    return (np.array([[-xx0, 0.0], [0.0, yy0]]),
            np.array([[-xx1, xy1], [-yx1, yy1]]))


def torsional_stiffness_elliptic(a, b, G1, nu1, G2, nu2):
    """
    Return the exact no-slip torsional stiffness of an elliptical contact (slow path).

    Rigid rotation of the contact under the traction ``(-A' y, B' x) / w`` (module docstring;
    Cerruti's solution, Johnson 1985 eq. 3.86; reduces to Lubkin 1951 for ``a = b``): the two
    bodies' displacements add, ``sum_i (M0 + nu_i M1) / G_i`` times ``a``, and
    ``ktau = (2 pi / 3) a b (B' a^2 + A' b^2)`` per unit twist.

    Parameters
    ----------
    a, b : float or array_like, shapes broadcastable
        Semi-axes, m (either order; > 0).
    G1, G2 : float or array_like
        Shear moduli, Pa (``inf`` rigid).
    nu1, nu2 : float or array_like
        Poisson's ratios.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``ktau0``, N m/rad.

    """
    args = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (a, b, G1, nu1, G2, nu2)))
    out = np.empty(args[0].shape)
    for idx in np.ndindex(out.shape):
        aa, bb, g1, n1, g2, n2 = (float(v[idx]) for v in args)
        aa, bb = max(aa, bb), min(aa, bb)
        if not (bb > 0.0 and aa < math.inf):
            out[idx] = 0.0 if bb == 0.0 else math.nan
            continue
        y = bb / aa
        m0, m1 = _torsion_matrices(y)
        mat = m0 * (1.0 / g1 + 1.0 / g2) + m1 * (n1 / g1 + n2 / g2)
        A_, B_ = np.linalg.solve(mat, [-1.0, 1.0])  # a = 1, beta = 1
        out[idx] = (2.0 * math.pi / 3.0) * y * (B_ + A_ * y * y) * aa ** 3
    return float(out) if out.ndim == 0 else out
