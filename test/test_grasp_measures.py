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
The pipeline's optional measures (core/measures.py) through GraspPipeline.update / update_many.

* index_std against Monte Carlo (10 000 noisy draws of the same wrenches, evaluated by the
  pipeline itself) on the three bundled grasps, scaled and frequency index; alert_confidence.
* natural frequency against the closed form of the symmetric three-finger grasp and of a
  hand-built two-degree-of-freedom case (an inertia product coupling two rotations).
* Ferrari-Canny epsilon: 0 for the hard antipodal pinch (spin unresisted), the support function
  of the analytic geometry for the paper's grasp, independent of the load.
"""
import math
from pathlib import Path

from grasp_stiffness_ros.core import ferrari_canny as fc
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.errors import GraspConfigError
from grasp_stiffness_ros.core.param_file import load_config
from grasp_stiffness_ros.core.pipeline import GraspPipeline
from grasp_support import squeeze_wrench
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = [ROOT / 'config' / 'three_finger_paper.yaml',
           ROOT / 'config' / 'two_finger_parallel.yaml',
           ROOT / 'bags' / 'three_finger_hold' / 'grasp_monitor.yaml']
FORCE_STD, TORQUE_STD = 0.02, 2e-4  # N, N m per axis


def _noisy(cfg, **changes):
    noise = {}
    for f in cfg.fingers:
        noise[f'contacts.{f}.force_noise_std'] = FORCE_STD
        noise[f'contacts.{f}.torque_noise_std'] = TORQUE_STD
    return cfg.with_changes(noise | changes)


def _nominal(cfg, rng):
    """Squeeze wrenches with distinct tangential loads and torsions (no kink, no symmetry)."""
    out = []
    for f in cfg.contacts:
        P = rng.uniform(4.0, 6.0)
        ft = rng.normal(size=3)
        ft *= rng.uniform(0.15, 0.35) * cfg.friction_coefficient * P / np.linalg.norm(ft)
        out.append(squeeze_wrench(f, P, tangential=ft, torsion=rng.uniform(0.4, 1.0) * 1e-3))
    return np.array(out)


def _monte_carlo_std(cfg, W, rng, n=10000):
    noisy = W[None] + rng.normal(size=(n,) + W.shape) * np.r_[[FORCE_STD] * 3, [TORQUE_STD] * 3]
    index = GraspPipeline(cfg).update_many(np.arange(n), noisy).index
    return index.std(ddof=1), index.mean()


@pytest.mark.parametrize('path', CONFIGS, ids=lambda p: p.parent.name + '/' + p.stem)
def test_index_std_matches_monte_carlo_through_the_pipeline(path):
    cfg = _noisy(load_config(path))
    rng = np.random.default_rng(8)
    W = _nominal(cfg, rng)
    state = GraspPipeline(cfg).update(0, [tuple(w) for w in W])
    batch = GraspPipeline(cfg).update_many([0, 1], np.array([W, W]))
    assert batch.index_std[0] == pytest.approx(state.index_std, rel=1e-6)
    assert batch.index_std[1] == batch.index_std[0]
    sampled, mean = _monte_carlo_std(cfg, W, rng)
    # Linearisation valid: a simple lambda_min, well separated (test_uncertainty.py).
    assert state.eigenvalues[1] - state.eigenvalues[0] > 5.0 * state.index_std
    assert mean == pytest.approx(state.index, abs=0.2 * state.index_std)
    assert state.index_std == pytest.approx(sampled, rel=0.10)


def test_index_std_of_the_frequency_index_matches_monte_carlo():
    cfg = _noisy(load_config(CONFIGS[0]), **{
        'index': 'frequency', 'stability_threshold': 1.0, 'object.mass': 0.2,
        'object.inertia': [2e-4, 1.5e-4, 1e-4, 1e-5, 0.0, 0.0]})
    rng = np.random.default_rng(3)
    W = _nominal(cfg, rng)
    state = GraspPipeline(cfg).update(0, [tuple(w) for w in W])
    batch = GraspPipeline(cfg).update_many([0], W[None])
    assert batch.index_std[0] == pytest.approx(state.index_std, rel=1e-6)
    sampled, _ = _monte_carlo_std(cfg, W, rng)
    assert state.index_std == pytest.approx(sampled, rel=0.10)


def test_unknown_noise_gives_nan_and_no_arrays():
    cfg = load_config(CONFIGS[0])
    W = _nominal(cfg, np.random.default_rng(1))
    assert math.isnan(GraspPipeline(cfg).update(0, list(W)).index_std)
    r = GraspPipeline(cfg).update_many([0], W[None])
    assert r.index_std is None and r.natural_frequency_min is None and r.epsilon is None
    assert math.isnan(GraspPipeline(cfg).update(0, list(W)).natural_frequency_min)


def test_alert_confidence_holds_back_unstable_within_the_noise():
    base = _noisy(load_config(CONFIGS[0]))
    W = _nominal(base, np.random.default_rng(8))
    s = GraspPipeline(base).update(0, [tuple(w) for w in W])
    threshold = s.index + 1.0 * s.index_std  # the index is one std below it
    for z, raised in ((0.0, True), (0.5, True), (2.0, False)):
        cfg = base.with_changes({'stability_threshold': threshold, 'alert_confidence': z})
        state = GraspPipeline(cfg).update(0, [tuple(w) for w in W])
        assert (('unstable', '') in state.alerts) is raised, z
        assert state.index_std == pytest.approx(s.index_std)
        r = GraspPipeline(cfg).update_many([0], W[None])
        assert (('unstable', '') in r.alerts[0]) is raised, z


def _symmetric(cfg, P=5.0):
    return [squeeze_wrench(f, P) for f in cfg.contacts]


def test_natural_frequency_of_the_symmetric_grasp_is_the_closed_form():
    """
    Paper grasp, contacts at 120 deg in the x-z plane at d, normals through the origin.

    K = blockdiag(K_tt, K_rr) with eigenvalues 1.5 (kn + kt) (in plane, twice), 3 kt (along y),
    3 kt d^2 (about y), 1.5 (kt d^2 + k_tau) (about in-plane axes, twice); with M =
    blockdiag(m I, J I) the lowest omega^2 is the smallest of those over m or J.
    """
    m, J = 0.2, 1e-6
    cfg = load_config(CONFIGS[0]).with_changes({
        'object.mass': m, 'object.inertia': [J, J, J, 0.0, 0.0, 0.0]})
    state = GraspPipeline(cfg).update(0, _symmetric(cfg))
    f = state.fingers[0]
    kn, kt, ktau = f.normal_stiffness, f.tangential_stiffness, f.torsional_stiffness
    d = math.sqrt(sum(v * v for v in f.point_grasp))
    omega2 = min(1.5 * (kn + kt) / m, 3 * kt / m, 3 * kt * d * d / J,
                 1.5 * (kt * d * d + ktau) / J)
    expected = math.sqrt(omega2) / (2 * math.pi)
    assert state.natural_frequency_min == pytest.approx(expected, rel=1e-9)
    assert omega2 == pytest.approx(3 * kt / m)  # the translation across the plane
    r = GraspPipeline(cfg).update_many([0], np.array([_symmetric(cfg)]))
    assert r.natural_frequency_min[0] == pytest.approx(expected, rel=1e-12)
    # As the index: in Hz, its mode shape (y translation) is the weakest direction.
    fcfg = cfg.with_changes({'index': 'frequency', 'stability_threshold': 1.0})
    s = GraspPipeline(fcfg).update(0, _symmetric(cfg))
    assert s.index == pytest.approx(expected, rel=1e-9)
    assert s.eigenvalues[0] == pytest.approx(omega2, rel=1e-9)
    np.testing.assert_allclose(s.weakest, [0, 1, 0, 0, 0, 0], atol=1e-9)
    rb = GraspPipeline(fcfg).update_many([0], np.array([_symmetric(cfg)]))
    assert rb.index[0] == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(rb.weakest[0], [0, 1, 0, 0, 0, 0], atol=1e-9)


def test_natural_frequency_of_a_two_dof_coupled_case():
    """
    Two-finger pinch along y: K = diag(2kt, 2kn, 2kt, 2kt d^2, 2k_tau, 2kt d^2).

    An inertia product Ixy = c J couples the rotations about x and y; with a light object and a
    small Izz they are the lowest pair: det(diag(k1, k2) - w M2) = 0 with M2 = J [[1, c],
    [c, 1]], k1 = 2 kt d^2, k2 = 2 k_tau, i.e. J^2 (1 - c^2) w^2 - J (k1 + k2) w + k1 k2 = 0;
    mode (rot x, rot y) proportional to (w c J, k1 - w J).
    """
    m, J, c, Izz = 1e-3, 1e-4, 0.5, 1e-7
    cfg = load_config(CONFIGS[1]).with_changes({
        'object.mass': m, 'object.inertia': [J, J, Izz, c * J, 0.0, 0.0],
        'index': 'frequency', 'stability_threshold': 1.0})
    state = GraspPipeline(cfg).update(0, _symmetric(cfg))
    K = state.stiffness
    assert np.abs(K - np.diag(np.diag(K))).max() < 1e-9 * np.abs(K).max()  # the pinch is diagonal
    f = state.fingers[0]
    kt, ktau = f.tangential_stiffness, f.torsional_stiffness
    d = math.sqrt(sum(v * v for v in f.point_grasp))
    k1, k2 = 2 * kt * d * d, 2 * ktau
    a, b, c0 = J * J * (1 - c * c), -J * (k1 + k2), k1 * k2
    w = (-b - math.sqrt(b * b - 4 * a * c0)) / (2 * a)
    assert w < min(2 * kt / m, 2 * kt * d * d / Izz)  # the pair is the lowest
    expected = math.sqrt(w) / (2 * math.pi)
    assert state.index == pytest.approx(expected, rel=1e-9)
    assert state.natural_frequency_min == state.index
    mode = np.array([w * c * J, k1 - w * J])
    mode /= np.linalg.norm(mode)
    weakest = state.weakest
    np.testing.assert_allclose(np.abs(weakest[3:5]), np.abs(mode), atol=1e-9)
    np.testing.assert_allclose(weakest[[0, 1, 2, 5]], 0.0, atol=1e-9)
    r = GraspPipeline(cfg).update_many([0], np.array([_symmetric(cfg)]))
    assert r.index[0] == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(r.weakest[0], weakest, atol=1e-9)


def test_frequency_index_needs_mass_and_inertia():
    params = dict(load_config(CONFIGS[0]).parameters)
    params['index'] = 'frequency'
    with pytest.raises(GraspConfigError, match='^object.mass: index frequency requires'):
        config_from_parameters(params)
    params['object.mass'] = 0.2
    with pytest.raises(GraspConfigError, match='^object.inertia: index frequency requires'):
        config_from_parameters(params)
    params['object.inertia'] = [1.0, 1.0, 1.0, 2.0, 0.0, 0.0]
    with pytest.raises(GraspConfigError, match='^object.inertia: must be positive definite'):
        config_from_parameters(params)
    params['object.inertia'] = [1e-4, 1e-4, 1e-4, 0.0, 0.0, 0.0]
    assert config_from_parameters(params).index == 'frequency'


def test_epsilon_of_the_hard_antipodal_pinch_is_zero():
    # Two hard contacts cannot resist a spin about the line through them (Ferrari & Canny 1992).
    cfg = load_config(CONFIGS[1]).with_changes({'ferrari_canny': True})
    p = GraspPipeline(cfg)
    state = p.update(7, _symmetric(cfg))
    assert p.epsilon_of(state) == 0.0 and state.epsilon == 0.0 and p.last_epsilon == (7, 0.0)
    assert GraspPipeline(cfg).update_many([0], np.array([_symmetric(cfg)])).epsilon[0] == 0.0


def test_epsilon_of_the_paper_grasp_is_the_support_function_of_its_geometry():
    """
    Contacts at d (sin t, 0, -cos t), t = 90, 210, 330 deg, pushing towards the centre.

    The sensed contacts give the analytic geometry's epsilon, whatever the load; and no
    direction u has a support value max_i u.w_i below it (the hull-free definition).
    """
    cfg = load_config(CONFIGS[0]).with_changes({'ferrari_canny': True})
    d, mu, L = 0.04, cfg.friction_coefficient, cfg.characteristic_length
    t = np.radians([90.0, 210.0, 330.0])
    points = d * np.column_stack([np.sin(t), np.zeros(3), -np.cos(t)])
    expected = fc.ferrari_canny(points, -points / d, mu, length=L)
    assert expected > 0.0
    p = GraspPipeline(cfg)
    for P in (1.0, 5.0, 9.0):  # epsilon ignores the load
        assert p.epsilon_of(p.update(0, _symmetric(cfg, P))) == pytest.approx(expected, rel=1e-6)
    r = GraspPipeline(cfg).update_many([0, 1], np.array([_symmetric(cfg, 2.0),
                                                         _symmetric(cfg, 8.0)]))
    np.testing.assert_allclose(r.epsilon, expected, rtol=1e-6)
    W = fc.primitive_wrenches(points, -points / d, mu, length=L)
    u = np.random.default_rng(2).normal(size=(200000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    h = (u @ W.T).max(axis=1)
    assert h.min() >= expected - 1e-12
    assert h.min() <= 1.5 * expected


def test_samples_csv_appends_the_measures(tmp_path):
    import csv

    from grasp_stiffness_ros.bag.analyze import analyze
    import yaml

    bag = ROOT / 'bags' / 'three_finger_hold'
    tree = yaml.safe_load((bag / 'grasp_monitor.yaml').read_text())
    params = tree['/**']['ros__parameters']
    params['ferrari_canny'] = True
    params['object'].update({'mass': 0.7, 'inertia': [5e-4, 5e-4, 5e-4, 0.0, 0.0, 0.0]})
    for f in params['fingers']:
        params['contacts'][f].update({'force_noise_std': 0.02, 'torque_noise_std': 2e-4})
    path = tmp_path / 'params.yaml'
    path.write_text(yaml.safe_dump(tree))
    analysis, status = analyze(bag, path, tmp_path / 'out', start_s=1.0, end_s=1.01)
    assert status == 0
    with open(tmp_path / 'out' / 'samples.csv', newline='') as fh:
        rows = list(csv.reader(fh))
    assert rows[0][-3:] == ['index_std', 'natural_frequency_min', 'epsilon']
    assert rows[0].index('alerts') < len(rows[0]) - 3  # appended after the existing columns
    r = analysis.result
    assert len(rows) - 1 == len(r.index) > 0
    for row, std, f, eps in zip(rows[1:], r.index_std, r.natural_frequency_min, r.epsilon):
        assert [float(v) for v in row[-3:]] == [std, f, eps]
    assert np.all(r.index_std[r.in_contact.all(axis=1)] > 0.0)
    # Off (the bag's own parameters): the columns are there, nan.
    analysis, _ = analyze(bag, bag / 'grasp_monitor.yaml', tmp_path / 'off', start_s=1.0,
                          end_s=1.01)
    with open(tmp_path / 'off' / 'samples.csv', newline='') as fh:
        rows = list(csv.reader(fh))
    assert rows[0][-3:] == ['index_std', 'natural_frequency_min', 'epsilon']
    assert all(v == 'nan' for row in rows[1:] for v in row[-3:])


def _finite_difference_std(cfg, W, index_of):
    """Return the first-order std from central differences of ``index_of`` (fresh pipelines)."""
    sigma = [FORCE_STD] * 3 + [TORQUE_STD] * 3
    var = 0.0
    for j in range(W.shape[0]):
        for k, h in enumerate(sigma):
            plus, minus = W.copy(), W.copy()
            plus[j, k] += h
            minus[j, k] -= h
            g = (index_of(cfg, plus) - index_of(cfg, minus)) / (2.0 * h)
            var += (g * h) ** 2
    return math.sqrt(var)


@pytest.mark.parametrize('radii', [(0.01, 0.01, 0.01), (0.012, 0.012, 0.01),
                                   (0.01, 0.04, 0.025)], ids=['sphere', 'spheroid', 'ellipsoid'])
def test_index_std_is_the_gradient_of_the_index_the_pipeline_computes(radii):
    """
    Check that index_std's probes follow the sample's own contact model (elliptical tips).

    The reference differentiates GraspPipeline.update itself, one fresh pipeline per probe:
    for an ellipsoidal tip it sees the exact elliptical Hertz contact, so a probe chain that
    fell back to a circular contact would be off by the model difference, not by O(h^2).
    """
    base = load_config(CONFIGS[1])
    radii_changes = {f'contacts.{f}.fingertip_radii': list(radii) for f in base.fingers}
    cfg = _noisy(base, **radii_changes)
    W = _nominal(cfg, np.random.default_rng(5))

    def index_of(c, wrenches):
        return GraspPipeline(c).update(0, [tuple(w) for w in wrenches]).index

    state = GraspPipeline(cfg).update(0, [tuple(w) for w in W])
    assert all(f.in_contact for f in state.fingers)
    reference = _finite_difference_std(cfg, W, index_of)
    assert state.index_std == pytest.approx(reference, rel=2e-3)
    batch = GraspPipeline(cfg).update_many([0], W[None])
    assert batch.index_std[0] == pytest.approx(reference, rel=2e-3)
