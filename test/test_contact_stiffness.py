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
Tests of grasp_stiffness_ros.core.contact_stiffness against independent results.

References: the hand-worked tables of docs/contact_mechanics.md (§1.6, §1.7), closed-form
identities, finite differences of the load-displacement laws (Hertz; Johnson 1985 eq. 7.44), and
the exact torsion solution of §1.6 evaluated here by direct quadrature of the elliptic
integrals (not with the module's table).
"""
from __future__ import annotations

import math
import warnings

from grasp_stiffness_ros.core import contact_stiffness as cs
from grasp_stiffness_ros.core import limit_surface
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

SEED = 12345
R1 = 0.010                                   # fingertip radius, m (paper Table I)
#: Paper Table I: (E [Pa], G [Pa], nu).
RUBBER = (2.5e6, 8.3e5, 0.5)
PE = (1.1e9, 3.87e8, 0.42)
AL = (7.1e10, 2.67e10, 0.33)
OBJECTS = {'Al': AL, 'rubber': RUBBER, 'PE': PE}
C_TORSION = 64.0 / (3.0 * math.pi ** 2)


def assert_printed(value: float, printed: str, slack: float = 0.0) -> None:
    """Assert that ``value`` rounds to the printed decimal ``printed`` (half a last digit)."""
    decimals = len(printed.split('.')[1]) if '.' in printed else 0
    tol = 0.5 * 10.0 ** -decimals + slack
    assert abs(value - float(printed)) <= tol * (1 + 1e-12), (value, printed)


def contact(obj: str, R2: float, P: float) -> dict[str, float]:
    E2, G2, nu2 = OBJECTS[obj]
    E1, G1, nu1 = RUBBER
    Rc = cs.relative_radius(R1, R2)
    Estar = cs.contact_modulus(E1, nu1, E2, nu2)
    a = cs.contact_radius(P, Rc, Estar)
    return {
        'Rc': Rc, 'Estar': Estar, 'a': a, 'delta': cs.normal_approach(P, Rc, Estar),
        'S': cs.tangential_compliance(G1, nu1, G2, nu2), 'Gstar': cs.torsional_modulus(G1, G2),
        'validity': cs.hertz_validity(a, R1, R2),
    }


# ------------------------------------------------------------------------------------------
# docs/contact_mechanics.md §1.7 table (rubber tip R1 = 10 mm)
# ------------------------------------------------------------------------------------------

TABLE_17 = [
    # object, R2 [m], P [N], Rc [mm], a [mm], a/R1, delta [mm], secant, tangent, kt0, ktau0
    ('Al', 0.040, 1.0, '8.000', '1.216', '0.122', '0.185', '5406', '8109', '5385', '0.00797'),
    ('Al', 0.040, 10.0, '8.000', '2.621', '0.262', '0.859', '11647', '17471', '11601', '0.0797'),
    ('Al', math.inf, 1.0, '10.00', '1.310', '0.131', '0.172', '5824', '8736', '5800', '0.00996'),
    ('Al', -0.040, 1.0, '13.33', '1.442', '0.144', '0.156', '6410', '9615', '6384', '0.01328'),
    ('Al', -0.020, 10.0, '20.00', '3.557', '0.356', '0.633', '15808', '23712', '15745',
     '0.1992'),
    ('rubber', 0.040, 1.0, '8.000', '1.533', '0.153', '0.294', '3406', '5109', '3392',
     '0.00797'),
    ('PE', 0.040, 1.0, '8.000', '1.217', '0.122', '0.185', '5397', '8096', '5377', '0.00797'),
]


@pytest.mark.parametrize('row', TABLE_17, ids=[f'{r[0]}-{r[1]}-{r[2]}' for r in TABLE_17])
def test_table_1_7(row):
    obj, R2, P, Rc, a, a_R1, delta, secant, tangent, kt0, ktau0 = row
    c = contact(obj, R2, P)
    assert_printed(c['Rc'] * 1e3, Rc)
    assert_printed(c['a'] * 1e3, a)
    assert_printed(c['validity'], a_R1)
    assert_printed(c['delta'] * 1e3, delta)
    assert_printed(cs.normal_stiffness(P, c['Rc'], c['Estar'], kind='secant'), secant)
    assert_printed(cs.normal_stiffness(P, c['Rc'], c['Estar']), tangent)
    assert_printed(cs.tangential_stiffness(c['a'], c['S']), kt0)
    assert_printed(cs.torsional_stiffness(c['a'], c['Gstar']), ktau0)


def test_contact_moduli_of_the_table():
    assert_printed(contact('Al', 0.04, 1.0)['Estar'] / 1e6, '3.333')
    assert_printed(contact('PE', 0.04, 1.0)['Estar'] / 1e6, '3.325')
    assert_printed(contact('rubber', 0.04, 1.0)['Estar'] / 1e6, '1.667')


def test_relative_radius_signed_and_flat():
    assert cs.relative_radius(0.01, 0.04) == pytest.approx(0.008, rel=1e-15)
    assert cs.relative_radius(0.01, -0.04) == pytest.approx(0.04 / 3.0, rel=1e-15)
    assert cs.relative_radius(0.01, math.inf) == 0.01
    assert cs.relative_radius(math.inf, 0.02) == 0.02
    assert cs.relative_radius(math.inf, math.inf) == math.inf
    out = cs.relative_radius(0.01, np.array([0.04, -0.04, np.inf, -np.inf]))
    np.testing.assert_allclose(out, [0.008, 0.04 / 3.0, 0.01, 0.01], rtol=1e-15)


def test_moduli_closed_forms():
    assert cs.contact_modulus(2.0e6, 0.5, math.inf, 0.3) == pytest.approx(2.0e6 / 0.75)
    assert cs.tangential_compliance(1e6, 0.5, 2e6, 0.0) == pytest.approx(1.5e-6 + 1e-6)
    assert cs.torsional_modulus(1e6, 3e6) == pytest.approx(0.75e6)
    assert cs.torsional_modulus(1e6, math.inf) == 1e6


# ------------------------------------------------------------------------------------------
# Hertz normal stiffness
# ------------------------------------------------------------------------------------------

def test_tangent_is_one_and_a_half_secant_and_two_a_estar():
    rng = np.random.default_rng(SEED)
    P = rng.uniform(0.01, 20.0, 100)
    Rc = rng.uniform(0.002, 0.05, 100)
    Estar = rng.uniform(1e6, 1e9, 100)
    tangent = cs.normal_stiffness(P, Rc, Estar)
    np.testing.assert_allclose(tangent, 1.5 * cs.normal_stiffness(P, Rc, Estar, 'secant'),
                               rtol=1e-14)
    np.testing.assert_allclose(tangent, 2.0 * cs.contact_radius(P, Rc, Estar) * Estar,
                               rtol=1e-14)
    # secant = P / delta (the paper's eq. 39 is the secant)
    np.testing.assert_allclose(cs.normal_stiffness(P, Rc, Estar, 'secant'),
                               P / cs.normal_approach(P, Rc, Estar), rtol=1e-14)


def test_tangent_equals_finite_difference_of_hertz_load():
    rng = np.random.default_rng(SEED + 1)
    for _ in range(20):
        Rc = rng.uniform(0.002, 0.05)
        Estar = rng.uniform(1e6, 1e9)
        delta = rng.uniform(1e-5, 1e-3)
        h = 1e-4 * delta
        fd = (cs.hertz_load(delta + h, Rc, Estar) - cs.hertz_load(delta - h, Rc, Estar)) / (2 * h)
        P = cs.hertz_load(delta, Rc, Estar)
        assert cs.normal_stiffness(P, Rc, Estar) == pytest.approx(fd, rel=1e-7)


def test_hertz_round_trips():
    rng = np.random.default_rng(SEED + 2)
    P = rng.uniform(0.01, 20.0, 50)
    Rc = rng.uniform(0.002, 0.05, 50)
    Estar = rng.uniform(1e6, 1e9, 50)
    delta = cs.normal_approach(P, Rc, Estar)
    np.testing.assert_allclose(cs.hertz_load(delta, Rc, Estar), P, rtol=1e-13)
    np.testing.assert_allclose(delta, cs.contact_radius(P, Rc, Estar) ** 2 / Rc, rtol=1e-13)
    # p0 = 3P / (2 pi a^2) integrated over the Hertz ellipsoid gives back P (eq. 36)
    a = cs.contact_radius(1.0, 0.01, 3e6)
    p0 = 3.0 / (2.0 * math.pi * a * a)
    total = quad(lambda r: p0 * math.sqrt(1.0 - (r / a) ** 2) * 2.0 * math.pi * r, 0.0, a)[0]
    assert total == pytest.approx(1.0, rel=1e-10)


def test_normal_stiffness_rejects_unknown_kind():
    with pytest.raises(ValueError, match="'chord'"):
        cs.normal_stiffness(1.0, 0.01, 3e6, kind='chord')
    with pytest.raises(ValueError, match='tangent'):
        cs.normal_stiffness(np.ones(3), 0.01, 3e6, kind=None)


# ------------------------------------------------------------------------------------------
# Tangential and torsional no-slip values
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize('nu', [0.0, 0.25, 0.33, 0.42, 0.5])
def test_kt0_over_kn_identical_materials(nu):
    E = 2.5e6
    G = E / (2.0 * (1.0 + nu))
    Rc = cs.relative_radius(0.01, 0.03)
    Estar = cs.contact_modulus(E, nu, E, nu)
    for P in (0.1, 1.0, 10.0):
        a = cs.contact_radius(P, Rc, Estar)
        kt0 = cs.tangential_stiffness(a, cs.tangential_compliance(G, nu, G, nu))
        assert kt0 / cs.normal_stiffness(P, Rc, Estar) == pytest.approx(
            2.0 * (1.0 - nu) / (2.0 - nu), rel=1e-13)
    if nu == 0.5:
        assert_printed(2.0 * (1.0 - nu) / (2.0 - nu), '0.667')


def test_ktau0_is_linear_in_load_and_radius():
    rng = np.random.default_rng(SEED + 3)
    for _ in range(20):
        E1, E2 = rng.uniform(1e6, 1e11, 2)
        nu1, nu2 = rng.uniform(0.0, 0.5, 2)
        G1, G2 = E1 / (2 * (1 + nu1)), E2 / (2 * (1 + nu2))
        Rc = cs.relative_radius(rng.uniform(0.005, 0.02), rng.choice([0.03, -0.05, math.inf]))
        P = rng.uniform(0.1, 20.0)
        Estar, Gstar = cs.contact_modulus(E1, nu1, E2, nu2), cs.torsional_modulus(G1, G2)
        ktau0 = cs.torsional_stiffness(cs.contact_radius(P, Rc, Estar), Gstar)
        assert ktau0 == pytest.approx(4.0 * Gstar / Estar * P * Rc, rel=1e-13)


# ------------------------------------------------------------------------------------------
# Partial slip: Mindlin (tangential) and the exact torsion law (§1.6)
# ------------------------------------------------------------------------------------------

def moment_ratio_exact(x: float) -> float:
    """Mz(x) / Mz,max by direct quadrature of §1.6 (independent of the module's table)."""
    val = quad(lambda y: y * y * ellipe(1.0 - y * y), x, 1.0, epsabs=1e-14, epsrel=1e-13)[0]
    return C_TORSION * val


TABLE_16 = [
    # Mz/Mzmax or Q/muP, kt/kt0, b/a (torsion), ktau/ktau0
    (0.0, '1.000', '1.000', '1.000'),
    (0.1, '0.966', '0.969', '0.911'),
    (0.2, '0.928', '0.936', '0.821'),
    (0.3, '0.888', '0.900', '0.728'),
    (0.4, '0.843', '0.859', '0.635'),
    (0.5, '0.794', '0.814', '0.539'),
    (0.6, '0.737', '0.761', '0.440'),
    (0.7, '0.669', '0.697', '0.339'),
    (0.8, '0.585', '0.615', '0.233'),
    (0.9, '0.464', '0.496', '0.122'),
    (0.95, '0.368', '0.398', '0.063'),
    (0.99, '0.215', '0.237', '0.013'),
]


@pytest.mark.parametrize('ratio, kt, b_a, ktau', TABLE_16)
def test_table_1_6(ratio, kt, b_a, ktau):
    # The b/a column matches to its printed digits. Four printed entries of the stiffness
    # columns are rounded up by 0.50-0.55 of a last digit (exact: kt/kt0(0.1) = 0.96549,
    # ktau/ktau0 at 0.2, 0.5, 0.7 = 0.82050, 0.53850, 0.33845, confirmed by the brentq/quad
    # inversion below), so those columns get a 0.1e-3 slack.
    a, S, Gstar, mu, P = 1.3e-3, 1.8e-6, 8.3e5, 0.7, 2.0
    kt0 = cs.tangential_stiffness(a, S)
    ktau0 = cs.torsional_stiffness(a, Gstar)
    Mzmax = cs.max_spin_moment(mu, P, a)
    assert_printed(cs.tangential_stiffness(a, S, ratio * mu * P, mu, P) / kt0, kt, slack=1e-4)
    assert_printed(cs.stick_radius_ratio_torsion(ratio), b_a)
    assert_printed(cs.torsional_stiffness(a, Gstar, ratio * Mzmax, mu, P) / ktau0, ktau,
                   slack=1e-4)


def test_table_1_6_headline_values():
    assert round(cs.stick_radius_ratio_torsion(0.9) ** 3, 3) == 0.122
    assert abs(cs.stick_radius_ratio_torsion(0.5) ** 3 - 0.539) < 0.6e-3


@pytest.mark.parametrize('ratio', [1e-4, 0.05, 0.33, 0.5, 0.77, 0.93, 0.999])
def test_stick_ratio_inverts_the_exact_moment_relation(ratio):
    x_true = brentq(lambda x: moment_ratio_exact(x) - ratio, 0.0, 1.0, xtol=1e-14)
    assert cs.stick_radius_ratio_torsion(ratio) == pytest.approx(x_true, abs=2e-9)
    assert cs.stick_radius_ratio_torsion(np.array([ratio]))[0] == pytest.approx(x_true, abs=2e-9)


def test_stick_ratio_limits_and_asymptotes():
    assert cs.stick_radius_ratio_torsion(0.0) == 1.0
    assert cs.stick_radius_ratio_torsion(1.0) == 0.0
    assert cs.stick_radius_ratio_torsion(1.5) == 0.0
    assert cs.stick_radius_ratio_torsion(-0.5) == cs.stick_radius_ratio_torsion(0.5)
    assert math.isnan(cs.stick_radius_ratio_torsion(math.nan))
    np.testing.assert_array_equal(
        cs.stick_radius_ratio_torsion(np.array([0.0, 1.0, 2.0, -1.0])), [1.0, 0.0, 0.0, 0.0])
    # Near full stick: Mz/Mzmax ~ (32 / (3 pi)) (1 - x) since E(0) = pi/2.
    eps = 1e-6
    assert 1.0 - cs.stick_radius_ratio_torsion(eps) == pytest.approx(
        eps * 3.0 * math.pi / 32.0, rel=1e-3)
    # Near full slip: 1 - Mz/Mzmax -> (64 / (9 pi^2)) x^3 (docs/contact_mechanics.md §1.6).
    for gap in (1e-5, 1e-6):
        assert cs.stick_radius_ratio_torsion(1.0 - gap) ** 3 / gap == pytest.approx(
            9.0 * math.pi ** 2 / 64.0, rel=2e-3)
    # The documented fit ktau/ktau0 ~ (1 - Mz/Mzmax)^0.902, max abs error 0.004 on [0, 1].
    r = np.linspace(0.0, 1.0, 2001)
    assert np.max(np.abs(cs.stick_radius_ratio_torsion(r) ** 3 - (1 - r) ** 0.902)) < 0.004


def test_full_slip_moment_is_three_pi_over_sixteen_mu_p_a():
    mu, P, a = 0.6, 3.0, 1.7e-3
    p0 = 3.0 * P / (2.0 * math.pi * a * a)
    direct = quad(lambda r: mu * p0 * math.sqrt(1 - (r / a) ** 2) * r * 2 * math.pi * r, 0, a)[0]
    assert cs.max_spin_moment(mu, P, a) == pytest.approx(direct, rel=1e-10)
    # Mz(x = 0) of §1.6: (4 mu P a / pi) int_0^1 y^2 E dy, with the integral = 3 pi^2 / 64.
    mz0 = 4 * mu * P * a / math.pi * quad(lambda y: y * y * ellipe(1 - y * y), 0, 1,
                                          epsabs=1e-15)[0]
    assert cs.max_spin_moment(mu, P, a) == pytest.approx(mz0, rel=1e-12)
    assert cs.max_spin_moment(mu, P, a) == pytest.approx(3 * math.pi / 16 * mu * P * a)


def test_torsion_law_by_finite_difference_of_exact_solution():
    # beta(x) = (mu p0 / 2)(1/G1 + 1/G2)[K(k) - E(k)], k^2 = 1 - x^2 (scipy: parameter m = k^2)
    # Mz(x) = (4 mu P a / pi) int_x^1 y^2 E(sqrt(1 - y^2)) dy.  dMz/dbeta must be ktau0 x^3.
    E1, G1, nu1 = RUBBER
    E2, G2, nu2 = AL
    mu, P = 0.8, 5.0
    Rc = cs.relative_radius(R1, 0.04)
    a = cs.contact_radius(P, Rc, cs.contact_modulus(E1, nu1, E2, nu2))
    Gstar = cs.torsional_modulus(G1, G2)
    p0 = 3.0 * P / (2.0 * math.pi * a * a)

    def beta(x):
        m = 1.0 - x * x
        return 0.5 * mu * p0 * (1.0 / G1 + 1.0 / G2) * (ellipk(m) - ellipe(m))

    def moment(x):
        return 4.0 * mu * P * a / math.pi * quad(lambda y: y * y * ellipe(1.0 - y * y), x, 1.0,
                                                 epsabs=1e-14, epsrel=1e-13)[0]

    ktau0 = 16.0 / 3.0 * Gstar * a ** 3
    for x in (0.2, 0.4, 0.6, 0.8, 0.9, 0.97):
        h = 1e-4
        slope = (moment(x + h) - moment(x - h)) / (beta(x + h) - beta(x - h))
        assert slope == pytest.approx(ktau0 * x ** 3, rel=1e-5)
        k = cs.torsional_stiffness(a, Gstar, moment(x), mu, P)
        assert k == pytest.approx(slope, rel=1e-5)
    # As b -> a the secant Mz / beta tends to the no-slip Lubkin value ktau0.
    x = 1.0 - 1e-5
    assert moment(x) / beta(x) == pytest.approx(ktau0, rel=1e-4)


def test_mindlin_partial_slip_by_finite_difference():
    # Johnson 1985 eq. 7.44: delta_t = (3 mu P S / 16 a)[1 - (1 - Q/muP)^(2/3)]; kt = dQ/d delta_t
    a, S, mu, P = 1.4e-3, 1.8e-6, 0.5, 4.0

    def delta_t(Q):
        return 3 * mu * P * S / (16 * a) * (1.0 - (1.0 - Q / (mu * P)) ** (2.0 / 3.0))

    for frac in (0.05, 0.3, 0.6, 0.9, 0.98):
        Q = frac * mu * P
        h = 1e-6 * mu * P
        fd = 2 * h / (delta_t(Q + h) - delta_t(Q - h))
        assert cs.tangential_stiffness(a, S, Q, mu, P) == pytest.approx(fd, rel=1e-6)
        assert cs.tangential_stiffness(a, S, -Q, mu, P) == cs.tangential_stiffness(a, S, Q, mu, P)
        assert cs.tangential_stiffness(a, S, Q, mu, P, partial_slip=False) == 8 * a / S
    # Q -> 0: the no-slip value of eq. 48; at and beyond gross slip: 0.
    assert cs.tangential_stiffness(a, S, 1e-12, mu, P) == pytest.approx(8 * a / S, rel=1e-12)
    assert cs.tangential_stiffness(a, S, mu * P, mu, P) == 0.0
    assert cs.tangential_stiffness(a, S, 2 * mu * P, mu, P) == 0.0
    Mzmax = cs.max_spin_moment(mu, P, a)
    assert cs.torsional_stiffness(a, 8e5, Mzmax, mu, P) == 0.0
    assert cs.torsional_stiffness(a, 8e5, 3 * Mzmax, mu, P) == 0.0
    assert cs.torsional_stiffness(a, 8e5, 3 * Mzmax, mu, P, partial_slip=False) == \
        pytest.approx(16 / 3 * 8e5 * a ** 3)


# ------------------------------------------------------------------------------------------
# Zero load, types, broadcasting, friction use, validity
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize('P', [0.0, -0.0, -1.0, -1e-300])
def test_zero_and_negative_load_give_zero(P):
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        for Rc in (0.008, math.inf):
            assert cs.contact_radius(P, Rc, 3e6) == 0.0
            assert cs.normal_approach(P, Rc, 3e6) == 0.0
            assert cs.normal_stiffness(P, Rc, 3e6) == 0.0
            assert cs.normal_stiffness(P, Rc, 3e6, 'secant') == 0.0
            arr = np.array([P, P])
            np.testing.assert_array_equal(cs.normal_stiffness(arr, Rc, 3e6), [0.0, 0.0])
            np.testing.assert_array_equal(cs.contact_radius(arr, Rc, 3e6), [0.0, 0.0])
        a = cs.contact_radius(P, 0.008, 3e6)
        assert cs.tangential_stiffness(a, 1.8e-6) == 0.0
        assert cs.tangential_stiffness(a, 1.8e-6, 0.1, 0.5, P) == 0.0
        assert cs.tangential_stiffness(1e-3, 1.8e-6, 0.0, 0.5, P) == 0.0   # no capacity
        assert cs.torsional_stiffness(a, 8e5) == 0.0
        assert cs.torsional_stiffness(a, 8e5, 1e-4, 0.5, P) == 0.0
        assert cs.max_spin_moment(0.5, P, a) == 0.0
        assert cs.max_spin_moment(math.inf, P, a) == 0.0
        assert cs.hertz_load(P * 1e-3, 0.008, 3e6) == 0.0
        np.testing.assert_array_equal(
            cs.tangential_stiffness(np.array([a, 1e-3]), 1.8e-6, 0.0, 0.5, P), [0.0, 0.0])
        np.testing.assert_array_equal(
            cs.torsional_stiffness(np.array([a, 1e-3]), 8e5, 0.0, 0.5, P), [0.0, 0.0])
        assert cs.friction_use(0.0, 0.0, 0.5, P, a) == 0.0
        assert cs.friction_use(0.1, 0.0, 0.5, P, a) == math.inf
        assert cs.friction_use(0.0, 1e-5, 0.5, P, a) == math.inf
        np.testing.assert_array_equal(
            cs.friction_use(np.array([0.0, 0.1, 0.0]), np.array([0.0, 0.0, 1e-5]), 0.5, P, a),
            [0.0, math.inf, math.inf])


def test_nan_propagates():
    assert math.isnan(cs.contact_radius(math.nan, 0.01, 3e6))
    assert math.isnan(cs.normal_stiffness(math.nan, 0.01, 3e6))
    assert math.isnan(cs.tangential_stiffness(1e-3, 1.8e-6, math.nan, 0.5, 1.0))
    assert math.isnan(cs.torsional_stiffness(1e-3, 8e5, math.nan, 0.5, 1.0))
    assert np.isnan(cs.contact_radius(np.array([math.nan]), 0.01, 3e6)[0])
    assert np.isnan(cs.torsional_stiffness(np.array([1e-3]), 8e5, math.nan, 0.5, 1.0)[0])


SCALAR_CALLS = [
    (cs.relative_radius, (0.01, 0.04)),
    (cs.contact_modulus, (2.5e6, 0.5, 7.1e10, 0.33)),
    (cs.tangential_compliance, (8.3e5, 0.5, 2.67e10, 0.33)),
    (cs.torsional_modulus, (8.3e5, 2.67e10)),
    (cs.contact_radius, (2.0, 0.008, 3.3e6)),
    (cs.normal_approach, (2.0, 0.008, 3.3e6)),
    (cs.hertz_load, (2e-4, 0.008, 3.3e6)),
    (cs.normal_stiffness, (2.0, 0.008, 3.3e6)),
    (cs.tangential_stiffness, (1.3e-3, 1.8e-6, 0.3, 0.6, 2.0)),
    (cs.torsional_stiffness, (1.3e-3, 8.3e5, 2e-4, 0.6, 2.0)),
    (cs.stick_radius_ratio_torsion, (0.37,)),
    (cs.max_spin_moment, (0.6, 2.0, 1.3e-3)),
    (cs.friction_use, (0.3, 2e-4, 0.6, 2.0, 1.3e-3)),
    (cs.hertz_validity, (1.3e-3, 0.01, -0.04)),
]


@pytest.mark.parametrize('func, args', SCALAR_CALLS, ids=[f.__name__ for f, _ in SCALAR_CALLS])
def test_float_in_float_out(func, args):
    # Each formula is one numpy implementation; scalars (float, float32) give a Python float.
    # Only the fused contact_coefficients_float promises no numpy call (test below).
    expected = func(*[np.asarray(x) for x in args])      # the array path, computed separately
    assert type(expected) is not float
    out = func(*args)
    out32 = func(*[np.float32(x) for x in args])
    assert type(out) is float
    assert type(out32) is float
    assert out == pytest.approx(float(expected), rel=1e-12)


def test_fused_float_path_runs_without_numpy(monkeypatch):
    class NoNumpy:
        def __getattr__(self, name):
            raise AssertionError(f'float path used numpy.{name}')

    args = (2.0, 0.3, 2e-4, 0.01, -0.04, 3.3e6, 1.8e-6, 8.3e5, 0.6)
    expected = cs.contact_coefficients(*[np.asarray(x) for x in args])
    monkeypatch.setattr(cs, 'np', NoNumpy())
    for slip in (True, False):
        for normal in ('tangent', 'secant'):
            out = cs.contact_coefficients_float(*args, slip, normal)
            assert all(type(v) is float for v in out)
    out = cs.contact_coefficients_float(*args)
    monkeypatch.undo()
    np.testing.assert_allclose(out, [float(v) for v in expected], rtol=1e-12)


def test_integer_arguments_give_floats():
    assert type(cs.contact_radius(1, 1, 1)) is float
    assert type(cs.hertz_validity(1, 2, 4)) is float
    assert cs.hertz_validity(1, 2, -4) == 0.5


def test_arrays_broadcast_and_match_the_float_path():
    rng = np.random.default_rng(SEED + 4)
    P = np.array([[-1.0], [0.0], [rng.uniform(0.1, 10.0)], [rng.uniform(0.1, 10.0)]])
    Rc = rng.uniform(0.005, 0.02, size=5)
    Estar = 3.3e6
    kn = cs.normal_stiffness(P, Rc, Estar)
    a = cs.contact_radius(P, Rc, Estar)
    assert kn.shape == a.shape == (4, 5)
    mu = 0.7
    Q = rng.uniform(0.0, 0.5, size=(4, 5)) * mu * np.clip(P, 0, None)
    Mz = rng.uniform(0.0, 1.2, size=(4, 5)) * cs.max_spin_moment(mu, P, a)
    kt = cs.tangential_stiffness(a, 1.8e-6, Q, mu, P)
    ktau = cs.torsional_stiffness(a, 8.3e5, Mz, mu, P)
    use = cs.friction_use(Q, Mz, mu, P, a)
    validity = cs.hertz_validity(a, 0.01, Rc)
    for i in range(4):
        for j in range(5):
            p, r = float(P[i, 0]), float(Rc[j])
            aij = cs.contact_radius(p, r, Estar)
            assert kn[i, j] == pytest.approx(cs.normal_stiffness(p, r, Estar), rel=1e-14)
            assert a[i, j] == pytest.approx(aij, rel=1e-14)
            assert kt[i, j] == pytest.approx(
                cs.tangential_stiffness(aij, 1.8e-6, float(Q[i, j]), mu, p), rel=1e-13)
            assert ktau[i, j] == pytest.approx(
                cs.torsional_stiffness(aij, 8.3e5, float(Mz[i, j]), mu, p), rel=1e-12)
            assert use[i, j] == pytest.approx(
                cs.friction_use(float(Q[i, j]), float(Mz[i, j]), mu, p, aij), rel=1e-13)
            assert validity[i, j] == pytest.approx(cs.hertz_validity(aij, 0.01, r), rel=1e-14)
    np.testing.assert_array_equal(kn[:2], 0.0)
    np.testing.assert_array_equal(ktau[:2], 0.0)
    assert np.all(np.isfinite(kn)) and np.all(kn[2:] > 0)
    assert cs.stick_radius_ratio_torsion(np.full((2, 3), 0.5)).shape == (2, 3)


def test_friction_use_hand_worked():
    # The limit-surface measure (docs/contact_mechanics.md §1.9): the pure modes are closed
    # forms; combined loads are the surface's radial measure of (u_f, u_m), which
    # test_limit_surface.py checks against an independent 2-D quadrature of the traction.
    mu, P, a = 0.5, 2.0, 1e-3
    Mzmax = 3 * math.pi / 16 * mu * P * a                  # 5.890e-4 N m
    assert cs.friction_use(0.5, 0.0, mu, P, a) == pytest.approx(0.5)
    assert cs.friction_use(0.0, 4.4e-4, mu, P, a) == pytest.approx(4.4e-4 / 5.890486e-4,
                                                                   rel=1e-6)
    combined = cs.friction_use(0.5, 0.7 * Mzmax, mu, P, a)
    assert combined == pytest.approx(limit_surface.friction_use(0.5, 0.7), rel=1e-12)
    assert 0.7 < combined < 1.2                            # above max(u_f, u_m), below the sum
    assert cs.friction_use(-0.9, -0.7 * Mzmax, mu, P, a) == pytest.approx(
        limit_surface.friction_use(0.9, 0.7), rel=1e-12)
    diagonal = limit_surface.DIAGONAL_USE
    assert cs.friction_use(diagonal, diagonal * Mzmax, mu, P, a) == pytest.approx(1.0, rel=1e-6)
    assert cs.friction_use(5.0, 1.0, math.inf, P, a) == 0.0
    assert cs.friction_use(0.0, 0.0, 0.0, P, a) == 0.0
    assert cs.friction_use(0.1, 0.0, 0.0, P, a) == math.inf


def test_hertz_validity_hand_worked():
    assert cs.hertz_validity(2e-3, 0.01, -0.02) == pytest.approx(0.2)
    assert cs.hertz_validity(2e-3, 0.01, 0.005) == pytest.approx(0.4)
    assert cs.hertz_validity(2e-3, 0.01, math.inf) == pytest.approx(0.2)
    np.testing.assert_allclose(cs.hertz_validity(2e-3, 0.01, np.array([-0.02, np.inf, 0.004])),
                               [0.2, 0.2, 0.5])


def test_contact_coefficients_composes_the_single_functions():
    """The one-call composite equals the separate functions, for floats and for arrays."""
    import numpy as np

    from grasp_stiffness_ros.core import contact_stiffness as cs
    rng = np.random.default_rng(4)
    E = cs.contact_modulus(2.5e6, 0.5, 7.1e10, 0.33)
    S = cs.tangential_compliance(8.3e5, 0.5, 2.67e10, 0.33)
    G = cs.torsional_modulus(8.3e5, 2.67e10)
    P = rng.uniform(0.0, 10.0, 50)
    Q = rng.uniform(0.0, 9.0, 50)
    Mz = rng.normal(scale=2e-3, size=50)
    for normal in ('tangent', 'secant'):
        for slip in (True, False):
            arr = cs.contact_coefficients(P, Q, Mz, 0.01, 0.04, E, S, G, 0.8,
                                          partial_slip=slip, normal=normal)
            for i in range(50):
                got = cs.contact_coefficients(float(P[i]), float(Q[i]), float(Mz[i]), 0.01, 0.04,
                                              E, S, G, 0.8, partial_slip=slip, normal=normal)
                a = cs.contact_radius(P[i], cs.relative_radius(0.01, 0.04), E)
                want = (a, cs.normal_stiffness(P[i], 0.008, E, kind=normal),
                        cs.tangential_stiffness(a, S, Q[i], 0.8, P[i], partial_slip=slip),
                        cs.torsional_stiffness(a, G, Mz[i], 0.8, P[i], partial_slip=slip),
                        cs.friction_use(Q[i], Mz[i], 0.8, P[i], a),
                        cs.hertz_validity(a, 0.01, 0.04))
                np.testing.assert_allclose(got, want, rtol=1e-12)
                np.testing.assert_allclose([v[i] for v in arr], want, rtol=1e-12)


def test_float_fast_path_equals_contact_coefficients():
    """contact_coefficients_float: the same numbers, also where a zero divisor needs numpy."""
    rng = np.random.default_rng(8)
    E = cs.contact_modulus(2.5e6, 0.5, 7.1e10, 0.33)
    S = cs.tangential_compliance(8.3e5, 0.5, 2.67e10, 0.33)
    G = cs.torsional_modulus(8.3e5, 2.67e10)
    cases = [(float(P), float(Q), float(M), 0.01, R2, E, S, G, mu)
             for P, Q, M in zip(rng.uniform(-1.0, 10.0, 40), rng.uniform(0.0, 9.0, 40),
                                rng.normal(scale=2e-3, size=40))
             for R2 in (0.04, math.inf, -0.04) for mu in (0.8, 0.0, math.inf)]
    cases += [(5.0, 1.0, 1e-3, 0.0, 0.04, E, S, G, 0.8),  # R1 = 0: ZeroDivisionError in floats
              (5e-324, 0.0, 0.0, 0.01, 0.04, E, S, G, 0.5),  # mu P underflows to 0
              (math.nan, 1.0, 0.0, 0.01, 0.04, E, S, G, 0.8)]
    for args in cases:
        for slip in (True, False):
            for normal in ('tangent', 'secant'):
                with warnings.catch_warnings():
                    warnings.simplefilter('ignore', RuntimeWarning)
                    got = cs.contact_coefficients_float(*args, slip, normal)
                    want = cs.contact_coefficients(*args, partial_slip=slip, normal=normal)
                assert type(got) is tuple and all(type(v) is float for v in got)
                np.testing.assert_array_equal(got, tuple(want))
    with pytest.raises(ValueError, match='normal'):
        cs.contact_coefficients_float(1.0, 0.0, 0.0, 0.01, 0.04, E, S, G, 0.8, True, 'chord')


def test_vectorised_stick_ratio_is_numpy_interp_of_the_table():
    """The bucketed table lookup gives np.interp's numbers exactly, nodes and edges included."""
    rng = np.random.default_rng(9)
    u_nodes = cs._TORSION_U
    r = np.concatenate([rng.uniform(-0.2, 1.2, 200_000), [0.0, -0.0, 1.0, math.nan, 5e-324],
                        1.0 - u_nodes ** 3, np.nextafter(1.0 - u_nodes ** 3, 2.0)])
    u = np.cbrt(1.0 - np.clip(np.abs(r), 0.0, 1.0))
    np.testing.assert_array_equal(cs.stick_radius_ratio_torsion(r),
                                  np.interp(u, u_nodes, cs._TORSION_X))
    for v in (u_nodes, np.nextafter(u_nodes, 2.0), np.nextafter(u_nodes, -1.0),
              np.arange(cs._BUCKETS + 1) / cs._BUCKETS):
        np.testing.assert_array_equal(cs._interp_torsion(v), np.interp(v, u_nodes, cs._TORSION_X))


def test_fused_float_path_equals_the_per_formula_array_functions():
    """contact_coefficients_float against the array functions composed by hand, to round-off."""
    rng = np.random.default_rng(12)
    E = cs.contact_modulus(2.5e6, 0.5, 7.1e10, 0.33)
    S = cs.tangential_compliance(8.3e5, 0.5, 2.67e10, 0.33)
    G = cs.torsional_modulus(8.3e5, 2.67e10)
    n = 400
    P = rng.uniform(-2.0, 10.0, n)
    P[:8] = [0.0, -0.0, -1.0, 1e-300, 5e-324, 1e300, 10.0, 10.0]
    mu = rng.choice([0.0, 0.3, 0.8, 1.5, math.inf], n)
    Rc_ish = rng.choice([0.01, 0.04, math.inf, -0.04], n)
    # Tangential force and torsion from no load through partial slip to beyond full slip
    # (Q >= mu P, |Mz| >= Mz,max), both signs of the torsion.
    R1 = 0.01
    a_est = cs.contact_radius(np.maximum(P, 0.0), cs.relative_radius(R1, Rc_ish), E)
    with np.errstate(invalid='ignore', over='ignore'):
        Q = rng.choice([0.0, 0.2, 0.9, 1.0, 1.7], n) * np.where(np.isinf(mu), 1.0, mu) \
            * np.abs(P)
        Mz = rng.choice([-1.3, -0.5, 0.0, 0.4, 0.99, 1.0], n) * np.where(
            np.isinf(mu), 1.0, mu) * np.abs(P) * a_est * (3.0 * math.pi / 16.0)
    Q[6], Mz[7] = 20.0, 1.0  # loads without capacity check against the tabulated edges
    with np.errstate(invalid='ignore'):
        Q = np.nan_to_num(Q, nan=0.0, posinf=1e3)
        Mz = np.nan_to_num(Mz, nan=0.0, posinf=1e3, neginf=-1e3)
    for slip in (True, False):
        for normal in ('tangent', 'secant'):
            Rc = cs.relative_radius(R1, Rc_ish)
            a = cs.contact_radius(P, Rc, E)
            want = np.stack([
                a, cs.normal_stiffness(P, Rc, E, kind=normal),
                cs.tangential_stiffness(a, S, Q, mu, P, partial_slip=slip),
                cs.torsional_stiffness(a, G, Mz, mu, P, partial_slip=slip),
                cs.friction_use(Q, Mz, mu, P, a), cs.hertz_validity(a, R1, Rc_ish)], axis=1)
            got = np.array([cs.contact_coefficients_float(
                float(P[i]), float(Q[i]), float(Mz[i]), R1, float(Rc_ish[i]), E, S, G,
                float(mu[i]), slip, normal) for i in range(n)])
            # NaN and inf where the array functions give them; the rest to round-off. At the
            # edge of full spin slip (|Mz| = Mz,max from a rounded differently) the stick ratio
            # is ill-conditioned: there the stiffnesses agree to round-off of their no-slip value.
            np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
            np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
            scale = np.abs(want)
            with np.errstate(invalid='ignore'):
                scale[:, 2] = np.maximum(scale[:, 2], cs.tangential_stiffness(
                    a, S, partial_slip=False))
                scale[:, 3] = np.maximum(scale[:, 3], cs.torsional_stiffness(
                    a, G, partial_slip=False))
            finite = np.isfinite(want)
            np.testing.assert_array_less(np.abs(got[finite] - want[finite]),
                                         1e-12 * scale[finite] + 1e-300)
            assert (got[:, 2] == 0.0).any() and (got[:, 3] == 0.0).any()  # full slip reached
            assert ((got[:, 2] > 0.0) & (got[:, 2] < 8.0 * got[:, 0] / S * (1 - 1e-6))).any() \
                or not slip  # partial slip reached
