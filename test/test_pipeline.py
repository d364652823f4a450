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
Test the assembled pipeline.

The paper's symmetric grasp against closed forms, frame invariance, batch == per-sample, and
robustness of the hot path.
"""
import math
import threading

from grasp_stiffness_ros.core.batch import concatenate_results
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.eigen_worker import eigen_worker
from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.pipeline import GraspPipeline
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

D = 0.040  # contact distance from the object centre, m
R1 = 0.010  # fingertip radius, m
THETAS = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)


def paper_grasp_parameters(model='soft_finger', object_radius=0.04, frame_rotation=None,
                           **extra):
    """Return the paper's section V grasp, sensors at the fingertip centres 50 mm off centre."""
    rot = Rotation.identity() if frame_rotation is None else frame_rotation
    values = {'fingers': ['f1', 'f2', 'f3'], 'model': model, 'object.material': 'aluminium',
              'characteristic_length': 0.04}
    for name, t in zip(('f1', 'f2', 'f3'), THETAS):
        u = np.array([math.sin(t), 0.0, -math.cos(t)])
        pos = rot.apply((D + R1) * u)
        values.update({
            f'contacts.{name}.sensor_position': pos.tolist(),
            f'contacts.{name}.sensor_orientation': rot.as_quat().tolist(),
            f'contacts.{name}.fingertip_center': [0.0, 0.0, 0.0],
            f'contacts.{name}.fingertip_radii': [R1, R1, R1],
            f'contacts.{name}.fingertip_material': 'rubber',
            f'contacts.{name}.object_radius': object_radius,
        })
    values.update(extra)
    return values


def squeeze_wrenches(P, tangential=None, torsion=None):
    """Object-on-fingertip wrenches (sensor frame = grasp-frame axes) for a pure squeeze."""
    out = []
    for j, t in enumerate(THETAS):
        u = np.array([math.sin(t), 0.0, -math.cos(t)])
        n = -u  # outward fingertip normal, towards the object centre
        c = R1 * n
        f = -P * n + (0 if tangential is None else tangential[j])
        m = np.cross(c, f) + (0 if torsion is None else torsion[j]) * n
        out.append(tuple(f) + tuple(m))
    return out


def test_symmetric_grasp_matches_closed_form_numbers():
    # docs/contact_mechanics.md §4.3, P = 5 N convex: [22.16, 22.16, 44.20 N m/rad;
    # 27 623, 34 612, 34 612 N/m] (independent numbers, computed by hand there).
    cfg = config_from_parameters(paper_grasp_parameters(index='raw'))
    state = GraspPipeline(cfg).update(0, squeeze_wrenches(5.0))
    assert all(f.in_contact for f in state.fingers)
    eig = np.sort(np.linalg.eigvalsh(state.stiffness))
    np.testing.assert_allclose(eig, [22.16, 22.16, 44.20, 27623, 34612, 34612], rtol=2e-3)
    assert state.index == pytest.approx(eig[0], rel=1e-12)
    assert state.positive_definite
    k_trans, k_rot = state.invariant_pair
    assert k_trans == pytest.approx(27623, rel=2e-3)
    assert k_rot == pytest.approx(22.16, rel=2e-3)
    # Contact points: at d along the in-plane directions; the triangle area of [28].
    for f, t in zip(state.fingers, THETAS):
        np.testing.assert_allclose(f.point_grasp, D * np.array([math.sin(t), 0, -math.cos(t)]),
                                   atol=1e-12)
    assert state.grasp_area == pytest.approx(3 * math.sqrt(3) / 4 * D ** 2, rel=1e-12)


def test_symmetric_grasp_spectrum_closed_form_all_loads_and_curvatures():
    for R2 in (0.04, math.inf, -0.04):
        cfg = config_from_parameters(paper_grasp_parameters(object_radius=R2, index='raw'))
        pipe = GraspPipeline(cfg)
        for P in (0.5, 2.0, 10.0):
            s = pipe.update(0, squeeze_wrenches(P))
            kn, kt, ktau = (s.fingers[0].normal_stiffness, s.fingers[0].tangential_stiffness,
                            s.fingers[0].torsional_stiffness)
            closed = sorted([1.5 * (kn + kt)] * 2 + [3 * kt, 3 * kt * D ** 2]
                            + [1.5 * (kt * D ** 2 + ktau)] * 2)
            np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(s.stiffness)), closed,
                                       rtol=1e-9)


def test_paper_model_is_singular_soft_finger_is_not():
    # Eq. (20) taken literally: no stiffness along the grasp-plane normal (y), lambda_min == 0.
    cfg = config_from_parameters(paper_grasp_parameters(model='paper'))
    assert cfg.index == 'raw' and cfg.normal_stiffness == 'secant' and not cfg.partial_slip
    s = GraspPipeline(cfg).update(0, squeeze_wrenches(5.0, tangential=[
        np.array([0.0, 0.0, 0.1]), np.array([0.1, 0.0, 0.0]), np.array([0.05, 0.0, 0.05])]))
    assert abs(s.index) < 1e-9 * s.eigenvalues[-1]
    assert not s.positive_definite
    assert abs(abs(s.weakest[1]) - 1.0) < 1e-9  # pure y translation
    assert ('not_positive_definite', '') in s.alerts


def test_eigenvalues_invariant_under_rotating_the_grasp_frame():
    rng = np.random.default_rng(5)
    base = config_from_parameters(paper_grasp_parameters(index='raw'))
    tangential = [rng.normal(scale=0.3, size=3) for _ in range(3)]
    w0 = squeeze_wrenches(4.0)
    # add in-tangent-plane loads
    for j, t in enumerate(THETAS):
        u = np.array([math.sin(t), 0.0, -math.cos(t)])
        tangential[j] -= tangential[j].dot(u) * u
    w0 = squeeze_wrenches(4.0, tangential=tangential, torsion=[1e-3, -2e-3, 5e-4])
    ref = np.linalg.eigvalsh(GraspPipeline(base).update(0, w0).stiffness)
    for _ in range(5):
        rot = Rotation.random(random_state=rng.integers(1 << 31))
        cfg = config_from_parameters(paper_grasp_parameters(frame_rotation=rot, index='raw'))
        # The sensors rotate with the frame; their readings (sensor frame) are unchanged.
        got = np.linalg.eigvalsh(GraspPipeline(cfg).update(0, w0).stiffness)
        np.testing.assert_allclose(got, ref, rtol=1e-9)


def random_sample_wrenches(rng, n):
    """Draw n samples of 3 fingers: loads, tangential parts, torsion, some absent / no contact."""
    W = np.full((n, 3, 6), np.nan)
    stale = np.zeros((n, 3), bool)
    for i in range(n):
        P = rng.uniform(0.0, 12.0, size=3)
        tang = []
        for t in THETAS:
            u = np.array([math.sin(t), 0.0, -math.cos(t)])
            v = rng.normal(scale=rng.choice([0.0, 0.5, 3.0]), size=3)
            tang.append(v - v.dot(u) * u)
        tors = rng.normal(scale=rng.choice([0.0, 2e-3]), size=3)
        ws = squeeze_wrenches(1.0, tangential=tang, torsion=tors)
        for j in range(3):
            fw = np.array(squeeze_wrenches(P[j], tangential=tang, torsion=tors)[j])
            roll = rng.random()
            if roll < 0.05:
                stale[i, j] = True
                continue
            if roll < 0.08:
                continue  # missing
            if roll < 0.10:
                fw = -fw  # sign inverted
            W[i, j] = fw
        del ws
    return W, stale


@pytest.mark.parametrize('model', ['soft_finger', 'paper'])
@pytest.mark.parametrize('geometric', [False, True])
def test_batch_path_equals_per_sample_path(model, geometric):
    rng = np.random.default_rng(11)
    W, stale = random_sample_wrenches(rng, 400)
    params = paper_grasp_parameters(model=model, geometric_stiffness=geometric,
                                    characteristic_length=0.0, alert_clear_samples=3)
    cfg = config_from_parameters(params)
    rejected = rng.random((400, 3)) < 0.02
    scalar = GraspPipeline(cfg)
    states = [scalar.update(i, [None if np.isnan(W[i, j, 0]) else tuple(W[i, j])
                                for j in range(3)], tuple(stale[i]), tuple(rejected[i]))
              for i in range(400)]
    batch = GraspPipeline(cfg).update_many(np.arange(400), W, stale, rejected)
    np.testing.assert_allclose(batch.index, [s.index for s in states], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(batch.stiffness, np.stack([s.stiffness for s in states]),
                               rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(batch.raw_min_eigenvalue,
                               [s.raw_min_eigenvalue for s in states], rtol=1e-9, atol=1e-9)
    assert batch.positive_definite.tolist() == [s.positive_definite for s in states]
    assert batch.alerts == [s.alerts for s in states]
    assert batch.level.tolist() == [int(s.level) for s in states]
    pf = np.array([[f.normal_force for f in s.fingers] for s in states])
    np.testing.assert_allclose(batch.normal_force, pf, rtol=1e-12, atol=1e-12)
    inc = np.array([[f.in_contact for f in s.fingers] for s in states])
    assert (batch.in_contact == inc).all()
    assert inc.sum() > 600  # the test exercises real contacts
    assert any(f.status == 'sign_inverted' for s in states for f in s.fingers)


finite = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=18, max_size=18))
def test_hot_path_never_raises_and_always_gives_a_status(values):
    cfg = config_from_parameters(paper_grasp_parameters())
    core = MonitorCore(cfg)
    out = []
    for j in range(3):
        out += core.on_wrench(j, 1_000 + j, '', values[6 * j: 6 * j + 6])
    out += core.flush()
    for s in out:
        assert all(f.status in ('ok', 'no_contact', 'inconsistent', 'sign_inverted',
                                'bad_input', 'stale', 'missing') for f in s.fingers)
        assert np.isfinite(s.index)


def _states_as_arrays(states):
    """Stack the per-sample fields the batch result holds."""
    return {
        'index': np.array([s.index for s in states]),
        'stiffness': np.stack([s.stiffness for s in states]),
        'eigenvalues': np.stack([s.eigenvalues for s in states]),
        'raw_min_eigenvalue': np.array([s.raw_min_eigenvalue for s in states]),
        'normal_force': np.array([[f.normal_force for f in s.fingers] for s in states]),
        'point_grasp': np.array([[f.point_grasp for f in s.fingers] for s in states]),
        'frame_grasp': np.array([[f.frame_grasp if f.frame_grasp is not None else
                                  np.full((3, 3), np.nan) for f in s.fingers] for s in states]),
    }


def _per_sample(pipe, W, stale, rejected, rows):
    return [pipe.update(i, [None if np.isnan(W[i, j, 0]) else tuple(W[i, j]) for j in range(3)],
                        tuple(stale[i]), tuple(rejected[i])) for i in rows]


@pytest.mark.parametrize('model', ['soft_finger', 'paper'])
def test_mixing_update_and_update_many_equals_all_per_sample(model):
    # The batch continues the per-sample state (alerts, contact counts, contact-frame memory)
    # and hands it back, whatever its internal block size.
    rng = np.random.default_rng(23)
    n = 400
    W, stale = random_sample_wrenches(rng, n)
    rejected = rng.random((n, 3)) < 0.02
    cfg = config_from_parameters(paper_grasp_parameters(
        model=model, characteristic_length=0.0, alert_clear_samples=3))
    reference = GraspPipeline(cfg)
    want = _per_sample(reference, W, stale, rejected, range(n))
    mixed = GraspPipeline(cfg)
    got: list = []
    for kind, lo, hi, chunk in (('one', 0, 90, 0), ('batch', 90, 230, 37), ('one', 230, 260, 0),
                                ('batch', 260, 261, 5), ('batch', 261, 400, 4096)):
        if kind == 'one':
            got += [('state', s) for s in _per_sample(mixed, W, stale, rejected, range(lo, hi))]
        else:
            got.append(('batch', mixed.update_many(np.arange(lo, hi), W[lo:hi], stale[lo:hi],
                                                   rejected[lo:hi], chunk_size=chunk)))
    # Every sample's alerts and level are exactly the per-sample ones.
    alerts, levels, index = [], [], []
    for kind, item in got:
        if kind == 'state':
            alerts.append(item.alerts)
            levels.append(int(item.level))
            index.append(item.index)
        else:
            alerts += item.alerts
            levels += item.level.tolist()
            index += item.index.tolist()
    assert alerts == [s.alerts for s in want]
    assert levels == [int(s.level) for s in want]
    np.testing.assert_allclose(index, [s.index for s in want], rtol=1e-9, atol=1e-9)
    ref = _states_as_arrays(want)
    batch = next(item for kind, item in got if kind == 'batch')
    np.testing.assert_allclose(batch.stiffness, ref['stiffness'][90:230], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(batch.frame_grasp, ref['frame_grasp'][90:230], atol=1e-12)
    np.testing.assert_allclose(batch.point_grasp, ref['point_grasp'][90:230], atol=1e-12)
    # The state handed back is the one the per-sample path reaches.
    assert mixed.tracker.state() == reference.tracker.state()
    assert mixed._contact_run == reference._contact_run
    for a, b in zip(mixed._previous_x, reference._previous_x):
        np.testing.assert_allclose(a, b, atol=1e-15)


def _with_measures(**extra):
    params = paper_grasp_parameters(**extra)
    for f in params['fingers']:
        params[f'contacts.{f}.force_noise_std'] = 0.05
        params[f'contacts.{f}.torque_noise_std'] = 0.002
    params.update({'object.mass': 0.2, 'object.inertia': [2e-4, 1.5e-4, 1e-4, 1e-5, 0.0, 0.0]})
    return params


@pytest.mark.parametrize('measures', [False, True], ids=['default', 'index_std+frequency'])
def test_batches_begun_before_the_previous_completes_equal_one_batch(measures):
    # iter_pipeline begins a window's batch before it completes the previous one, so the eigen
    # worker still holds the previous window's blocks: the results and the state handed back
    # must be those of one batch over all the samples.
    rng = np.random.default_rng(37)
    n = 900
    W, stale = random_sample_wrenches(rng, n)
    rejected = rng.random((n, 3)) < 0.02
    params = (_with_measures if measures else paper_grasp_parameters)(
        characteristic_length=0.0, alert_clear_samples=3)
    cfg = config_from_parameters(params)
    whole = GraspPipeline(cfg)
    want = whole.update_many(np.arange(n), W, stale, rejected, chunk_size=n,
                             raw_min_eigenvalue=True)
    overlapped = GraspPipeline(cfg)
    bounds = [0, 250, 251, 640, n]
    parts, waiting = [], None
    for lo, hi in zip(bounds, bounds[1:]):
        begun = overlapped.begin_many(np.arange(lo, hi), W[lo:hi], stale[lo:hi],
                                      rejected[lo:hi], chunk_size=16, raw_min_eigenvalue=True)
        if waiting is not None:
            parts.append(waiting.complete())
        waiting = begun
    parts.append(waiting.complete())
    with pytest.raises(RuntimeError):
        waiting.complete()
    got = concatenate_results(parts)
    names = ['stiffness', 'index', 'raw_min', 'eigenvalues', 'positive_definite', 'status',
             'in_contact', 'frame_grasp', 'level', 'alerts_changed', 'hertz_caveat']
    if measures:
        names += ['index_std', 'natural_frequency_min']
        assert np.isfinite(want.index_std).any() and np.isfinite(want.natural_frequency_min).any()
    for name in names:
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)
    assert got.alerts == want.alerts
    assert overlapped.tracker.state() == whole.tracker.state()
    assert overlapped._contact_run == whole._contact_run
    assert overlapped._caveat == whole._caveat
    assert overlapped._previous_x == whole._previous_x


def test_a_cancelled_batch_leaves_its_jobs_unrun_and_cannot_complete():
    rng = np.random.default_rng(43)
    W, stale = random_sample_wrenches(rng, 900)
    pipe = GraspPipeline(config_from_parameters(paper_grasp_parameters()))
    blocker = threading.Event()
    worker = eigen_worker()
    if worker is None:
        pytest.skip('one core: no eigen worker, the jobs run at once')
    held = worker.submit(blocker.wait, 10.0)   # the worker is busy: nothing else starts
    pending = pipe.begin_many(np.arange(900), W, stale, chunk_size=16)
    pending.cancel()
    blocker.set()
    held.result(timeout=10)
    assert pending.jobs and all(future.cancelled() for future, _ in pending.jobs)
    with pytest.raises(RuntimeError):
        pending.complete()
    later = pipe.begin_many(np.arange(900, 920), W[:20], stale[:20])
    with pytest.raises(RuntimeError, match='order they began'):
        later.complete()


def test_batches_complete_in_the_order_they_began():
    rng = np.random.default_rng(41)
    W, stale = random_sample_wrenches(rng, 40)
    pipe = GraspPipeline(config_from_parameters(paper_grasp_parameters()))
    first = pipe.begin_many(np.arange(20), W[:20], stale[:20])
    second = pipe.begin_many(np.arange(20, 40), W[20:], stale[20:])
    with pytest.raises(RuntimeError, match='order they began'):
        second.complete()
    first.complete()
    second.complete()


@pytest.mark.parametrize('model,geometric', [('soft_finger', False), ('paper', False),
                                             ('soft_finger', True)])
def test_batch_chunk_boundaries_do_not_change_results(model, geometric):
    rng = np.random.default_rng(29)
    n = 300
    W, stale = random_sample_wrenches(rng, n)
    rejected = rng.random((n, 3)) < 0.02
    cfg = config_from_parameters(paper_grasp_parameters(
        model=model, geometric_stiffness=geometric, characteristic_length=0.0,
        alert_clear_samples=3))
    results = []
    for chunk in (n, 1, 7, 64):
        pipe = GraspPipeline(cfg)
        r = pipe.update_many(np.arange(n), W, stale, rejected, chunk_size=chunk)
        results.append((r, pipe.tracker.state(), pipe._contact_run, pipe._previous_x))
    one, state, runs, previous = results[0]
    for r, s, c, p in results[1:]:
        for name in ('stiffness', 'index', 'raw_min_eigenvalue', 'eigenvalues',
                     'positive_definite', 'characteristic_length', 'status', 'in_contact',
                     'point', 'normal', 'normal_force', 'tangential_force', 'torsion',
                     'friction_use', 'hertz_ratio', 'point_grasp', 'frame_grasp', 'level',
                     'alerts_changed', 'normal_stiffness', 'contact_semi_major',
                     'contact_semi_minor', 'hertz_caveat'):
            np.testing.assert_array_equal(getattr(r, name), getattr(one, name), err_msg=name)
        assert r.alerts == one.alerts
        assert (s, c, p) == (state, runs, previous)


def test_eigenvalues_and_weakest_direction_of_both_paths():
    # The per-sample eigenvalues are those of numpy's eigvalsh (the batch path's), and the
    # on-demand weakest direction is the batch's, a unit eigenvector of the smallest one.
    rng = np.random.default_rng(31)
    W, stale = random_sample_wrenches(rng, 60)
    for index in ('scaled', 'raw'):
        cfg = config_from_parameters(paper_grasp_parameters(index=index,
                                                            characteristic_length=0.0))
        pipe = GraspPipeline(cfg)
        states = _per_sample(pipe, W, stale, np.zeros((60, 3), bool), range(60))
        batch = GraspPipeline(cfg).update_many(np.arange(60), W, stale)
        for i, s in enumerate(states):
            top = abs(s.eigenvalues).max()
            np.testing.assert_allclose(s.eigenvalues, np.linalg.eigvalsh(s.decomposed),
                                       rtol=0, atol=1e-13 * top)
            np.testing.assert_allclose(batch.eigenvalues[i], s.eigenvalues, rtol=0,
                                       atol=1e-9 * top)
            v = s.weakest
            assert abs(np.linalg.norm(v) - 1.0) < 1e-12
            assert np.linalg.norm(s.decomposed @ v - s.eigenvalues[0] * v) < 1e-9 * top
            if s.eigenvalues[1] - s.eigenvalues[0] > 1e-6 * top:  # a simple eigenvalue
                np.testing.assert_allclose(batch.weakest[i], v, atol=1e-6)
        assert batch.weakest.shape == (60, 6)


def test_gathered_wrenches_and_eager_raw_min_equal_the_plain_batch():
    """Passing GatheredWrenches (per-finger arrays + index), raw_min_eigenvalue=True: no change."""
    from grasp_stiffness_ros.core.state import GatheredWrenches
    rng = np.random.default_rng(31)
    n = 500
    W, stale = random_sample_wrenches(rng, n)
    cfg = config_from_parameters(paper_grasp_parameters(alert_clear_samples=3))
    plain = GraspPipeline(cfg).update_many(np.arange(n), W, stale, chunk_size=64)
    # per finger: the present rows, shuffled, and the index that finds them again
    per_finger, index = [], np.full((n, 3), -1)
    for j in range(3):
        present = np.flatnonzero(~np.isnan(W[:, j]).all(axis=1))
        order = rng.permutation(present.size)
        per_finger.append(W[present[order], j])
        index[present[order], j] = np.arange(present.size)
    gathered = GraspPipeline(cfg).update_many(np.arange(n), GatheredWrenches(per_finger, index),
                                              stale, chunk_size=64, raw_min_eigenvalue=True)
    assert gathered.raw_min is not None
    for name in ('stiffness', 'index', 'eigenvalues', 'status', 'point', 'frame_grasp',
                 'level', 'raw_min_eigenvalue'):
        np.testing.assert_array_equal(getattr(gathered, name), getattr(plain, name),
                                      err_msg=name)
    assert gathered.alerts == plain.alerts
    # lambda_min(K) in SI, independently of the package: numpy on the stored K
    np.testing.assert_allclose(gathered.raw_min_eigenvalue,
                               np.linalg.eigvalsh(plain.stiffness)[:, 0], rtol=0, atol=0)


def test_batch_in_a_forked_child_after_the_parent_used_it():
    """The eigenvalue thread does not survive fork(): a child makes its own (no deadlock)."""
    import multiprocessing
    if 'fork' not in multiprocessing.get_all_start_methods():
        pytest.skip('no fork on this platform')
    rng = np.random.default_rng(5)
    W, stale = random_sample_wrenches(rng, 300)
    cfg = config_from_parameters(paper_grasp_parameters())
    parent = GraspPipeline(cfg).update_many(np.arange(300), W, stale, chunk_size=32)
    ctx = multiprocessing.get_context('fork')
    with ctx.Pool(1) as pool:
        child = pool.apply_async(_batch_index, (cfg, W, stale)).get(timeout=60)
    np.testing.assert_array_equal(child, parent.index)


def _batch_index(cfg, W, stale):
    return GraspPipeline(cfg).update_many(np.arange(len(W)), W, stale, chunk_size=32).index


def test_finish_runs_the_jobs_the_worker_has_not_started_on_the_caller_thread():
    """Jobs still queued behind a busy worker are taken back (last first); none runs twice."""
    from concurrent.futures import ThreadPoolExecutor
    from functools import partial
    import threading

    from grasp_stiffness_ros.core.eigen_worker import finish
    started, release = threading.Event(), threading.Event()
    ran: list[tuple[int, str]] = []

    def job(k):
        if k == 0:
            started.set()
            release.wait(10)  # the worker is busy with job 0 until the caller has taken back
        ran.append((k, threading.current_thread().name))

    def taken_back(k):
        job(k)
        if k == 1:  # the last one the caller can take: let the worker finish job 0
            release.set()

    with ThreadPoolExecutor(1, thread_name_prefix='worker') as pool:
        jobs = [(pool.submit(job, k), partial(taken_back, k)) for k in range(5)]
        assert started.wait(10)
        finish(jobs)
    caller = threading.current_thread().name
    assert sorted(k for k, _ in ran) == [0, 1, 2, 3, 4]
    assert ran[:4] == [(4, caller), (3, caller), (2, caller), (1, caller)]
    assert ran[4][0] == 0 and ran[4][1].startswith('worker')


def test_put_writes_columns_in_row_major_order_and_refuses_a_copy():
    from grasp_stiffness_ros.core.batch import _put
    out = np.zeros((4, 2, 3, 3))
    columns = [np.arange(4) * 10 + k for k in range(9)]
    _put(out[:, 1], columns)        # a strided view, as r.frame_grasp[rows, j]
    np.testing.assert_array_equal(out[:, 1], np.stack(columns, axis=-1).reshape(4, 3, 3))
    assert not out[:, 0].any()
    with pytest.raises(ValueError):
        _put(out[:, 1].transpose(0, 2, 1), columns)  # would flatten to a copy


def test_in_blocks_covers_every_row_once():
    from grasp_stiffness_ros.core.eigen_worker import in_blocks
    hits = np.zeros(10, int)

    def job(rows):
        hits[rows] += 1
    in_blocks(10, job, size=3)
    np.testing.assert_array_equal(hits, 1)
