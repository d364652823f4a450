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
``~/markers``: a ``visualization_msgs/MarkerArray`` of the grasp for RViz and Foxglove.

All markers are in ``grasp_frame`` and stamped with the sample's input stamp. Namespaces and ids
are deterministic, so each marker is replaced in place from one message to the next:

=========  ==========  ======================================================================
ns         id          marker
=========  ==========  ======================================================================
contact    finger j    SPHERE at the sensed contact point (``FingerState.point_grasp``)
normal     finger j    ARROW from the contact along the outward fingertip normal (contact z),
                       :data:`NORMAL_LENGTH` long
force      finger j    ARROW from the contact: the force the finger applies on the object,
                       ``P z - |f_t| x`` (contact frame axes, x along the tangential force),
                       :data:`FORCE_SCALE` m per N
weakest    0           ARROW from the grasp origin along the translational part of the weakest
                       eigenvector (``GraspState.weakest[:3]``), :data:`WEAKEST_LENGTH` per unit
weakest    1           ARROW from the grasp origin along its rotational part (the axis)
=========  ==========  ======================================================================

RViz keeps a marker until it is deleted or its lifetime expires, so a marker that merely stops
being sent would freeze where it was: every message carries all ``3 F + 2`` ids, and a finger
not in contact (the fingers left out of ``~/contact_points``,
:func:`~.conversions.contact_slots`) gets ``DELETE`` for its three ids, so they disappear at
the next marker message. The ``weakest`` markers are deleted while no finger is in contact. Every
float of every marker is finite and every orientation a unit quaternion (a marker whose
geometry would not be finite is sent as ``DELETE`` instead): RViz rejects a marker with a NaN.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import Point
import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .conversions import contact_slots, ns_to_stamp
from ..core.state import GraspState

__all__ = ['NS_CONTACT', 'NS_NORMAL', 'NS_FORCE', 'NS_WEAKEST', 'NORMAL_LENGTH', 'FORCE_SCALE',
           'WEAKEST_LENGTH', 'CONTACT_DIAMETER', 'markers_message']

NS_CONTACT = 'contact'
NS_NORMAL = 'normal'
NS_FORCE = 'force'
NS_WEAKEST = 'weakest'
#: Display length of a contact normal, m.
NORMAL_LENGTH = 0.02
#: Display scale of a contact force, m per N.
FORCE_SCALE = 0.002
#: Display length of a unit weakest direction, m.
WEAKEST_LENGTH = 0.05
#: Diameter of a contact sphere, m.
CONTACT_DIAMETER = 0.006
_SHAFT = 0.002
_HEAD = 0.004

_GREEN = ColorRGBA(r=0.1, g=0.8, b=0.2, a=1.0)
_BLUE = ColorRGBA(r=0.2, g=0.4, b=1.0, a=1.0)
_ORANGE = ColorRGBA(r=1.0, g=0.55, b=0.0, a=1.0)
_RED = ColorRGBA(r=0.9, g=0.1, b=0.1, a=1.0)
_MAGENTA = ColorRGBA(r=0.8, g=0.1, b=0.8, a=1.0)


def _marker(header, ns: str, marker_id: int, kind: int, color: ColorRGBA) -> Marker:
    m = Marker()
    m.header = header
    m.ns = ns
    m.id = marker_id
    m.type = kind
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = color
    return m


def _delete(header, ns: str, marker_id: int) -> Marker:
    m = Marker()
    m.header = header
    m.ns = ns
    m.id = marker_id
    m.action = Marker.DELETE
    m.pose.orientation.w = 1.0  # unit quaternion: a strict checker accepts a DELETE too
    return m


def _finite(values) -> bool:
    return all(math.isfinite(v) for v in values)


def _weakest(state: GraspState) -> list[float] | None:
    """Give the weakest direction as 6 floats, or None when it is not finite."""
    try:
        w = [float(v) for v in state.weakest]
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):  # a K with NaN: no direction
        return None
    return w if _finite(w) else None


def _arrow(header, ns: str, marker_id: int, start, direction, length: float,
           color: ColorRGBA) -> Marker:
    m = _marker(header, ns, marker_id, Marker.ARROW, color)
    m.scale.x = _SHAFT
    m.scale.y = _HEAD
    m.scale.z = _HEAD
    x, y, z = (float(v) for v in start)
    m.points = [Point(x=x, y=y, z=z),
                Point(x=x + length * direction[0], y=y + length * direction[1],
                      z=z + length * direction[2])]
    return m


def markers_message(state: GraspState, grasp_frame: str) -> MarkerArray:
    """
    Build the markers of one sample (see the module docstring for the layout).

    Parameters
    ----------
    state : GraspState
        The sample.
    grasp_frame : str
        ``header.frame_id`` of every marker.

    Returns
    -------
    MarkerArray
        ``3 F + 2`` markers (F fingers), ADD or DELETE.

    """
    msg = MarkerArray()
    header = Marker().header
    header.stamp = ns_to_stamp(state.stamp_ns)
    header.frame_id = grasp_frame
    markers = []
    any_contact = False
    for j, (f, slot) in enumerate(zip(state.fingers, contact_slots(state))):
        P = f.normal_force
        Q = f.tangential_force if f.tangential_force == f.tangential_force else 0.0
        if slot < 0 or not _finite((P, Q)):
            markers += [_delete(header, NS_CONTACT, j), _delete(header, NS_NORMAL, j),
                        _delete(header, NS_FORCE, j)]
            continue
        rows = f.frame_grasp
        any_contact = True
        sphere = _marker(header, NS_CONTACT, j, Marker.SPHERE, _GREEN)
        sphere.pose.position.x, sphere.pose.position.y, sphere.pose.position.z = f.point_grasp
        sphere.scale.x = sphere.scale.y = sphere.scale.z = CONTACT_DIAMETER
        markers.append(sphere)
        x_axis = (rows[0][0], rows[1][0], rows[2][0])
        z_axis = (rows[0][2], rows[1][2], rows[2][2])
        markers.append(_arrow(header, NS_NORMAL, j, f.point_grasp, z_axis, NORMAL_LENGTH,
                              _BLUE))
        force = tuple(P * z_axis[i] - Q * x_axis[i] for i in range(3))
        markers.append(_arrow(header, NS_FORCE, j, f.point_grasp, force, FORCE_SCALE, _ORANGE))
    w = _weakest(state) if any_contact else None
    if w is not None:
        origin = (0.0, 0.0, 0.0)
        markers.append(_arrow(header, NS_WEAKEST, 0, origin, w[:3], WEAKEST_LENGTH, _RED))
        markers.append(_arrow(header, NS_WEAKEST, 1, origin, w[3:], WEAKEST_LENGTH, _MAGENTA))
    else:
        markers += [_delete(header, NS_WEAKEST, 0), _delete(header, NS_WEAKEST, 1)]
    msg.markers = markers
    return msg
