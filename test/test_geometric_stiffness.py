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
Tests of grasp_stiffness_ros.core.geometric_stiffness (docs/contact_mechanics.md §5).

The reference is a finite-difference Hessian of the exact Hertz energy of a rigid fingertip
pressing on a curved object that moves by a small twist, in exponential coordinates
``q = (u, theta)`` about the grasp origin (scipy's ``Rotation.from_rotvec``):

``U(q) = (8/15) E* sqrt(Rc) delta(q)^(5/2)``,
``delta(q) = delta0 + (R1 + rho) - sgn(l) |exp([theta]) c_o + u - c_f|``,

with ``c_o = p + rho z`` (object centre of curvature, body-fixed), ``c_f = p - R1 z`` (fingertip
centre, fixed), ``l = R1 + rho`` and ``delta0`` the Hertz approach of the preload ``P`` (the
rigid-body gap function is zero at q = 0, the elastic approach ``delta0`` is carried by the
contact). Its Hessian at q = 0 must be ``kn g g^T + P H`` with ``g = [z; p x z]``.
"""
from __future__ import annotations

import math

from grasp_stiffness_ros.core import contact_stiffness as cs
from grasp_stiffness_ros.core.geometric_stiffness import geometric_stiffness
from grasp_stiffness_ros.core.spatial import adjoint
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

SEED = 777
R1 = 0.010                      # fingertip radius, m
E_STAR = 3.3332e6               # rubber tip on aluminium, Pa (docs/contact_mechanics.md §1.7)
RUBBER = (2.5e6, 8.3e5, 0.5)    # paper Table I: E, G, nu
AL = (7.1e10, 2.67e10, 0.33)


def hessian(f, steps) -> np.ndarray:
    """
    Finite-difference Hessian [6, 6] of a scalar function of q [6].

    Central differences with steps ``h`` and ``2 h``, Richardson-combined (error O(h^4)).
    """
    steps = np.asarray(steps, dtype=float)

    def central(h):
        H = np.zeros((6, 6))
        E = np.diag(h)
        for i in range(6):
            for j in range(i, 6):
                ei, ej = E[i], E[j]
                H[i, j] = H[j, i] = (f(ei + ej) - f(ei - ej) - f(ej - ei) + f(-ei - ej)) / (
                    4.0 * h[i] * h[j])
        return H

    return (4.0 * central(steps) - central(2.0 * steps)) / 3.0


def sphere_gap(q, z, p, rho):
    """
    Rigid-body gap (R1 + rho) - sgn(l) |exp([theta]) c_o + u - c_f| of the two spheres, m.

    0 at q = 0, > 0 means more overlap. With d = l z + e, e = (exp([theta]) c_o - c_o) + u
    (since c_o - c_f = l z), it is evaluated as -sgn(l)(|d|^2 - l^2)/(|d| + |l|) with
    |d|^2 - l^2 = e.e + 2 l z.e, which avoids the cancellation of |d| - |l| for large radii.
    """
    co = p + rho * z
    ell = R1 + rho
    e = (Rotation.from_rotvec(q[3:]).apply(co) - co) + q[:3]
    dist = np.linalg.norm(ell * z + e)
    return -math.copysign(1.0, ell) * (np.dot(e, e) + 2.0 * ell * np.dot(z, e)) / (
        dist + abs(ell))


def plane_gap(q, z, p):
    """Exact gap of the fingertip sphere against a flat, body-fixed object face, m."""
    rot = Rotation.from_rotvec(q[3:])
    n = rot.apply(z)                               # inward face normal after the motion
    point = rot.apply(p) + q[:3]                   # the face point that was at p
    cf = p - R1 * z
    return R1 - float(np.dot(n, point - cf))


def hertz_state(P, Rc):
    """Approach delta0 (m) and tangent stiffness kn (N/m), closed-form Hertz."""
    delta0 = (9.0 * P * P / (16.0 * Rc * E_STAR ** 2)) ** (1.0 / 3.0)
    kn = 2.0 * E_STAR * math.sqrt(Rc) * math.sqrt(delta0)
    return delta0, kn


def energy(gap, Rc, delta0):
    def U(q):
        delta = delta0 + gap(q)
        assert delta > 0.0
        return 8.0 / 15.0 * E_STAR * math.sqrt(Rc) * delta ** 2.5
    return U


def random_contact(rng):
    z = rng.normal(size=3)
    z /= np.linalg.norm(z)
    p = rng.uniform(-0.04, 0.04, size=3)           # general position: normal misses O
    return z, p


def literal_h(z, p, rho):
    """§5 formula as printed: -(1/l) B^T (I - zz^T) B + blkdiag(0, (z.c_o)I - sym(z c_o^T))."""
    co = p + rho * z
    cx = np.array([[0.0, -co[2], co[1]], [co[2], 0.0, -co[0]], [-co[1], co[0], 0.0]])
    B = np.hstack([np.eye(3), -cx])
    H = -(B.T @ (np.eye(3) - np.outer(z, z)) @ B) / (R1 + rho)
    H[3:, 3:] += np.dot(z, co) * np.eye(3) - 0.5 * (np.outer(z, co) + np.outer(co, z))
    return H


def energy_steps(delta0):
    """FD steps for the Hertz energy: 0.3 % of delta0 (m), and 20x that in rad (|p| ~ 5 cm)."""
    h = 3e-3 * delta0
    return [h] * 3 + [20.0 * h] * 3


@pytest.mark.parametrize('rho', [0.020, -0.020, 0.040, -0.040, 0.100])
def test_hessian_of_exact_energy(rho):
    rng = np.random.default_rng(SEED)
    Rc = cs.relative_radius(R1, rho)
    for P in (10.0, 2.0, 0.5):
        z, p = random_contact(rng)
        delta0, kn = hertz_state(P, Rc)
        U = energy(lambda q: sphere_gap(q, z, p, rho), Rc, delta0)
        fd = hessian(U, energy_steps(delta0))
        g = np.concatenate([z, np.cross(p, z)])
        elastic = kn * np.outer(g, g)
        geo = geometric_stiffness(P, z, p, R1, rho)
        model = elastic + geo
        scale = np.max(np.abs(model))
        assert np.max(np.abs(fd - model)) <= 1e-5 * scale
        # The geometric part on its own (~1 % of the total) to 1e-5 of its size.
        assert np.max(np.abs(fd - elastic - geo)) <= 1e-5 * np.max(np.abs(geo))
        # It is resolved: without it the mismatch is > 1000x the achieved one.
        assert np.max(np.abs(fd - elastic)) > 1e3 * np.max(np.abs(fd - model))


@pytest.mark.parametrize('rho', [0.020, -0.020, 0.040, -0.040, 0.100])
def test_h_is_hessian_of_gap_function(rho):
    rng = np.random.default_rng(SEED + 1)
    for _ in range(3):
        z, p = random_contact(rng)
        fd = hessian(lambda q: sphere_gap(q, z, p, rho), [1e-4] * 6)
        H = geometric_stiffness(1.0, z, p, R1, rho)
        assert np.max(np.abs(fd - H)) <= 1e-7 * np.max(np.abs(H))
        np.testing.assert_allclose(H, literal_h(z, p, rho), rtol=0, atol=1e-12)


def test_flat_limit_against_exact_plane_contact():
    # The object face is a plane (rho = inf): exact energy with the plane gap, Rc = R1.
    rng = np.random.default_rng(SEED + 2)
    for P in (10.0, 2.0, 0.5):
        z, p = random_contact(rng)
        delta0, kn = hertz_state(P, R1)
        fd = hessian(energy(lambda q: plane_gap(q, z, p), R1, delta0), energy_steps(delta0))
        g = np.concatenate([z, np.cross(p, z)])
        geo = geometric_stiffness(P, z, p, R1, math.inf)
        assert np.all(np.isfinite(geo))
        np.testing.assert_array_equal(geo[:3, :3], 0.0)
        model = kn * np.outer(g, g) + geo
        assert np.max(np.abs(fd - model)) <= 1e-5 * np.max(np.abs(model))
        assert np.max(np.abs(fd - kn * np.outer(g, g) - geo)) <= 1e-5 * np.max(np.abs(geo))
        fd_gap = hessian(lambda q: plane_gap(q, z, p), [1e-4] * 6)
        assert np.max(np.abs(fd_gap - geo / P)) <= 1e-9
        np.testing.assert_array_equal(geometric_stiffness(P, z, p, R1, -math.inf), geo)


def test_flat_limit_against_very_large_sphere():
    # A sphere of radius 1 km with the sphere energy, compared with the rho = inf formula:
    # the finite-radius terms are O(R1 / rho, |p| / rho) ~ 1e-4 .. 1e-3 of the geometric part.
    rho = 1.0e3
    rng = np.random.default_rng(SEED + 3)
    for P in (10.0, 5.0):                     # the rounding grows like P^(-4/3) here
        z, p = random_contact(rng)
        Rc = cs.relative_radius(R1, rho)
        delta0, kn = hertz_state(P, Rc)
        fd = hessian(energy(lambda q: sphere_gap(q, z, p, rho), Rc, delta0),
                     energy_steps(delta0))
        g = np.concatenate([z, np.cross(p, z)])
        elastic = kn * np.outer(g, g)
        geo_inf = geometric_stiffness(P, z, p, R1, math.inf)
        model = elastic + geo_inf
        assert np.max(np.abs(fd - model)) <= 1e-5 * np.max(np.abs(model))
        assert np.max(np.abs(fd - elastic - geo_inf)) <= 3e-3 * np.max(np.abs(geo_inf))
        # The remaining difference is the finite radius, which the rho formula captures (to
        # the rounding of |c_o| ~ 1e3 m in the energy, ~5e-5 of the geometric part).
        geo_rho = geometric_stiffness(P, z, p, R1, rho)
        assert np.max(np.abs(fd - elastic - geo_rho)) <= 2e-4 * np.max(np.abs(geo_inf))
    # and the finite-radius formula converges to the flat one like 1/rho
    for big in (1e4, 1e6):
        diff = geometric_stiffness(P, z, p, R1, big) - geo_inf
        assert 0.0 < np.max(np.abs(diff)) <= 2.0 * P / big


@pytest.mark.parametrize('rho', [0.02, -0.02, 0.04, -0.04, 0.1, math.inf])
def test_central_contact_closed_form(rho):
    # p = -d z (the normal passes through O): docs/contact_mechanics.md §5 simplified form.
    d = 0.04
    z = np.array([0.6, 0.0, -0.8])
    N = np.eye(3) - np.outer(z, z)
    zx = np.array([[0.0, -z[2], z[1]], [z[2], 0.0, -z[0]], [-z[1], z[0], 0.0]])
    if math.isinf(rho):
        tt, tr, rr = 0.0 * N, zx, (R1 + d) * N
    else:
        ell = R1 + rho
        tt, tr, rr = -N / ell, (rho - d) * zx / ell, (rho - d) * (R1 + d) * N / ell
    expected = np.block([[tt, tr], [tr.T, rr]])
    np.testing.assert_allclose(geometric_stiffness(1.0, z, -d * z, R1, rho), expected,
                               rtol=0, atol=1e-13)


def test_zero_load_symmetry_broadcasting_and_shapes():
    rng = np.random.default_rng(SEED + 4)
    z = rng.normal(size=(4, 3))
    p = rng.uniform(-0.04, 0.04, size=(4, 3))
    rho = np.array([0.02, -0.03, np.inf, 0.1])
    P = np.array([5.0, 0.0, -1.0, 2.0])
    K = geometric_stiffness(P, z, p, R1, rho)
    assert K.shape == (4, 6, 6)
    np.testing.assert_allclose(K, np.swapaxes(K, -1, -2), atol=1e-13)
    np.testing.assert_array_equal(K[1], 0.0)
    np.testing.assert_array_equal(K[2], 0.0)
    for i in (0, 3):
        zi = z[i] / np.linalg.norm(z[i])                       # z is normalised
        np.testing.assert_allclose(K[i], P[i] * literal_h(zi, p[i], rho[i]), atol=1e-12)
    # one contact against several loads: [3] x [3] -> [3, 6, 6]; linear in P
    K1 = geometric_stiffness(np.array([1.0, 2.0, 4.0]), z[0], p[0], R1, 0.05)
    np.testing.assert_allclose(K1[2], 4.0 * K1[0], rtol=1e-14)
    assert geometric_stiffness(1.0, z[:, None], p[None, :], R1, 0.05).shape == (4, 4, 6, 6)
    with pytest.raises(ValueError, match=r'\(4, 2\)'):
        geometric_stiffness(1.0, np.zeros((4, 2)), p, R1, 0.05)


# ------------------------------------------------------------------------------------------
# Symmetric three-finger grasp of docs/contact_mechanics.md §4.1 / §5
# ------------------------------------------------------------------------------------------
# Contacts at d (sin t, 0, -cos t), t = pi/2, 7 pi/6, 11 pi/6 (paper eq. 60-61 decoded): all
# three lie on the x-z great circle, so the grasp-plane normal is the y axis. Every contact
# normal is perpendicular to y, hence every projector I - z z^T contains the full e_y e_y^T:
# the y entries of the table are twice the in-plane x and z entries.

D = 0.040
THETAS = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)
TABLE_5 = [
    # rho, translational diag [N/m], rotational diag [N m/rad], % of elastic K (rounded)
    (0.040, (-300.0, -600.0, -300.0), (0.0, 0.0, 0.0), (-1.7, -0.7), 1),
    (math.inf, (0.0, 0.0, 0.0), (0.75, 1.5, 0.75), (2.5, 2.5), 1),
    (-0.040, (500.0, 1000.0, 500.0), (2.0, 4.0, 2.0), (1.0, 6.0), 0),
]


def three_finger_grasp():
    p = np.array([[D * math.sin(t), 0.0, -D * math.cos(t)] for t in THETAS])
    z = -p / D                                      # outward fingertip normal, towards O
    return p, z


@pytest.mark.parametrize('rho, trans, rot, pct, digits', TABLE_5)
def test_symmetric_three_finger_grasp_table(rho, trans, rot, pct, digits):
    P = 10.0
    p, z = three_finger_grasp()
    K = geometric_stiffness(P, z, p, R1, rho).sum(axis=0)
    np.testing.assert_allclose(np.diag(K)[:3], trans, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.diag(K)[3:], rot, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(K - np.diag(np.diag(K)), 0.0, atol=1e-12)   # no coupling
    # grasp-plane normal = y: its entries are twice the in-plane ones
    assert K[1, 1] == pytest.approx(2 * K[0, 0], abs=1e-12)
    assert K[4, 4] == pytest.approx(2 * K[3, 3], abs=1e-12)
    # Relative to the elastic soft-finger K = sum Ad diag(kt, kt, kn, 0, 0, ktau) Ad^T.
    E1, G1, nu1 = RUBBER
    E2, G2, nu2 = AL
    Rc = cs.relative_radius(R1, rho)
    Estar = cs.contact_modulus(E1, nu1, E2, nu2)
    a = cs.contact_radius(P, Rc, Estar)
    kn = cs.normal_stiffness(P, Rc, Estar)
    kt = cs.tangential_stiffness(a, cs.tangential_compliance(G1, nu1, G2, nu2))
    ktau = cs.torsional_stiffness(a, cs.torsional_modulus(G1, G2))
    y = np.array([0.0, 1.0, 0.0])
    R = np.stack([np.column_stack([np.cross(y, zi), y, zi]) for zi in z])
    Ad = adjoint(R, p)
    Kc = np.diag([kt, kt, kn, 0.0, 0.0, ktau])
    K_el = (Ad @ Kc @ np.swapaxes(Ad, -1, -2)).sum(axis=0)
    nonzero = np.abs(np.diag(K)) > 1e-9
    ratio = 100.0 * np.diag(K)[nonzero] / np.diag(K_el)[nonzero]
    assert round(ratio.min(), digits) == pct[0]
    assert round(ratio.max(), digits) == pct[1]
