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
Natural frequencies of the held object against closed forms and scipy's generalized eigh.

* the symmetric three-finger grasp of the paper (docs/contact_mechanics.md §4.3 spectrum) with a
  solid aluminium sphere: K is block diagonal about the centre, so omega^2 = eig(K_tt)/m and
  eig(K_rr)/I with I = (2/5) m r^2;
* a hand-built two-degree-of-freedom case (a spring at a lever arm plus a torsion spring),
  solved by the quadratic formula;
* reference-point invariance (the same body described about its COM and about another point).
"""
import math

from grasp_stiffness_ros.core import contact_stiffness as cs
from grasp_stiffness_ros.core import dynamics as dy
from grasp_stiffness_ros.core.grasp_stiffness import contact_stiffness_matrix, grasp_stiffness
from grasp_stiffness_ros.core.materials import get_material
import numpy as np
import pytest
from scipy.linalg import eigh


def _paper_grasp(P=5.0, d=0.04, R1=0.01, R2=0.04):
    """K (about the centre) and (kn, kt, ktau) of the symmetric three-finger grasp of §4.3."""
    tip, obj = get_material('rubber'), get_material('aluminium')
    Estar = cs.contact_modulus(tip.youngs_modulus, tip.poisson_ratio, obj.youngs_modulus,
                               obj.poisson_ratio)
    S = cs.tangential_compliance(tip.shear_modulus, tip.poisson_ratio, obj.shear_modulus,
                                 obj.poisson_ratio)
    Gs = cs.torsional_modulus(tip.shear_modulus, obj.shear_modulus)
    Rc = cs.relative_radius(R1, R2)
    a = cs.contact_radius(P, Rc, Estar)
    kn, kt, ktau = cs.normal_stiffness(P, Rc, Estar), 8.0 * a / S, 16.0 / 3.0 * Gs * a ** 3
    Rs, ps = [], []
    for th in (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6):
        p = d * np.array([math.sin(th), 0.0, -math.cos(th)])
        z = -p / d  # towards the centre
        y = np.array([0.0, 1.0, 0.0])
        Rs.append(np.column_stack([np.cross(y, z), y, z]))
        ps.append(p)
    Kc = contact_stiffness_matrix(kn, kt, ktau)
    K = grasp_stiffness(np.array(Rs), np.array(ps), np.broadcast_to(Kc, (3, 6, 6)))
    return K, kn, kt, ktau


def test_symmetric_three_finger_grasp_solid_sphere():
    d = 0.04
    K, kn, kt, ktau = _paper_grasp(d=d)
    r = 0.04
    m = 2700.0 * 4.0 / 3.0 * math.pi * r ** 3  # aluminium sphere, kg
    Isph = 0.4 * m * r * r
    M = dy.spatial_inertia(m, [Isph, Isph, Isph, 0.0, 0.0, 0.0])
    expected = sorted([1.5 * (kn + kt) / m] * 2 + [3.0 * kt / m, 3.0 * kt * d * d / Isph]
                      + [1.5 * (kt * d * d + ktau) / Isph] * 2)
    modes = dy.natural_frequencies(K, M)
    np.testing.assert_allclose(modes.omega_squared, expected, rtol=1e-10)
    f, mode = dy.lowest_natural_frequency(K, M)
    assert f == pytest.approx(math.sqrt(3.0 * kt / m) / (2 * math.pi), rel=1e-12)
    assert 10.0 < f < 100.0  # docs/contact_mechanics.md §4.6: tens of Hz here
    # The lowest mode is the translation normal to the grasp plane (y).
    np.testing.assert_allclose(mode, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0], atol=1e-9)


def test_hand_built_two_dof():
    # A spring k along x acting at height h on z (screw [x; h z x x] = [1,0,0; 0,h,0]) and a
    # torsion spring kth about y; every other direction very stiff. det(K2 - w^2 M2) = 0:
    # m J w^4 - (m (k h^2 + kth) + J k) w^2 + k kth = 0.
    m, J, k, h, kth = 0.5, 2e-3, 4000.0, 0.03, 2.0
    K = np.diag([k, 1e9, 1e9, 1e9, k * h * h + kth, 1e9])
    K[0, 4] = K[4, 0] = k * h
    M = dy.spatial_inertia(m, [1.0, J, 1.0, 0.0, 0.0, 0.0])
    b = m * (k * h * h + kth) + J * k
    disc = math.sqrt(b * b - 4.0 * m * J * k * kth)
    w2 = ((b - disc) / (2 * m * J), (b + disc) / (2 * m * J))
    modes = dy.natural_frequencies(K, M)
    np.testing.assert_allclose(modes.omega_squared[:2], w2, rtol=1e-10)
    f, mode = dy.lowest_natural_frequency(K, M)
    assert f == pytest.approx(math.sqrt(w2[0]) / (2 * math.pi), rel=1e-12)
    v = np.array([k * h, m * w2[0] - k])  # (K2 - w^2 M2) v = 0, first row
    v = v / np.linalg.norm(v) * np.sign(v[np.argmax(np.abs(v))])
    np.testing.assert_allclose(mode[[0, 4]], v, atol=1e-9)
    np.testing.assert_allclose(mode[[1, 2, 3, 5]], 0.0, atol=1e-9)


def test_against_scipy_generalized_eigh_batch():
    rng = np.random.default_rng(6)
    n = 7
    X = rng.normal(size=(n, 6, 6))
    K = X @ np.swapaxes(X, -1, -2) * 1e3 - 50.0 * np.eye(6)  # some indefinite
    mass = rng.uniform(0.1, 2.0, n)
    inertia = np.column_stack([rng.uniform(1e-3, 2e-3, (n, 3)), rng.uniform(-1e-4, 1e-4, (n, 3))])
    com = rng.uniform(-0.02, 0.02, (n, 3))
    M = dy.spatial_inertia(mass, inertia, com)
    modes = dy.natural_frequencies(K, M)
    for j in range(n):
        w, v = eigh(K[j], M[j])
        np.testing.assert_allclose(modes.omega_squared[j], w, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(modes.frequency[j],
                                   np.sign(w) * np.sqrt(np.abs(w)) / (2 * math.pi), rtol=1e-9)
        u = v[:, 0] / np.linalg.norm(v[:, 0])
        assert abs(abs(u @ modes.modes[j, :, 0]) - 1.0) < 1e-8
        assert np.linalg.norm(modes.modes[j], axis=0) == pytest.approx(np.ones(6))


def test_reference_point_invariance_and_com_coupling():
    # The same body and springs about the COM and about a point O displaced by -c (so the COM
    # sits at c in the new frame): twists map as q_com = T q_O, T = [[I, -[c]x], [0, I]];
    # K_O = T^T K T, and spatial_inertia(m, I_O, com=c) must equal T^T M_com T.
    K, *_ = _paper_grasp()
    m, Ic = 0.7, np.array([[4e-4, 1e-5, 0.0], [1e-5, 5e-4, 2e-5], [0.0, 2e-5, 6e-4]])
    c = np.array([0.01, -0.02, 0.015])
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    T = np.eye(6)
    T[:3, 3:] = -cx
    Io = Ic - m * cx @ cx
    M_com = dy.spatial_inertia(m, [Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2]])
    M_O = dy.spatial_inertia(m, [Io[0, 0], Io[1, 1], Io[2, 2], Io[0, 1], Io[0, 2], Io[1, 2]], c)
    np.testing.assert_allclose(M_O, T.T @ M_com @ T, atol=1e-15)
    a = dy.natural_frequencies(K, M_com)
    b = dy.natural_frequencies(T.T @ K @ T, M_O)
    np.testing.assert_allclose(a.frequency, b.frequency, rtol=1e-9)
    # Mode shapes map back: T q_O is the COM twist (up to normalisation and sign).
    q = T @ b.modes[:, 0]
    q /= np.linalg.norm(q)
    assert abs(abs(q @ a.modes[:, 0]) - 1.0) < 1e-8


def test_inertia_entries_and_errors():
    Imat = dy.inertia_matrix([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(Imat, [[1.0, 0.1, 0.2], [0.1, 2.0, 0.3], [0.2, 0.3, 3.0]])
    with pytest.raises(ValueError):
        dy.inertia_matrix([1.0, 2.0, 3.0])
    with pytest.raises(np.linalg.LinAlgError):
        dy.natural_frequencies(np.eye(6), dy.spatial_inertia(-1.0, [1, 1, 1, 0, 0, 0]))
