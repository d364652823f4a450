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
Live fingertip poses: per-finger pose history and the "latest pose at or before a stamp" rule.

With ``contacts.<f>.pose_topic`` set, the pose of finger f's sensor frame in ``grasp_frame``
(``x_grasp = R x_sensor + p``, as ``sensor_position`` / ``sensor_orientation``) comes from
stamped poses instead of the parameters. The rule, by header stamps only:

* a sample of stamp ``t`` uses the pose with the latest stamp ``<= t`` (of equal stamps, the
  one received last);
* the finger raises ``pose_stale`` at that sample when there is no such pose, or when it is more
  than ``pose_timeout`` older than ``t``. The sample then still uses that latest pose (the
  last known one), or the parameter pose when the finger has none at or before ``t``;
* a pose whose ``header.frame_id`` is not ``grasp_frame`` is rejected as ``wrong_frame``, one
  with a non-finite value or a quaternion whose norm differs from 1 by more than
  :data:`~grasp_stiffness_ros.core.config.QUATERNION_TOLERANCE` as ``bad_input`` (within it
  the quaternion is normalised). A rejected pose is never applied; it is counted for its
  finger and raises ``bad_input`` as a rejected wrench does.

Live (:class:`PoseHistory`, fed message by message), a sample sees the poses received before it
is evaluated. The history is kept sorted by stamp, so a pose that arrives after a newer one, or
before the wrenches of an earlier stamp are evaluated, still serves the samples of its stamps;
after each sample it drops the poses no later sample can use (those before the latest one at or
before the sample's reference stamp: later samples have later stamps), and it never holds more
than :data:`POSE_HISTORY` poses (the oldest go first). Offline (:func:`sample_pose_index`, on a
whole recording) the same rule runs over every recorded pose. The two agree on every sample
evaluated after the poses of stamps up to its own have arrived, i.e. when pose messages are not
delivered later than the wrenches that follow them in stamp time, and when wrenches do not lag
the poses by more than :data:`POSE_HISTORY` pose periods (2.56 s at 100 Hz).

Poses are held as 12-tuples ``(r00, r01, r02, r10, ..., r22, p0, p1, p2)``: the rotation's rows,
then the position, the form :class:`~grasp_stiffness_ros.core.pipeline.GraspPipeline` reads.
"""
from __future__ import annotations

from bisect import bisect_right, insort
import math
from typing import NamedTuple, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ['POSE_HISTORY', 'Pose12', 'pose_from_quaternion', 'check_pose', 'PoseHistory',
           'RecordedPoses', 'recorded_poses', 'sample_pose_index', 'SamplePoses']

#: Most poses a finger's live history holds.
POSE_HISTORY = 256

Pose12 = tuple[float, float, float, float, float, float, float, float, float, float, float,
               float]


def pose_from_quaternion(position, quaternion):
    """
    Return a pose as its 12 numbers: the rows of ``R(q)``, then ``p``.

    ``R`` is the active rotation of the unit quaternion ``q = (x, y, z, w)`` (ROS order,
    Hamilton convention), ``x_grasp = R x_sensor + p``; the components may be floats or arrays
    (the same operations either way, hence the same numbers).

    Parameters
    ----------
    position : 3 floats or 3 arrays
        Sensor origin in grasp_frame [m].
    quaternion : 4 floats or 4 arrays
        Unit quaternion x y z w (already normalised).

    Returns
    -------
    tuple of 12 floats or arrays

    """
    x, y, z, w = quaternion
    p0, p1, p2 = position
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w),
            2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w),
            2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y),
            p0, p1, p2)


def check_pose(frame_id: str, expected_frame: str, position: Sequence[float],
               quaternion: Sequence[float], tolerance: float
               ) -> tuple[str | None, Pose12 | None]:
    """
    Gate one received pose; return ``(reason, None)`` or ``(None, pose)``.

    Parameters
    ----------
    frame_id, expected_frame : str
        The message's header.frame_id and ``grasp_frame``.
    position : 3 floats
        [m].
    quaternion : 4 floats
        x y z w; normalised when its norm is within ``tolerance`` of 1.
    tolerance : float
        Allowed ``| |q| - 1 |``.

    """
    if frame_id != expected_frame:
        return 'wrong_frame', None
    p0, p1, p2 = (float(v) for v in position)
    x, y, z, w = (float(v) for v in quaternion)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not (math.isfinite(p0 + p1 + p2) and math.isfinite(norm)
            and abs(norm - 1.0) <= tolerance):
        return 'bad_input', None
    return None, pose_from_quaternion((p0, p1, p2), (x / norm, y / norm, z / norm, w / norm))


class PoseHistory:
    """
    One finger's received poses, sorted by stamp (the live side of the rule above).

    Parameters
    ----------
    capacity : int
        Most poses held (:data:`POSE_HISTORY`).

    """

    def __init__(self, capacity: int = POSE_HISTORY) -> None:
        self.capacity = max(1, int(capacity))
        self.stamps: list[int] = []
        self.poses: list[Pose12] = []
        self.received = 0

    def add(self, stamp_ns: int, pose: Pose12) -> None:
        """Insert a pose by stamp; one of an equal stamp replaces it (the last received wins)."""
        self.received += 1
        stamps = self.stamps
        if not stamps or stamp_ns > stamps[-1]:
            stamps.append(stamp_ns)
            self.poses.append(pose)
        else:
            k = bisect_right(stamps, stamp_ns)
            if k and stamps[k - 1] == stamp_ns:
                self.poses[k - 1] = pose
                return
            insort(stamps, stamp_ns)
            self.poses.insert(k, pose)
        if len(stamps) > self.capacity:
            del stamps[0]
            del self.poses[0]

    def lookup(self, stamp_ns: int) -> tuple[Pose12 | None, int | None]:
        """Return the latest pose at or before ``stamp_ns`` and its stamp (None, None if none)."""
        k = bisect_right(self.stamps, stamp_ns)
        if k == 0:
            return None, None
        return self.poses[k - 1], self.stamps[k - 1]

    def prune(self, reference_ns: int) -> None:
        """Drop the poses before the latest one at or before ``reference_ns``."""
        k = bisect_right(self.stamps, reference_ns) - 1
        if k > 0:
            del self.stamps[:k]
            del self.poses[:k]


class RecordedPoses(NamedTuple):
    """One finger's accepted poses of a recording, sorted by stamp (equal stamps: last kept)."""

    stamps: NDArray[np.int64]  # (m,)
    poses: NDArray[np.float64]  # (m, 12)
    rejected_stamps: NDArray[np.int64]  # stamps of the rejected ones
    rejections: dict[str, int]


def recorded_poses(stamps, frame_ok, positions, quaternions, tolerance: float) -> RecordedPoses:
    """
    Gate a finger's recorded poses at once (:func:`check_pose` vectorised) and sort them.

    Parameters
    ----------
    stamps : (m,) int64
        Header stamps, in recorded (arrival) order.
    frame_ok : (m,) bool
        Whether header.frame_id is grasp_frame.
    positions : (m, 3) float
        Sensor origins in grasp_frame [m].
    quaternions : (m, 4) float
        x y z w.
    tolerance : float
        As :func:`check_pose`.

    """
    stamps = np.asarray(stamps, dtype=np.int64).reshape(-1)
    frame_ok = np.asarray(frame_ok, dtype=bool).reshape(-1)
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    q = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    x, y, z, w = q.T
    with np.errstate(invalid='ignore', over='ignore'):
        norm = np.sqrt(x * x + y * y + z * z + w * w)
        good = np.isfinite(p[:, 0] + p[:, 1] + p[:, 2]) & np.isfinite(norm) & (
            np.abs(norm - 1.0) <= tolerance)
    wrong = ~frame_ok
    bad = frame_ok & ~good
    ok = frame_ok & good
    idx = np.flatnonzero(ok)
    # stable sort by stamp; of equal stamps keep the last received
    order = idx[np.argsort(stamps[idx], kind='stable')]
    s = stamps[order]
    last = np.ones(len(s), dtype=bool)
    last[:-1] = s[1:] != s[:-1]
    order = order[last]
    n = norm[order]
    table = np.stack(pose_from_quaternion(
        tuple(p[order].T), (x[order] / n, y[order] / n, z[order] / n, w[order] / n)),
        axis=-1).reshape(-1, 12)
    return RecordedPoses(stamps[order], table, stamps[~ok],
                         {'wrong_frame': int(wrong.sum()), 'bad_input': int(bad.sum())})


def sample_pose_index(pose_stamps: NDArray[np.int64], sample_stamps: NDArray[np.int64],
                      timeout_ns: int) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """
    Return, per sample, the row of its latest pose at or before its stamp, and pose_stale.

    Parameters
    ----------
    pose_stamps : (m,) int64
        Stamps of the accepted poses, sorted, unique (:func:`recorded_poses`).
    sample_stamps : (N,) int64
        The samples' stamps.
    timeout_ns : int
        ``pose_timeout`` in ns.

    Returns
    -------
    index : (N,) int64
        Row in ``pose_stamps``, -1 when no pose is at or before the stamp.
    stale : (N,) bool
        No such pose, or it is more than ``timeout_ns`` older than the sample.

    """
    sample_stamps = np.asarray(sample_stamps, dtype=np.int64)
    k = np.searchsorted(pose_stamps, sample_stamps, side='right') - 1
    have = k >= 0
    age = sample_stamps - np.asarray(pose_stamps, dtype=np.int64)[np.maximum(k, 0)] \
        if len(pose_stamps) else np.zeros(len(sample_stamps), np.int64)
    return k, ~have | (age > timeout_ns)


class SamplePoses:
    """
    Per-sample sensor poses of N samples, for :meth:`GraspPipeline.update_many`.

    Parameters
    ----------
    tables : sequence of F (m_j + 1, 12) float arrays or None
        Each finger's poses (12-tuples as rows) with its parameter pose as the last row; None
        for a finger without pose topic (its parameter pose throughout).
    index : (N, F) int64
        Row of each sample's pose in its finger's table; -1 picks the last row (the parameter
        pose).
    stale : (N, F) bool
        pose_stale per sample and finger.
    rejected : (N, F) bool
        A pose of the finger rejected since the previous sample (raises bad_input).

    """

    def __init__(self, tables: Sequence[NDArray[np.float64] | None], index: NDArray[np.int64],
                 stale: NDArray[np.bool_], rejected: NDArray[np.bool_]) -> None:
        self.tables = list(tables)
        self.index = np.asarray(index, dtype=np.int64)
        self.stale = np.asarray(stale, dtype=bool)
        self.rejected = np.asarray(rejected, dtype=bool)

    def block(self, rows: slice, j: int) -> tuple[tuple, tuple] | None:
        """Give finger j's rotation rows and position over ``rows`` (arrays), None = fixed."""
        table = self.tables[j]
        if table is None:
            return None
        v = table[self.index[rows, j]]
        return ((v[:, 0], v[:, 1], v[:, 2]), (v[:, 3], v[:, 4], v[:, 5]),
                (v[:, 6], v[:, 7], v[:, 8])), (v[:, 9], v[:, 10], v[:, 11])
