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
The topics of a simulated bag: names, message types and connection order.

- ``/<finger>/wrench`` geometry_msgs/msg/WrenchStamped, frame_id ``<finger>_ft_link``.
- ``/ground_truth/<finger>/contact`` geometry_msgs/msg/PointStamped: the true contact point in
  that finger's sensor frame, same stamp and frame_id as the regular wrench sample; NaN x, y, z
  while the finger does not touch (P = 0). One per regular wrench sample (none for injected
  duplicates, none during a dropout).
- ``/ground_truth/<finger>/normal_force`` std_msgs/msg/Float64: the true P [N], one per contact
  message, in the same order (Float64 has no stamp: pair them by order or by log time).
- ``/ground_truth/<finger>/torsion`` std_msgs/msg/Float64: the true ``tau_s`` [N*m] (signed
  about the outward fingertip normal, object-on-fingertip), same pairing.
- ``/ground_truth/external_wrench`` geometry_msgs/msg/WrenchStamped: the external wrench on the
  object (grasp frame, about the origin), stamped and logged at each tick.
- ``/ground_truth/events`` std_msgs/msg/String: one JSON object per expected alert
  ``{"kind", "finger", "start_ns", "end_ns", "note", "reason"}``, logged at the bag start.
"""
from __future__ import annotations

from typing import Final

from .specs import Scenario

#: Message types and the two grasp-wide ground-truth topics.
WRENCH_TYPE: Final[str] = 'geometry_msgs/msg/WrenchStamped'
POINT_TYPE: Final[str] = 'geometry_msgs/msg/PointStamped'
FLOAT_TYPE: Final[str] = 'std_msgs/msg/Float64'
STRING_TYPE: Final[str] = 'std_msgs/msg/String'
EVENTS_TOPIC: Final[str] = '/ground_truth/events'
EXTERNAL_TOPIC: Final[str] = '/ground_truth/external_wrench'


def wrench_topic(finger: str) -> str:
    """Return the wrench topic of a finger."""
    return f'/{finger}/wrench'


def contact_topic(finger: str) -> str:
    """Return the ground-truth contact-point topic of a finger."""
    return f'/ground_truth/{finger}/contact'


def normal_force_topic(finger: str) -> str:
    """Return the ground-truth normal-force topic of a finger."""
    return f'/ground_truth/{finger}/normal_force'


def torsion_topic(finger: str) -> str:
    """Return the ground-truth torsion topic of a finger."""
    return f'/ground_truth/{finger}/torsion'


def topic_list(sc: Scenario) -> list[str]:
    """
    Return every topic of a scenario's bag, in connection order.

    Parameters
    ----------
    sc : Scenario
        The scenario.

    Returns
    -------
    list of str
        Wrench topics, then ground truth.

    """
    topics = [wrench_topic(f) for f in sc.finger_names] + [EVENTS_TOPIC, EXTERNAL_TOPIC]
    for f in sc.finger_names:
        topics += [contact_topic(f), normal_force_topic(f), torsion_topic(f)]
    return topics


def topic_types(sc: Scenario) -> dict[str, str]:
    """Return the message type of every topic of a scenario's bag."""
    types = {wrench_topic(f): WRENCH_TYPE for f in sc.finger_names}
    types[EVENTS_TOPIC] = STRING_TYPE
    types[EXTERNAL_TOPIC] = WRENCH_TYPE
    for f in sc.finger_names:
        types[contact_topic(f)] = POINT_TYPE
        types[normal_force_topic(f)] = FLOAT_TYPE
        types[torsion_topic(f)] = FLOAT_TYPE
    return types
