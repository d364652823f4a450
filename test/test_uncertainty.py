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
First-order noise propagation to the index against Monte Carlo on the three bundled grasps.

The chain wrench -> K_i is built here from the public core functions (contact sensing, the
Hertz/Mindlin/Lubkin coefficients and the soft-finger ``Ad K_c Ad^T`` terms), vectorised over
samples; the index is lambda_min(S K S) with the configured fixed L. The Monte Carlo draws
10 000 noisy copies of the same wrenches and evaluates the whole chain for each.
"""
import math
from pathlib import Path

from grasp_stiffness_ros.core import contact_stiffness as cs
from grasp_stiffness_ros.core.contact_sensing import sense_contacts
from grasp_stiffness_ros.core.fingertip import Fingertip
from grasp_stiffness_ros.core.grasp_stiffness import full_entries, soft_finger_terms
from grasp_stiffness_ros.core.param_file import load_config
from grasp_stiffness_ros.core.uncertainty import index_std, index_std_from_gradient
from grasp_support import squeeze_wrench
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = [ROOT / 'config' / 'three_finger_paper.yaml',
           ROOT / 'config' / 'two_finger_parallel.yaml',
           ROOT / 'bags' / 'three_finger_hold' / 'grasp_monitor.yaml']


class Chain:
    """Finger contributions to S K S for a configuration (soft-finger model, fixed L)."""

    def __init__(self, cfg):
        """Derive the per-finger constants from the configuration."""
        assert cfg.model == 'soft_finger' and cfg.characteristic_length > 0.0
        self.cfg = cfg
        obj = cfg.object_material
        self.fingers = []
        for f in cfg.contacts:
            tip = f.fingertip_material
            self.fingers.append({
                'cfg': f, 'tip': Fingertip(f.fingertip_center, f.fingertip_radii),
                'Estar': cs.contact_modulus(tip.youngs_modulus, tip.poisson_ratio,
                                            obj.youngs_modulus, obj.poisson_ratio),
                'S': cs.tangential_compliance(tip.shear_modulus, tip.poisson_ratio,
                                              obj.shear_modulus, obj.poisson_ratio),
                'Gstar': cs.torsional_modulus(tip.shear_modulus, obj.shear_modulus)})
        L = cfg.characteristic_length
        s = np.array([1.0, 1.0, 1.0, 1.0 / L, 1.0 / L, 1.0 / L])
        self.outer = s[:, None] * s[None, :]

    def many(self, i, w):
        """K_i of finger i for wrenches w (n, 6): shape (n, 6, 6), scaled by S on both sides."""
        w = np.atleast_2d(w)
        fi = self.fingers[i]
        f = fi['cfg']
        est = sense_contacts(w[:, :3], w[:, 3:], fi['tip'], min_force=self.cfg.min_contact_force,
                             facing=f.facing, half_angle=f.half_angle)
        assert np.all(est.ok)
        R1 = fi['tip'].mean_radius_of_curvature(est.point)
        Q = np.linalg.norm(est.tangential_force, axis=1)
        co = cs.contact_coefficients(est.normal_force, Q, est.torsion, R1, f.object_radius,
                                     fi['Estar'], fi['S'], fi['Gstar'],
                                     self.cfg.friction_coefficient,
                                     partial_slip=self.cfg.partial_slip,
                                     normal=self.cfg.normal_stiffness)
        R = f.sensor_rotation
        p = est.point @ R.T + f.sensor_position
        z = est.normal @ R.T
        terms = soft_finger_terms(co.normal_stiffness, co.tangential_stiffness,
                                  co.torsional_stiffness, tuple(p.T), tuple(z.T))
        K = np.stack(full_entries(terms), axis=-1).reshape(-1, 6, 6)
        return K * self.outer

    def index(self, W):
        """lambda_min of S K S for wrenches W (n, F, 6)."""
        K = sum(self.many(i, W[:, i]) for i in range(W.shape[1]))
        return np.linalg.eigvalsh(K)


def _nominal(cfg, rng):
    """Squeeze wrenches with distinct tangential loads and torsions (no kink, no symmetry)."""
    out = []
    for f in cfg.contacts:
        P = rng.uniform(4.0, 6.0)
        mu = cfg.friction_coefficient
        ft = rng.normal(size=3)
        ft *= rng.uniform(0.15, 0.35) * mu * P / np.linalg.norm(ft)
        out.append(squeeze_wrench(f, P, tangential=ft, torsion=rng.uniform(0.4, 1.0) * 1e-3))
    return np.array(out)


@pytest.mark.parametrize('path', CONFIGS, ids=lambda p: p.parent.name + '/' + p.stem)
def test_first_order_std_matches_monte_carlo(path):
    cfg = load_config(path)
    chain = Chain(cfg)
    rng = np.random.default_rng(8)
    W = _nominal(cfg, rng)
    F = W.shape[0]
    sigma = np.array([0.02, 0.02, 0.02, 2e-4, 2e-4, 2e-4])  # N and N m per axis
    eig, vec = np.linalg.eigh(sum(chain.many(i, W[i]) for i in range(F))[0])
    result = index_std(chain.many, W, vec[:, 0], sigma, vectorized=True)
    # The scalar calling convention gives the same numbers.
    scalar = index_std(lambda i, w: chain.many(i, w[None])[0], W, vec[:, 0], sigma)
    assert scalar.std == pytest.approx(result.std, rel=1e-12)
    assert result.std == pytest.approx(index_std_from_gradient(result.gradient, sigma))
    assert result.share.sum() == pytest.approx(1.0)
    # Monte Carlo: 10 000 noisy copies of the same wrenches through the whole chain.
    n = 10000
    noisy = W[None] + rng.normal(size=(n, F, 6)) * sigma
    lam = chain.index(noisy)[:, 0]
    sampled = lam.std(ddof=1)
    # Validity of the linearisation: a simple eigenvalue separated from the next by several
    # standard deviations (9x on the bag geometry, the tightest of the three).
    assert eig[1] - eig[0] > 5.0 * result.std
    assert lam.mean() == pytest.approx(eig[0], abs=0.2 * result.std)
    assert result.std == pytest.approx(sampled, rel=0.10)
    # The sampling error of a std from 10 000 draws is ~0.7 %; the agreement is far tighter.
    assert result.std == pytest.approx(sampled, rel=0.05)


def test_zero_noise_and_absent_fingers():
    cfg = load_config(CONFIGS[1])
    chain = Chain(cfg)
    W = _nominal(cfg, np.random.default_rng(9))
    v = np.linalg.eigh(sum(chain.many(i, W[i]) for i in range(2))[0])[1][:, 0]
    calls = []

    def counted(i, w):
        calls.append(i)
        return chain.many(i, w[None])[0]

    sig = np.zeros((2, 6))
    sig[0, 2] = 0.05  # only the normal force of the first finger is noisy
    W[1] = math.nan
    r = index_std(counted, W, v, sig)
    assert len(calls) == 2 and set(calls) == {0}
    assert np.all(np.isnan(r.gradient[1]))
    assert r.std == pytest.approx(abs(r.gradient[0, 2]) * 0.05)
    assert r.share[0, 2] == pytest.approx(1.0)
