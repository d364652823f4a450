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
Tests of the ellipsoidal fingertip geometry against closed forms written here.

Curvatures are checked against the first and second fundamental forms of the parametrisation
``x = o + (a sin(th) cos(ph), b sin(th) sin(ph), c cos(th))``, normals against a finite-difference
gradient of the implicit function, and the point maps by round trips.
"""
from __future__ import annotations

import dataclasses
import math

from grasp_stiffness_ros.core.fingertip import Fingertip
import numpy as np
import pytest


def _param_point(center, radii, th, ph):
    """
    Surface point and analytic derivatives of the parametrisation.

    Parameters
    ----------
    center, radii : array_like, shape (3,)
        Ellipsoid centre and semi-axes [m].
    th, ph : numpy.ndarray, shape (N,)
        Polar and azimuthal parameters [rad].

    Returns
    -------
    tuple of numpy.ndarray, each shape (N, 3)
        ``x, x_th, x_ph, x_thth, x_thph, x_phph`` [m].

    """
    a, b, c = radii
    st, ct, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
    zero = np.zeros_like(th)
    x = np.asarray(center) + np.stack((a * st * cp, b * st * sp, c * ct), axis=-1)
    x_t = np.stack((a * ct * cp, b * ct * sp, -c * st), axis=-1)
    x_p = np.stack((-a * st * sp, b * st * cp, zero), axis=-1)
    x_tt = np.stack((-a * st * cp, -b * st * sp, -c * ct), axis=-1)
    x_tp = np.stack((-a * ct * sp, b * ct * cp, zero), axis=-1)
    x_pp = np.stack((-a * st * cp, -b * st * sp, zero), axis=-1)
    return x, x_t, x_p, x_tt, x_tp, x_pp


def _fundamental_forms(center, radii, th, ph):
    """
    Gaussian curvature and principal radii from the fundamental forms (independent reference).

    Parameters
    ----------
    center, radii : array_like, shape (3,)
        Ellipsoid centre and semi-axes [m].
    th, ph : numpy.ndarray, shape (N,)
        Parameters [rad].

    Returns
    -------
    tuple
        Points (N, 3) [m], Gaussian curvature (N,) [1/m^2], principal radii (N, 2) ascending [m].

    """
    x, x_t, x_p, x_tt, x_tp, x_pp = _param_point(center, radii, th, ph)
    nrm = np.cross(x_t, x_p)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    e, f, g = (np.sum(x_t * x_t, -1), np.sum(x_t * x_p, -1), np.sum(x_p * x_p, -1))
    ll, mm, nn = (np.sum(x_tt * nrm, -1), np.sum(x_tp * nrm, -1), np.sum(x_pp * nrm, -1))
    det1 = e * g - f * f
    k_gauss = (ll * nn - mm * mm) / det1
    h_mean = (e * nn - 2.0 * f * mm + g * ll) / (2.0 * det1)
    disc = np.sqrt(np.maximum(h_mean * h_mean - k_gauss, 0.0))
    kappa = np.abs(np.stack((h_mean + disc, h_mean - disc), axis=-1))
    return x, k_gauss, np.sort(1.0 / kappa, axis=-1)


@pytest.fixture
def rng():
    """
    Seeded generator.

    Returns
    -------
    numpy.random.Generator
        Deterministic RNG.

    """
    return np.random.default_rng(20240517)


@pytest.mark.parametrize('radii', [
    (0.0, 0.01, 0.01), (-0.01, 0.01, 0.01), (np.nan, 0.01, 0.01), (np.inf, 0.01, 0.01),
    (0.01, 0.01), (0.01, 0.01, 0.01, 0.01),
])
def test_invalid_radii_raise(radii):
    with pytest.raises(ValueError, match='radii'):
        Fingertip((0.0, 0.0, 0.0), radii)


@pytest.mark.parametrize('center', [(np.nan, 0.0, 0.0), (0.0, np.inf, 0.0), (0.0, 0.0), 'abc'])
def test_invalid_center_raise(center):
    with pytest.raises(ValueError, match='center'):
        Fingertip(center, (0.01, 0.01, 0.01))


def test_frozen_hashable_and_normalised():
    tip = Fingertip(np.array([0.0, 0.0, 0.02]), [0.01, 0.012, 0.015])
    assert tip == Fingertip((0, 0, 0.02), (0.01, 0.012, 0.015))
    assert hash(tip) == hash(Fingertip((0, 0, 0.02), (0.01, 0.012, 0.015)))
    assert tip.center == (0.0, 0.0, 0.02) and isinstance(tip.radii[0], float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        tip.radii = (1.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        tip.center_array[0] = 1.0
    assert Fingertip.sphere((0, 0, 0), 0.01).is_sphere and not tip.is_sphere
    assert tip.size == 0.015


def test_surface_value_sign_and_centre():
    tip = Fingertip((0.001, 0.002, 0.003), (0.01, 0.02, 0.03))
    assert tip.surface_value(tip.center) == pytest.approx(-1.0)
    # (x - o) = (r_x / 2, 0, 0): S = 1/4 - 1 ; along z at twice the semi-axis: S = 4 - 1.
    assert tip.surface_value((0.006, 0.002, 0.003)) == pytest.approx(-0.75)
    assert tip.surface_value((0.001, 0.002, 0.063)) == pytest.approx(3.0)


def test_sphere_curvature(rng):
    radius = 0.0125
    tip = Fingertip.sphere(rng.uniform(-0.03, 0.03, 3), radius)
    u = rng.normal(size=(500, 3))
    x = tip.center_array + radius * u / np.linalg.norm(u, axis=1, keepdims=True)
    np.testing.assert_allclose(tip.gaussian_curvature(x), 1.0 / radius ** 2, rtol=1e-12)
    np.testing.assert_allclose(tip.mean_radius_of_curvature(x), radius, rtol=1e-12)
    np.testing.assert_allclose(tip.principal_radii_of_curvature(x), radius, rtol=1e-9)
    assert tip.max_radius_of_curvature() == pytest.approx(radius, rel=1e-15)


def test_principal_radii_at_the_axes():
    a, b, c = 0.01, 0.014, 0.02
    o = np.array([0.003, -0.004, 0.05])
    tip = Fingertip(o, (a, b, c))
    expected = {
        (a, 0, 0): (b * b / a, c * c / a), (0, b, 0): (a * a / b, c * c / b),
        (0, 0, c): (a * a / c, b * b / c), (0, 0, -c): (a * a / c, b * b / c),
    }
    for d, radii in expected.items():
        x = o + np.array(d, dtype=float)
        np.testing.assert_allclose(tip.principal_radii_of_curvature(x), sorted(radii),
                                   rtol=1e-12)
        assert tip.mean_radius_of_curvature(x) == pytest.approx(np.sqrt(np.prod(radii)),
                                                                rel=1e-12)
        assert tip.gaussian_curvature(x) == pytest.approx(1.0 / np.prod(radii), rel=1e-12)


def test_curvatures_match_fundamental_forms(rng):
    for _ in range(5):
        radii = rng.uniform(0.005, 0.03, 3)
        center = rng.uniform(-0.05, 0.05, 3)
        tip = Fingertip(center, radii)
        th = rng.uniform(0.05, np.pi - 0.05, 400)
        ph = rng.uniform(-np.pi, np.pi, 400)
        x, k_gauss, principal = _fundamental_forms(center, radii, th, ph)
        np.testing.assert_allclose(tip.gaussian_curvature(x), k_gauss, rtol=1e-9)
        np.testing.assert_allclose(tip.mean_radius_of_curvature(x), 1.0 / np.sqrt(k_gauss),
                                   rtol=1e-9)
        np.testing.assert_allclose(tip.principal_radii_of_curvature(x), principal, rtol=1e-6)
        bound = max(radii) ** 2 / min(radii)
        assert np.all(principal <= bound * (1 + 1e-9))
        assert tip.max_radius_of_curvature() == pytest.approx(bound, rel=1e-15)


def test_off_surface_point_is_projected_radially():
    tip = Fingertip((0.0, 0.0, 0.0), (0.01, 0.014, 0.02))
    x = np.array([0.02, 0.0, 0.0])  # twice the semi-axis along x: projects to (a, 0, 0)
    assert tip.mean_radius_of_curvature(x) == pytest.approx(0.014 * 0.02 / 0.01, rel=1e-12)


def test_normal_matches_finite_difference_gradient(rng):
    tip = Fingertip(rng.uniform(-0.02, 0.02, 3), (0.011, 0.017, 0.008))
    th = rng.uniform(0.1, np.pi - 0.1, 200)
    ph = rng.uniform(-np.pi, np.pi, 200)
    x = _param_point(tip.center, tip.radii, th, ph)[0]
    h = 1e-7
    grad = np.stack([(tip.surface_value(x + h * e) - tip.surface_value(x - h * e)) / (2 * h)
                     for e in np.eye(3)], axis=-1)
    grad /= np.linalg.norm(grad, axis=-1, keepdims=True)
    n = tip.outward_normal(x)
    np.testing.assert_allclose(n, grad, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, rtol=1e-14)
    assert np.all(np.sum(n * (x - tip.center_array), axis=-1) > 0.0)  # outward


def test_point_from_normal_round_trip(rng):
    tip = Fingertip(rng.uniform(-0.02, 0.02, 3), (0.009, 0.021, 0.013))
    n = rng.normal(size=(1000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    x = tip.point_from_normal(3.7 * n)  # any length
    np.testing.assert_allclose(tip.surface_value(x), 0.0, atol=1e-13)
    np.testing.assert_allclose(tip.outward_normal(x), n, atol=1e-13)
    # Opposite direction: from a parametrised point, its analytic normal maps back to it.
    th = rng.uniform(0.0, np.pi, 300)
    ph = rng.uniform(-np.pi, np.pi, 300)
    xp, x_t, x_p = _param_point(tip.center, tip.radii, th, ph)[:3]
    nrm = np.cross(x_t, x_p)
    nrm *= np.sign(np.sum(nrm * (xp - tip.center_array), axis=-1))[:, None]
    ok = np.linalg.norm(nrm, axis=-1) > 1e-6  # the poles have a degenerate parametrisation
    np.testing.assert_allclose(tip.point_from_normal(nrm[ok]), xp[ok], atol=1e-15)


def test_point_from_direction(rng):
    tip = Fingertip(rng.uniform(-0.02, 0.02, 3), (0.009, 0.021, 0.013))
    u = rng.normal(size=(200, 3))
    x = tip.point_from_direction(u)
    np.testing.assert_allclose(tip.surface_value(x), 0.0, atol=1e-13)
    d = x - tip.center_array
    np.testing.assert_allclose(np.cross(d, u), 0.0, atol=1e-15)
    assert np.all(np.sum(d * u, axis=-1) > 0.0)


def test_vectorised_shapes(rng):
    tip = Fingertip((0.0, 0.0, 0.01), (0.01, 0.012, 0.02))
    x = tip.point_from_direction(rng.normal(size=(4, 5, 3)))
    assert tip.surface_value(x).shape == (4, 5)
    assert tip.outward_normal(x).shape == (4, 5, 3)
    assert tip.gaussian_curvature(x).shape == (4, 5)
    assert tip.mean_radius_of_curvature(x).shape == (4, 5)
    assert tip.principal_radii_of_curvature(x).shape == (4, 5, 2)
    single = tip.mean_radius_of_curvature(x[1, 2])
    assert np.ndim(single) == 0
    assert single == pytest.approx(tip.mean_radius_of_curvature(x)[1, 2], rel=1e-15)


def _normal_curvature_fd(tip, x, t, h=2e-5):
    """
    Return the normal-section curvature along unit tangent ``t`` by finite differences.

    Step ``h`` along ``t`` and back onto the surface along the normal (bisection of S), then
    ``kappa = 2 s / h^2`` from the normal drop ``s`` (both sides averaged: O(h^2)).
    """
    n = tip.outward_normal(x)
    drops = []
    for sign in (1.0, -1.0):
        q = x + sign * h * t
        lo, hi = -1e-3, 1e-3
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if tip.surface_value(q + mid * n) > 0.0:
                hi = mid
            else:
                lo = mid
        drops.append(-0.5 * (lo + hi))
    return 2.0 * np.mean(drops) / h ** 2


def test_principal_frame_against_finite_differences():
    tip = Fingertip((0.001, -0.002, 0.003), (0.009, 0.012, 0.020))
    rng = np.random.default_rng(4)
    x = tip.point_from_direction(rng.normal(size=(6, 3)))
    R_major, R_minor, d1 = tip.principal_frame(x)
    for i in range(len(x)):
        n = tip.outward_normal(x[i])
        assert abs(d1[i] @ n) < 1e-12 and np.linalg.norm(d1[i]) == pytest.approx(1.0)
        d2 = np.cross(n, d1[i])
        k1 = _normal_curvature_fd(tip, x[i], d1[i])
        k2 = _normal_curvature_fd(tip, x[i], d2)
        assert 1.0 / R_major[i] == pytest.approx(k1, rel=1e-4)
        assert 1.0 / R_minor[i] == pytest.approx(k2, rel=1e-4)
        # d1 is the flattest direction: no tangent direction curves less (Euler's theorem).
        for phi in np.linspace(0.0, np.pi, 7)[1:-1]:
            t = math.cos(phi) * d1[i] + math.sin(phi) * d2
            k = _normal_curvature_fd(tip, x[i], t)
            assert k == pytest.approx(k1 * math.cos(phi) ** 2 + k2 * math.sin(phi) ** 2,
                                      rel=1e-4)
        # the float path: the same numbers
        fM, fm, fd = tip.principal_frame_float(tuple(x[i]))
        assert (fM, fm) == pytest.approx((R_major[i], R_minor[i]), rel=1e-13)
        assert abs(abs(np.dot(fd, d1[i])) - 1.0) < 1e-12
    np.testing.assert_allclose(np.sort(np.c_[R_minor, R_major], axis=1),
                               tip.principal_radii_of_curvature(x), rtol=1e-12)
    # A sphere: both radii are the radius, the direction any tangent.
    ball = Fingertip.sphere((0.0, 0.0, 0.0), 0.01)
    p = ball.point_from_direction(np.array([0.3, -0.2, 0.9]))
    R_major, R_minor, d = ball.principal_frame(p)
    assert (R_major, R_minor) == pytest.approx((0.01, 0.01), rel=1e-12)
    assert abs(d @ ball.outward_normal(p)) < 1e-12
