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
The Hertzian limit surface against closed forms and an independent 2-D quadrature.

The module integrates along rays from the centre of rotation (COR) with elementary radial
integrals; the checks here integrate the Coulomb traction ``mu p(r) (-v / |v|)`` over the disc in
polar coordinates about the *contact centre* with nested adaptive ``scipy.integrate.quad`` instead.
"""
import math

from grasp_stiffness_ros.core import limit_surface as ls
import numpy as np
import pytest
from scipy.integrate import quad


def _slip_loads(c):
    """
    (u_f, u_m) at gross slip for a COR at (c, 0) (a = mu = P = 1), by nested adaptive quadrature.

    Velocity of a contact point r about the COR C: v = z x (r - C); the friction traction is
    -p(r) v / |v| with p = (3 / (2 pi)) sqrt(1 - r^2). Force and moment about the centre.
    """
    p0 = 3.0 / (2.0 * math.pi)

    def traction(phi, r):
        x, y = r * math.cos(phi), r * math.sin(phi)
        vx, vy = -y, x - c  # z x (r - C)
        n = math.hypot(vx, vy)
        if n == 0.0:
            return 0.0, 0.0, 0.0
        p = p0 * math.sqrt(max(0.0, 1.0 - r * r))
        tx, ty = -p * vx / n, -p * vy / n
        return tx * r, ty * r, (x * ty - y * tx) * r  # r dr dphi area element

    # The COR lies on the x axis: by the mirror symmetry y -> -y, f_x = 0 and the f_y and m_z
    # integrands are even in phi, so integrate phi over [0, pi] and double. Nested adaptive quad
    # with the COR radius r = c as a break point (the traction direction jumps at the COR).
    def integral(k):
        def inner(r):
            return quad(lambda phi: traction(phi, r)[k], 0.0, math.pi, epsabs=1e-12,
                        epsrel=1e-12, limit=200)[0]
        points = [c] if c < 1.0 else None
        return 2.0 * quad(inner, 0.0, 1.0, points=points, epsabs=1e-11, epsrel=1e-11,
                          limit=200)[0]

    fy, mz = integral(1), integral(2)
    return abs(fy), abs(mz) / (3.0 * math.pi / 16.0)


def test_closed_form_ends():
    # Pure sliding: |f_t| = mu P (Coulomb); pure spin: (3 pi/16) mu P a (Lubkin 1951, Johnson
    # 1985 section 7.3). In normalised loads both are 1, and the friction use is the load.
    assert ls.friction_use(1.0, 0.0) == pytest.approx(1.0, abs=1e-15)
    assert ls.friction_use(0.0, 1.0) == pytest.approx(1.0, abs=1e-15)
    assert ls.friction_use(0.37, 0.0) == pytest.approx(0.37, rel=1e-15)
    assert ls.friction_use(0.0, 0.81) == pytest.approx(0.81, rel=1e-15)
    # The same ends from the physical loads: mu = 0.5, P = 4 N, a = 2 mm.
    mu, P, a = 0.5, 4.0, 0.002
    assert ls.combined_friction_use(mu * P, 0.0, mu, P, a) == pytest.approx(1.0, abs=1e-15)
    spin = 3.0 * math.pi / 16.0 * mu * P * a
    assert ls.combined_friction_use(0.0, spin, mu, P, a) == pytest.approx(1.0, abs=1e-15)
    # And from the direct curve evaluation: COR at the centre and at infinity.
    u_f, u_m = ls.surface_point([0.0, 2.0])
    np.testing.assert_allclose(u_f, [0.0, 1.0], atol=1e-14)
    np.testing.assert_allclose(u_m, [1.0, 0.0], atol=1e-14)


@pytest.mark.parametrize('c', [0.25, 0.9, 1.5, 4.0])
def test_independent_quadrature_points_lie_on_the_surface(c):
    u_f, u_m = _slip_loads(c)
    assert ls.friction_use(u_f, u_m) == pytest.approx(1.0, abs=1e-6)
    # The module's own curve evaluation at the same COR agrees with the quadrature.
    s = c if c < 1.0 else 2.0 - 1.0 / c
    f, m = ls.surface_point([s])
    assert f[0] == pytest.approx(u_f, abs=1e-7)
    assert m[0] == pytest.approx(u_m, abs=1e-7)


def test_diagonal_gross_slip_point():
    # Force and spin shared equally: gross slip at u_f = u_m = 0.6655 (not 1, not 0.5).
    u_f, u_m = _slip_loads(0.6262761)  # the COR distance of the diagonal point
    assert u_f == pytest.approx(u_m, abs=1e-6)
    assert u_f == pytest.approx(0.66547, abs=1e-5)
    assert ls.DIAGONAL_USE == pytest.approx(u_f, abs=1e-6)
    assert ls.friction_use(0.66547, 0.66547) == pytest.approx(1.0, abs=2e-5)
    assert ls.friction_use(0.5, 0.5) == pytest.approx(0.5 / 0.6654675, rel=1e-6)


def test_radial_homogeneity():
    rng = np.random.default_rng(1)
    u = rng.uniform(0.0, 2.0, size=(200, 2))
    k = rng.uniform(0.01, 50.0, size=200)
    base = ls.friction_use_many(u[:, 0], u[:, 1])
    np.testing.assert_allclose(ls.friction_use_many(k * u[:, 0], k * u[:, 1]), k * base,
                               rtol=1e-13)
    for (x, y), kk, b in zip(u[:20], k[:20], base[:20]):
        assert ls.friction_use(kk * x, kk * y) == pytest.approx(kk * b, rel=1e-13)


def test_interpolation_error_bound():
    # Dense direct evaluation of the curve (parameters between the table's nodes): every point
    # must have friction use 1 within the stated bound.
    s = np.linspace(0.0, 2.0, 20011)
    u_f, u_m = ls.surface_point(s)
    err = np.abs(ls.friction_use_many(u_f, u_m) - 1.0)
    assert err.max() <= ls.INTERPOLATION_ERROR
    # Midpoints in polar angle, where linear interpolation errs most.
    theta = (np.arange(ls.TABLE_INTERVALS) + 0.5) * (0.5 * math.pi / ls.TABLE_INTERVALS)
    s_mid = np.interp(theta, np.arctan2(u_m, u_f)[::-1], s[::-1])
    f, m = ls.surface_point(s_mid)
    assert np.abs(ls.friction_use_many(f, m) - 1.0).max() <= ls.INTERPOLATION_ERROR


def test_convex_and_between_the_two_simple_rules():
    # The surface lies outside the diamond u_f + u_m = 1 and inside the square max = 1.
    rng = np.random.default_rng(2)
    u = rng.uniform(0.0, 1.0, size=(1000, 2))
    use = ls.friction_use_many(u[:, 0], u[:, 1])
    assert np.all(use <= u.sum(axis=1) + 1e-12)
    assert np.all(use >= u.max(axis=1) - 1e-12)


def test_scalar_and_array_paths_agree_and_edge_values():
    rng = np.random.default_rng(3)
    u = rng.uniform(-3.0, 3.0, size=(500, 2))
    many = ls.friction_use_many(u[:, 0], u[:, 1])
    one = np.array([ls.friction_use(x, y) for x, y in u])
    np.testing.assert_allclose(one, many, rtol=1e-15, atol=0.0)
    assert ls.friction_use(0.0, 0.0) == 0.0
    assert math.isnan(ls.friction_use(math.nan, 0.2))
    assert ls.friction_use(math.inf, 0.2) == math.inf
    out = ls.friction_use_many([0.0, math.nan, math.inf], [0.0, 0.1, 0.0])
    assert out[0] == 0.0 and math.isnan(out[1]) and out[2] == math.inf
    assert ls.combined_friction_use(0.0, 0.0, 0.5, 0.0, 0.0) == 0.0
    assert ls.combined_friction_use(0.1, 0.0, 0.5, 0.0, 0.0) == math.inf
    arr = ls.combined_friction_use(np.array([0.0, 0.1, 1.0]), 0.0, 0.5, np.array([0.0, 0.0, 4.0]),
                                   0.002)
    np.testing.assert_allclose(arr, [0.0, math.inf, 0.5])
