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
Ferrari-Canny epsilon against a hand-derived value and the support function of its wrenches.

Also: grasps that are not force closure give 0; rotation and scale invariance.
"""
import math

from grasp_stiffness_ros.core import ferrari_canny as fc
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

D = 0.03  # m


def _antipodal(mu, g, L=D):
    """Two soft contacts at (0, 0, +-D) pushing along -+z, 4 cone edges along +-x, +-y."""
    pts = np.array([[0.0, 0.0, D], [0.0, 0.0, -D]])
    nrm = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    tang = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    return fc.ferrari_canny(pts, nrm, mu, num_edges=4, length=L, torsion=g * L, tangents=tang)


@pytest.mark.parametrize('mu, g', [(0.5, 0.5), (0.5, 0.1), (1.0, 1.0), (0.3, 2.0), (1.2, 0.3),
                                   (2.0, 3.0)])
def test_antipodal_soft_pinch_matches_hand_derivation(mu, g):
    """
    Epsilon of the antipodal soft pinch, derived by hand (L = D, torsion gamma = g L).

    Primitive wrenches [f; m/L] (contact at +D z, push -z; at -D z, push +z; edges +-mu x, y):
    w1 = (+-mu, 0, -1; 0, +-mu, 0), w2 = (0, +-mu, -1; -+mu, 0, 0), w3 = (0, 0, -1; 0, 0, +-g),
    w4 = (+-mu, 0, 1; 0, -+mu, 0), w5 = (0, +-mu, 1; +-mu, 0, 0), w6 = (0, 0, 1; 0, 0, +-g).
    For a unit direction u = (v; w) the support function h(u) = max_i u.w_i is
    max(A - v_z, B + v_z) with A = max(mu|v_x + w_y|, mu|v_y - w_x|, g|w_z|) and
    B = max(mu|v_x - w_y|, mu|v_y + w_x|, g|w_z|). With h = H and v_z = lam H (0 <= lam <= 1)
    these bound |u|^2 = 1 <= H^2 phi(lam), phi = (2 + 2 lam^2)/mu^2 + lam^2 + (1 - lam)^2/g^2,
    with equality reachable. phi is convex, so its maximum is at lam = 0 or 1 and
    epsilon = min_u h(u) = 1 / sqrt(max(2/mu^2 + 1/g^2, 4/mu^2 + 1)).
    """
    expected = 1.0 / math.sqrt(max(2.0 / mu ** 2 + 1.0 / g ** 2, 4.0 / mu ** 2 + 1.0))
    assert _antipodal(mu, g) == pytest.approx(expected, rel=1e-9)


def test_not_force_closure_gives_zero():
    # Hard antipodal pinch: nothing resists the spin about the pinch axis.
    pts = np.array([[0.0, 0.0, D], [0.0, 0.0, -D]])
    nrm = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    assert fc.ferrari_canny(pts, nrm, 0.8, length=D) == 0.0
    # Three contacts that all push with a +z component: no combination of them can resist a
    # force along +z on the object (the origin lies outside the hull).
    th = np.array([0.0, 2 * math.pi / 3, 4 * math.pi / 3])
    p = np.column_stack([D * np.cos(th), D * np.sin(th), -0.01 * np.ones(3)])
    n = np.column_stack([-np.cos(th), -np.sin(th), np.ones(3)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert fc.ferrari_canny(p, n, 0.3, length=D, torsion=0.001) == 0.0
    # One contact, or frictionless two.
    assert fc.ferrari_canny(pts[:1], nrm[:1], 0.8) == 0.0
    assert fc.ferrari_canny(pts, nrm, 0.0, length=D, torsion=0.0) == 0.0


def _paper_grasp(d=0.04):
    th = np.array([math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6])
    p = d * np.column_stack([np.sin(th), np.zeros(3), -np.cos(th)])
    return p, -p / d


def test_support_function_check_and_invariances():
    # Independent of the hull: epsilon = min over unit u of max_i u.w_i (the support function);
    # no random direction may go below it, and the best of many comes close.
    p, n = _paper_grasp()
    eps = fc.ferrari_canny(p, n, 0.8, length=0.04, torsion=0.002)
    assert eps > 0.0
    W = fc.primitive_wrenches(p, n, 0.8, length=0.04, torsion=0.002)
    rng = np.random.default_rng(7)
    u = rng.normal(size=(200000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    h = (u @ W.T).max(axis=1)
    assert h.min() >= eps - 1e-12
    assert h.min() <= 1.5 * eps
    # Rotating the whole grasp (cones rotated with it) and scaling it with L change nothing.
    R = Rotation.from_euler('zyx', [0.3, -1.1, 0.7]).as_matrix()
    t1, _ = fc.tangent_basis(n)
    base = fc.ferrari_canny(p, n, 0.8, length=0.04, torsion=0.002, tangents=t1)
    rot = fc.ferrari_canny(p @ R.T, n @ R.T, 0.8, length=0.04, torsion=0.002,
                           tangents=t1 @ R.T)
    scaled = fc.ferrari_canny(2.5 * p, n, 0.8, length=0.1, torsion=0.005, tangents=t1)
    assert rot == pytest.approx(base, rel=1e-9)
    assert scaled == pytest.approx(base, rel=1e-9)
    # Torsion and friction only add wrenches: epsilon cannot decrease.
    hard = fc.ferrari_canny(p, n, 0.8, length=0.04, tangents=t1)
    assert 0.0 < hard <= base + 1e-12
    assert fc.ferrari_canny(p, n, 0.4, length=0.04, tangents=t1) <= hard + 1e-12


def test_primitive_wrenches_by_hand_and_batch():
    W = fc.primitive_wrenches([[0.0, 0.0, D]], [[0.0, 0.0, -1.0]], 0.5, num_edges=4,
                              length=D, torsion=0.2 * D, tangents=[[1.0, 0.0, 0.0]])
    # Edges at 0, 90, 180, 270 deg from t1 = x with t2 = n x t1 = -y; then the two spins.
    expected = [[0.5, 0, -1, 0, 0.5, 0], [0, -0.5, -1, 0.5, 0, 0], [-0.5, 0, -1, 0, -0.5, 0],
                [0, 0.5, -1, -0.5, 0, 0], [0, 0, -1, 0, 0, -0.2], [0, 0, -1, 0, 0, 0.2]]
    np.testing.assert_allclose(W, expected, atol=1e-15)
    p, n = _paper_grasp()
    pts = np.stack([p, p, p])
    nrm = np.stack([n, n, n])
    contact = np.array([[True] * 3, [True, True, False], [True] * 3])
    many = fc.ferrari_canny_many(pts, nrm, 0.8, contact, length=0.04,
                                 torsion=np.full((3, 3), 0.002))
    one = fc.ferrari_canny(p, n, 0.8, length=0.04, torsion=0.002)
    assert many[0] == pytest.approx(one) and many[2] == pytest.approx(one)
    # Two soft contacts 120 deg apart: the chord between them is 30 deg off each normal, so
    # they hold with mu = 0.8 (cone half-angle 38.7 deg) but not with mu = 0.4 (21.8 deg).
    assert many[1] > 0.0
    low = fc.ferrari_canny_many(pts, nrm, 0.4, contact, length=0.04,
                                torsion=np.full((3, 3), 0.002))
    assert low[1] == 0.0 and low[0] > 0.0
    with pytest.raises(ValueError):
        fc.primitive_wrenches(p, n, 0.8, num_edges=2)
