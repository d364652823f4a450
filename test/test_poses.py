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
Live fingertip poses in the core: the history rule, the gate, and both pipeline paths.

The independent references: scipy's quaternion -> matrix; a brute-force "latest at or before"
search; and, for the pipeline, a configuration that holds the same pose as its parameter pose
(the long-tested fixed-pose path).
"""
from __future__ import annotations

from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.pipeline import GraspPipeline
from grasp_stiffness_ros.core.poses import (
    check_pose, pose_from_quaternion, PoseHistory, recorded_poses, sample_pose_index)
import numpy as np
from pose_scenario import (
    alert_runs, config, DT_NS, feed_live, feed_offline, feed_windowed, fixed_pose_parameters,
    GRASP_FRAME, messages, pose_at, POSE_EVERY, T0_NS, wrench_at)
import pytest
from scipy.spatial.transform import Rotation

N = 600


# ------------------------------------------------------------------ the pieces
def test_pose_rows_are_scipys_rotation_matrix():
    rng = np.random.default_rng(3)
    for q in Rotation.random(20, random_state=4).as_quat():
        p = rng.normal(size=3)
        v = pose_from_quaternion(tuple(p), tuple(q))
        np.testing.assert_allclose(np.reshape(v[:9], (3, 3)),
                                   Rotation.from_quat(q).as_matrix(), atol=1e-15)
        assert v[9:] == tuple(p)


def test_gate_checks_frame_finite_values_and_unit_quaternion():
    q = (0.0, 0.0, 0.0, 1.0)
    assert check_pose('other', 'object', (0, 0, 0), q, 1e-3) == ('wrong_frame', None)
    assert check_pose('', 'object', (0, 0, 0), q, 1e-3) == ('wrong_frame', None)
    assert check_pose('object', 'object', (np.nan, 0, 0), q, 1e-3)[0] == 'bad_input'
    assert check_pose('object', 'object', (0, 0, 0), (0, 0, 0, 1.01), 1e-3)[0] == 'bad_input'
    assert check_pose('object', 'object', (0, 0, 0), (0, 0, 0, 0), 1e-3)[0] == 'bad_input'
    # within tolerance: normalised (R exactly the identity for (0, 0, 0, 1 + 5e-4))
    reason, pose = check_pose('object', 'object', (1, 2, 3), (0, 0, 0, 1.0005), 1e-3)
    assert reason is None and pose == (1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 2, 3)


def _brute(stamps, t):
    """Index of the latest stamp <= t (last of equals), -1 when none."""
    best = -1
    for k, s in enumerate(stamps):
        if s <= t and (best < 0 or s >= stamps[best]):
            best = k
    return best


def test_history_gives_the_latest_pose_at_or_before_a_stamp_whatever_the_arrival_order():
    rng = np.random.default_rng(7)
    stamps = rng.choice(np.arange(0, 200, 3), size=40, replace=False).tolist()
    stamps += stamps[:5]  # repeated stamps: the last received wins
    history = PoseHistory()
    for k, s in enumerate(stamps):
        history.add(s, (float(k),) * 12)
    for t in range(-5, 210):
        pose, at = history.lookup(t)
        b = _brute(stamps, t)
        if b < 0:
            assert pose is None and at is None
        else:
            assert at == stamps[b]
            # the last message received with that stamp
            last = max(k for k, s in enumerate(stamps) if s == stamps[b])
            assert pose[0] == float(last)


def test_history_prune_keeps_what_later_samples_need_and_the_capacity_bounds_it():
    history = PoseHistory(capacity=5)
    for s in (10, 20, 30, 40):
        history.add(s, (float(s),) * 12)
    history.prune(25)  # later samples have stamps > 25: 20 is the oldest they can use
    assert history.stamps == [20, 30, 40]
    assert history.lookup(26)[1] == 20 and history.lookup(35)[1] == 30
    for s in (50, 60, 70, 80):
        history.add(s, (float(s),) * 12)
    assert history.stamps == [40, 50, 60, 70, 80]  # the oldest went first
    history.add(45, (45.0,) * 12)  # late, inserted in order
    assert history.stamps == [45, 50, 60, 70, 80]


def test_offline_lookup_equals_brute_force_and_flags_age():
    stamps = np.array([5, 9, 2, 9, 30], np.int64)
    rec = recorded_poses(stamps, np.ones(5, bool), np.arange(15.0).reshape(5, 3),
                         np.tile([0.0, 0.0, 0.0, 1.0], (5, 1)), 1e-3)
    assert rec.stamps.tolist() == [2, 5, 9, 30]
    assert rec.poses[2, 9] == 9.0  # the second message stamped 9 (position [9, 10, 11])
    t = np.arange(0, 45)
    index, stale = sample_pose_index(rec.stamps, t, 10)
    for ti, k, s in zip(t.tolist(), index.tolist(), stale.tolist()):
        b = _brute(rec.stamps.tolist(), ti)
        assert k == b
        assert s == (b < 0 or ti - rec.stamps[b] > 10)


# ------------------------------------------------------------------ the pipeline paths
def test_per_sample_poses_equal_the_same_poses_given_as_parameters():
    cfg = config()
    pipe = GraspPipeline(cfg)
    for i in (0, 150, 420, 999):
        pq = [pose_at(cfg, j, i) for j in range(2)]
        poses = [pose_from_quaternion(p, q) for p, q in pq]
        w = [wrench_at(cfg, j, i) for j in range(2)]
        state = pipe.update(T0_NS + i * DT_NS, w, poses=poses, pose_stale=[False, False])
        ref = GraspPipeline(config_from_parameters(fixed_pose_parameters(cfg, pq))).update(
            T0_NS + i * DT_NS, w)
        np.testing.assert_allclose(state.stiffness, ref.stiffness, rtol=1e-12,
                                   atol=1e-12 * np.abs(ref.stiffness).max())
        assert state.index == pytest.approx(ref.index, rel=1e-12)
        for a, b in zip(state.fingers, ref.fingers):
            np.testing.assert_allclose(a.point_grasp, b.point_grasp, atol=1e-15)


def test_moving_poses_change_the_index_and_live_equals_offline():
    cfg = config()
    msgs = messages(cfg, N)
    live = feed_live(MonitorCore(cfg), msgs)
    offline = feed_offline(MonitorCore(cfg), msgs)
    index = np.array([s.index for s in live])
    assert len(live) == len(offline.index) == N
    np.testing.assert_allclose(index, offline.index, rtol=1e-12)
    np.testing.assert_allclose(np.array([s.stiffness for s in live]), offline.stiffness,
                               rtol=1e-12, atol=1e-9)
    assert [s.alerts for s in live] == offline.alerts
    assert not any(k == 'pose_stale' for a in offline.alerts for k, _ in a)
    # each sample used the pose of its own pose period (stamp k * 10 ms <= its stamp)
    pipe = GraspPipeline(cfg)
    for i in range(0, N, 37):
        poses = [pose_from_quaternion(*pose_at(cfg, j, (i // POSE_EVERY) * POSE_EVERY))
                 for j in range(2)]
        ref = pipe.update(T0_NS + i * DT_NS, [wrench_at(cfg, j, i) for j in range(2)],
                          poses=poses)
        assert index[i] == pytest.approx(ref.index, rel=1e-12)
    # and the poses matter: the fixed (parameter) poses give another index
    fixed = GraspPipeline(cfg).update(T0_NS + (N - 1) * DT_NS,
                                      [wrench_at(cfg, j, N - 1) for j in range(2)])
    assert abs(fixed.index - index[-1]) > 0.05 * index[-1]


def test_pose_stale_when_the_stream_stops_and_clears_when_it_resumes():
    cfg = config(alert_clear_samples=5)
    # pose periods 10..29 (100 ms .. 290 ms) not published; pose 9 at 90 ms is the last known
    msgs = messages(cfg, N, pose_gaps=((10, 30),))
    live = feed_live(MonitorCore(cfg), msgs)
    offline = feed_offline(MonitorCore(cfg), msgs)
    assert [s.alerts for s in live] == offline.alerts
    for finger in ('left', 'right'):
        runs = alert_runs(offline.alerts, 'pose_stale', finger)
        # raised at the first sample more than pose_timeout (100 ms) after 90 ms: 191 ms;
        # released from the sample of the next pose (300 ms) on, cleared at the 5th (304)
        assert runs == [(191, 303)], runs
    # while stale the samples use the last known pose (period 9)
    i = 250
    pipe = GraspPipeline(cfg)
    poses = [pose_from_quaternion(*pose_at(cfg, j, 90)) for j in range(2)]
    ref = pipe.update(0, [wrench_at(cfg, j, i) for j in range(2)], poses=poses)
    assert offline.index[i] == pytest.approx(ref.index, rel=1e-12)
    assert live[i].level >= 1


def test_no_pose_yet_raises_pose_stale_and_uses_the_parameter_pose():
    cfg = config(alert_clear_samples=3)
    first = T0_NS + 30 * DT_NS  # the first pose published
    msgs = [m for m in messages(cfg, 100, ahead=0) if not (m[0] == 'pose' and m[2] < first)]
    live = feed_live(MonitorCore(cfg), msgs)
    offline = feed_offline(MonitorCore(cfg), msgs)
    assert [s.alerts for s in live] == offline.alerts
    assert alert_runs(offline.alerts, 'pose_stale', 'left') == [(0, 31)]
    ref = GraspPipeline(cfg).update(0, [wrench_at(cfg, j, 5) for j in range(2)])
    assert offline.index[5] == pytest.approx(ref.index, rel=1e-12)
    assert live[5].index == pytest.approx(ref.index, rel=1e-12)


def test_rejected_poses_are_counted_not_applied_and_raise_bad_input():
    cfg = config(alert_clear_samples=3)
    bad = {20: ('world', pose_at(cfg, 0, 200)[1]),  # wrong frame
           30: (GRASP_FRAME, (0.0, 0.0, 0.0, 2.0))}  # not a unit quaternion
    msgs = messages(cfg, 400, bad_poses=bad)
    cores = MonitorCore(cfg), MonitorCore(cfg)
    live = feed_live(cores[0], msgs)
    offline = feed_offline(cores[1], msgs)
    for core in cores:
        assert core.finger_rejected[0]['wrong_frame'] == 1
        assert core.finger_rejected[0]['bad_input'] == 1
        assert core.finger_rejected[1]['wrong_frame'] == 0
    assert [s.alerts for s in live] == offline.alerts
    # bad_input raised at the first sample whose reference is newer than the rejected stamp
    runs = alert_runs(offline.alerts, 'bad_input', 'left')
    assert runs == [(201, 203), (301, 303)], runs
    # the rejected pose is not applied: samples 200..209 use the pose of period 19
    pipe = GraspPipeline(cfg)
    poses = [pose_from_quaternion(*pose_at(cfg, 0, 190)),
             pose_from_quaternion(*pose_at(cfg, 1, 200))]
    ref = pipe.update(0, [wrench_at(cfg, j, 205) for j in range(2)], poses=poses)
    assert offline.index[205] == pytest.approx(ref.index, rel=1e-12)
    assert live[205].index == pytest.approx(ref.index, rel=1e-12)


def test_rejected_poses_flag_the_same_sample_whole_or_window_by_window():
    # A recording's rejected poses are known from the start: each flags bad_input at one
    # sample, the first newer than it, however the recording is cut into windows.
    cfg = config(alert_clear_samples=3)
    bad = {20: ('world', pose_at(cfg, 0, 200)[1]), 30: (GRASP_FRAME, (0.0, 0.0, 0.0, 2.0))}
    msgs = messages(cfg, 400, bad_poses=bad)
    whole = feed_offline(MonitorCore(cfg), msgs)
    for size in (100, 333, 1000):
        windowed = feed_windowed(MonitorCore(cfg), msgs, size)
        assert alert_runs(windowed.alerts, 'bad_input', 'left') == [(201, 203), (301, 303)]
        assert windowed.alerts == whole.alerts
        np.testing.assert_array_equal(windowed.index, whole.index)


def test_a_late_pose_serves_the_samples_of_its_stamp_evaluated_after_it_arrives():
    cfg = config()
    msgs = messages(cfg, 200, ahead=3)  # poses run three periods ahead of the wrenches
    live = feed_live(MonitorCore(cfg), msgs)
    offline = feed_offline(MonitorCore(cfg), msgs)
    np.testing.assert_allclose([s.index for s in live], offline.index, rtol=1e-12)
    # swap each pose pair's order in time: arrival order no longer follows stamps
    swapped = list(msgs)
    poses = [k for k, m in enumerate(swapped) if m[0] == 'pose']
    for a, b in zip(poses[0::4], poses[2::4]):
        swapped[a], swapped[b] = swapped[b], swapped[a]
    again = feed_live(MonitorCore(cfg), swapped)
    np.testing.assert_allclose([s.index for s in again], offline.index, rtol=1e-12)


def test_pose_timeout_is_reconfigurable_and_validated():
    cfg = config()
    assert cfg.pose_timeout == 0.1 and cfg.finger('left').pose_topic == '/left/pose'
    core = MonitorCore(cfg)
    core.reconfigure(cfg.with_changes({'pose_timeout': 0.5}))
    assert core._pose_timeout_ns == 500_000_000
    from grasp_stiffness_ros.core.errors import GraspConfigError
    with pytest.raises(GraspConfigError, match='pose_timeout'):
        cfg.with_changes({'pose_timeout': 0.0})
    with pytest.raises(GraspConfigError, match='contacts.left.pose_topic'):
        cfg.with_changes({'contacts.left.pose_topic': '/other'})  # read-only
    with pytest.raises(GraspConfigError, match='contacts.left.pose_topic'):
        config(**{'contacts.left.pose_topic': 'not a topic'})
    with pytest.raises(ValueError, match='no pose_topic'):
        MonitorCore(config(**{'contacts.left.pose_topic': ''})).on_pose(
            'left', 0, GRASP_FRAME, (0, 0, 0), (0, 0, 0, 1))
