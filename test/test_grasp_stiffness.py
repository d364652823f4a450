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
"""The closed-form contact terms of the hot paths equal the literal sum of Ad K_c Ad^T."""
from grasp_stiffness_ros.core.grasp_stiffness import (
    contact_stiffness_matrix, full_entries, grasp_stiffness, paper_terms, soft_finger_terms)
import numpy as np
import pytest
from scipy.spatial.transform import Rotation


@pytest.mark.parametrize('model', ['soft_finger', 'paper'])
def test_terms_equal_the_adjoint_congruence(model):
    rng = np.random.default_rng(3)
    for _ in range(200):
        F = rng.integers(1, 5)
        R = Rotation.random(F, random_state=rng.integers(1 << 31)).as_matrix()
        p = rng.normal(scale=0.05, size=(F, 3))
        kn, kt, ktau = rng.uniform(1e3, 2e4, F), rng.uniform(1e3, 2e4, F), rng.uniform(0, 0.1, F)
        want = grasp_stiffness(R, p, contact_stiffness_matrix(kn, kt, ktau, model))
        total = np.zeros(21)
        for i in range(F):
            x, z = tuple(R[i][:, 0]), tuple(R[i][:, 2])
            t = (paper_terms(kn[i], kt[i], ktau[i], tuple(p[i]), x, z) if model == 'paper'
                 else soft_finger_terms(kn[i], kt[i], ktau[i], tuple(p[i]), z))
            total += np.asarray(t)
        got = np.array(full_entries(tuple(total))).reshape(6, 6)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9 * np.abs(want).max())


def test_terms_broadcast_over_arrays_like_floats():
    rng = np.random.default_rng(4)
    p = rng.normal(size=(3, 10))
    z = rng.normal(size=(3, 10))
    kn, kt, ktau = rng.random(10), rng.random(10), rng.random(10)
    arrays = soft_finger_terms(kn, kt, ktau, tuple(p), tuple(z))
    for i in range(10):
        floats = soft_finger_terms(kn[i], kt[i], ktau[i], tuple(p[:, i]), tuple(z[:, i]))
        np.testing.assert_allclose([a[i] for a in arrays], floats, rtol=1e-15)
