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
Tests of intrinsic contact sensing (scalar and batch paths).

Every expected value comes from a contact built here by the forward model
``f = -P n + f_t``, ``m = c x f + tau n`` (the wrench the object applies on the fingertip, moment
about the sensor origin), from closed-form boundaries, or from Bicchi's K-first form with a
linear solve written in this file; never from the functions' own output.
"""
from __future__ import annotations

import math

from grasp_stiffness_ros.core.contact_sensing import (
    BatchContacts, ContactEstimate, sense_contact, sense_contacts)
from grasp_stiffness_ros.core.conventions import STATUS_CODES, STATUS_NAMES
from grasp_stiffness_ros.core.fingertip import Fingertip
from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

MIN_FORCE = 0.05
TOL = 1e-9


# --------------------------------------------------------------------------------------------
# Forward model (independent of the package)
# --------------------------------------------------------------------------------------------

def _random_tip(rng, sphere):
    """
    Random fingertip: 5-20 mm, aspect ratio <= 2, centre offset up to 40 mm.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    sphere : bool
        Equal radii if True.

    Returns
    -------
    tuple
        ``(center (3,), radii (3,))`` [m].

    """
    size = rng.uniform(0.005, 0.02)
    radii = np.full(3, size) if sphere else size * rng.uniform(0.7, 1.4, 3)
    return rng.uniform(-0.04, 0.04, 3), radii


def _surface_from_direction(center, radii, u):
    """
    Surface point along ``u`` from the centre and its outward normal ``A^2 d / |A^2 d|``.

    Parameters
    ----------
    center, radii : numpy.ndarray, shape (3,)
        Ellipsoid [m].
    u : numpy.ndarray, shape (N, 3)
        Directions.

    Returns
    -------
    tuple of numpy.ndarray, shape (N, 3)
        Contact points [m] and unit outward normals.

    """
    d = u / np.linalg.norm(u / radii, axis=1, keepdims=True)
    g = d / radii ** 2
    return center + d, g / np.linalg.norm(g, axis=1, keepdims=True)


def _random_tangent(rng, n):
    """
    Random unit vectors orthogonal to each normal.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    n : numpy.ndarray, shape (N, 3)
        Unit normals.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        Unit tangent vectors.

    """
    w = rng.normal(size=n.shape)
    w -= np.sum(w * n, axis=1, keepdims=True) * n
    return w / np.linalg.norm(w, axis=1, keepdims=True)


def _wrench(c, n, P, ft, tau):
    """
    Forward model: the wrench the object applies on the fingertip.

    Parameters
    ----------
    c, n : numpy.ndarray, shape (N, 3)
        Contact points [m] and outward normals.
    P : numpy.ndarray, shape (N,)
        Normal forces [N].
    ft : numpy.ndarray, shape (N, 3)
        Tangential forces [N].
    tau : numpy.ndarray, shape (N,)
        Spin moments about the outward normal [N m].

    Returns
    -------
    tuple of numpy.ndarray, shape (N, 3)
        Force [N] and moment about the sensor origin [N m].

    """
    f = -P[:, None] * n + ft
    return f, np.cross(c, f) + tau[:, None] * n


def _random_contacts(rng, center, radii, count, *, u=None, friction=1.0):
    """
    Random contacts: pure normal pushes, torsion-free, and general ones, within the cone.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    center, radii : numpy.ndarray, shape (3,)
        Ellipsoid [m].
    count : int
        Number of contacts.
    u : numpy.ndarray, shape (count, 3), optional
        Directions from the centre (random if None).
    friction : float, optional
        Largest ``|f_t| / P``.

    Returns
    -------
    dict
        ``c, n, P, ft, tau, f, m`` arrays.

    """
    if u is None:
        u = rng.normal(size=(count, 3))
    c, n = _surface_from_direction(center, radii, u)
    P = rng.uniform(0.2, 20.0, count)
    ratio = rng.uniform(0.0, friction, count)
    kind = rng.integers(0, 4, count)
    ratio[kind == 0] = 0.0  # pure normal force, f_t = 0
    ft = (ratio * P)[:, None] * _random_tangent(rng, n)
    tau = rng.uniform(-0.2, 0.2, count) * P * max(radii)
    tau[kind == 1] = 0.0  # torsion-free point contact
    f, m = _wrench(c, n, P, ft, tau)
    return {'c': c, 'n': n, 'P': P, 'ft': ft, 'tau': tau, 'f': f, 'm': m}


def _check_estimate(est, truth, i, size):
    """
    Assert one scalar estimate equals contact ``i`` of ``truth`` to 1e-9 relative.

    Parameters
    ----------
    est : ContactEstimate
        Estimate to check.
    truth : dict
        Output of :func:`_random_contacts`.
    i : int
        Contact index.
    size : float
        Fingertip length scale [m].

    """
    fmag = float(np.linalg.norm(truth['f'][i]))
    assert est.status == 'ok', (i, est)
    np.testing.assert_allclose(est.point, truth['c'][i], rtol=0, atol=TOL * size)
    np.testing.assert_allclose(est.normal, truth['n'][i], rtol=0, atol=TOL)
    assert abs(est.normal_force - truth['P'][i]) <= TOL * fmag
    np.testing.assert_allclose(est.tangential_force, truth['ft'][i], rtol=0, atol=TOL * fmag)
    assert abs(est.torsion - truth['tau'][i]) <= TOL * size * fmag
    assert 0.0 <= est.residual <= TOL * size * fmag


# --------------------------------------------------------------------------------------------
# Round trips
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize('sphere', [True, False])
def test_scalar_round_trips(sphere):
    rng = np.random.default_rng(11 if sphere else 12)
    total = 0
    for _ in range(25):
        center, radii = _random_tip(rng, sphere)
        tip = Fingertip(center, radii)
        truth = _random_contacts(rng, center, radii, 240)
        tilt = rng.uniform(0.0, math.radians(60.0), 240)[:, None]
        facing = np.cos(tilt) * truth['n'] + np.sin(tilt) * _random_tangent(rng, truth['n'])
        for i in range(240):
            fac = None if i % 2 else tuple(facing[i])  # within 60 deg of the true normal
            est = sense_contact(tuple(truth['f'][i]), tuple(truth['m'][i]), tip,
                                min_force=MIN_FORCE, facing=fac, half_angle=1.45)
            _check_estimate(est, truth, i, max(radii))
            total += 1
    assert total >= 6000  # 12 000 over both parametrisations


@pytest.mark.parametrize('sphere', [True, False])
def test_batch_round_trips(sphere):
    rng = np.random.default_rng(21 if sphere else 22)
    for _ in range(10):
        center, radii = _random_tip(rng, sphere)
        tip = Fingertip(center, radii)
        truth = _random_contacts(rng, center, radii, 1000)
        out = sense_contacts(truth['f'], truth['m'], tip, min_force=MIN_FORCE)
        assert isinstance(out, BatchContacts) and len(out) == 1000
        assert out.status.dtype == np.int8 and np.all(out.ok)
        size = max(radii)
        fmag = np.linalg.norm(truth['f'], axis=1)
        assert np.all(np.abs(out.point - truth['c']) < TOL * size)
        assert np.all(np.abs(out.normal - truth['n']) < TOL)
        assert np.all(np.abs(out.normal_force - truth['P']) < TOL * fmag)
        assert np.all(np.abs(out.tangential_force - truth['ft']) < TOL * fmag[:, None])
        assert np.all(np.abs(out.torsion - truth['tau']) < TOL * size * fmag)
        assert np.all(out.residual < TOL * size * fmag)


def test_numpy_array_inputs_accepted():
    tip = Fingertip((0.0, 0.0, 0.03), (0.01, 0.01, 0.012))
    rng = np.random.default_rng(3)
    truth = _random_contacts(rng, np.array(tip.center), np.array(tip.radii), 5)
    for i in range(5):
        _check_estimate(sense_contact(truth['f'][i], truth['m'][i], tip, min_force=MIN_FORCE),
                        truth, i, 0.012)
        _check_estimate(sense_contact(list(truth['f'][i]), truth['m'][i].tolist(), tip,
                                      min_force=MIN_FORCE), truth, i, 0.012)


def test_torsion_free_exactly_zero_f_dot_m():
    """At ``f.m = 0`` exactly (Bicchi's K-first form is 0/0 there) the answer is exact."""
    radius = 0.01
    tip = Fingertip.sphere((0.0, 0.0, 0.0), radius)
    for cx in (0.0, 0.003, -0.006):
        c = np.array([cx, 0.0, math.sqrt(radius ** 2 - cx ** 2)])
        f = np.array([0.0, 0.0, -5.0])
        m = np.cross(c, f)
        assert float(f @ m) == 0.0
        est = sense_contact(tuple(f), tuple(m), tip, min_force=MIN_FORCE)
        assert est.ok
        np.testing.assert_allclose(est.point, c, atol=1e-15)
        assert est.torsion == pytest.approx(0.0, abs=1e-15)
        assert est.normal_force == pytest.approx(5.0 * c[2] / radius, rel=1e-12)


def test_continuous_through_zero_torsion():
    tip = Fingertip((0.002, -0.001, 0.02), (0.01, 0.013, 0.009))
    center, radii = np.array(tip.center), np.array(tip.radii)
    c, n = _surface_from_direction(center, radii, np.array([[0.3, -0.2, 1.0]]))
    ft = 0.4 * _random_tangent(np.random.default_rng(5), n)
    points = []
    for tau in (-1e-6, -1e-12, 0.0, 1e-12, 1e-6):
        f, m = _wrench(c, n, np.array([3.0]), ft, np.array([tau]))
        est = sense_contact(tuple(f[0]), tuple(m[0]), tip, min_force=MIN_FORCE)
        assert est.ok and est.torsion == pytest.approx(tau, abs=1e-15)
        points.append(est.point)
    np.testing.assert_allclose(points, np.repeat(c, 5, axis=0), atol=1e-15)


def test_matches_bicchi_k_first_form_away_from_zero_torsion():
    """Cross-check against Bicchi's published K-first form with a linear solve (section 2.4)."""
    rng = np.random.default_rng(8)
    for _ in range(200):
        center, radii = _random_tip(rng, sphere=False)
        tip = Fingertip(center, radii)
        truth = _random_contacts(rng, center, radii, 1)
        f, m = truth['f'][0], truth['m'][0]
        if abs(truth['tau'][0]) < 1e-4 * max(radii):
            continue
        amat = np.diag(1.0 / radii)
        det_a = float(np.prod(1.0 / radii))
        m_o = m - np.cross(center, f)
        fm = float(f @ m_o)
        sigma = det_a ** 2 * float(np.sum((m_o * radii) ** 2)) - float(np.sum((amat @ f) ** 2))
        k = -np.sign(fm) / (math.sqrt(2.0) * det_a) * math.sqrt(
            sigma + math.sqrt(sigma ** 2 + 4.0 * det_a ** 2 * fm ** 2))
        skew_f = np.array([[0, -f[2], f[1]], [f[2], 0, -f[0]], [-f[1], f[0], 0]])
        d = np.linalg.solve(k * amat @ amat - skew_f, m_o)
        est = sense_contact(f, m, tip, min_force=MIN_FORCE)
        np.testing.assert_allclose(est.point, center + d, atol=1e-9 * max(radii))


# --------------------------------------------------------------------------------------------
# Statuses
# --------------------------------------------------------------------------------------------

def _facing_contacts(rng, center, radii, count, friction):
    """
    Contacts whose normals lie within 30 degrees of +z.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    center, radii : numpy.ndarray, shape (3,)
        Ellipsoid [m].
    count : int
        Number of contacts.
    friction : float
        Largest ``|f_t| / P``.

    Returns
    -------
    dict
        Output of :func:`_random_contacts`, restricted to normals within 30 deg of +z.

    """
    u = rng.normal(size=(40 * count, 3)) + (0.0, 0.0, 1.5)
    _, n = _surface_from_direction(center, radii, u)
    u = u[n[:, 2] > math.cos(math.radians(30.0))][:count]
    assert len(u) == count
    truth = _random_contacts(rng, center, radii, count, u=u, friction=friction)
    truth['tau'] *= 0.25
    truth['f'], truth['m'] = _wrench(truth['c'], truth['n'], truth['P'], truth['ft'],
                                     truth['tau'])
    return truth


@pytest.mark.parametrize('sphere', [True, False])
def test_sign_inverted_detected(sphere):
    rng = np.random.default_rng(31 if sphere else 32)
    for _ in range(10):
        center, radii = _random_tip(rng, sphere)
        tip = Fingertip(center, radii)
        truth = _facing_contacts(rng, center, radii, 100, friction=0.3)
        kw = {'min_force': MIN_FORCE, 'facing': (0.0, 0.0, 2.0)}  # facing is normalised
        for i in range(100):
            f, m = tuple(truth['f'][i]), tuple(truth['m'][i])
            _check_estimate(sense_contact(f, m, tip, **kw), truth, i, max(radii))
            neg = sense_contact(tuple(-truth['f'][i]), tuple(-truth['m'][i]), tip, **kw)
            assert neg.status == 'sign_inverted'
            assert math.isnan(neg.normal_force) and all(map(math.isnan, neg.point))
            # Without the region check the reaction fits the far side of the tip silently.
            blind = sense_contact(tuple(-truth['f'][i]), tuple(-truth['m'][i]), tip,
                                  min_force=MIN_FORCE)
            assert blind.ok and blind.normal[2] < 0.0
        out = sense_contacts(-truth['f'], -truth['m'], tip, **kw)
        assert np.all(out.status == STATUS_CODES['sign_inverted'])


def test_outside_cap_both_ways_is_inconsistent():
    tip = Fingertip.sphere((0.0, 0.0, 0.0), 0.01)
    n = np.array([[math.sin(math.radians(80.0)), 0.0, math.cos(math.radians(80.0))]])
    c = 0.01 * n  # 80 deg from facing; its antipode (the reaction's fit) is at 100 deg
    f, m = _wrench(c, n, np.array([4.0]), np.zeros((1, 3)), np.array([0.0]))
    for sign in (1.0, -1.0):
        est = sense_contact(tuple(sign * f[0]), tuple(sign * m[0]), tip, min_force=MIN_FORCE,
                            facing=(0.0, 0.0, 1.0), half_angle=math.radians(60.0))
        assert est.status == 'inconsistent'
    # The same contact inside a wider cap is fine, its reaction is sign_inverted.
    kw = {'min_force': MIN_FORCE, 'facing': (0.0, 0.0, 1.0),
          'half_angle': math.radians(91.0)}
    assert sense_contact(tuple(f[0]), tuple(m[0]), tip, **kw).ok
    assert sense_contact(tuple(-f[0]), tuple(-m[0]), tip, **kw).status == 'sign_inverted'


def test_force_tangent_to_surface_is_inconsistent():
    """On a sphere the threshold ``t^2 = 0.05^2 F`` is ``|f_t| / P = sqrt(399) = 19.97``."""
    radius = 0.01
    tip = Fingertip.sphere((0.001, 0.002, 0.03), radius)
    c, n = _surface_from_direction(np.array(tip.center), np.full(3, radius),
                                   np.array([[0.2, 0.5, 1.0]]))
    w = _random_tangent(np.random.default_rng(4), n)
    results = {}
    for ratio in (19.9, 20.1, 1e3, math.inf):
        P = 0.5 if math.isfinite(ratio) else 0.0
        ft = (10.0 if not math.isfinite(ratio) else ratio * P) * w
        f, m = _wrench(c, n, np.array([P]), ft, np.array([0.0]))
        results[ratio] = sense_contact(tuple(f[0]), tuple(m[0]), tip, min_force=MIN_FORCE)
    assert results[19.9].ok
    assert results[19.9].normal_force == pytest.approx(0.5, rel=1e-9)
    for ratio in (20.1, 1e3, math.inf):
        assert results[ratio].status == 'inconsistent'
        assert all(math.isnan(v) for v in results[ratio].normal + (results[ratio].torsion,))


def test_pure_moment_with_small_force_is_inconsistent():
    """``f.m_o = 0`` with ``|m_o| > R |f|``: the line of action misses the sphere."""
    radius = 0.01
    o = np.array([0.0, 0.01, 0.04])
    tip = Fingertip.sphere(o, radius)
    f = np.array([0.0, 0.0, -1.0])
    for offset, expected in ((0.99, 'ok'), (1.01, 'inconsistent'), (50.0, 'inconsistent')):
        m_o = np.array([0.0, offset * radius * 1.0, 0.0])  # |m_o| / |f| = offset R
        m = m_o + np.cross(o, f)
        est = sense_contact(tuple(f), tuple(m), tip, min_force=MIN_FORCE)
        assert est.status == expected, offset
        if expected == 'ok':
            # Entry point of the line of action o + (f x m_o)/|f|^2 + lambda f (section 2.5).
            c0 = np.cross(f, m_o) / (f @ f)
            lam = -math.sqrt(radius ** 2 - c0 @ c0) / math.sqrt(f @ f)
            np.testing.assert_allclose(est.point, o + c0 + lam * f, atol=1e-12)
    # Pure moment, tiny force below min_force: no contact at all.
    est = sense_contact((0.0, 0.0, -0.01), (0.0, 0.2, 0.0), tip, min_force=MIN_FORCE)
    assert est.status == 'no_contact'


def test_no_contact_conventions():
    tip = Fingertip.sphere((0.0, 0.0, 0.0), 0.01)
    for f, m in (((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), ((0.0, 0.0, -0.049), (0.0, 0.0, 0.0)),
                 ((0.0, 0.0, 0.0), (0.0, 0.1, 0.0))):
        est = sense_contact(f, m, tip, min_force=MIN_FORCE)
        assert est.status == 'no_contact' and not est.ok
        assert est.normal_force == 0.0 and est.torsion == 0.0
        assert est.tangential_force == (0.0, 0.0, 0.0)
        assert all(math.isnan(v) for v in est.point + est.normal + (est.residual,))
    # |f| >= min_force but P < min_force: the contact exists but carries no usable load.
    c, n = np.array([[0.0, 0.0, 0.01]]), np.array([[0.0, 0.0, 1.0]])
    f, m = _wrench(c, n, np.array([0.045]), np.array([[0.03, 0.0, 0.0]]), np.array([0.0]))
    assert np.linalg.norm(f) >= MIN_FORCE
    assert sense_contact(tuple(f[0]), tuple(m[0]), tip, min_force=MIN_FORCE).status == (
        'no_contact')
    assert sense_contact(tuple(f[0]), tuple(m[0]), tip, min_force=0.04).ok


@pytest.mark.parametrize('force, torque', [
    ((math.nan, 0.0, -1.0), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, math.nan, 0.0)),
    ((math.inf, 0.0, -1.0), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, 0.0, -math.inf)),
    ((1e300, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, -1.0), (1e300, 1e300, 1e300)),
    ((0.0, 0.0, -2000.5), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, 0.0, 200.5)),
    ((math.nan, 0.0, 1e-9), (0.0, 0.0, 0.0)),  # bad_input wins over no_contact
    ((10 ** 400, 0, 0), (0, 0, 0)),  # an int too large for a float
])
def test_bad_input(force, torque):
    tip = Fingertip.sphere((0.0, 0.0, 0.0), 0.01)
    est = sense_contact(force, torque, tip, min_force=MIN_FORCE)
    assert est.status == 'bad_input'
    assert all(math.isnan(v) for v in est.point + est.normal + est.tangential_force)
    assert math.isnan(est.normal_force) and math.isnan(est.torsion)


def test_limits_are_keywords_and_facing_validated():
    tip = Fingertip.sphere((0.0, 0.0, 0.0), 0.01)
    f, m = (0.0, 0.0, -30.0), (0.0, 0.0, 0.0)
    assert sense_contact(f, m, tip, min_force=MIN_FORCE).ok
    assert sense_contact(f, m, tip, min_force=MIN_FORCE, max_force=20.0).status == 'bad_input'
    m2 = (0.0, 0.0, 0.5)
    assert sense_contact(f, m2, tip, min_force=MIN_FORCE).ok
    assert sense_contact(f, m2, tip, min_force=MIN_FORCE, max_torque=0.4).status == 'bad_input'
    for facing in ((0.0, 0.0, 0.0), (math.nan, 0.0, 1.0), (math.inf, 0.0, 0.0)):
        assert sense_contact(f, m, tip, min_force=MIN_FORCE, facing=facing).status == (
            'bad_input')
        out = sense_contacts([f], [m], tip, min_force=MIN_FORCE, facing=facing)
        assert out.status.tolist() == [STATUS_CODES['bad_input']]
    with pytest.raises(ValueError):
        sense_contacts(np.zeros((3, 2)), np.zeros((3, 2)), tip, min_force=MIN_FORCE)
    with pytest.raises(ValueError):
        sense_contacts(np.zeros((3, 3)), np.zeros((4, 3)), tip, min_force=MIN_FORCE)


def test_estimate_dataclass():
    tip = Fingertip.sphere((0.0, 0.0, 0.0), 0.01)
    est = sense_contact((0.0, 0.0, -2.0), (0.0, 0.0, 0.0), tip, min_force=MIN_FORCE)
    assert isinstance(est, ContactEstimate) and est.ok
    assert est == ContactEstimate('ok', est.point, est.normal, est.normal_force,
                                  est.tangential_force, est.torsion, est.residual)
    assert est.point == pytest.approx((0.0, 0.0, 0.01)) and est.normal_force == 2.0
    with pytest.raises(AttributeError):
        est.status = 'bad_input'
    out = sense_contacts([(0.0, 0.0, -2.0)], [(0.0, 0.0, 0.0)], tip, min_force=MIN_FORCE)
    assert out.estimate(0) == est


# --------------------------------------------------------------------------------------------
# Batch == scalar, all statuses
# --------------------------------------------------------------------------------------------

def _mixed_dataset(rng, center, radii):
    """
    Wrenches that produce every status with ``facing = +z``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    center, radii : numpy.ndarray, shape (3,)
        Ellipsoid [m].

    Returns
    -------
    tuple of numpy.ndarray, shape (N, 3)
        Forces [N] and moments [N m].

    """
    good = _facing_contacts(rng, center, radii, 1500, friction=0.3)
    allc = _random_contacts(rng, center, radii, 1500)
    tang = _facing_contacts(rng, center, radii, 300, friction=0.3)
    tang['ft'] *= 100.0
    tang_f, tang_m = _wrench(tang['c'], tang['n'], tang['P'], tang['ft'], tang['tau'])
    tiny_f = rng.normal(scale=0.02, size=(300, 3))
    tiny_m = rng.normal(scale=0.01, size=(300, 3))
    rand_f = rng.normal(scale=3.0, size=(1000, 3))
    rand_m = rng.normal(scale=0.05, size=(1000, 3))
    bad_f = rng.normal(size=(300, 3))
    bad_m = rng.normal(scale=0.01, size=(300, 3))
    specials = np.array([math.nan, math.inf, -math.inf, 1e300, -1e300, 5e3])
    idx = rng.integers(0, 3, 300)
    bad_f[np.arange(150), idx[:150]] = specials[rng.integers(0, 6, 150)]
    bad_m[np.arange(150, 300), idx[150:]] = specials[rng.integers(0, 6, 150)] * 0.1
    forces = np.concatenate((good['f'], -good['f'], allc['f'], tang_f, tiny_f, rand_f, bad_f))
    torques = np.concatenate((good['m'], -good['m'], allc['m'], tang_m, tiny_m, rand_m, bad_m))
    perm = rng.permutation(len(forces))
    return forces[perm], torques[perm]


@pytest.mark.parametrize('sphere', [True, False])
def test_batch_equals_scalar_every_status(sphere):
    rng = np.random.default_rng(41 if sphere else 42)
    center, radii = _random_tip(rng, sphere)
    tip = Fingertip(center, radii)
    forces, torques = _mixed_dataset(rng, center, radii)
    for facing in ((0.0, 0.0, 1.0), None):
        kw = {'min_force': MIN_FORCE, 'facing': facing, 'half_angle': math.radians(80.0)}
        out = sense_contacts(forces, torques, tip, **kw)
        counts = np.bincount(out.status, minlength=5)
        expected_present = [0, 1, 2, 4] + ([3] if facing is not None else [])
        assert all(counts[k] > 0 for k in expected_present), counts
        if facing is None:
            assert counts[3] == 0
        ests = [sense_contact(tuple(forces[i]), tuple(torques[i]), tip, **kw)
                for i in range(len(forces))]
        assert [STATUS_NAMES[k] for k in out.status] == [e.status for e in ests]
        for name in ('point', 'normal', 'tangential_force', 'normal_force', 'torsion',
                     'residual'):
            want = np.array([getattr(e, name) for e in ests])
            np.testing.assert_allclose(getattr(out, name), want, rtol=1e-12, atol=1e-300,
                                       equal_nan=True, err_msg=name)


# --------------------------------------------------------------------------------------------
# Property test: never an exception, always a status, batch agrees
# --------------------------------------------------------------------------------------------

_any_float = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-50.0, max_value=50.0),
    st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e300, math.nan, math.inf]),
)
_vec = st.tuples(_any_float, _any_float, _any_float)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(force=_vec, torque=_vec, min_force=st.sampled_from([0.0, 0.05, 1.0, math.nan]),
       facing=st.one_of(st.none(), _vec), half_angle=st.one_of(_any_float, st.just(1.2)),
       sphere=st.booleans())
def test_property_never_raises(force, torque, min_force, facing, half_angle, sphere):
    tip = Fingertip((0.0, 0.0, 0.02), (0.01, 0.01, 0.01) if sphere else (0.01, 0.014, 0.008))
    kw = {'min_force': min_force, 'facing': facing, 'half_angle': half_angle}
    est = sense_contact(force, torque, tip, **kw)
    assert est.status in STATUS_CODES
    if est.ok:
        values = est.point + est.normal + est.tangential_force + (
            est.normal_force, est.torsion, est.residual)
        assert all(math.isfinite(v) for v in values)
        assert abs(math.hypot(*est.normal) - 1.0) < 1e-12
        assert abs(float(tip.surface_value(est.point))) < 1e-9
        assert not est.normal_force < min_force
    out = sense_contacts([force], [torque], tip, **kw)
    assert STATUS_NAMES[out.status[0]] == est.status
    np.testing.assert_allclose(out.point[0], est.point, rtol=1e-12, equal_nan=True)
    np.testing.assert_allclose(out.normal_force[0], est.normal_force, rtol=1e-12,
                               equal_nan=True)


# --------------------------------------------------------------------------------------------
# Noise sensitivity
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize('offset', [0.0, 0.03])
def test_noise_sensitivity_of_the_contact_point(offset):
    """
    10 mN / 0.1 mN m white noise on a 10 mm sphere pushed normally at 5 N.

    First order about a normal push, the contact point moves in the tangent plane by
    ``T (dm - c x df) / P`` (``T = I - n n^T``, ``c`` from the sensor origin; the spin part of
    the moment error goes into the torsion). For isotropic noise its mean square is
    ``(2 sigma_m^2 + sigma_f^2 (2 |c|^2 - |T c|^2)) / P^2``; with the sensor at the sphere centre
    (``c = R n``) that is ``sqrt(2 (sigma_m^2 + R^2 sigma_f^2)) / P = 0.040 mm``, the figure of
    docs/contact_mechanics.md §2.7. A 30 mm sensor offset adds the lever arm of the force noise.
    The measured RMS must be within [0.8, 1.2] of the estimate: far above the round-off floor, and
    a wrong sign, a lost term or a biased solution would leave the band.
    """
    rng = np.random.default_rng(7)
    radius, P, sigma_f, sigma_m = 0.010, 5.0, 0.010, 1e-4
    center = np.array([0.0, 0.0, offset])
    tip = Fingertip.sphere(center, radius)
    count = 20000
    u = rng.normal(size=(count, 3))
    u[:, 2] = np.abs(u[:, 2])
    c, n = _surface_from_direction(center, np.full(3, radius), u)
    f, m = _wrench(c, n, np.full(count, P), np.zeros((count, 3)),
                   rng.uniform(-1e-3, 1e-3, count))
    out = sense_contacts(f + rng.normal(scale=sigma_f, size=f.shape),
                         m + rng.normal(scale=sigma_m, size=m.shape), tip, min_force=MIN_FORCE)
    assert np.all(out.ok)
    rms = float(np.sqrt(np.mean(np.sum((out.point - c) ** 2, axis=1))))
    tc = c - np.sum(c * n, axis=1, keepdims=True) * n
    lever = 2.0 * np.sum(c * c, axis=1) - np.sum(tc * tc, axis=1)
    estimate = float(np.sqrt(np.mean(2.0 * sigma_m ** 2 + sigma_f ** 2 * lever))) / P
    if offset == 0.0:
        assert estimate == pytest.approx(4.0e-5, rel=1e-9)
    print(f'noise (sensor {offset * 1e3:.0f} mm from the centre): RMS contact-point error '
          f'{rms * 1e3:.4f} mm, first-order estimate {estimate * 1e3:.4f} mm')
    assert 0.8 * estimate < rms < 1.2 * estimate
