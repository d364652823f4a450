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
Contact stiffness coefficients: Hertz (normal), Mindlin (tangential), Lubkin (torsional).

Every formula is the corrected form of ``docs/contact_mechanics.md`` (paper eq. 29-59
checked against Johnson 1985 *Contact Mechanics*, Mindlin 1949, Lubkin 1951, Deresiewicz 1954).
SI units throughout: m, N, Pa, N/m, N m/rad.

Every formula is written once, with numpy: each function accepts Python floats or numpy arrays;
with any array argument the arguments broadcast and an ``ndarray`` is returned, with only scalar
arguments (Python or numpy scalars) a Python ``float`` (:func:`_float_for_scalars`, the one
dispatch). A normal load ``P <= 0`` (no contact) gives zero size and zero stiffness, never an
error; NaN inputs propagate as NaN, zero divisors give numpy's inf/NaN.

The one exception is :func:`contact_coefficients_float`, the per-finger hot path of the 1 kHz
loop: the same formulas fused into one pure-float function (no numpy call),
``test/test_contact_stiffness.py`` proves it equal to the per-formula functions.

The module's size (~800 lines) is earned: 14 formulas with their literature docstrings, the exact
torsional stick-ratio table and the fused float path.

Radii are signed: convex > 0, concave < 0, flat = ``inf``. Hertz theory needs ``Rc > 0``, i.e.
``|R2| > R1`` for a concave object; the configuration layer rejects conforming contacts.
"""
from __future__ import annotations

from bisect import bisect_right
import functools
import math
from typing import Callable, NamedTuple

import numpy as np
from scipy.special import ellipe

from . import limit_surface

__all__ = [
    'ContactCoefficients',
    'contact_coefficients',
    'contact_coefficients_float',
    'contact_modulus',
    'contact_radius',
    'friction_use',
    'hertz_load',
    'hertz_validity',
    'max_spin_moment',
    'normal_approach',
    'normal_stiffness',
    'relative_radius',
    'stick_radius_ratio_torsion',
    'tangential_compliance',
    'tangential_stiffness',
    'torsional_modulus',
    'torsional_stiffness',
]

_SCALAR_TYPES = (float, int, np.floating, np.integer)
_FLAG_TYPES = (bool, np.bool_, str)
_FLOAT_ERRORS = (ZeroDivisionError, OverflowError, ValueError)
_THIRD = 1.0 / 3.0
_INF = math.inf
_NAN = math.nan
#: Mz,max / (mu P a) = 3 pi / 16 (full-slip spin moment, docs/contact_mechanics.md §1.5).
_SPIN = 3.0 * math.pi / 16.0


def _scalars(*args) -> bool:
    """Return True when every argument is a Python or numpy scalar (not an array, not 0-d)."""
    for arg in args:
        if not isinstance(arg, _SCALAR_TYPES):
            return False
    return True


def _float_for_scalars(formula: Callable) -> Callable:
    """
    Return ``formula`` (a numpy implementation) giving a Python float for scalar arguments.

    Numeric arguments count; flags and kinds (``bool``, ``str``) do not. Any array argument,
    0-d included, keeps numpy's result.
    """
    @functools.wraps(formula)
    def dispatch(*args, **kwargs):
        out = formula(*args, **kwargs)
        if _scalars(*[v for v in (*args, *kwargs.values()) if not isinstance(v, _FLAG_TYPES)]):
            return float(out)
        return out
    return dispatch


def _arrays(*args) -> list[np.ndarray]:
    return [np.asarray(arg, dtype=float) for arg in args]


# --------------------------------------------------------------------------------------------
# Geometry and moduli
# --------------------------------------------------------------------------------------------

@_float_for_scalars
def relative_radius(R1, R2):
    """
    Return the relative radius of curvature ``Rc`` with ``1/Rc = 1/R1 + 1/R2`` (paper eq. 29).

    Radii are signed: convex > 0, concave < 0, flat = ``inf``. One flat body gives the other
    radius; ``Rc = inf`` only for two flat bodies (and for the exactly conforming, invalid
    ``R2 = -R1``). ``Rc <= 0`` (concave with ``|R2| < R1``) is returned as is: it is outside
    Hertz theory and must be rejected by the caller.

    Parameters
    ----------
    R1, R2 : float or array_like, shape broadcastable
        Signed principal radii of curvature of the two bodies at the contact, in m.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``Rc`` in m.

    """
    R1, R2 = _arrays(R1, R2)
    with np.errstate(divide='ignore', invalid='ignore'):
        return 1.0 / (1.0 / R1 + 1.0 / R2)


@_float_for_scalars
def contact_modulus(E1, nu1, E2, nu2):
    """
    Return the contact modulus ``E*``, ``1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2`` (paper eq. 32).

    Johnson 1985, eq. (4.3). A rigid body has ``E = inf``.

    Parameters
    ----------
    E1, E2 : float or array_like, shape broadcastable
        Young's moduli of the two bodies, in Pa.
    nu1, nu2 : float or array_like, shape broadcastable
        Poisson's ratios (dimensionless).

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``E*`` in Pa.

    """
    E1, nu1, E2, nu2 = _arrays(E1, nu1, E2, nu2)
    with np.errstate(divide='ignore', invalid='ignore'):
        return 1.0 / ((1.0 - nu1 * nu1) / E1 + (1.0 - nu2 * nu2) / E2)


@_float_for_scalars
def tangential_compliance(G1, nu1, G2, nu2):
    """
    Return Mindlin's tangential compliance ``S = (2-nu1)/G1 + (2-nu2)/G2`` (paper eq. 47/48).

    Mindlin 1949; Johnson 1985, eq. (7.30): the no-slip tangential displacement of a circular
    contact of radius ``a`` under a force ``Q`` is ``Q S / (8 a)``.

    Parameters
    ----------
    G1, G2 : float or array_like, shape broadcastable
        Shear moduli of the two bodies, in Pa.
    nu1, nu2 : float or array_like, shape broadcastable
        Poisson's ratios (dimensionless).

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``S`` in 1/Pa.

    """
    G1, nu1, G2, nu2 = _arrays(G1, nu1, G2, nu2)
    with np.errstate(divide='ignore', invalid='ignore'):
        return (2.0 - nu1) / G1 + (2.0 - nu2) / G2


@_float_for_scalars
def torsional_modulus(G1, G2):
    """
    Return the torsional contact modulus ``G*``, ``1/G* = 1/G1 + 1/G2`` (paper eq. 58/59).

    Lubkin 1951; Johnson 1985, §7.3 (twist ``beta = 3 Mz / (16 G* a^3)``).

    Parameters
    ----------
    G1, G2 : float or array_like, shape broadcastable
        Shear moduli of the two bodies, in Pa.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``G*`` in Pa.

    """
    G1, G2 = _arrays(G1, G2)
    with np.errstate(divide='ignore', invalid='ignore'):
        return 1.0 / (1.0 / G1 + 1.0 / G2)


# --------------------------------------------------------------------------------------------
# Hertz normal contact
# --------------------------------------------------------------------------------------------

def _positive_load_cbrt(P, base):
    """Cube root of ``base`` where ``P > 0``; 0 where ``P <= 0``; NaN for NaN / negative base."""
    with np.errstate(invalid='ignore'):
        root = np.where(base >= 0.0, np.cbrt(np.abs(base)), _NAN)
        return np.where(P > 0.0, root, np.where(P <= 0.0, 0.0, _NAN))


@_float_for_scalars
def contact_radius(P, Rc, Estar):
    """
    Return the Hertz contact radius ``a = (3 P Rc / (4 E*))^(1/3)`` (paper eq. 37).

    Johnson 1985, eq. (4.22). ``P <= 0`` gives ``a = 0``.

    Parameters
    ----------
    P : float or array_like, shape broadcastable
        Normal load, in N.
    Rc : float or array_like, shape broadcastable
        Relative radius (:func:`relative_radius`), in m; must be > 0 (else NaN).
    Estar : float or array_like, shape broadcastable
        Contact modulus (:func:`contact_modulus`), in Pa.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``a`` in m.

    """
    P, Rc, Estar = _arrays(P, Rc, Estar)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        return _positive_load_cbrt(P, 0.75 * P * Rc / Estar)


@_float_for_scalars
def normal_approach(P, Rc, Estar):
    """
    Return the Hertz approach ``delta = a^2 / Rc = (9 P^2 / (16 Rc E*^2))^(1/3)`` (paper eq. 38).

    Johnson 1985, eq. (4.23). ``P <= 0`` gives ``delta = 0``.

    Parameters
    ----------
    P : float or array_like, shape broadcastable
        Normal load, in N.
    Rc : float or array_like, shape broadcastable
        Relative radius, in m (> 0).
    Estar : float or array_like, shape broadcastable
        Contact modulus, in Pa.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        Approach of distant points ``delta`` in m.

    """
    P, Rc, Estar = _arrays(P, Rc, Estar)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        return _positive_load_cbrt(P, 9.0 * P * P / (16.0 * Rc * Estar * Estar))


@_float_for_scalars
def hertz_load(delta, Rc, Estar):
    """
    Return the Hertz load ``P(delta) = (4/3) E* sqrt(Rc) delta^(3/2)`` (inverse of paper eq. 38).

    Johnson 1985, eq. (4.23) solved for ``P``. ``delta <= 0`` (separation) gives 0.

    Parameters
    ----------
    delta : float or array_like, shape broadcastable
        Normal approach, in m.
    Rc : float or array_like, shape broadcastable
        Relative radius, in m (> 0).
    Estar : float or array_like, shape broadcastable
        Contact modulus, in Pa.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        Normal load ``P`` in N.

    """
    delta, Rc, Estar = _arrays(delta, Rc, Estar)
    with np.errstate(invalid='ignore', over='ignore'):
        load = (4.0 / 3.0) * Estar * np.sqrt(Rc) * np.abs(delta) ** 1.5
        return np.where(delta > 0.0, load, np.where(delta <= 0.0, 0.0, _NAN))


_NORMAL_KINDS = {'tangent': 6.0, 'secant': 16.0 / 9.0}


@_float_for_scalars
def normal_stiffness(P, Rc, Estar, kind: str = 'tangent'):
    """
    Return the Hertz normal contact stiffness.

    ``kind='tangent'`` (default, the stiffness ``dP/d delta``; docs/contact_mechanics.md §1.3,
    Johnson 1985 eq. 4.23 differentiated): ``kn = 2 a E* = (6 P Rc E*^2)^(1/3)``.
    ``kind='secant'`` (the paper's eq. 39, which is ``P / delta``, not the stiffness):
    ``kn = (4/3) a E* = (16 P Rc E*^2 / 9)^(1/3)``, i.e. the tangent is 1.5 x the secant.
    ``P <= 0`` gives 0.

    Parameters
    ----------
    P : float or array_like, shape broadcastable
        Normal load, in N.
    Rc : float or array_like, shape broadcastable
        Relative radius, in m (> 0).
    Estar : float or array_like, shape broadcastable
        Contact modulus, in Pa.
    kind : {'tangent', 'secant'}, optional
        Which stiffness to return.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``kn`` in N/m.

    Raises
    ------
    ValueError
        For any other ``kind``.

    """
    c = _NORMAL_KINDS.get(kind) if isinstance(kind, str) else None
    if c is None:
        raise ValueError(f"kind must be 'tangent' or 'secant' (got {kind!r})")
    P, Rc, Estar = _arrays(P, Rc, Estar)
    with np.errstate(invalid='ignore', over='ignore'):
        return _positive_load_cbrt(P, c * P * Rc * Estar * Estar)


# --------------------------------------------------------------------------------------------
# Tangential (Mindlin) stiffness
# --------------------------------------------------------------------------------------------

def _capacity(mu, P):
    """``mu P`` where both are > 0, else 0 (avoids ``inf * 0``); NaN propagates."""
    with np.errstate(invalid='ignore', over='ignore'):
        cap = np.where((mu > 0.0) & (P > 0.0), mu * P, 0.0)
        return np.where(np.isnan(mu) | np.isnan(P), _NAN, cap)


@_float_for_scalars
def tangential_stiffness(a, S, Q=0.0, mu=_INF, P=_INF, partial_slip: bool = True):
    """
    Return the tangential contact stiffness ``kt``.

    No slip (Mindlin 1949; paper eq. 48): ``kt0 = 8 a / S``. With partial slip under a monotonic
    tangential load ``Q`` at constant ``P`` (Cattaneo-Mindlin; Johnson 1985, eq. 7.44
    differentiated, docs/contact_mechanics.md §1.4):
    ``kt = dQ/d delta_t = kt0 (1 - |Q|/(mu P))^(1/3)`` (``= 8 b / S`` with the stick radius
    ``b``), and 0 at or beyond gross slip (``|Q| >= mu P``). ``a <= 0``, ``P <= 0`` or
    ``mu <= 0`` with partial slip give 0.

    Parameters
    ----------
    a : float or array_like, shape broadcastable
        Contact radius, in m.
    S : float or array_like, shape broadcastable
        Tangential compliance (:func:`tangential_compliance`), in 1/Pa.
    Q : float or array_like, shape broadcastable, optional
        Tangential force magnitude, in N (the sign is ignored). Default 0.
    mu : float or array_like, shape broadcastable, optional
        Friction coefficient (dimensionless). Default ``inf`` (no slip).
    P : float or array_like, shape broadcastable, optional
        Normal load, in N. Default ``inf``.
    partial_slip : bool, optional
        Apply the partial-slip reduction (default True); False returns ``kt0``.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``kt`` in N/m.

    """
    a, S, Q, mu, P = _arrays(a, S, Q, mu, P)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        kt0 = np.where(a > 0.0, 8.0 * a / S, np.where(a <= 0.0, 0.0, _NAN))
        if not partial_slip:
            return kt0 + np.zeros_like(Q + mu + P)
        cap = _capacity(mu, P)
        ratio = np.where(cap > 0.0, np.abs(Q) / cap, np.where(np.isnan(cap), _NAN, _INF))
        factor = np.where(ratio >= 1.0, 0.0, np.cbrt(1.0 - np.minimum(ratio, 1.0)))
        return np.where(a > 0.0, kt0 * factor, kt0)


# --------------------------------------------------------------------------------------------
# Torsional (Lubkin) stiffness with the exact partial-slip law
# --------------------------------------------------------------------------------------------

_TABLE_INTERVALS = 8192


def _build_torsion_table(n: int = _TABLE_INTERVALS) -> tuple[np.ndarray, np.ndarray]:
    """
    Tabulate the stick ratio ``x = b/a`` against ``u = (1 - Mz/Mz,max)^(1/3)``.

    docs/contact_mechanics.md §1.6:
    ``Mz(x)/Mz,max = (64/(3 pi^2)) int_x^1 y^2 E(sqrt(1-y^2)) dy``, so
    ``1 - Mz/Mz,max = (64/(3 pi^2)) F(x)`` with ``F(x) = int_0^x y^2 E(k_y) dy``,
    ``k_y^2 = 1 - y^2`` (scipy's ``ellipe`` takes the parameter ``m = k^2 = 1 - y^2``).
    ``F`` is accumulated with 6-point Gauss-Legendre on ``n`` equal intervals of ``x`` (the
    total reproduces ``3 pi^2 / 64`` to ~1e-16). ``u`` is smooth and monotone in ``x`` at both
    ends (``u ~ x`` near full slip, where ``1 - Mz/Mz,max ~ (64/(9 pi^2)) x^3``), so linear
    interpolation of ``x(u)`` is accurate to ~5e-10 with ``n = 8192``.

    Returns
    -------
    u : numpy.ndarray, shape [n + 1]
        Strictly increasing from 0 to 1.
    x : numpy.ndarray, shape [n + 1]
        Stick ratios from 0 to 1.

    """
    x = np.linspace(0.0, 1.0, n + 1)
    nodes, weights = np.polynomial.legendre.leggauss(6)
    half = 0.5 * np.diff(x)
    y = (0.5 * (x[:-1] + x[1:]))[:, None] + half[:, None] * nodes[None, :]
    f = y * y * ellipe(1.0 - y * y)
    F = np.concatenate(([0.0], np.cumsum(half * (f @ weights))))
    u = np.cbrt(np.clip(F * (64.0 / (3.0 * math.pi ** 2)), 0.0, 1.0))
    u[0], u[-1] = 0.0, 1.0
    if not np.all(np.diff(u) > 0.0):  # pragma: no cover - a build error, not a runtime case
        raise RuntimeError('torsion stick-ratio table is not monotone')
    return u, x


_TORSION_U, _TORSION_X = _build_torsion_table()
_TORSION_U_LIST = _TORSION_U.tolist()
_TORSION_X_LIST = _TORSION_X.tolist()
_TORSION_LAST = len(_TORSION_U_LIST) - 1


# np.interp(u, _TORSION_U, _TORSION_X) for many u at once, without its per-value bisection:
# u in bucket floor(u B) lies at most one table node above the bucket's first (checked below).
_BUCKETS = 16384
_BUCKET_START = np.searchsorted(_TORSION_U, np.arange(_BUCKETS + 1) / _BUCKETS, 'right') - 1
if np.diff(_BUCKET_START).max() > 1:  # pragma: no cover - a build error, not a runtime case
    raise RuntimeError('torsion table: more than one node per bucket')
_TORSION_U_NEXT = np.append(_TORSION_U[1:], _INF)
_TORSION_SLOPE = np.diff(_TORSION_X) / np.diff(_TORSION_U)


def _interp_torsion(u):
    """``np.interp(u, _TORSION_U, _TORSION_X)``, with the same operations (so the same bits)."""
    nan = np.isnan(u)
    u0 = np.clip(np.where(nan, 0.0, u), 0.0, 1.0)  # the table spans [0, 1]
    j = _BUCKET_START[(u0 * _BUCKETS).astype(np.intp)]
    j += _TORSION_U_NEXT[j] <= u0
    k = np.minimum(j, _TORSION_LAST - 1)
    x = _TORSION_SLOPE[k] * (u0 - _TORSION_U[k]) + _TORSION_X[k]
    x = np.where(_TORSION_U[j] == u0, _TORSION_X[j], x)
    return np.where(nan, _NAN, x)


def _stick_ratio(r):
    """Stick ratio ``b/a`` of |moment ratio| ``r`` (array): the table at ``u = (1 - r)^(1/3)``."""
    r = np.abs(np.asarray(r, dtype=float))
    u = np.cbrt(1.0 - np.clip(r, 0.0, 1.0))
    return _interp_torsion(u)


@_float_for_scalars
def stick_radius_ratio_torsion(moment_ratio):
    """
    Return the torsional stick-zone ratio ``x = b/a`` for a spin moment ratio ``Mz/Mz,max``.

    Exact partial-slip torsion of a Hertz contact (docs/contact_mechanics.md §1.6, re-derived from
    the Reissner-Sagoci building block; agrees qualitatively with Lubkin 1951 and Deresiewicz
    1954):
    ``x`` solves ``Mz/Mz,max = (64/(3 pi^2)) int_x^1 y^2 E(sqrt(1-y^2)) dy``, with
    ``Mz,max = (3 pi/16) mu P a``. Inverted from a table built once at import (accuracy ~1e-9).

    Parameters
    ----------
    moment_ratio : float or array_like, shape [...]
        ``|Mz| / Mz,max`` (dimensionless; the sign is ignored). ``0`` gives 1 (full stick),
        ``>= 1`` gives 0 (full slip).

    Returns
    -------
    float or numpy.ndarray, shape [...]
        ``b/a`` in [0, 1] (dimensionless).

    """
    return _stick_ratio(moment_ratio)


def _spin_capacity(mu, P, a):
    with np.errstate(invalid='ignore', over='ignore'):
        cap = np.where((mu > 0.0) & (P > 0.0) & (a > 0.0), _SPIN * mu * P * a, 0.0)
        return np.where(np.isnan(mu) | np.isnan(P) | np.isnan(a), _NAN, cap)


@_float_for_scalars
def max_spin_moment(mu, P, a):
    """
    Return the full-slip spin moment ``Mz,max = (3 pi / 16) mu P a``.

    docs/contact_mechanics.md §1.5: ``int_0^a mu p(r) r 2 pi r dr`` for the Hertz pressure
    ``p = p0 sqrt(1 - r^2/a^2)``, ``p0 = 3 P / (2 pi a^2)`` (Johnson 1985, §7.3; Lubkin 1951).
    0 if any of ``mu``, ``P``, ``a`` is <= 0.

    Parameters
    ----------
    mu : float or array_like, shape broadcastable
        Friction coefficient (dimensionless).
    P : float or array_like, shape broadcastable
        Normal load, in N.
    a : float or array_like, shape broadcastable
        Contact radius, in m.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``Mz,max`` in N m.

    """
    mu, P, a = _arrays(mu, P, a)
    return _spin_capacity(mu, P, a)


@_float_for_scalars
def torsional_stiffness(a, Gstar, Mz=0.0, mu=_INF, P=_INF, partial_slip: bool = True):
    """
    Return the torsional (spin) contact stiffness ``ktau``.

    No slip (Lubkin 1951; paper eq. 59 corrected, docs/contact_mechanics.md §1.5):
    ``ktau0 = (16/3) G* a^3`` ``(= 4 (G*/E*) P Rc)``. With partial slip under a monotonic spin
    moment (docs/contact_mechanics.md §1.6): ``ktau = dMz/d beta = ktau0 (b/a)^3`` with the stick
    ratio ``b/a`` of :func:`stick_radius_ratio_torsion` at ``|Mz| / Mz,max``,
    ``Mz,max = (3 pi/16) mu P a``; 0 at or beyond full slip. ``a <= 0``, ``P <= 0`` or
    ``mu <= 0`` with partial slip give 0.

    Parameters
    ----------
    a : float or array_like, shape broadcastable
        Contact radius, in m.
    Gstar : float or array_like, shape broadcastable
        Torsional modulus (:func:`torsional_modulus`), in Pa.
    Mz : float or array_like, shape broadcastable, optional
        Spin moment about the contact normal, in N m (the sign is ignored). Default 0.
    mu : float or array_like, shape broadcastable, optional
        Friction coefficient (dimensionless). Default ``inf`` (no slip).
    P : float or array_like, shape broadcastable, optional
        Normal load, in N. Default ``inf``.
    partial_slip : bool, optional
        Apply the partial-slip reduction (default True); False returns ``ktau0``.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        ``ktau`` in N m/rad.

    """
    a, Gstar, Mz, mu, P = _arrays(a, Gstar, Mz, mu, P)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        kt0 = np.where(a > 0.0, (16.0 / 3.0) * Gstar * a ** 3, np.where(a <= 0.0, 0.0, _NAN))
        if not partial_slip:
            return kt0 + np.zeros_like(Mz + mu + P)
        cap = _spin_capacity(mu, P, a)
        ratio = np.where(cap > 0.0, np.abs(Mz) / cap, np.where(np.isnan(cap), _NAN, _INF))
        x = _stick_ratio(ratio)
        return np.where(a > 0.0, kt0 * x ** 3, kt0)


# --------------------------------------------------------------------------------------------
# Friction use and Hertz validity
# --------------------------------------------------------------------------------------------

def _use(load, cap):
    """Friction use ``|load| / cap``: 0 for no load, inf for no capacity, NaN propagates."""
    load = np.abs(load)
    with np.errstate(divide='ignore', invalid='ignore'):
        use = np.where(cap > 0.0, load / cap, _INF)
        use = np.where(load == 0.0, 0.0, use)
        return np.where(np.isnan(load) | np.isnan(cap), _NAN, use)


@_float_for_scalars
def friction_use(Q, Mz, mu, P, a):
    """
    Return the friction use of a contact under a combined tangential force and spin.

    The radial measure to the Hertzian limit surface (:func:`limit_surface.friction_use`;
    Goyal, Ruina & Papadopoulos 1991; docs/contact_mechanics.md §1.9) of the sliding use
    ``u_f = |Q| / (mu P)`` (Coulomb) and the spin use ``u_m = |Mz| / Mz,max``,
    ``Mz,max = (3 pi/16) mu P a`` (:func:`max_spin_moment`); 1 is the onset of gross slip. It
    equals ``u_f`` under pure sliding and ``u_m`` under pure spin, and exceeds
    ``max(u_f, u_m)`` under combined load (by up to 1/0.665 = 1.50 on the diagonal: the two
    modes share the same friction). With no capacity (``P <= 0``, ``mu <= 0`` or ``a <= 0``)
    a non-zero load gives ``inf`` and a zero load 0; NaN propagates.

    Parameters
    ----------
    Q : float or array_like, shape broadcastable
        Tangential force magnitude, in N.
    Mz : float or array_like, shape broadcastable
        Spin moment about the normal, in N m.
    mu : float or array_like, shape broadcastable
        Friction coefficient (dimensionless).
    P : float or array_like, shape broadcastable
        Normal load, in N.
    a : float or array_like, shape broadcastable
        Contact radius, in m.

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        Friction use (dimensionless, >= 0).

    """
    Q, Mz, mu, P, a = _arrays(Q, Mz, mu, P, a)
    slide = _use(Q, _capacity(mu, P))
    spin = _use(Mz, _spin_capacity(mu, P, a))
    use = limit_surface.friction_use_many(slide, spin)
    return np.where(np.isnan(slide) | np.isnan(spin), _NAN, use)


@_float_for_scalars
def hertz_validity(a, R1, R2):
    """
    Return the Hertz validity ratio ``a / min(R1, |R2|)`` (docs/contact_mechanics.md §1.8).

    Hertz theory needs ``a << R1, |R2|``; docs/design.md §3 flags a ratio above
    ``hertz_validity_ratio`` (default 0.2). A flat body (``inf``) drops out of the minimum.

    Parameters
    ----------
    a : float or array_like, shape broadcastable
        Contact radius, in m.
    R1, R2 : float or array_like, shape broadcastable
        Signed radii of curvature of the two bodies, in m (their magnitudes are used).

    Returns
    -------
    float or numpy.ndarray, broadcast shape
        The ratio (dimensionless).

    """
    a, R1, R2 = _arrays(a, R1, R2)
    with np.errstate(divide='ignore', invalid='ignore'):
        return a / np.minimum(np.abs(R1), np.abs(R2))


# --------------------------------------------------------------------------------------------
# Everything one contact needs, in one call (the per-sample hot path)
# --------------------------------------------------------------------------------------------

class ContactCoefficients(NamedTuple):
    """The coefficients of one contact (floats, or arrays of the broadcast shape)."""

    contact_radius: float
    normal_stiffness: float
    tangential_stiffness: float
    torsional_stiffness: float
    friction_use: float
    hertz_ratio: float


def _use_float(load: float, cap: float) -> float:
    """:func:`_use` for floats (fused path)."""
    load = abs(load)
    if load != load or cap != cap:
        return _NAN
    if load == 0.0:
        return 0.0
    if cap <= 0.0:
        return _INF
    return load / cap


def _stick_ratio_float(r: float) -> float:
    """:func:`_stick_ratio` for one float (bisection of the table lists; fused path)."""
    r = abs(r)
    if r >= 1.0:
        return 0.0
    if r <= 0.0:
        return 1.0
    if r != r:
        return _NAN
    u = (1.0 - r) ** _THIRD
    i = bisect_right(_TORSION_U_LIST, u)
    if i > _TORSION_LAST:
        return 1.0
    u0, u1 = _TORSION_U_LIST[i - 1], _TORSION_U_LIST[i]
    x0, x1 = _TORSION_X_LIST[i - 1], _TORSION_X_LIST[i]
    return x0 + (u - u0) * (x1 - x0) / (u1 - u0)


_limit_use = limit_surface.friction_use


def contact_coefficients_float(P: float, Q: float, Mz: float, R1: float, R2: float,
                               Estar: float, S: float, Gstar: float, mu: float,
                               partial_slip: bool = True, normal: str = 'tangent'
                               ) -> tuple[float, float, float, float, float, float]:
    """
    Return :func:`contact_coefficients` for Python floats (the 1 kHz hot path), without numpy.

    The formulas of eq. 29 (:func:`relative_radius`), 37 (:func:`contact_radius`), 39 or the
    tangent (:func:`normal_stiffness`), 48 with Mindlin partial slip
    (:func:`tangential_stiffness`), 59 with the exact Lubkin partial slip
    (:func:`torsional_stiffness`), :func:`friction_use` and :func:`hertz_validity`, fused into
    float arithmetic; equal to those functions to round-off (float ``** (1/3)`` and the bisected
    table lookup may differ from numpy's cube root and interpolation in the last bit). Every
    argument must be a ``float`` (pass them positionally); ``normal`` as in
    :func:`contact_coefficients`. A float error (a zero divisor) falls back to the array
    functions, whose inf/NaN it returns.

    Returns
    -------
    tuple of float
        The six :class:`ContactCoefficients` fields, as a plain tuple.

    """
    c = _NORMAL_KINDS.get(normal) if isinstance(normal, str) else None
    if c is None:
        raise ValueError(f"normal must be 'tangent' or 'secant' (got {normal!r})")
    try:
        inv = 1.0 / R1 + 1.0 / R2  # eq. 29
        Rc = 1.0 / inv if inv != 0.0 else _INF
        if P > 0.0:
            base = 0.75 * P * Rc / Estar  # eq. 37
            a = base ** _THIRD if base >= 0.0 else _NAN
            base = c * P * Rc * Estar * Estar  # tangent 2 a E* or secant eq. 39
            kn = base ** _THIRD if base >= 0.0 else _NAN
        else:
            a = kn = 0.0 if P <= 0.0 else _NAN
        # Full-slip spin moment (3 pi/16) mu P a, shared by eq. 59 and the friction use.
        if mu != mu or P != P or a != a:
            spin_cap = _NAN
        elif mu <= 0.0 or P <= 0.0 or a <= 0.0:
            spin_cap = 0.0
        else:
            spin_cap = _SPIN * mu * P * a
        if a > 0.0:
            kt = 8.0 * a / S  # eq. 48
            ktau = (16.0 / 3.0) * Gstar * a * a * a  # eq. 59
            if partial_slip and mu > 0.0 and P > 0.0 and spin_cap > 0.0:
                # The common case (NaN compares false): each load ratio once, shared by the
                # partial-slip laws and the friction use (the general branches below give the
                # same numbers).
                ratio = abs(Q) / (mu * P)
                spin = abs(Mz) / spin_cap
                kt = 0.0 if ratio >= 1.0 else kt * (1.0 - ratio) ** _THIRD
                x = _stick_ratio_float(spin)
                ktau = ktau * x * x * x
                if ratio == ratio and spin == spin:
                    return (a, kn, kt, ktau, _limit_use(ratio, spin),
                            a / min(abs(R1), abs(R2)))
            elif partial_slip:
                if mu != mu or P != P:
                    kt = _NAN
                elif mu <= 0.0 or P <= 0.0:
                    kt = 0.0
                else:
                    ratio = abs(Q) / (mu * P)
                    kt = 0.0 if ratio >= 1.0 else kt * (1.0 - ratio) ** _THIRD
                if spin_cap != spin_cap:
                    ktau = _NAN
                elif spin_cap <= 0.0:
                    ktau = 0.0
                else:
                    x = _stick_ratio_float(abs(Mz) / spin_cap)
                    ktau = ktau * x * x * x
        else:
            kt = ktau = 0.0 if a <= 0.0 else _NAN
        if mu != mu or P != P:
            slide = _NAN
        else:
            slide = _use_float(Q, mu * P if (mu > 0.0 and P > 0.0) else 0.0)
        spin = _use_float(Mz, spin_cap)
        if slide != slide or spin != spin:
            use = _NAN
        else:
            use = _limit_use(slide, spin)
        return a, kn, kt, ktau, use, a / min(abs(R1), abs(R2))
    except _FLOAT_ERRORS:
        # A zero divisor (e.g. mu P underflowing): numpy's rules give inf/NaN instead.
        return tuple(float(v) for v in _coefficients_arrays(
            P, Q, Mz, R1, R2, Estar, S, Gstar, mu, partial_slip, normal))


def contact_coefficients(P, Q, Mz, R1, R2, Estar, S, Gstar, mu, *, partial_slip: bool = True,
                         normal: str = 'tangent') -> ContactCoefficients:
    """
    Return every stiffness coefficient of one contact from its loads and constants.

    Composes, with the same formulas: :func:`relative_radius` (eq. 29), :func:`contact_radius`
    (eq. 37), :func:`normal_stiffness` (tangent ``2 a E*`` or secant eq. 39),
    :func:`tangential_stiffness` (eq. 48 with Mindlin partial slip), :func:`torsional_stiffness`
    (eq. 59 with the exact Lubkin partial slip), :func:`friction_use` and :func:`hertz_validity`.
    Scalars take :func:`contact_coefficients_float` (the node's per-finger path at 1 kHz).

    Parameters
    ----------
    P, Q : float or array_like
        Normal load and tangential force magnitude, in N.
    Mz : float or array_like
        Torsion about the normal, in N m.
    R1, R2 : float or array_like
        Signed radii of curvature of fingertip and object, in m (``inf`` flat).
    Estar, S, Gstar : float or array_like
        :func:`contact_modulus` (Pa), :func:`tangential_compliance` (1/Pa) and
        :func:`torsional_modulus` (Pa) of the material pair.
    mu : float or array_like
        Friction coefficient.
    partial_slip : bool, optional
        Apply the partial-slip reductions (default True).
    normal : {'tangent', 'secant'}, optional
        Normal stiffness kind (default tangent).

    Returns
    -------
    ContactCoefficients
        ``(contact_radius m, normal_stiffness N/m, tangential_stiffness N/m,
        torsional_stiffness N m/rad, friction_use, hertz_ratio)``.

    """
    c = _NORMAL_KINDS.get(normal) if isinstance(normal, str) else None
    if c is None:
        raise ValueError(f"normal must be 'tangent' or 'secant' (got {normal!r})")
    if _scalars(P, Q, Mz, R1, R2, Estar, S, Gstar, mu):
        return ContactCoefficients._make(contact_coefficients_float(
            float(P), float(Q), float(Mz), float(R1), float(R2), float(Estar), float(S),
            float(Gstar), float(mu), partial_slip, normal))
    return _coefficients_arrays(P, Q, Mz, R1, R2, Estar, S, Gstar, mu, partial_slip, normal)


def _coefficients_arrays(P, Q, Mz, R1, R2, Estar, S, Gstar, mu, partial_slip, normal):
    """Array path of :func:`contact_coefficients` (the single functions composed)."""
    Rc = relative_radius(R1, R2)
    a = contact_radius(P, Rc, Estar)
    return ContactCoefficients(
        a, normal_stiffness(P, Rc, Estar, kind=normal),
        tangential_stiffness(a, S, Q, mu, P, partial_slip=partial_slip),
        torsional_stiffness(a, Gstar, Mz, mu, P, partial_slip=partial_slip),
        friction_use(Q, Mz, mu, P, a), hertz_validity(a, R1, R2))
