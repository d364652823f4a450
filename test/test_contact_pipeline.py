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
Issue #12 in the pipeline: limit-surface friction use, elliptical Hertz contacts, Hertz caveat.

Each quantity is checked against an independent route: :mod:`limit_surface` on the sensed
loads, :mod:`elliptic_hertz` (exact solver, Mindlin, slow exact torsion) at the principal radii
of :meth:`Fingertip.principal_radii_of_curvature`, the literal ``Ad K_c Ad^T`` congruence, and
the circular formulas of :mod:`contact_stiffness` for a sphere. Per-sample == batch throughout.
"""
import math

from grasp_stiffness_ros.core import contact_stiffness as cs
from grasp_stiffness_ros.core import elliptic_hertz as eh
from grasp_stiffness_ros.core import elliptic_stiffness as es
from grasp_stiffness_ros.core import limit_surface as ls
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.conventions import Level
from grasp_stiffness_ros.core.grasp_stiffness import grasp_stiffness
from grasp_stiffness_ros.core.pipeline import GraspPipeline
import numpy as np
import pytest
from scipy.special import ellipe

D = 0.040
THETAS = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)
SPHERE = (0.010, 0.010, 0.010)
ELLIPSOID = (0.012, 0.008, 0.010)
MU = 0.8


def parameters(radii=SPHERE, **extra):
    """Three rubber tips on a 40 mm aluminium sphere, sensors at the tip centres."""
    values = {'fingers': ['f1', 'f2', 'f3'], 'object.material': 'aluminium',
              'characteristic_length': 0.04, 'friction_coefficient': MU}
    for name, t in zip(('f1', 'f2', 'f3'), THETAS):
        u = np.array([math.sin(t), 0.0, -math.cos(t)])
        values.update({
            f'contacts.{name}.sensor_position': ((D + 0.01) * u).tolist(),
            f'contacts.{name}.sensor_orientation': [0.0, 0.0, 0.0, 1.0],
            f'contacts.{name}.fingertip_center': [0.0, 0.0, 0.0],
            f'contacts.{name}.fingertip_radii': list(radii),
            f'contacts.{name}.fingertip_material': 'rubber',
            f'contacts.{name}.object_radius': 0.04,
        })
    values.update(extra)
    return values


def normals(rng):
    """Outward tip normals near the direction of the object, tilted so the axes are generic."""
    out = []
    for t in THETAS:
        n = -np.array([math.sin(t), 0.0, -math.cos(t)]) + rng.normal(scale=0.25, size=3)
        out.append(n / np.linalg.norm(n))
    return out


def wrenches(cfg, P, rng, n_list, shear=0.3, spin=2e-3):
    """Object-on-fingertip wrenches consistent with each tip (contact on the surface)."""
    out = []
    for f, n, p in zip(cfg.contacts, n_list, P):
        tip = np.asarray(f.fingertip_radii)
        c = np.asarray(f.fingertip_center) + tip ** 2 * n / np.linalg.norm(tip * n)
        t = rng.normal(size=3)
        t -= t.dot(n) * n
        t *= shear * MU * p * rng.random() / np.linalg.norm(t)
        force = -p * n + t
        moment = np.cross(c, force) + spin * rng.uniform(-1, 1) * p * n
        out.append(tuple(np.r_[force, moment]))
    return out


def run_both(cfg, W):
    """Per-sample states and the batch result of the same samples."""
    scalar = GraspPipeline(cfg)
    states = [scalar.update(i, list(W[i])) for i in range(len(W))]
    batch = GraspPipeline(cfg).update_many(np.arange(len(W)), np.asarray(W, dtype=float))
    return states, batch


def per_finger(states, name):
    return np.array([[getattr(f, name) for f in s.fingers] for s in states], dtype=float)


@pytest.mark.parametrize('radii', [SPHERE, ELLIPSOID])
@pytest.mark.parametrize('model', ['soft_finger', 'paper'])
def test_new_quantities_per_sample_equal_batch(radii, model):
    rng = np.random.default_rng(3)
    cfg = config_from_parameters(parameters(radii, model=model, alert_clear_samples=3))
    W = []
    for i in range(200):
        P = rng.uniform(0.0, 12.0, size=3) if i < 160 else np.full(3, 0.5)  # then light
        W.append(wrenches(cfg, P, rng, normals(rng)))
    states, batch = run_both(cfg, W)
    for name, field in (('normal_stiffness', 'normal_stiffness'),
                        ('contact_radius', 'contact_semi_major'),
                        ('contact_semi_minor', 'contact_semi_minor'),
                        ('friction_use', 'friction_use'), ('hertz_ratio', 'hertz_ratio')):
        np.testing.assert_allclose(getattr(batch, field), per_finger(states, name),
                                   rtol=1e-12, atol=0, err_msg=name)
    assert (batch.hertz_caveat == per_finger(states, 'hertz_caveat').astype(bool)).all()
    assert batch.hertz_caveat.any() and not batch.hertz_caveat.all()
    np.testing.assert_allclose(batch.stiffness, np.stack([s.stiffness for s in states]),
                               rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(batch.index, [s.index for s in states], rtol=1e-9, atol=1e-9)
    assert batch.alerts == [s.alerts for s in states]


def test_sphere_keeps_the_circular_formulas_exactly():
    # The spherical fast path: today's circular formulas, bit for bit (friction use aside).
    rng = np.random.default_rng(5)
    cfg = config_from_parameters(parameters(SPHERE))
    pipe = GraspPipeline(cfg)
    fm = pipe.fingers[0]
    for _ in range(20):
        s = pipe.update(0, wrenches(cfg, rng.uniform(0.5, 12.0, size=3), rng, normals(rng)))
        f = s.fingers[0]
        a, kn, kt, ktau, _, hertz = cs.contact_coefficients_float(
            f.normal_force, f.tangential_force, f.torsion, 0.01, 0.04, fm.contact_modulus,
            fm.tangential_compliance, fm.torsional_modulus, MU)
        assert (f.contact_radius, f.normal_stiffness, f.tangential_stiffness,
                f.torsional_stiffness, f.hertz_ratio) == (a, kn, kt, ktau, hertz)
        assert f.contact_semi_minor == a
        # The elliptical formulas reduce to the same numbers for equal radii.
        el = es.ElasticPair.of(*(cfg.contacts[0].fingertip_material.youngs_modulus,
                                 cfg.contacts[0].fingertip_material.poisson_ratio,
                                 cfg.contacts[0].fingertip_material.shear_modulus,
                                 cfg.object_material.youngs_modulus,
                                 cfg.object_material.poisson_ratio,
                                 cfg.object_material.shear_modulus))
        ea, eb, ekn, ekt1, ekt2, ektau, euse, ehz = es.elliptic_coefficients_float(
            f.normal_force, f.tangential_force, f.torsion, 0.01, 0.01, 0.04, el, MU)
        for got, want in ((ea, a), (eb, a), (ekn, kn), (ekt1, kt), (ekt2, kt), (ektau, ktau),
                          (euse, f.friction_use), (ehz, hertz)):
            assert got == pytest.approx(want, rel=1e-12, abs=0)


@pytest.mark.parametrize('radii', [SPHERE, ELLIPSOID])
def test_friction_use_is_the_limit_surface_measure_of_the_sensed_loads(radii):
    rng = np.random.default_rng(7)
    cfg = config_from_parameters(parameters(radii))
    pipe = GraspPipeline(cfg)
    checked = 0
    for _ in range(30):
        s = pipe.update(0, wrenches(cfg, rng.uniform(1.0, 12.0, size=3), rng, normals(rng),
                                    shear=1.0, spin=1.5e-3))
        for f in s.fingers:
            a, b = f.contact_radius, f.contact_semi_minor
            # Full-slip spin moment of the (elliptical) Hertz pressure: (3/8) mu P a E(e).
            spin_cap = 0.375 * MU * f.normal_force * a * ellipe(1.0 - (b / a) ** 2)
            if radii == SPHERE:
                assert spin_cap == pytest.approx(3 * math.pi / 16 * MU * f.normal_force * a,
                                                 rel=1e-14)
            want = ls.friction_use(f.tangential_force / (MU * f.normal_force),
                                   abs(f.torsion) / spin_cap)
            # (the ellipse's E(e) comes from the elliptic_hertz table: its error bound)
            assert f.friction_use == pytest.approx(
                want, rel=1e-12 if radii == SPHERE else 2 * eh.TABLE_ERROR)
            checked += want > max(f.tangential_force / (MU * f.normal_force),
                                  abs(f.torsion) / spin_cap) * 1.01
    assert checked > 10  # combined loads, where the measure exceeds max(u_f, u_m)


@pytest.mark.parametrize('model', ['soft_finger', 'paper'])
def test_ellipsoidal_tip_against_elliptic_hertz(model):
    rng = np.random.default_rng(9)
    cfg = config_from_parameters(parameters(ELLIPSOID, model=model, partial_slip=False))
    tip_mat, obj = cfg.contacts[0].fingertip_material, cfg.object_material
    Estar = cs.contact_modulus(tip_mat.youngs_modulus, tip_mat.poisson_ratio,
                               obj.youngs_modulus, obj.poisson_ratio)
    pipe = GraspPipeline(cfg)
    n_list = normals(rng)
    s = pipe.update(0, wrenches(cfg, [3.0, 7.0, 11.0], rng, n_list))
    R, p, Kc = [], [], []
    for f, fm in zip(s.fingers, pipe.fingers):
        assert f.in_contact
        point = np.array(f.point)
        R_min, R_max = fm.fingertip.principal_radii_of_curvature(point)
        A, B = eh.relative_curvatures(R_max, R_min, 0.04)
        ell = eh.elliptic_contact(np.array(f.normal_force), np.array(A), np.array(B),
                                  np.array(Estar))
        assert f.contact_radius == pytest.approx(float(ell.a), rel=1e-12)
        assert f.contact_semi_minor == pytest.approx(float(ell.b), rel=1e-12)
        # tangent dP/d delta (soft finger's default), or the secant P / delta (paper's)
        kn = float(ell.kn) if model == 'soft_finger' else f.normal_force / float(ell.delta)
        assert f.normal_stiffness == pytest.approx(kn, rel=1e-12)
        assert f.hertz_ratio == pytest.approx(float(ell.a) / R_min, rel=1e-12)
        assert float(ell.b) < 0.95 * float(ell.a)  # a real ellipse
        kt_major, kt_minor = eh.mindlin_tangential_stiffness(
            float(ell.a), float(ell.K), float(ell.D), tip_mat.shear_modulus,
            tip_mat.poisson_ratio, obj.shear_modulus, obj.poisson_ratio)
        ktau = eh.torsional_stiffness_elliptic(float(ell.a), float(ell.b),
                                               tip_mat.shear_modulus, tip_mat.poisson_ratio,
                                               obj.shear_modulus, obj.poisson_ratio)
        assert f.torsional_stiffness == pytest.approx(ktau, rel=es.TORSION_TABLE_ERROR)
        # The flatter principal direction from the shape operator's eigenvectors.
        w = 1.0 / np.asarray(ELLIPSOID) ** 2
        g = w * (point - fm.fingertip.center_array)
        nrm = g / np.linalg.norm(g)
        proj = np.eye(3) - np.outer(nrm, nrm)
        vals, vecs = np.linalg.eigh(proj @ np.diag(w) @ proj / np.linalg.norm(g))
        d1 = vecs[:, 1]  # smallest non-zero curvature (the zero one belongs to the normal)
        assert vals[0] == pytest.approx(0.0, abs=1e-9 * vals[2])
        frame = np.array(f.frame_grasp)  # columns x, y, z (sensor axes = grasp axes here)
        dx, dy = d1 @ frame[:, 0], d1 @ frame[:, 1]
        tangent = kt_minor * np.eye(2) + (kt_major - kt_minor) * np.outer([dx, dy], [dx, dy])
        assert f.tangential_stiffness == pytest.approx(tangent[0, 0], rel=1e-12)
        k = np.zeros((6, 6))
        k[:2, :2] = tangent if model == 'soft_finger' else [[tangent[0, 0], 0], [0, 0]]
        k[2, 2] = kn
        k[5, 5] = ktau
        R.append(frame)
        p.append(f.point_grasp)
        Kc.append(k)
    literal = grasp_stiffness(np.array(R), np.array(p), np.array(Kc))
    np.testing.assert_allclose(s.stiffness, literal, rtol=0,
                               atol=3 * es.TORSION_TABLE_ERROR * np.abs(literal).max())
    np.testing.assert_allclose(s.stiffness[:3], literal[:3], rtol=1e-9, atol=1e-6)


def hold_then_release(cfg, n_high=40, n_low=40):
    rng = np.random.default_rng(1)
    n_list = [-np.array([math.sin(t), 0.0, -math.cos(t)]) for t in THETAS]
    return ([wrenches(cfg, [10.0] * 3, rng, n_list, shear=0.0, spin=0.0)] * n_high
            + [wrenches(cfg, [1.0] * 3, rng, n_list, shear=0.0, spin=0.0)] * n_low)


@pytest.mark.parametrize('alert', [False, True])
def test_hertz_caveat_raises_the_level_only_as_an_alert(alert):
    cfg = config_from_parameters(parameters(SPHERE, hertz_validity_alert=alert,
                                            alert_clear_samples=5, stability_threshold=100.0))
    W = hold_then_release(cfg)
    states, batch = run_both(cfg, W)
    s = states[30]
    assert all(f.hertz_ratio > 0.2 and f.hertz_caveat for f in s.fingers)  # a/R1 = 0.26
    hertz_alerts = [k for k in s.alerts if k[0] == 'hertz_validity']
    if alert:
        assert len(hertz_alerts) == 3 and s.level == Level.WARN
    else:
        assert not hertz_alerts and s.level == Level.OK and s.message == ''
    caveat = per_finger(states, 'hertz_caveat').astype(bool)
    assert (batch.hertz_caveat == caveat).all()
    assert batch.level.tolist() == [int(x.level) for x in states]
    assert batch.alerts == [x.alerts for x in states]
    # The caveat clears like an alert: after alert_clear_samples samples below the ratio.
    assert caveat[40:44].all() and not caveat[44:].any()
    # Switching the alert on and off keeps the caveat, moves it in and out of the alerts.
    pipe = GraspPipeline(cfg)
    for w in W[:30]:
        last = pipe.update(0, w)
    pipe.reconfigure(cfg.with_changes({'hertz_validity_alert': not alert}))
    for w in W[30:36]:
        last = pipe.update(0, w)
    assert all(f.hertz_caveat for f in last.fingers)
    assert any(k[0] == 'hertz_validity' for k in last.alerts) is (not alert)


def test_torsion_table_against_the_exact_solution():
    rng = np.random.default_rng(2)
    for nu1, nu2 in ((0.49, 0.33), (0.0, 0.0), (0.3, 0.5)):
        G1, G2 = 1.7e6, 2.6e10
        pair = es.ElasticPair.of(2 * G1 * (1 + nu1), nu1, G1, 2 * G2 * (1 + nu2), nu2, G2)
        for y in np.r_[rng.uniform(es.TORSION_MIN_RATIO, 1.0, 6), 1.0, 0.01]:
            a = 1e-3
            exact = eh.torsional_stiffness_elliptic(a, a * y, G1, nu1, G2, nu2)
            table = (16 / 3) * pair.Gstar * a ** 3 * es._torsion_g_float(pair.table, y, pair)
            assert table == pytest.approx(exact, rel=es.TORSION_TABLE_ERROR)
        assert pair.table[-1] == 1.0  # Lubkin's circle, exactly
