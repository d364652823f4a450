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
Read the fingertip pose topics (``contacts.<f>.pose_topic``) of a bag for the offline analysis.

Each configured pose topic is read as ``geometry_msgs/msg/PoseStamped`` through the rosbags
typestore, in recorded order, and handed to :meth:`MonitorCore.add_recorded_poses`, which gates
the poses as the node does (frame, finite, unit quaternion) and later gives every sample its
pose by stamp (:mod:`grasp_stiffness_ros.core.poses`). Pose topics are a few hundred messages a
second at most, so rosbags' deserialiser is fast enough here.
"""
from __future__ import annotations

from pathlib import Path
from typing import NamedTuple, Sequence

import numpy as np

from .errors import BagTruncatedError
from .reader import BagSource

__all__ = ['POSE_STAMPED', 'RecordedPoseTopic', 'pose_topics', 'read_poses', 'feed_poses',
           'read_finger_poses']

POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'


class RecordedPoseTopic(NamedTuple):
    """One pose topic of a bag, in recorded order."""

    stamp_ns: np.ndarray  # (m,) int64 header stamps
    frame_ids: list[str]  # (m,) header frame_id
    position: np.ndarray  # (m, 3) m
    orientation: np.ndarray  # (m, 4) x y z w


def _resolve(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


def pose_topics(config, remap: dict[str, str] | None = None) -> dict[int, str]:
    """
    Give finger index -> bag topic of every finger with a ``pose_topic``.

    Relative names resolve in the root namespace (as ``analyze`` resolves the wrench topics);
    ``remap`` (``--remap OLD:=NEW``) applies as to the wrench topics.
    """
    remap = remap or {}
    out = {}
    for j, finger in enumerate(config.contacts):
        if finger.pose_topic:
            name = _resolve(finger.pose_topic)
            out[j] = _resolve(remap.get(name, remap.get(finger.pose_topic, name)))
    return out


def read_poses(path: str | Path, topics: Sequence[str], *, start_s: float | None = None,
               end_s: float | None = None) -> dict[str, RecordedPoseTopic]:
    """
    Read PoseStamped topics of a bag.

    Parameters
    ----------
    path : str or Path
        The bag (directory or bare storage file).
    topics : sequence of str
        Topics to read; each must be in the bag with type PoseStamped.
    start_s, end_s : float, optional
        Seconds from the bag's first message, as ``analyze --start/--end``.

    Returns
    -------
    dict
        Topic -> :class:`RecordedPoseTopic`. A bag that breaks part-way gives what precedes
        the break (the wrench reader reports the break).

    Raises
    ------
    BagTopicError
        A topic is missing or has another type.

    """
    names = tuple(dict.fromkeys(topics))
    rows: dict[str, list] = {t: [] for t in names}
    if not names:
        return {}
    with BagSource(path) as bag:
        bag.check_topics(names, POSE_STAMPED)
        origin = bag.start_ns or 0
        lo = None if start_s is None else origin + int(round(start_s * 1e9))
        hi = None if end_s is None else origin + int(round(end_s * 1e9))
        try:
            for topic, _, raw in bag.iter_raw(names, lo, hi):
                try:
                    msg = bag.typestore.deserialize_cdr(raw, POSE_STAMPED)
                except Exception:  # noqa: BLE001 - an undecodable pose ends the topic's data
                    break
                p, q = msg.pose.position, msg.pose.orientation
                st = msg.header.stamp
                rows[topic].append((st.sec * 1_000_000_000 + st.nanosec, msg.header.frame_id,
                                    (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)))
        except BagTruncatedError:
            pass
    return {t: RecordedPoseTopic(np.array([r[0] for r in rows[t]], dtype=np.int64),
                                 [r[1] for r in rows[t]],
                                 np.array([r[2] for r in rows[t]], dtype=float).reshape(-1, 3),
                                 np.array([r[3] for r in rows[t]], dtype=float).reshape(-1, 4))
            for t in names}


def feed_poses(core, poses: dict[int, RecordedPoseTopic]) -> None:
    """Give each finger's recorded poses (finger index -> topic data) to a MonitorCore."""
    frame = core.config.grasp_frame
    for j, rec in poses.items():
        core.add_recorded_poses(j, rec.stamp_ns, np.array([f == frame for f in rec.frame_ids],
                                                          dtype=bool),
                                rec.position, rec.orientation)


def read_finger_poses(path: str | Path, config, remap: dict[str, str] | None = None, *,
                      start_s: float | None = None, end_s: float | None = None
                      ) -> dict[int, RecordedPoseTopic]:
    """Read the pose topics of ``config`` from a bag: finger index -> its poses ({} if none)."""
    topics = pose_topics(config, remap)
    data = read_poses(path, list(topics.values()), start_s=start_s, end_s=end_s)
    return {j: data[t] for j, t in topics.items()}
