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
Tests of the contact frame and the Z-Y-Z angles.

References: scipy's ``Rotation`` (intrinsic 'ZYZ'), vectors and closed forms written here, and
the paper's eq. (18) evaluated literally to show what it gets wrong.
"""
from __future__ import annotations

import math

from grasp_stiffness_ros.core.contact_frame import (
    contact_frame, contact_frames, GIMBAL_LOCK_EPS, rotation_from_zyz, zyz_angles)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

EPS = 1e-6


def _unit(v):
    """
    Normalise along the last axis.

    Parameters
    ----------
    v : numpy.ndarray, shape (..., 3)
        Vectors.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Unit vectors.

    """
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _tangent(rng, n, scale=1.0):
    """
    Random vectors orthogonal to each normal.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    n : numpy.ndarray, shape (N, 3)
        Unit normals.
    scale : float or numpy.ndarray, optional
        Length of each vector.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        Tangent vectors of the given length.

    """
    w = rng.normal(size=n.shape)
    for _ in range(2):  # twice: orthogonal to round-off
        w -= np.sum(w * n, axis=1, keepdims=True) * n
    return np.reshape(scale, (-1, 1)) * _unit(w)


def _assert_proper(r, atol=1e-14):
    """
    Assert ``r`` is a proper rotation.

    Parameters
    ----------
    r : array_like, shape (..., 3, 3)
        Matrices.
    atol : float, optional
        Tolerance on ``R^T R - I``.

    """
    r = np.asarray(r, dtype=float)
    eye = np.broadcast_to(np.eye(3), r.shape)
    np.testing.assert_allclose(np.swapaxes(r, -1, -2) @ r, eye, atol=atol)
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=atol)


def test_x_along_tangential_force():
    rng = np.random.default_rng(1)
    n = _unit(rng.normal(size=(2000, 3)))
    ft = _tangent(rng, n, rng.uniform(1e-5, 50.0, 2000))
    for i in range(2000):
        r = np.array(contact_frame(n[i] * 2.5, ft[i]))  # any normal length
        _assert_proper(r)
        np.testing.assert_allclose(r[:, 2], n[i], atol=1e-15)
        np.testing.assert_allclose(r[:, 0], ft[i] / np.linalg.norm(ft[i]), atol=1e-15)
        np.testing.assert_allclose(r[:, 1], np.cross(n[i], r[:, 0]), atol=1e-15)


def test_normal_component_of_tangential_force_removed():
    r = np.array(contact_frame((0.0, 0.0, 1.0), (3.0, 4.0, 100.0)))
    np.testing.assert_allclose(r[:, 0], (0.6, 0.8, 0.0), atol=1e-15)
    _assert_proper(r)


def test_previous_x_fallback_and_threshold():
    n = (0.0, 0.0, 1.0)
    small = (1e-9, 0.0, 0.0)  # below eps: undefined tangential direction
    r = np.array(contact_frame(n, small, previous_x=(1.0, 1.0, 5.0)))
    np.testing.assert_allclose(r[:, 0], (math.sqrt(0.5), math.sqrt(0.5), 0.0), atol=1e-15)
    # Projection of the unit previous_x shorter than 0.1: falls back to the least-aligned axis.
    r = np.array(contact_frame(n, small, previous_x=(0.0, 0.09, 1.0)))
    np.testing.assert_allclose(r, np.eye(3), atol=1e-15)
    r = np.array(contact_frame(n, small, previous_x=(0.0, 0.2, 1.0)))
    np.testing.assert_allclose(r[:, 0], (0.0, 1.0, 0.0), atol=1e-15)
    # Just above eps counts as well defined and wins over previous_x.
    r = np.array(contact_frame(n, (0.0, -2e-6, 0.0), previous_x=(1.0, 0.0, 0.0)))
    np.testing.assert_allclose(r[:, 0], (0.0, -1.0, 0.0), atol=1e-15)


@pytest.mark.parametrize('normal, axis', [
    ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)), ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0)),
    ((0.6, 0.8, 0.0), (0.0, 0.0, 1.0)), ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((0.0, -0.6, 0.8), (1.0, 0.0, 0.0)), ((0.8, 0.1, 0.59), (0.0, 1.0, 0.0)),
])
def test_least_aligned_axis_fallback(normal, axis):
    z = np.array(normal) / np.linalg.norm(normal)
    e = np.array(axis)
    expected = _unit(e - (e @ z) * z)
    for prev in (None, normal, (math.nan, 0.0, 0.0), (0.0, 0.0, 0.0)):
        r = np.array(contact_frame(normal, (0.0, 0.0, 0.0), previous_x=prev))
        _assert_proper(r)
        np.testing.assert_allclose(r[:, 0], expected, atol=1e-15)
        np.testing.assert_allclose(r[:, 2], z, atol=1e-15)


def test_invalid_normal_gives_nan_never_raises():
    for n in ((0.0, 0.0, 0.0), (math.nan, 0.0, 1.0), (math.inf, 0.0, 0.0)):
        r = np.array(contact_frame(n, (1.0, 0.0, 0.0)))
        assert np.all(np.isnan(r))
    r = np.array(contact_frame((0.0, 0.0, 1.0), (math.nan, 0.0, 0.0),
                               previous_x=(math.inf, 0.0, 0.0)))
    np.testing.assert_allclose(r, np.eye(3), atol=1e-15)


_floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.floats(min_value=-2.0, max_value=2.0),
                    st.sampled_from([0.0, 1e-300, 5e-324, 1e300]))
_vec = st.tuples(_floats, _floats, _floats)


@settings(max_examples=300, deadline=None)
@given(normal=_vec, ft=_vec, prev=st.one_of(st.none(), _vec))
def test_property_always_proper_or_nan(normal, ft, prev):
    r = np.array(contact_frame(normal, ft, previous_x=prev))
    if all(map(math.isfinite, normal)) and any(v != 0.0 for v in normal):
        assert np.all(np.isfinite(r))
        _assert_proper(r, atol=1e-14)
        z = np.array(normal) / max(map(abs, normal))
        np.testing.assert_allclose(r[:, 2], z / np.linalg.norm(z), atol=1e-15)
    else:
        assert np.all(np.isnan(r))


def test_gimbal_lock_frames():
    for nz in (1.0, -1.0):
        for ft in ((0.0, 0.0, 0.0), (0.0, 3.0, 0.0), (-1.0, -1.0, 0.0)):
            r = contact_frame((0.0, 0.0, nz), ft)
            _assert_proper(r)
            phi, psi, gamma = zyz_angles(r)
            assert all(map(math.isfinite, (phi, psi, gamma)))
            assert gamma == 0.0 and psi == (0.0 if nz > 0 else math.pi)
            np.testing.assert_allclose(rotation_from_zyz(phi, psi, gamma), r, atol=1e-15)
    batch = np.array([contact_frame((0.0, 0.0, s), (1.0, 2.0, 0.0)) for s in (1.0, -1.0)])
    phi, psi, gamma = zyz_angles(batch)
    assert np.all(np.isfinite(phi)) and np.all(gamma == 0.0)
    np.testing.assert_allclose(rotation_from_zyz(phi, psi, gamma), batch, atol=1e-15)


def test_zyz_round_trip_against_scipy():
    rots = Rotation.random(3000, random_state=5)
    mats = rots.as_matrix()
    ref = rots.as_euler('ZYZ')
    phi, psi, gamma = zyz_angles(mats)
    ours = np.stack((phi, psi, gamma), axis=-1)
    diff = np.angle(np.exp(1j * (ours - ref)))  # wrapped to (-pi, pi]
    np.testing.assert_allclose(diff, 0.0, atol=1e-12)
    assert np.all((psi >= 0.0) & (psi <= math.pi))
    assert np.all(np.abs(phi) <= math.pi) and np.all(np.abs(gamma) <= math.pi)
    np.testing.assert_allclose(rotation_from_zyz(phi, psi, gamma), mats, atol=1e-14)
    # rotation_from_zyz is Rz(phi) Ry(psi) Rz(gamma) (paper eq. 13, middle factor with psi).
    np.testing.assert_allclose(rotation_from_zyz(*ref.T),
                               Rotation.from_euler('ZYZ', ref).as_matrix(), atol=1e-15)
    for i in range(0, 3000, 100):  # the scalar path (tuple rows) agrees with the batch path
        single = zyz_angles(tuple(map(tuple, mats[i])))
        assert all(isinstance(v, float) for v in single)
        np.testing.assert_allclose(single, ours[i], atol=1e-15)


@pytest.mark.parametrize('psi', [1e-13, 1e-9, 1e-5, math.pi - 1e-9, math.pi - 1e-13])
def test_zyz_near_gimbal_lock_rebuilds_exactly(psi):
    rng = np.random.default_rng(9)
    phi = rng.uniform(-math.pi, math.pi, 200)
    gamma = rng.uniform(-math.pi, math.pi, 200)
    mats = Rotation.from_euler('ZYZ', np.stack((phi, np.full(200, psi), gamma), -1)).as_matrix()
    angles = zyz_angles(mats)
    locked = math.sin(psi) <= GIMBAL_LOCK_EPS
    # Exact off the lock; at the lock gamma = 0 drops terms of order sin(psi) <= 1e-12.
    atol = 3.0 * GIMBAL_LOCK_EPS if locked else 1e-14
    np.testing.assert_allclose(rotation_from_zyz(*angles), mats, atol=atol)
    if locked:
        assert np.all(angles[2] == 0.0)
    else:
        np.testing.assert_allclose(angles[1], psi, rtol=1e-6)


def test_x_continuous_under_small_normal_rotations_without_tangential_force():
    """The normal sweeps through +z and across the least-aligned-axis switch with f_t = 0."""
    steps = 4000
    polar = np.linspace(-1.2, 1.2, steps)
    azimuth = (polar + 1.2) / 2.4 * (math.pi / 2.0)  # x-dominant first, y-dominant at the end
    n = np.stack((np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth),
                  np.cos(polar)), axis=-1)
    # One well-defined tangential direction at the start (chosen to stay far from the normals
    # of the sweep), then f_t = 0 for the whole sweep.
    e1 = _unit(np.cross(n[0], (0.0, 1.0, 0.0)))
    ft0 = math.cos(2.16) * e1 + math.sin(2.16) * np.cross(n[0], e1)
    prev = np.array(contact_frame(n[0], ft0))[:, 0]
    np.testing.assert_allclose(prev, ft0, atol=1e-15)
    xs = [prev]
    for i in range(1, steps):
        r = np.array(contact_frame(n[i], (0.0, 0.0, 0.0), previous_x=prev))
        _assert_proper(r)
        xs.append(r[:, 0])
    jumps = np.linalg.norm(np.diff(np.array(xs), axis=0), axis=1)
    angular = np.linalg.norm(np.diff(n, axis=0), axis=1)
    assert angular.max() < 2e-3
    # x = T v / |T v| (T = I - n n^T, v the remembered direction) moves by at most
    # |dn| / |T v| per step, to first order; the sweep keeps |T v| above the 0.1 threshold.
    tv = np.linalg.norm(prev - np.sum(n * prev, axis=1, keepdims=True) * n, axis=1)
    assert tv.min() > 0.5
    assert np.all(jumps <= 1.05 * angular / np.minimum(tv[1:], tv[:-1]) + 1e-12)
    # The batch path gives the same frames from the one well-defined sample.
    ft = np.zeros((steps, 3))
    ft[0] = ft0
    frames = contact_frames(n, ft)
    np.testing.assert_array_equal(frames[:, :, 0], np.array(xs))
    # Without the memory, the least-aligned-axis fallback jumps on this sweep.
    plain = np.array([np.array(contact_frame(v, (0.0, 0.0, 0.0)))[:, 0] for v in n])
    assert np.linalg.norm(np.diff(plain, axis=0), axis=1).max() > 1.0


def test_batch_equals_sequential_scalar():
    rng = np.random.default_rng(17)
    count = 6000
    n = _unit(rng.normal(size=(count, 3)))
    kind = rng.integers(0, 6, count)
    n[kind == 1] = (0.0, 0.0, 1.0)
    n[kind == 2] = (0.0, 0.0, -1.0)
    ft = _tangent(rng, n, rng.uniform(1e-3, 10.0, count))
    ft[kind == 3] = 0.0
    ft[kind == 1] *= rng.integers(0, 2, int(np.sum(kind == 1)))[:, None]
    ft[kind == 4] *= 1e-9  # far below eps
    ft[rng.random(count) < 0.4] = 0.0  # long runs without a tangential force
    n[rng.random(count) < 0.01] = np.nan
    n[rng.random(count) < 0.01] = 0.0
    frames = contact_frames(n, ft, eps=EPS)
    prev = None
    expected = np.empty((count, 3, 3))
    for i in range(count):
        r = contact_frame(n[i], ft[i], previous_x=prev, eps=EPS)
        expected[i] = r
        if np.all(np.isfinite(n[i])) and np.any(n[i] != 0.0) and np.linalg.norm(ft[i]) > EPS:
            prev = (r[0][0], r[1][0], r[2][0])
    np.testing.assert_array_equal(frames, expected)
    # A seed direction for the first chunk behaves like previous_x of the first sample.
    seeded = contact_frames(np.zeros((1, 3)) + (0.0, 0.0, 1.0), np.zeros((1, 3)),
                            previous_x=(0.0, 1.0, 0.0))
    np.testing.assert_allclose(seeded[0][:, 0], (0.0, 1.0, 0.0), atol=1e-15)


def test_batch_uses_parallel_previous_fallback():
    n = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    ft = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    frames = contact_frames(n, ft)
    np.testing.assert_allclose(frames[0][:, 0], (1.0, 0.0, 0.0), atol=1e-15)
    # previous (1, 0, 0) is parallel to n[1]: least aligned axis of (1, 0, 0) is y.
    np.testing.assert_allclose(frames[1][:, 0], (0.0, 1.0, 0.0), atol=1e-15)
    # n[2]: the last *well-defined* direction is still (1, 0, 0) (no chained fallbacks).
    np.testing.assert_allclose(frames[2][:, 0], (1.0, 0.0, 0.0), atol=1e-15)
    _assert_proper(frames)


def test_paper_eq18_rebuilds_wrong_rotations():
    """Paper eq. (18) with acos/atan loses quadrants; atan2 from the vectors is exact."""
    rng = np.random.default_rng(2000)
    count = 2000
    n = _unit(rng.normal(size=(count, 3)))
    t = _tangent(rng, n)
    frames = np.stack((t, np.cross(n, t), n), axis=-1)
    with np.errstate(invalid='ignore', divide='ignore'):
        psi = np.arccos(n[:, 2])
        phi = np.arctan(n[:, 1] / n[:, 0])
        gamma = np.arccos(-t[:, 2] / np.sqrt(1.0 - n[:, 2] ** 2))
    paper = rotation_from_zyz(phi, psi, gamma)
    err_paper = np.abs(paper - frames).max(axis=(1, 2))
    wrong = float(np.mean(err_paper > 1e-6))
    print(f'eq. (18) rebuilds the wrong rotation for {wrong:.1%} of {count} random frames')
    assert wrong > 0.6
    ours = rotation_from_zyz(*zyz_angles(frames))
    assert np.abs(ours - frames).max() < 1e-14
    # And at the gimbal lock eq. (18) is 0/0.
    with np.errstate(invalid='ignore', divide='ignore'):
        lock_gamma = np.arccos(-np.float64(1.0) / np.sqrt(1.0 - np.float64(1.0) ** 2) * 0.0)
        lock_phi = np.arctan(np.float64(0.0) / np.float64(0.0))
    assert np.isnan(lock_gamma) and np.isnan(lock_phi)


def test_batch_in_chunks_with_the_returned_memory_equals_one_call():
    rng = np.random.default_rng(19)
    count = 3000
    n = _unit(rng.normal(size=(count, 3)))
    ft = _tangent(rng, n, rng.uniform(1e-3, 10.0, count))
    ft[rng.random(count) < 0.5] = 0.0  # long runs that need the memory
    n[rng.random(count) < 0.02] = np.nan
    for seed in (None, (0.0, 1.0, 0.0)):
        whole, last = contact_frames(n, ft, eps=EPS, previous_x=seed, return_last=True)
        np.testing.assert_array_equal(whole, contact_frames(n, ft, eps=EPS, previous_x=seed))
        memory, parts = seed, []
        for lo in range(0, count, 97):
            frames, memory = contact_frames(n[lo:lo + 97], ft[lo:lo + 97], eps=EPS,
                                            previous_x=memory, return_last=True)
            parts.append(frames)
        np.testing.assert_array_equal(np.concatenate(parts), whole)
        assert memory == last
    # No well-defined direction: the memory passed in comes back.
    _, kept = contact_frames(n[:5], np.zeros((5, 3)), previous_x=(1.0, 0.0, 0.0),
                             return_last=True)
    assert kept == (1.0, 0.0, 0.0)
