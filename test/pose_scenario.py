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
A gripper closing while it holds: moving sensor poses and the wrenches they imply (ROS-free).

config/two_finger_parallel.yaml with ``pose_topic`` set on both fingers and the RMS contact
distance as characteristic length (so the index depends on where the contacts are). Over the
run each sensor origin moves 5 mm towards the object along the pinch axis and both sensor frames
turn about the grasp y axis by up to 0.2 rad; the poses are stamped every ``POSE_EVERY``
wrench periods (100 Hz against 1 kHz). Each finger's wrench is that of a contact at the pole of
its dome that faces the object (the same point of the sensor frame throughout), f = -P n + Q t,
m = c x f + tau n, with a normal force ramping from 2 N to 6 N.
"""
from __future__ import annotations

from pathlib import Path

from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.param_file import load_parameters
import numpy as np
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'two_finger_parallel.yaml'
T0_NS = 1_700_000_000 * 1_000_000_000
DT_NS = 1_000_000  # 1 kHz wrenches
POSE_EVERY = 10  # a pose every 10 wrench periods: 100 Hz
FINGERS = ('left', 'right')
POSE_TOPICS = ('/left/pose', '/right/pose')
GRASP_FRAME = 'object'


def parameters(**extra) -> dict[str, object]:
    """Give the flat parameters of the moving-gripper scenario."""
    values = load_parameters(CONFIG)
    values['characteristic_length'] = 0.0
    for f, topic in zip(FINGERS, POSE_TOPICS):
        values[f'contacts.{f}.pose_topic'] = topic
    values.update(extra)
    return values


def config(**extra):
    """Give the GraspConfig of :func:`parameters`."""
    return config_from_parameters(parameters(**extra))


def pose_at(cfg, j: int, i: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Give finger j's sensor (position, quaternion x y z w) in grasp_frame at wrench period i."""
    finger = cfg.contacts[j]
    s = min(max(i / 1000.0, 0.0), 1.0)
    closing = 0.005 * s
    p0 = np.asarray(finger.sensor_position, dtype=float)
    p = p0 - closing * np.sign(p0[1]) * np.array([0.0, 1.0, 0.0])
    turn = Rotation.from_rotvec([0.0, 0.2 * s, 0.0])
    q = turn * Rotation.from_quat(np.asarray(finger.sensor_orientation, dtype=float))
    return tuple(turn.apply(p).tolist()), tuple(q.as_quat().tolist())


def wrench_at(cfg, j: int, i: int) -> tuple[float, ...]:
    """Give finger j's sensor-frame wrench at wrench period i (the same contact point)."""
    finger = cfg.contacts[j]
    P = 2.0 + 4.0 * min(i / 1000.0, 1.0)
    n = np.asarray(finger.facing, dtype=float)
    c = np.asarray(finger.fingertip_center, dtype=float) + float(finger.fingertip_radii[2]) * n
    t = np.array([1.0, 0.0, 0.0]) - n * n[0]
    t /= np.linalg.norm(t)
    f = -P * n + 0.2 * P * t
    m = np.cross(c, f) + 0.00005 * P * n
    return tuple(float(v) for v in np.concatenate([f, m]))


def messages(cfg, n: int, pose_gaps: tuple[tuple[int, int], ...] = (), ahead: int = 1,
             bad_poses: dict[int, tuple[str, tuple]] | None = None):
    """
    Give the scenario's messages in publishing order.

    Rows ``('pose', j, stamp, frame, position, quaternion)`` and ``('wrench', j, stamp, w)``:
    before the wrenches of pose period k, the poses of period k + ``ahead`` are published (a
    pose stream running slightly ahead). ``pose_gaps``: half-open ranges of pose periods not
    published. ``bad_poses``: pose period -> (frame_id, quaternion) replacing that period's
    frame and orientation on finger 0 (a wrong frame or a non-unit quaternion).
    """
    bad_poses = bad_poses or {}
    out = []
    periods = (n + POSE_EVERY - 1) // POSE_EVERY

    def poses(k: int) -> None:
        if k >= periods + ahead or any(a <= k < b for a, b in pose_gaps):
            return
        for j in range(len(cfg.contacts)):
            p, q = pose_at(cfg, j, k * POSE_EVERY)
            frame = GRASP_FRAME
            if j == 0 and k in bad_poses:
                frame, q = bad_poses[k]
            out.append(('pose', j, T0_NS + k * POSE_EVERY * DT_NS, frame, p, q))

    for k in range(ahead + 1):
        poses(k)
    for i in range(n):
        if i % POSE_EVERY == 0 and i:
            poses(i // POSE_EVERY + ahead)
        for j in range(len(cfg.contacts)):
            out.append(('wrench', j, T0_NS + i * DT_NS, wrench_at(cfg, j, i)))
    return out


def feed_live(core, msgs):
    """Feed messages to a MonitorCore one by one (as the node); give the evaluated states."""
    states = []
    for m in msgs:
        if m[0] == 'pose':
            core.on_pose(m[1], m[2], m[3], m[4], m[5])
        else:
            states += core.on_wrench(m[1], m[2], '', m[3])
    return states + core.flush()


def feed_offline(core, msgs):
    """Run the offline path (ingest_recording, recorded poses, update_many) on messages."""
    F = len(core.names)
    wrench_rows = [[m for m in msgs if m[0] == 'wrench' and m[1] == j] for j in range(F)]
    order = [(m[1], sum(1 for x in msgs[:k] if x[0] == 'wrench' and x[1] == m[1]))
             for k, m in enumerate(msgs) if m[0] == 'wrench']
    stamps = [np.array([m[2] for m in rows], np.int64) for rows in wrench_rows]
    wrenches = [np.array([m[3] for m in rows], float).reshape(-1, 6) for rows in wrench_rows]
    frames = [np.ones(len(s), bool) for s in stamps]
    rec = core.ingest_recording(stamps, frames, wrenches, np.array([o[0] for o in order]),
                                np.array([o[1] for o in order]))
    for j in range(F):
        rows = [m for m in msgs if m[0] == 'pose' and m[1] == j]
        if core.pose_histories[j] is None:
            continue
        core.add_recorded_poses(
            j, np.array([m[2] for m in rows], np.int64),
            np.array([m[3] == core.config.grasp_frame for m in rows], bool),
            np.array([m[4] for m in rows], float).reshape(-1, 3),
            np.array([m[5] for m in rows], float).reshape(-1, 4))
    from grasp_stiffness_ros.core.state import GatheredWrenches
    samples = rec.samples
    return core.pipeline.update_many(
        samples.stamp_ns, GatheredWrenches(rec.corrected, samples.index), samples.stale,
        rec.rejected, poses=core.sample_poses(samples))


def feed_windowed(core, msgs, size: int):
    """Run :func:`feed_offline` window by window (``size`` wrench messages each), joined."""
    from grasp_stiffness_ros.core.batch import concatenate_results
    from grasp_stiffness_ros.core.state import GatheredWrenches
    F = len(core.names)
    for j in range(F):
        rows = [m for m in msgs if m[0] == 'pose' and m[1] == j]
        if core.pose_histories[j] is not None:
            core.add_recorded_poses(
                j, np.array([m[2] for m in rows], np.int64),
                np.array([m[3] == core.config.grasp_frame for m in rows], bool),
                np.array([m[4] for m in rows], float).reshape(-1, 3),
                np.array([m[5] for m in rows], float).reshape(-1, 4))
    wrench_msgs = [m for m in msgs if m[0] == 'wrench']

    def evaluate(rec):
        samples = rec.samples
        return core.pipeline.update_many(
            samples.stamp_ns, GatheredWrenches(rec.corrected, samples.index), samples.stale,
            rec.rejected, poses=core.sample_poses(samples))
    parts = []
    for lo in range(0, len(wrench_msgs), size):
        window = wrench_msgs[lo:lo + size]
        rows = [[m for m in window if m[1] == j] for j in range(F)]
        order, seen = [], [0] * F
        for m in window:
            order.append((m[1], seen[m[1]]))
            seen[m[1]] += 1
        stamps = [np.array([m[2] for m in r], np.int64) for r in rows]
        parts.append(evaluate(core.ingest_window(
            stamps, [np.ones(len(t), bool) for t in stamps],
            [np.array([m[3] for m in r], float).reshape(-1, 6) for r in rows],
            np.array([o[0] for o in order], np.int64), np.array([o[1] for o in order], np.int64),
            None)))
    parts.append(evaluate(core.finish()))
    return concatenate_results(parts)


def fixed_pose_parameters(cfg, poses) -> dict[str, object]:
    """Give the scenario's parameters with ``poses`` [(p, q) per finger] as parameter poses."""
    values = parameters()
    for f, (p, q) in zip(FINGERS, poses):
        values[f'contacts.{f}.pose_topic'] = ''
        values[f'contacts.{f}.sensor_position'] = list(p)
        values[f'contacts.{f}.sensor_orientation'] = list(q)
        # the facing the scenario's own parameter pose resolves to (+z), given explicitly
        values[f'contacts.{f}.fingertip_facing'] = [float(v) for v in cfg.finger(f).facing]
    return values


def alert_runs(alerts, kind: str, finger: str) -> list[tuple[int, int]]:
    """Give the [first, last] sample positions of each run where (kind, finger) is active."""
    on = [(kind, finger) in a for a in alerts]
    runs = []
    start = None
    for i, v in enumerate(on + [False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            runs.append((start, i - 1))
            start = None
    return runs
