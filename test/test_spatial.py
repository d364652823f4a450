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
Tests of grasp_stiffness_ros.core.spatial against independent results.

Every check compares with something computed another way: numpy's cross product, direct
moment transfer, rigid-body kinematics, scipy's Rotation, numpy's matrix inverse.
"""
from __future__ import annotations

import re

from grasp_stiffness_ros.core.spatial import (
    adjoint, adjoint_inverse, DELTA, is_rotation, quaternion_from_rotation,
    rotation_from_quaternion, skew, transform_stiffness,
)
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

SEED = 20240611


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


def random_poses(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random rotations [n, 3, 3] (scipy) and translations [n, 3] in m (up to 0.2 m)."""
    R = Rotation.random(n, random_state=rng).as_matrix()
    p = rng.uniform(-0.2, 0.2, size=(n, 3))
    return R, p


def spd(rng: np.random.Generator, n: int) -> np.ndarray:
    """Random symmetric positive definite 6x6 matrices [n, 6, 6]."""
    A = rng.normal(size=(n, 6, 6))
    return A @ np.swapaxes(A, -1, -2) + 0.1 * np.eye(6)


def test_skew_times_vector_is_cross_product(rng):
    v = rng.normal(size=(5, 4, 3))
    w = rng.normal(size=(5, 4, 3))
    S = skew(v)
    assert S.shape == (5, 4, 3, 3)
    np.testing.assert_allclose(np.einsum('...ij,...j->...i', S, w), np.cross(v, w),
                               rtol=0, atol=1e-14)
    np.testing.assert_array_equal(S, -np.swapaxes(S, -1, -2))


def test_skew_rejects_bad_shape():
    with pytest.raises(ValueError, match=r'\(2, 4\)'):
        skew(np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r'\(\)'):
        skew(1.0)


def test_delta_is_block_swap_and_involution():
    w = np.arange(6.0)
    np.testing.assert_array_equal(DELTA @ w, [3.0, 4.0, 5.0, 0.0, 1.0, 2.0])
    np.testing.assert_array_equal(DELTA @ DELTA, np.eye(6))   # I6, not I3 as eq. says
    assert not DELTA.flags.writeable


def test_adjoint_blocks_follow_paper_eq_10(rng):
    R, p = random_poses(rng, 1)
    Ad = adjoint(R[0], p[0])
    px = np.array([[0.0, -p[0, 2], p[0, 1]], [p[0, 2], 0.0, -p[0, 0]],
                   [-p[0, 1], p[0, 0], 0.0]])
    np.testing.assert_allclose(Ad[:3, :3], R[0], atol=0)
    np.testing.assert_allclose(Ad[3:, 3:], R[0], atol=0)
    np.testing.assert_allclose(Ad[:3, 3:], 0.0, atol=0)
    np.testing.assert_allclose(Ad[3:, :3], px @ R[0], atol=1e-15)


def test_wrench_transform_is_direct_moment_transfer(rng):
    R, p = random_poses(rng, 50)
    f_B = rng.normal(size=(50, 3))
    m_B = rng.normal(size=(50, 3))
    w_A = np.einsum('nij,nj->ni', adjoint(R, p), np.concatenate([f_B, m_B], axis=-1))
    f_A = np.einsum('nij,nj->ni', R, f_B)
    m_A = np.einsum('nij,nj->ni', R, m_B) + np.cross(p, f_A)
    np.testing.assert_allclose(w_A[:, :3], f_A, atol=1e-14)
    np.testing.assert_allclose(w_A[:, 3:], m_A, atol=1e-14)


def test_force_at_a_point_gives_moment_about_each_origin(rng):
    # A pure force f through a point r: the moment about any origin is r x f. Built in B and
    # mapped by Ad it must equal r_A x f_A computed in A.
    R, p = random_poses(rng, 20)
    r_B = rng.normal(size=(20, 3)) * 0.05
    f_B = rng.normal(size=(20, 3))
    w_B = np.concatenate([f_B, np.cross(r_B, f_B)], axis=-1)
    w_A = np.einsum('nij,nj->ni', adjoint(R, p), w_B)
    r_A = np.einsum('nij,nj->ni', R, r_B) + p
    f_A = np.einsum('nij,nj->ni', R, f_B)
    np.testing.assert_allclose(w_A[:, 3:], np.cross(r_A, f_A), atol=1e-14)


def test_twist_duality_and_power_invariance(rng):
    # Twist [delta; theta] about A's origin; point velocities v(r) = delta + theta x r.
    R, p = random_poses(rng, 30)
    T_A = rng.normal(size=(30, 6))
    delta_A, theta_A = T_A[:, :3], T_A[:, 3:]
    Rt = np.swapaxes(R, -1, -2)
    # Kinematics: B's origin moves with delta_A + theta_A x p; both expressed in B.
    T_B_kin = np.concatenate([np.einsum('nij,nj->ni', Rt, delta_A + np.cross(theta_A, p)),
                              np.einsum('nij,nj->ni', Rt, theta_A)], axis=-1)
    T_B = np.einsum('nji,nj->ni', adjoint(R, p), T_A)            # Ad^T T_A
    np.testing.assert_allclose(T_B, T_B_kin, atol=1e-14)
    # Power of a force f applied at a point r equals f . v(r), in any frame.
    r_B = rng.normal(size=(30, 3)) * 0.05
    f_B = rng.normal(size=(30, 3))
    w_B = np.concatenate([f_B, np.cross(r_B, f_B)], axis=-1)
    w_A = np.einsum('nij,nj->ni', adjoint(R, p), w_B)
    r_A = np.einsum('nij,nj->ni', R, r_B) + p
    f_A = w_A[:, :3]
    power_kin = np.sum(f_A * (delta_A + np.cross(theta_A, r_A)), axis=-1)
    np.testing.assert_allclose(np.sum(w_A * T_A, axis=-1), power_kin, atol=1e-13)
    np.testing.assert_allclose(np.sum(w_B * T_B, axis=-1), power_kin, atol=1e-13)


def test_delta_identities_hold_and_paper_a5_does_not(rng):
    R, p = random_poses(rng, 40)
    Ad = adjoint(R, p)
    AdT = np.swapaxes(Ad, -1, -2)
    np.testing.assert_allclose(AdT @ DELTA @ Ad, np.broadcast_to(DELTA, Ad.shape), atol=1e-14)
    Ad_inv_T = np.swapaxes(np.linalg.inv(Ad), -1, -2)
    np.testing.assert_allclose(DELTA @ Ad_inv_T @ DELTA, Ad, atol=1e-13)
    # The paper's eq., Ad = DELTA Ad^-1 DELTA, is false for a generic pose.
    paper = DELTA @ np.linalg.inv(Ad) @ DELTA
    err = np.max(np.abs(paper - Ad), axis=(-2, -1))
    assert np.all(err > 0.05)


def test_adjoint_inverse_is_matrix_inverse_and_inverse_pose(rng):
    R, p = random_poses(rng, 25)
    inv = adjoint_inverse(R, p)
    np.testing.assert_allclose(inv, np.linalg.inv(adjoint(R, p)), atol=1e-13)
    Rt = np.swapaxes(R, -1, -2)
    np.testing.assert_allclose(inv, adjoint(Rt, -np.einsum('nij,nj->ni', Rt, p)), atol=1e-15)


def test_adjoint_broadcasts_batch_dimensions(rng):
    R, p = random_poses(rng, 3)
    Ad = adjoint(R[:, None], p[None, :])          # [3, 1] x [1, 3] -> [3, 3]
    assert Ad.shape == (3, 3, 6, 6)
    for i in range(3):
        for j in range(3):
            np.testing.assert_array_equal(Ad[i, j], adjoint(R[i], p[j]))
    assert adjoint(np.eye(3), p).shape == (3, 6, 6)
    with pytest.raises(ValueError, match=r'\(3, 4\)'):
        adjoint(np.eye(3), np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r'\(2, 2\)'):
        adjoint(np.eye(2), np.zeros(3))


def test_transform_stiffness_preserves_elastic_energy(rng):
    # K_A = Ad K_B Ad^T must store the same energy 1/2 T^T K T for the same motion, with the
    # twist in B obtained from kinematics (not from Ad).
    R, p = random_poses(rng, 10)
    K_B = spd(rng, 10)
    K_A = transform_stiffness(adjoint(R, p), K_B)
    T_A = rng.normal(size=(10, 6))
    Rt = np.swapaxes(R, -1, -2)
    T_B = np.concatenate([np.einsum('nij,nj->ni', Rt, T_A[:, :3] + np.cross(T_A[:, 3:], p)),
                          np.einsum('nij,nj->ni', Rt, T_A[:, 3:])], axis=-1)
    e_A = np.einsum('ni,nij,nj->n', T_A, K_A, T_A)
    e_B = np.einsum('ni,nij,nj->n', T_B, K_B, T_B)
    np.testing.assert_allclose(e_A, e_B, rtol=1e-12)
    np.testing.assert_allclose(K_A, np.swapaxes(K_A, -1, -2), atol=1e-12)


def test_transform_stiffness_broadcasts(rng):
    R, p = random_poses(rng, 4)
    K = spd(rng, 1)[0]
    out = transform_stiffness(adjoint(R, p), K)
    assert out.shape == (4, 6, 6)
    for i in range(4):
        Ad = adjoint(R[i], p[i])
        np.testing.assert_allclose(out[i], Ad @ K @ Ad.T, atol=1e-13)
    with pytest.raises(ValueError, match=r'\(6, 5\)'):
        transform_stiffness(np.eye(6), np.zeros((6, 5)))


def test_rotation_from_quaternion_matches_scipy(rng):
    q = rng.normal(size=(200, 4))                     # unnormalised on purpose
    R = rotation_from_quaternion(q)
    np.testing.assert_allclose(R, Rotation.from_quat(q).as_matrix(), atol=1e-14)
    # ROS order (x, y, z, w): w = cos(45 deg), z = sin(45 deg) is +90 degrees about z.
    s = np.sqrt(0.5)
    np.testing.assert_allclose(rotation_from_quaternion([0.0, 0.0, s, s]),
                               [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], atol=1e-15)
    np.testing.assert_array_equal(rotation_from_quaternion([0.0, 0.0, 0.0, 2.0]), np.eye(3))
    assert rotation_from_quaternion(q.reshape(10, 20, 4)).shape == (10, 20, 3, 3)


@pytest.mark.parametrize('bad', [np.zeros(3), np.zeros((5, 3)), np.zeros((4, 4, 5)), 1.0])
def test_rotation_from_quaternion_names_bad_shape(bad):
    with pytest.raises(ValueError, match=re.escape('[..., 4]')) as info:
        rotation_from_quaternion(bad)
    assert f'(got shape {np.shape(bad)})' in str(info.value)


def test_rotation_from_quaternion_rejects_zero_and_nan():
    with pytest.raises(ValueError, match='non-zero'):
        rotation_from_quaternion([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match='finite'):
        rotation_from_quaternion([[0.0, 0.0, 0.0, 1.0], [np.nan, 0.0, 0.0, 1.0]])


def test_quaternion_from_rotation_matches_scipy_and_round_trips(rng):
    rot = Rotation.random(300, random_state=rng)
    q = quaternion_from_rotation(rot.as_matrix())
    ref = rot.as_quat()
    ref = np.where(ref[:, 3:4] < 0.0, -ref, ref)                 # canonical w >= 0
    np.testing.assert_allclose(q, ref, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-15)
    assert np.all(q[:, 3] >= 0.0)
    np.testing.assert_allclose(rotation_from_quaternion(q), rot.as_matrix(), atol=1e-14)


def test_quaternion_from_rotation_half_turns_and_identity():
    # 180-degree rotations (trace = -1) exercise the x-, y-, z-dominant branches.
    for axis in np.eye(3).tolist() + [[1.0, 1.0, 0.0], [0.3, -0.4, 0.866]]:
        axis = np.asarray(axis) / np.linalg.norm(axis)
        R = Rotation.from_rotvec(np.pi * axis).as_matrix()
        q = quaternion_from_rotation(R)
        np.testing.assert_allclose(np.abs(np.dot(q[:3], axis)), 1.0, atol=1e-12)
        np.testing.assert_allclose(q[3], 0.0, atol=1e-12)
        np.testing.assert_allclose(rotation_from_quaternion(q), R, atol=1e-14)
    np.testing.assert_array_equal(quaternion_from_rotation(np.eye(3)), [0.0, 0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match=r'\(4, 4\)'):
        quaternion_from_rotation(np.eye(4))


def test_is_rotation(rng):
    R = Rotation.random(6, random_state=rng).as_matrix()
    assert is_rotation(R[0]) is True
    np.testing.assert_array_equal(is_rotation(R), np.ones(6, dtype=bool))
    reflection = R[1] @ np.diag([1.0, 1.0, -1.0])
    assert is_rotation(reflection) is False                 # orthogonal but det = -1
    assert is_rotation(1.01 * R[2]) is False
    assert is_rotation(R[3] + 1e-4) is False
    assert is_rotation(R[3] + 1e-4, tol=1e-2) is True
    bad = R[4].copy()
    bad[0, 0] = np.nan
    np.testing.assert_array_equal(is_rotation(np.stack([R[5], bad])), [True, False])
    with pytest.raises(ValueError, match=r'\(3,\)'):
        is_rotation(np.zeros(3))
