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
The simulator: determinism, bundled bags, bag format and the physics of the ground truth.

The physics checks read noise-free bags back (what a consumer sees), so they also test the
message layout: equilibrium of the object, contact points on the fingertip ellipsoids, the
contact sign f . n < 0 and the pure-torsion moment about the true contact.
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import math
from pathlib import Path

from grasp_stiffness_ros import sim
from grasp_stiffness_ros.core.conventions import ALERT_KINDS
from grasp_stiffness_ros.sim import scenarios as scn
import numpy as np
import pytest
import yaml

rosbags_hl = pytest.importorskip('rosbags.highlevel')
typesys = pytest.importorskip('rosbags.typesys')
mcap_reader = pytest.importorskip('mcap.reader')
mcap_records = pytest.importorskip('mcap.records')
mcap_stream = pytest.importorskip('mcap.stream_reader')
mcap_ros2_decoder = pytest.importorskip('mcap_ros2.decoder')

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / 'bags'
NAMES = scn.SCENARIO_NAMES
MAX_BAG_BYTES = 2_000_000


def _make_bags_module():
    spec = importlib.util.spec_from_file_location('make_bags', ROOT / 'scripts' / 'make_bags.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SEEDS = _make_bags_module().SEEDS


def _typestore():
    return typesys.get_typestore(typesys.Stores.ROS2_JAZZY)


def _raw_messages(bag: Path) -> list[tuple[str, str, int, bytes]]:
    with rosbags_hl.AnyReader([bag], default_typestore=_typestore()) as reader:
        return [(c.topic, c.msgtype, t, bytes(raw)) for c, t, raw in reader.messages()]


def _flatten(msg) -> tuple:
    if dataclasses.is_dataclass(msg):
        out: tuple = ()
        for f in dataclasses.fields(msg):
            if f.name != '__msgtype__':
                out += _flatten(getattr(msg, f.name))
        return out
    return (msg,)


def _same_values(a: tuple, b: tuple) -> bool:
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if isinstance(x, float) or isinstance(y, float):
            if not np.isclose(x, y, rtol=1e-12, atol=1e-12, equal_nan=True):
                return False
        elif x != y:
            return False
    return True


def _leaves(doc) -> tuple:
    """List a YAML document's keys and scalar values, depth first in file order."""
    if isinstance(doc, dict):
        return sum(((k,) + _leaves(v) for k, v in doc.items()), ())
    if isinstance(doc, list):
        return (len(doc),) + sum((_leaves(v) for v in doc), ())
    return (doc,)


def _comments(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.lstrip().startswith('#')]


def _wrench_key(rec: sim.Recording) -> list[tuple]:
    return [(w.finger, w.tick, w.stamp_ns, w.log_ns, w.frame_id, repr(w.wrench), w.regular)
            for w in rec.wrenches]


# ---------------------------------------------------------------------------------------------
# determinism


def test_same_seed_same_messages():
    a = sim.record('corrupt_input', seed=7)
    b = sim.record('corrupt_input', seed=7)
    assert _wrench_key(a) == _wrench_key(b)
    assert a.events == b.events
    np.testing.assert_array_equal(a.bias, b.bias)


def test_different_seed_different_noise_and_stamps():
    a = sim.record('three_finger_hold', seed=1)
    b = sim.record('three_finger_hold', seed=2)
    wa = np.array([w.wrench for w in a.wrenches])
    wb = np.array([w.wrench for w in b.wrenches])
    assert np.mean(wa != wb) > 0.5
    assert [w.stamp_ns for w in a.wrenches] != [w.stamp_ns for w in b.wrenches]
    assert not np.allclose(a.bias, b.bias)


def test_noise_flag_keeps_stamps():
    noisy = sim.record('sensor_dropout', seed=3, noise=True)
    exact = sim.record('sensor_dropout', seed=3, noise=False)
    assert [(w.stamp_ns, w.log_ns) for w in noisy.wrenches] == \
        [(w.stamp_ns, w.log_ns) for w in exact.wrenches]
    assert not exact.bias.any()


def test_same_seed_same_bytes(tmp_path):
    a = sim.simulate('two_finger_pinch', tmp_path / 'a' / 'pinch', seed=3)
    b = sim.simulate('two_finger_pinch', tmp_path / 'b' / 'pinch', seed=3)
    for name in ('pinch.mcap', 'metadata.yaml', sim.PARAMS_FILE):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


# ---------------------------------------------------------------------------------------------
# bundled bags


@pytest.mark.parametrize('name', NAMES)
def test_bundled_bag_is_up_to_date(name, tmp_path):
    bundled = BAGS / name
    assert bundled.is_dir(), f'missing {bundled}: run scripts/make_bags.py'
    fresh = sim.simulate(name, tmp_path / name, seed=SEEDS[name])
    old, new = _raw_messages(bundled), _raw_messages(fresh)
    assert len(old) == len(new), f'{name}: regenerate with scripts/make_bags.py'
    ts = _typestore()
    for (t_old, m_old, log_old, raw_old), (t_new, m_new, log_new, raw_new) in zip(old, new):
        assert (t_old, m_old, log_old) == (t_new, m_new, log_new)
        if raw_old != raw_new:      # tolerate last-ulp platform differences only
            a = _flatten(ts.deserialize_cdr(raw_old, m_old))
            b = _flatten(ts.deserialize_cdr(raw_new, m_new))
            assert _same_values(a, b), f'{name} {t_old} @ {log_old}: {a} != {b}'
    old_params, new_params = ((d / sim.PARAMS_FILE).read_text() for d in (bundled, fresh))
    assert _comments(old_params) == _comments(new_params)
    assert _same_values(_leaves(yaml.safe_load(old_params)), _leaves(yaml.safe_load(new_params)))


@pytest.mark.parametrize('name', NAMES)
def test_bundled_bag_format(name):
    bag = BAGS / name
    mcap_file = bag / f'{name}.mcap'
    assert sum(f.stat().st_size for f in bag.iterdir()) < MAX_BAG_BYTES
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9
    assert meta['storage_identifier'] == 'mcap'
    assert meta['compression_format'] == '' and meta['compression_mode'] == ''
    assert meta['relative_file_paths'] == [mcap_file.name]
    sc = scn.get_scenario(name)
    types = sim.topic_types(sc)
    seen = {}
    for entry in meta['topics_with_message_count']:
        topic = entry['topic_metadata']
        seen[topic['name']] = topic['type']
        (qos,) = topic['offered_qos_profiles']
        assert (qos['reliability'], qos['history'], qos['depth'], qos['durability']) == \
            ('reliable', 'keep_last', 10, 'volatile')
    assert seen == types
    # the mcap library (and mcap_ros2) reads it on its own
    with mcap_file.open('rb') as f:   # the CRCs verify (test/test_crcs.py checks them apart)
        chunks = [r for r in mcap_stream.StreamReader(f, emit_chunks=True,
                                                      validate_crcs=True).records
                  if isinstance(r, mcap_records.Chunk)]
    assert chunks and all(c.compression == 'zstd' for c in chunks)
    assert all(c.uncompressed_crc != 0 for c in chunks)
    assert all(len(c.data) < c.uncompressed_size for c in chunks)
    with mcap_file.open('rb') as f:
        reader = mcap_reader.make_reader(
            f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary.statistics.message_count == meta['message_count']
        assert all(ci.compression == 'zstd' for ci in summary.chunk_indexes)
        first = sc.fingers[0]
        topics = [sim.wrench_topic(first.name), sim.EVENTS_TOPIC, sim.EXTERNAL_TOPIC,
                  sim.contact_topic(first.name), sim.normal_force_topic(first.name)]
        counts = dict.fromkeys(topics, 0)
        for _, channel, _, decoded in reader.iter_decoded_messages(topics=topics):
            counts[channel.topic] += 1
            if channel.topic == sim.EVENTS_TOPIC:
                json.loads(decoded.data)
            elif channel.topic == sim.EXTERNAL_TOPIC:
                assert decoded.header.frame_id == sc.grasp_frame
            elif channel.topic == sim.normal_force_topic(first.name):
                assert decoded.data >= 0.0
            else:
                assert decoded.header.frame_id in (first.frame_id, 'base_link')
    assert counts[sim.EXTERNAL_TOPIC] == sc.n_ticks
    assert counts[sim.contact_topic(first.name)] == counts[sim.normal_force_topic(first.name)]
    assert counts[sim.wrench_topic(first.name)] >= counts[sim.contact_topic(first.name)] > 1000


@pytest.mark.parametrize('name', NAMES)
def test_params_file(name):
    bag = BAGS / name
    assert sorted(p.name for p in bag.glob('*.yaml'))[0] == sim.PARAMS_FILE
    doc = yaml.safe_load((bag / sim.PARAMS_FILE).read_text())
    params = doc['/**']['ros__parameters']
    sc = scn.get_scenario(name)
    assert params['fingers'] == list(sc.finger_names)
    assert params['object']['material'] == sc.object_material
    assert params['min_contact_force'] == 0.2 and params['stale_timeout'] == 0.1
    assert params['sync_slop'] == 0.0005 and params['friction_coefficient'] == 0.8
    assert params['stability_threshold'] == sc.stability_threshold
    fields = {'wrench_topic', 'frame_id', 'wrench_sign', 'sensor_position',
              'sensor_orientation', 'fingertip_center', 'fingertip_radii',
              'fingertip_material', 'object_radius'}
    for f in sc.fingers:
        block = params['contacts'][f.name]
        assert set(block) == fields
        assert block['wrench_topic'] == sim.wrench_topic(f.name).lstrip('/')  # relative
        # The poses come from trigonometry: equal up to the last bits a CPU may change.
        assert _same_values(tuple(block['sensor_position']), f.sensor_position)
        assert _same_values(tuple(block['sensor_orientation']), f.sensor_orientation)
        assert math.isclose(np.linalg.norm(block['sensor_orientation']), 1.0, rel_tol=1e-12)
        assert block['wrench_sign'] == f.wrench_sign


@pytest.mark.parametrize('name', NAMES)
def test_expected_events(name):
    bag = BAGS / name
    sc = scn.get_scenario(name)
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    start = meta['starting_time']['nanoseconds_since_epoch']
    end = start + meta['duration']['nanoseconds']
    with rosbags_hl.AnyReader([bag], default_typestore=_typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == sim.EVENTS_TOPIC]
        events = [json.loads(reader.deserialize(raw, c.msgtype).data)
                  for c, _, raw in reader.messages(connections=conns)]
    assert events
    for ev in events:
        assert set(ev) == {'kind', 'finger', 'start_ns', 'end_ns', 'note', 'reason'}
        assert ev['kind'] in ALERT_KINDS
        assert ev['finger'] in (*sc.finger_names, '')
        assert isinstance(ev['start_ns'], int) and start <= ev['start_ns'] <= end
        assert ev['end_ns'] is None or ev['start_ns'] <= ev['end_ns'] <= end
        assert ev['reason'] in ('', 'bad_input', 'wrong_frame', 'out_of_order')

    def windows(kind, finger=None):
        return [((e['start_ns'] - start) / 1e9,
                 None if e['end_ns'] is None else (e['end_ns'] - start) / 1e9)
                for e in events if e['kind'] == kind and (finger is None or e['finger'] == finger)]

    assert windows('unstable')[0][0] == 0.0     # no contact at the start of every bag
    assert not windows('sign_inverted')
    # hertz_validity is a caveat, not an alert, unless the scenario makes it one
    # (hertz_validity_alert, off in every bundled bag): never an expected event.
    assert not sc.hertz_validity_alert and not windows('hertz_validity')
    if name == 'three_finger_hold':
        assert not windows('slip_risk') and not windows('contact_lost')
    elif name == 'slip_onset':
        ((t0, t1),) = windows('slip_risk')
        assert [e['finger'] for e in events if e['kind'] == 'slip_risk'] == ['f1']
        assert 2.5 < t0 < 2.7 and 3.0 < t1 < 3.2
    elif name == 'contact_loss':
        assert windows('contact_lost') == windows('contact_lost', 'f3')
        ((t0, t1),) = windows('contact_lost')
        assert 1.85 < t0 < 1.9 and t1 is None
        assert windows('unstable')[-1][1] is None
    elif name == 'sensor_dropout':
        ((t0, t1),) = windows('stale', 'f2')
        assert abs(t0 - 1.6) < 0.002 and abs(t1 - 1.8) < 0.001
    elif name == 'corrupt_input':
        bad = [e for e in events if e['kind'] == 'bad_input']
        assert [(e['finger'], e['reason']) for e in bad] == [
            ('f1', 'bad_input'), ('f2', 'bad_input'), ('f3', 'bad_input'),
            ('f1', 'out_of_order'), ('f2', 'out_of_order'), ('f3', 'wrong_frame'),
            ('f1', 'bad_input'), ('f2', 'bad_input')]
    elif name == 'two_finger_pinch':
        assert not windows('slip_risk') and not windows('hertz_validity')


# ---------------------------------------------------------------------------------------------
# physics, read back from noise-free bags


@dataclasses.dataclass
class _FingerData:
    stamps: np.ndarray          # (N,) clean regular wrench messages (finite, right frame, unique)
    wrench: np.ndarray          # (N, 6) as published
    truth_stamps: np.ndarray    # (M,) ground-truth samples
    contact: np.ndarray         # (M, 3) sensor frame, NaN when P == 0
    normal_force: np.ndarray    # (M,)
    torsion: np.ndarray         # (M,)


def _stamp(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _vec6(w) -> list[float]:
    return [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]


def _read_exact_bag(bag: Path, sc: sim.Scenario):
    ts = _typestore()
    params = yaml.safe_load((bag / sim.PARAMS_FILE).read_text())['/**']['ros__parameters']
    by_topic: dict[str, list] = {}
    for topic, mtype, _, raw in _raw_messages(bag):
        by_topic.setdefault(topic, []).append(ts.deserialize_cdr(raw, mtype))
    fingers = {}
    for f in sc.fingers:
        msgs = by_topic[sim.wrench_topic(f.name)]
        stamps = np.array([_stamp(m.header) for m in msgs], dtype=np.int64)
        wrench = np.array([_vec6(m.wrench) for m in msgs])
        frame_ok = np.array([m.header.frame_id == f.frame_id for m in msgs])
        finite = np.all(np.isfinite(wrench), axis=1)
        ok = frame_ok & finite
        ok[finite] &= np.abs(wrench[finite]).max(axis=1) < 1e3
        _, first = np.unique(stamps, return_index=True)
        unique = np.zeros(len(msgs), dtype=bool)
        unique[first] = True
        ok &= unique
        contacts = by_topic[sim.contact_topic(f.name)]
        assert all(c.header.frame_id == f.frame_id for c in contacts)
        fingers[f.name] = _FingerData(
            stamps=stamps[ok], wrench=wrench[ok],
            truth_stamps=np.array([_stamp(c.header) for c in contacts], dtype=np.int64),
            contact=np.array([[c.point.x, c.point.y, c.point.z] for c in contacts]),
            normal_force=np.array([m.data for m in by_topic[sim.normal_force_topic(f.name)]]),
            torsion=np.array([m.data for m in by_topic[sim.torsion_topic(f.name)]]))
    ext = by_topic[sim.EXTERNAL_TOPIC]
    external = (np.array([_stamp(m.header) for m in ext], dtype=np.int64),
                np.array([_vec6(m.wrench) for m in ext]))
    return params, fingers, external


@pytest.fixture(scope='module')
def exact_bags(tmp_path_factory):
    root = tmp_path_factory.mktemp('exact')
    out = {}
    for name in NAMES:
        sc = scn.get_scenario(name)
        bag = sim.simulate(name, root / name, seed=SEEDS[name], noise=False)
        out[name] = (sc, *_read_exact_bag(bag, sc))
    return out


def _pose(block):
    rot = sim.rotation_from_quaternion(block['sensor_orientation'])
    return rot, np.asarray(block['sensor_position'], dtype=float)


@pytest.mark.parametrize('name', NAMES)
def test_equilibrium(exact_bags, name):
    sc, params, fingers, (ext_stamps, ext_wrench) = exact_bags[name]
    n_t = sc.n_ticks
    assert np.array_equal(ext_stamps, sc.start_time_ns + np.arange(n_t) * 1_000_000)
    total = np.zeros((n_t, 6))
    count = np.zeros(n_t, dtype=int)
    for fname, data in fingers.items():
        block = params['contacts'][fname]
        rot, pos = _pose(block)
        w = block['wrench_sign'] * data.wrench           # object-on-fingertip, sensor frame
        f_g = w[:, :3] @ rot.T
        m_g = w[:, 3:] @ rot.T + np.cross(pos, f_g)
        tick = (data.stamps - sc.start_time_ns) // 1_000_000
        np.add.at(total, tick, np.c_[f_g, m_g])
        np.add.at(count, tick, 1)
    complete = count == len(fingers)
    assert complete.sum() > 0.85 * n_t
    # sum of the finger-on-object wrenches (-total) plus the external load is zero
    np.testing.assert_allclose(-total[complete] + ext_wrench[complete], 0.0, atol=1e-9)


@pytest.mark.parametrize('name', NAMES)
def test_contact_geometry_and_torsion(exact_bags, name):
    sc, params, fingers, _ = exact_bags[name]
    for fname, data in fingers.items():
        block = params['contacts'][fname]
        rot, pos = _pose(block)
        center = np.asarray(block['fingertip_center'])
        radii = np.asarray(block['fingertip_radii'])
        free = data.normal_force == 0.0
        assert np.all(np.isnan(data.contact[free])) and np.all(data.torsion[free] == 0.0)
        assert np.all(data.normal_force >= 0.0) and (~free).sum() > 0.5 * sc.n_ticks
        c, p, tau = data.contact[~free], data.normal_force[~free], data.torsion[~free]
        # on the ellipsoid, and on the object surface in the grasp frame
        np.testing.assert_allclose(np.sum(((c - center) / radii) ** 2, axis=1), 1.0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(pos + c @ rot.T, axis=1),
                                   block['object_radius'], atol=1e-12)
        # pair with the clean wrench of the same stamp
        stamps = data.truth_stamps[~free]
        where = np.searchsorted(data.stamps, stamps)
        where = np.minimum(where, len(data.stamps) - 1)
        paired = data.stamps[where] == stamps
        assert paired.mean() > 0.99
        w = block['wrench_sign'] * data.wrench[where[paired]]
        c, p, tau = c[paired], p[paired], tau[paired]
        f, m = w[:, :3], w[:, 3:]
        n = (c - center) / radii ** 2
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        f_n = np.sum(f * n, axis=1)
        assert np.all(f_n < 0.0)
        np.testing.assert_allclose(-f_n, p, atol=1e-9)
        np.testing.assert_allclose(m - np.cross(c, f) - tau[:, None] * n, 0.0, atol=1e-12)


def test_stamps_within_sync_slop():
    rec = sim.record('three_finger_hold', seed=1)
    stamps = {}
    for w in rec.wrenches:
        stamps.setdefault(w.tick, []).append(w.stamp_ns)
    spread = max(max(s) - min(s) for s in stamps.values())
    assert spread < rec.truth.scenario.sync_slop * 1e9
    for w in rec.wrenches:
        assert 0 < w.log_ns - w.stamp_ns < 1_000_000


# ---------------------------------------------------------------------------------------------
# ground truth in memory


def test_torsion_sign_convention():
    truth = sim.ground_truth(scn.get_scenario('three_finger_hold'))
    assert np.abs(truth.torsion).max() > 1e-4      # the pulse makes torsion
    # the finger's moment on the object about the outward normal z is -torsion
    moment = truth.external_wrench[:, 3:].copy()
    for i, geo in enumerate(truth.geometry):
        moment += np.cross(geo.contact_grasp, truth.force_on_object[i])
        moment -= truth.torsion[i][:, None] * geo.normal_grasp
    np.testing.assert_allclose(moment, 0.0, atol=1e-12)
    # and in the sensor frame, m - c x f = torsion n_s
    for i, geo in enumerate(truth.geometry):
        w = truth.sensor_wrench[i]
        spin = w[:, 3:] - np.cross(geo.contact_sensor, w[:, :3])
        np.testing.assert_allclose(spin, truth.torsion[i][:, None] * geo.normal_sensor,
                                   atol=1e-13)


def test_index_matches_contact_mechanics_4_6():
    truth = sim.ground_truth(scn.get_scenario('three_finger_hold'))
    k = int(np.argmin(np.abs(truth.normal_force[0, :1700] - 5.0)))
    assert np.allclose(truth.normal_force[:, k], 5.0)
    assert truth.index[k] == pytest.approx(13849, rel=1e-3)     # docs/contact_mechanics.md §4.6


def test_contacts_are_off_the_apex():
    for name in ('three_finger_hold', 'two_finger_pinch'):
        truth = sim.ground_truth(scn.get_scenario(name))
        for geo in truth.geometry:
            assert geo.normal_sensor[2] < 0.999     # not along the sensor z axis


def test_noise_model():
    noisy = sim.record('three_finger_hold', seed=1)
    exact = sim.record('three_finger_hold', seed=1, noise=False)
    a = np.array([w.wrench for w in noisy.wrenches]).reshape(3, -1, 6)
    b = np.array([w.wrench for w in exact.wrenches]).reshape(3, -1, 6)
    err = a - b
    np.testing.assert_allclose(err.mean(axis=1), noisy.bias, atol=3e-4)
    std = err.std(axis=1)
    assert np.all((std[:, :3] > 0.003) & (std[:, :3] < 0.006))
    assert np.all((std[:, 3:] > 0.015e-3) & (std[:, 3:] < 0.03e-3))
    assert np.all(np.abs(noisy.bias[:, :3]) < 0.15) and np.all(np.abs(noisy.bias[:, 3:]) < 5e-4)
    steps = a / np.r_[[sim.FORCE_RESOLUTION] * 3, [sim.TORQUE_RESOLUTION] * 3]
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)


def test_material_values_match_library():
    materials = pytest.importorskip('grasp_stiffness_ros.core.materials')
    for name in ('rubber', 'polyethylene', 'aluminium'):
        lib = materials.get_material(name)
        own = sim.material_properties(name)
        assert (lib.youngs_modulus, lib.poisson_ratio, lib.shear_modulus) == \
            (own.youngs_modulus, own.poisson_ratio, own.shear_modulus)
    rubber, own, lib = (sim.material_properties('rubber'), sim.material_properties('pla'),
                        materials.get_material('pla'))

    def e_star(obj_e, obj_nu):
        return 1 / ((1 - rubber.poisson_ratio ** 2) / rubber.youngs_modulus
                    + (1 - obj_nu ** 2) / obj_e)

    assert e_star(lib.youngs_modulus, lib.poisson_ratio) == pytest.approx(
        e_star(own.youngs_modulus, own.poisson_ratio), rel=1e-3)


# ---------------------------------------------------------------------------------------------
# CLI glue


def test_cli(tmp_path, capsys):
    parser = sim.add_simulate_arguments(argparse.ArgumentParser())
    out = tmp_path / 'pinch'
    args = parser.parse_args(['two_finger_pinch', '--out', str(out), '--seed', '2', '--no-noise'])
    assert sim.run_simulate(args) == 0
    assert (out / 'pinch.mcap').is_file() and (out / sim.PARAMS_FILE).is_file()
    assert sim.run_simulate(args) == 2
    assert 'exists' in capsys.readouterr().err
    args = parser.parse_args(['two_finger_pinch', '--out', str(out), '--force'])
    assert sim.run_simulate(args) == 0
    with pytest.raises(SystemExit):
        parser.parse_args(['no_such_scenario', '--out', str(out)])
    with pytest.raises(KeyError, match='known'):
        scn.get_scenario('no_such_scenario')


def test_hertz_validity_is_an_expected_event_only_as_an_alert():
    from grasp_stiffness_ros.sim.expected import expected_events
    from grasp_stiffness_ros.sim.ground_truth import ground_truth
    sc = scn.get_scenario('three_finger_hold')
    for alert in (False, True):
        truth = ground_truth(dataclasses.replace(sc, hertz_validity_alert=alert))
        stamps = {f.name: truth.tick_ns for f in sc.fingers}
        kept = {f.name: np.ones(len(truth.tick_ns), bool) for f in sc.fingers}
        events = [e for e in expected_events(truth, stamps, kept)
                  if e['kind'] == 'hertz_validity']
        if not alert:
            assert not events
            continue
        # a / R1 = 0.26 at 10 N on the rubber tips: the caveat from ~0.87 s to the end
        assert sorted(e['finger'] for e in events) == ['f1', 'f2', 'f3']
        for e in events:
            assert 0.85 < (e['start_ns'] - truth.tick_ns[0]) / 1e9 < 0.88 and e['end_ns'] is None


def test_simulator_limit_surface_agrees_with_the_core():
    # Two independent computations of the Hertzian limit surface: the simulator's 2-D midpoint
    # quadrature and the core's ray integrals (docs/contact_mechanics.md §1.9).
    from grasp_stiffness_ros.core import limit_surface
    from grasp_stiffness_ros.sim.mechanics import limit_surface_use
    theta = np.linspace(0.0, 0.5 * math.pi, 401)
    u_f, u_m = 0.9 * np.cos(theta), 0.9 * np.sin(theta)
    sim_use = limit_surface_use(u_f, u_m)
    core_use = limit_surface.friction_use_many(u_f, u_m)
    np.testing.assert_allclose(sim_use, core_use, rtol=1e-3)
    assert sim_use[0] == pytest.approx(0.9, rel=1e-12)      # pure sliding: u_f
    assert sim_use[-1] == pytest.approx(0.9, rel=1e-12)     # pure spin: u_m
    assert limit_surface_use(np.zeros(1), np.zeros(1))[0] == 0.0
