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
Elliptical Hertz contact against independent results.

* the eccentricity against scipy's ``brentq`` on Johnson's eq. (4.39) with ``ellipk``/``ellipe``;
* the whole normal solution against Boussinesq's integral of the Hertz pressure (the surface
  displacement inside the ellipse must be ``delta - A x^2 - B y^2``);
* kn against a finite difference of delta(P); the circle against the circular Hertz functions;
* Mindlin's tangential compliances against Cerruti's integral over the no-slip traction.
"""
import math

from grasp_stiffness_ros.core import contact_stiffness as cs
from grasp_stiffness_ros.core import elliptic_hertz as eh
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

ESTAR = 3.0e6  # Pa
P = 2.0  # N


def _johnson_ratio(m):
    """B/A of Johnson 1985 eq. 4.39 at parameter m = e^2 (scipy takes the parameter)."""
    K, E = ellipk(m), ellipe(m)
    return (E / (1.0 - m) - K) / (K - E)


def _reference(P, A, B, Estar):
    """Return (a, b, delta, kn, m) from brentq on eq. 4.39 and Johnson's closed forms (A <= B)."""
    m = brentq(lambda m: _johnson_ratio(m) - B / A, 1e-12, 1.0 - 1e-15, xtol=1e-16,
               rtol=1e-15)
    K, E = ellipk(m), ellipe(m)
    a = (3.0 * P * (K - E) / (2.0 * math.pi * A * Estar * m)) ** (1.0 / 3.0)
    delta = 3.0 * P * K / (2.0 * math.pi * a * Estar)
    return a, a * math.sqrt(1.0 - m), delta, 1.5 * P / delta, m


@pytest.mark.parametrize('ratio', [1.001, 1.3, 4.0, 7.0, 37.0, 900.0, 9000.0])
def test_eccentricity_against_brentq(ratio):
    m = brentq(lambda m: _johnson_ratio(m) - ratio, 1e-12, 1.0 - 1e-15, xtol=1e-16, rtol=1e-15)
    assert float(eh.eccentricity(ratio)) == pytest.approx(math.sqrt(m), rel=1e-9)
    assert float(eh.eccentricity(1.0 / ratio)) == pytest.approx(math.sqrt(m), rel=1e-9)


def test_table_accuracy_against_independent_solution():
    rng = np.random.default_rng(4)
    ratios = np.exp(rng.uniform(0.0, math.log(eh.MAX_RATIO), 60))
    worst = 0.0
    for r in ratios:
        A = 25.0
        B = A * r
        ref = _reference(P, A, B, ESTAR)
        got = eh.elliptic_contact(P, A, B, ESTAR)
        for g, x in zip((got.a, got.b, got.delta, got.kn), ref[:4]):
            worst = max(worst, abs(g / x - 1.0))
        assert got.e == pytest.approx(math.sqrt(ref[4]), rel=1e-6)
    assert worst <= eh.TABLE_ERROR
    # Beyond the table the exact solver takes over.
    ref = _reference(P, 1.0, 3e4, ESTAR)
    got = eh.elliptic_contact(P, 1.0, 3e4, ESTAR)
    assert got.kn == pytest.approx(ref[3], rel=1e-9)
    assert got.a == pytest.approx(ref[0], rel=1e-9)


def _boussinesq_displacement(x0, y0, a, b, p0, Estar):
    """u_z at (x0, y0) from p0 sqrt(1 - x^2/a^2 - y^2/b^2): (1/(pi E*)) int p / rho dA."""
    def inner(phi):
        c, s = math.cos(phi), math.sin(phi)
        # 1 - (x0 + r c)^2/a^2 - (y0 + r s)^2/b^2 = -(q2 r^2 + q1 r + q0)
        q2 = c * c / a ** 2 + s * s / b ** 2
        q1 = 2.0 * (x0 * c / a ** 2 + y0 * s / b ** 2)
        q0 = x0 ** 2 / a ** 2 + y0 ** 2 / b ** 2 - 1.0
        rmax = (-q1 + math.sqrt(q1 * q1 - 4.0 * q2 * q0)) / (2.0 * q2)
        return quad(lambda r: p0 * math.sqrt(max(0.0, -(q2 * r * r + q1 * r + q0))), 0.0, rmax,
                    epsabs=0.0, epsrel=1e-12)[0]
    return quad(inner, 0.0, 2.0 * math.pi, epsabs=0.0, epsrel=1e-11, limit=200)[0] / (
        math.pi * Estar)


@pytest.mark.parametrize('R1_major, R1_minor, R2', [(0.04, 0.01, math.inf),
                                                    (0.04, 0.01, -0.08),
                                                    (0.012, 0.0144, 0.03)])
def test_normal_solution_satisfies_the_contact_condition(R1_major, R1_minor, R2):
    A, B = eh.relative_curvatures(R1_major, R1_minor, R2)
    c = eh.elliptic_contact(P, A, B, ESTAR)
    p0 = 3.0 * P / (2.0 * math.pi * c.a * c.b)
    for x0, y0 in ((0.0, 0.0), (0.5 * c.a, 0.0), (0.0, 0.6 * c.b), (0.3 * c.a, -0.4 * c.b)):
        u = _boussinesq_displacement(x0, y0, c.a, c.b, p0, ESTAR)
        assert u == pytest.approx(c.delta - A * x0 ** 2 - B * y0 ** 2, rel=1e-6)


def test_tangent_stiffness_is_the_derivative_of_the_approach():
    A, B = eh.relative_curvatures(0.04, 0.01, 0.03)
    for load in (0.1, 2.0, 30.0):
        h = 1e-5 * load
        d_hi = eh.elliptic_contact(load + h, A, B, ESTAR).delta
        d_lo = eh.elliptic_contact(load - h, A, B, ESTAR).delta
        assert eh.elliptic_contact(load, A, B, ESTAR).kn == pytest.approx(
            2.0 * h / (d_hi - d_lo), rel=1e-7)


def test_circle_reduces_to_circular_hertz():
    for R1, R2 in ((0.01, 0.04), (0.01, math.inf), (0.01, -0.04)):
        A, B = eh.relative_curvatures(R1, R1, R2)
        Rc = cs.relative_radius(R1, R2)
        c = eh.elliptic_contact(P, A, B, ESTAR)
        a = cs.contact_radius(P, Rc, ESTAR)
        assert c.a == pytest.approx(a, rel=1e-14)
        assert c.b == pytest.approx(a, rel=1e-14)
        assert c.e == 0.0
        assert c.kn == pytest.approx(2.0 * a * ESTAR, rel=1e-14)
        assert c.kn == pytest.approx(cs.normal_stiffness(P, Rc, ESTAR), rel=1e-14)
        assert c.delta == pytest.approx(cs.normal_approach(P, Rc, ESTAR), rel=1e-14)


def test_circular_approximation_errors():
    # Geometric-mean tip radius sqrt(10 * 40) = 20 mm instead of the 10/40 mm ellipsoid:
    # kn too low by 2.6 % on a flat object and by 8.8 % on a concave one (R2 = -80 mm).
    flat = eh.circular_approximation_ratio(0.04, 0.01, math.inf)
    concave = eh.circular_approximation_ratio(0.04, 0.01, -0.08)
    assert flat - 1.0 == pytest.approx(-0.026, abs=5e-4)
    assert concave - 1.0 == pytest.approx(-0.088, abs=5e-4)
    # The same from the independent solution and the circular Hertz functions.
    for R2, ratio in ((math.inf, flat), (-0.08, concave)):
        A, B = eh.relative_curvatures(0.04, 0.01, R2)
        kn_exact = _reference(P, A, B, ESTAR)[3]
        kn_circ = cs.normal_stiffness(P, cs.relative_radius(0.02, R2), ESTAR)
        assert kn_circ / kn_exact == pytest.approx(ratio, rel=1e-7)


def test_johnson_greenwood_approximation_as_a_check():
    # Johnson 1985 / Greenwood 1997: b/a ~ (A/B)^(2/3), within ~3 % for B/A <= 10.
    for r in (1.5, 2.0, 4.0, 10.0):
        e = float(eh.eccentricity(r))
        assert math.sqrt(1.0 - e * e) == pytest.approx(r ** (-2.0 / 3.0), rel=0.035)


def _cerruti_displacement(x0, y0, a, b, q0, G, nu, along_x):
    """
    Tangential displacement at (x0, y0) from q0 (1 - x^2/a^2 - y^2/b^2)^(-1/2) along x (or y).

    Cerruti (Johnson 1985 eq. 3.86a on the surface): u_x = Q ((1-nu)/rho + nu dx^2/rho^3)/(2 pi G).
    In polar coordinates about the field point the radial integral of the traction is
    elementary: int_0^r1 dr / sqrt(q2 (r1 - r)(r - r2)) = (pi/2 + asin((r1+r2)/(r1-r2)))/sqrt(q2).
    """
    def inner(phi):
        c, s = math.cos(phi), math.sin(phi)
        q2 = c * c / a ** 2 + s * s / b ** 2
        q1 = 2.0 * (x0 * c / a ** 2 + y0 * s / b ** 2)
        q0_ = x0 ** 2 / a ** 2 + y0 ** 2 / b ** 2 - 1.0
        root = math.sqrt(q1 * q1 - 4.0 * q2 * q0_)
        r1, r2 = (-q1 + root) / (2.0 * q2), (-q1 - root) / (2.0 * q2)
        radial = (0.5 * math.pi + math.asin((r1 + r2) / (r1 - r2))) / math.sqrt(q2)
        w = c * c if along_x else s * s
        return q0 * radial * ((1.0 - nu) + nu * w)
    return quad(inner, 0.0, 2.0 * math.pi, epsabs=0.0, epsrel=1e-12, limit=200)[0] / (
        2.0 * math.pi * G)


@pytest.mark.parametrize('ratio', [1.0, 3.0, 20.0])
@pytest.mark.parametrize('nu', [0.0, 0.3, 0.5])
def test_mindlin_tangential_against_cerruti_integral(ratio, nu):
    A = 20.0
    c = eh.elliptic_contact(P, A, A * ratio, ESTAR)
    G = 1.0e6
    Q = 1.0
    q0 = Q / (2.0 * math.pi * c.a * c.b)
    # Rigid second body (G2 = inf): only the first body's compliance.
    kx, ky = eh.mindlin_tangential_stiffness(c.a, c.K, c.D, G, nu, math.inf, 0.0)
    for x0, y0 in ((0.0, 0.0), (0.4 * c.a, 0.3 * c.b)):  # uniform inside the ellipse
        ux = _cerruti_displacement(x0, y0, c.a, c.b, q0, G, nu, True)
        uy = _cerruti_displacement(x0, y0, c.a, c.b, q0, G, nu, False)
        assert Q / ux == pytest.approx(kx, rel=1e-6)
        assert Q / uy == pytest.approx(ky, rel=1e-6)
    if ratio == 1.0:  # Mindlin's circle, paper eq. 48
        S = cs.tangential_compliance(G, nu, math.inf, 0.0)
        assert kx == pytest.approx(8.0 * c.a / S, rel=1e-13)
        assert ky == pytest.approx(8.0 * c.a / S, rel=1e-13)


def test_torsion_equivalent_circle():
    Gs = 4.0e5
    a = cs.contact_radius(P, 0.008, ESTAR)
    assert eh.torsional_stiffness_equivalent(a, a, Gs) == pytest.approx(
        cs.torsional_stiffness(a, Gs, partial_slip=False), rel=1e-14)


def test_float_and_array_paths_and_edge_values():
    rng = np.random.default_rng(5)
    A = rng.uniform(1.0, 50.0, 40)
    B = A * np.exp(rng.uniform(0.0, 8.0, 40))
    loads = rng.uniform(0.01, 20.0, 40)
    arr = eh.elliptic_contact(loads, B, A, ESTAR)  # either order
    for j in range(40):
        one = eh.elliptic_contact(float(loads[j]), float(A[j]), float(B[j]), ESTAR)
        for u, v in zip(one, arr):
            assert u == pytest.approx(float(v[j]), rel=1e-13, abs=0.0)
    zero = eh.elliptic_contact(0.0, 10.0, 20.0, ESTAR)
    assert zero.a == 0.0 and zero.kn == 0.0 and zero.delta == 0.0
    assert math.isnan(eh.elliptic_contact(1.0, -1.0, 20.0, ESTAR).a)
    edge = eh.elliptic_contact(np.array([0.0, 1.0, math.nan]), np.array([10.0, -1.0, 10.0]),
                               20.0, ESTAR)
    assert edge.kn[0] == 0.0 and math.isnan(edge.kn[1]) and math.isnan(edge.kn[2])


def _cerruti_linear_coefficients(x0, y0, a, b, nu):
    """
    At (x0, y0): u_x / y0 and u_y / x0 per unit traction constant (G = 1), by nested quad.

    Traction constants: q_x = -A' y / w and q_y = B' x / w, w = sqrt(1 - x^2/a^2 - y^2/b^2).
    Cerruti (Johnson 1985 eq. 3.86a/b on the surface), with rho the distance and phi the angle
    of the source seen from the field point: u_x = [q_x (1 - nu + nu cos^2) + q_y nu cos sin]
    / (2 pi rho), u_y = [q_y (1 - nu + nu sin^2) + q_x nu cos sin] / (2 pi rho). The radial
    integrals carry the (r1 - r)^(-1/2) end singularity as quad's algebraic weight.
    """
    def radial(phi, density):
        c, s = math.cos(phi), math.sin(phi)
        q2 = c * c / a ** 2 + s * s / b ** 2
        q1 = 2.0 * (x0 * c / a ** 2 + y0 * s / b ** 2)
        q0 = x0 ** 2 / a ** 2 + y0 ** 2 / b ** 2 - 1.0
        root = math.sqrt(q1 * q1 - 4.0 * q2 * q0)
        r1, r2 = (-q1 + root) / (2.0 * q2), (-q1 - root) / (2.0 * q2)
        # w = sqrt(q2 (r1 - r)(r - r2)); weight (r1 - r)^(-1/2) taken by quad.
        f = (lambda r: density(x0 + r * c, y0 + r * s) / math.sqrt(q2 * (r - r2)))
        return quad(f, 0.0, r1, weight='alg', wvar=(0.0, -0.5), epsabs=1e-13,
                    epsrel=1e-12)[0]

    def ang(fun):
        return quad(fun, 0.0, 2.0 * math.pi, epsabs=0.0, epsrel=1e-11, limit=400)[0] / (
            2.0 * math.pi)

    ys = (lambda x, y: y)  # density of q_x per unit -A'
    xs = (lambda x, y: x)  # density of q_y per unit B'
    ux_A = -ang(lambda p: (1.0 - nu + nu * math.cos(p) ** 2) * radial(p, ys))
    ux_B = ang(lambda p: nu * math.cos(p) * math.sin(p) * radial(p, xs))
    uy_A = -ang(lambda p: nu * math.cos(p) * math.sin(p) * radial(p, ys))
    uy_B = ang(lambda p: (1.0 - nu + nu * math.sin(p) ** 2) * radial(p, xs))
    return np.array([[ux_A / y0, ux_B / y0], [uy_A / x0, uy_B / x0]])


@pytest.mark.parametrize('ratio, nu', [(0.5, 0.3), (0.25, 0.5), (0.8, 0.0)])
def test_elliptic_torsion_against_independent_cerruti_solution(ratio, nu):
    a, b, G = 1.0, ratio, 1.0
    # Rigid rotation beta = 1: u_x / y = -1 and u_y / x = +1, imposed at a field point other
    # than the module's; the same constants must hold at a second point (displacements linear).
    C = _cerruti_linear_coefficients(0.2 * a, 0.3 * b, a, b, nu)
    A_, B_ = np.linalg.solve(C, [-1.0, 1.0])
    C2 = _cerruti_linear_coefficients(-0.5 * a, 0.4 * b, a, b, nu)
    np.testing.assert_allclose(C2 @ [A_, B_], [-1.0, 1.0], rtol=1e-7)
    # Moment: int (x q_y - y q_x) dA = B' int x^2/w + A' int y^2/w
    #                                = (2 pi / 3) a b (B' a^2 + A' b^2).
    moment = 2.0 * math.pi / 3.0 * a * b * (B_ * a * a + A_ * b * b)
    k = eh.torsional_stiffness_elliptic(a, b, G, nu, math.inf, 0.0)
    assert k == pytest.approx(moment, rel=1e-7)
    assert k > eh.torsional_stiffness_equivalent(a, b, G)  # the equal-area circle is softer


def test_elliptic_torsion_circle_is_lubkin_for_any_poisson_ratio():
    a = 1.3e-3
    for nu1, nu2 in ((0.0, 0.0), (0.5, 0.3), (0.45, 0.0)):
        G1, G2 = 6e5, 2.6e10
        k = eh.torsional_stiffness_elliptic(a, a, G1, nu1, G2, nu2)
        assert k == pytest.approx(16.0 / 3.0 * cs.torsional_modulus(G1, G2) * a ** 3, rel=1e-12)
    arr = eh.torsional_stiffness_elliptic(np.array([a, a]), np.array([a, 0.5 * a]), 6e5, 0.5,
                                          math.inf, 0.0)
    assert arr.shape == (2,) and arr[0] > arr[1] > eh.torsional_stiffness_equivalent(
        a, 0.5 * a, 6e5)
