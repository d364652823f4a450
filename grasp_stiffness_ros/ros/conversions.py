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
Conversions between ROS messages and the plain values of the core.

Everything here is a change of representation only: stamps <-> integer nanoseconds, a
``WrenchStamped`` -> ``(stamp_ns, frame_id, 6-tuple)``, :class:`~..core.conventions.Level` <->
the 1-byte ``bytes`` rclpy uses for ``DiagnosticStatus.level``, and a
:class:`~..core.state.GraspState` -> the node's output messages. The hot path
(:func:`wrench_from_cdr`, :func:`index_message`) uses plain Python, no numpy.
"""
from __future__ import annotations

import math
import numbers
from typing import Iterable, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose, PoseArray, WrenchStamped
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from ..cdr import float64_cdr, pose_array_cdr_values, wrench_stamped_from_cdr
from ..core.conventions import Level, NS_PER_S
from ..core.state import GraspState

__all__ = [
    'stamp_to_ns', 'ns_to_stamp', 'wrench_from_msg', 'wrench_from_cdr', 'level_to_byte',
    'level_from_byte', 'index_message', 'index_cdr', 'stiffness_message', 'quaternion_from_matrix',
    'contact_slots', 'contact_points_message', 'contact_points_cdr', 'format_value', 'key_values',
    'diagnostic_status',
]


def stamp_to_ns(stamp: Time) -> int:
    """
    Convert a ``builtin_interfaces/Time`` to integer nanoseconds.

    Parameters
    ----------
    stamp : builtin_interfaces.msg.Time
        ``sec`` (int32) and ``nanosec`` (uint32).

    Returns
    -------
    int
        ``sec * 1e9 + nanosec``, exact.

    """
    return stamp.sec * NS_PER_S + stamp.nanosec


def ns_to_stamp(stamp_ns: int) -> Time:
    """
    Convert integer nanoseconds to a ``builtin_interfaces/Time``.

    Parameters
    ----------
    stamp_ns : int
        Nanoseconds since the epoch (of the clock in use).

    Returns
    -------
    builtin_interfaces.msg.Time
        ``nanosec`` always in ``[0, 1e9)`` (floor division, also for negative stamps).

    """
    sec, nanosec = divmod(int(stamp_ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def wrench_from_msg(msg) -> tuple[int, str, tuple[float, float, float, float, float, float]]:
    """
    Unpack a ``geometry_msgs/WrenchStamped``.

    Parameters
    ----------
    msg : geometry_msgs.msg.WrenchStamped
        The measured wrench, in ``header.frame_id``, moment about that frame's origin.

    Returns
    -------
    stamp_ns : int
        ``header.stamp`` in nanoseconds.
    frame_id : str
        ``header.frame_id``.
    wrench : tuple of 6 float
        ``(fx, fy, fz, tx, ty, tz)`` in N and N*m, force first (conventions.py).

    """
    header = msg.header
    f = msg.wrench.force
    t = msg.wrench.torque
    stamp = header.stamp
    return (stamp.sec * NS_PER_S + stamp.nanosec, header.frame_id,
            (f.x, f.y, f.z, t.x, t.y, t.z))


def wrench_from_cdr(data: bytes) -> tuple[int, str, tuple[float, float, float, float, float,
                                                          float]]:
    """
    Unpack a serialized ``geometry_msgs/WrenchStamped`` (what a raw subscription delivers).

    Plain CDR (both endiannesses, any frame_id length) is read with :mod:`struct`
    (:func:`grasp_stiffness_ros.cdr.wrench_stamped_from_cdr`); anything else goes through
    rclpy's own deserialiser. Same result as :func:`wrench_from_msg` of the deserialised message.

    Raises
    ------
    Exception
        Whatever rclpy raises for a payload it cannot deserialise either.

    """
    fields = wrench_stamped_from_cdr(data)
    if fields is None:
        return wrench_from_msg(deserialize_message(data, WrenchStamped))
    return fields


def level_to_byte(level: Level | int) -> bytes:
    r"""
    Convert a level to the 1-byte ``bytes`` of ``DiagnosticStatus.level`` in rclpy.

    Parameters
    ----------
    level : Level or int
        0 OK, 1 WARN, 2 ERROR, 3 STALE.

    Returns
    -------
    bytes
        ``b'\x00'`` (OK) ... ``b'\x03'`` (STALE), written ``bytes((level,))``.

    """
    return bytes((int(level),))


def level_from_byte(level: bytes | int) -> Level:
    """
    Convert ``DiagnosticStatus.level`` (rclpy ``bytes`` or an int, as rosbags gives it).

    Parameters
    ----------
    level : bytes or int
        A 1-byte ``bytes`` or an integer 0..3.

    Returns
    -------
    Level

    """
    if isinstance(level, (bytes, bytearray)):
        level = level[0]
    return Level(int(level))


def index_message(state: GraspState) -> Float64:
    """Give ``~/stability_index``: the configured index of the sample."""
    return Float64(data=state.index)


_STIFFNESS_LAYOUT_DIMS = (('row', 6, 36), ('col', 6, 6))


def stiffness_message(state: GraspState) -> Float64MultiArray:
    """
    Give ``~/stiffness``: K in SI about the grasp-frame origin, 6x6 row-major.

    The layout has dims ``row`` (size 6, stride 36) and ``col`` (size 6, stride 6), offset 0, as
    ``std_msgs/MultiArrayLayout`` documents for a row-major matrix.
    """
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=stride)
                      for label, size, stride in _STIFFNESS_LAYOUT_DIMS]
    msg.layout.data_offset = 0
    msg.data = state.stiffness.ravel().tolist()
    return msg


def quaternion_from_matrix(rows: Sequence[Sequence[float]]) -> tuple[float, float, float, float]:
    """
    Give the unit quaternion ``(x, y, z, w)`` of a rotation matrix given as rows.

    A pure-Python twin of :func:`grasp_stiffness_ros.core.spatial.quaternion_from_rotation`
    (Shepperd's method, canonical sign ``w >= 0``) for the per-sample output path, where a
    numpy call per finger costs more than the arithmetic.

    Parameters
    ----------
    rows : 3 x 3 nested sequence
        Proper rotation ``R`` (columns = the rotated frame's axes).

    Returns
    -------
    tuple of 4 float
        ``(x, y, z, w)`` (ROS order), unit norm.

    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rows
    trace = r00 + r11 + r22
    dominant = max(r00, r11, r22, trace)
    if dominant == trace:
        q = (r21 - r12, r02 - r20, r10 - r01, 1.0 + trace)
    elif dominant == r00:
        q = (1.0 + r00 - r11 - r22, r01 + r10, r02 + r20, r21 - r12)
    elif dominant == r11:
        q = (r01 + r10, 1.0 - r00 + r11 - r22, r12 + r21, r02 - r20)
    else:
        q = (r02 + r20, r12 + r21, 1.0 - r00 - r11 + r22, r10 - r01)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if q[3] < 0.0:
        norm = -norm
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def contact_slots(state: GraspState) -> list[int]:
    """
    Give each finger's pose index in this sample's ``~/contact_points`` (-1: not published).

    The order rule of ``~/contact_points``: the poses are the fingers in contact (with a finite
    contact point and frame), in ``fingers`` order; a finger not in contact (no contact, stale,
    rejected reading) is left out, so that every published float is finite (RViz's PoseArray
    display rejects a whole message with one NaN). ``/diagnostics`` reports the slot of each
    finger as ``contact_points_slot``.

    Parameters
    ----------
    state : GraspState
        The sample (F fingers).

    Returns
    -------
    list of int
        F entries: ``0, 1, ...`` for the published fingers in order, ``-1`` for the others.

    """
    slots = []
    n = 0
    for finger in state.fingers:
        if _published(finger):
            slots.append(n)
            n += 1
        else:
            slots.append(-1)
    return slots


def _published(finger) -> bool:
    """Tell whether a finger has a pose in ``~/contact_points`` (in contact, finite geometry)."""
    if not finger.in_contact or finger.frame_grasp is None:
        return False
    (a, b, c), (d, e, f), (g, h, i) = finger.frame_grasp
    total = sum(finger.point_grasp) + a + b + c + d + e + f + g + h + i
    return total - total == 0.0  # False for any NaN or Inf among them


def contact_points_message(state: GraspState, grasp_frame: str) -> PoseArray:
    """
    Give ``~/contact_points``: one pose per finger in contact, in ``fingers`` order.

    ``header.stamp`` is the sample's input stamp (``GraspState.stamp_ns``), ``frame_id``
    ``grasp_frame``. A finger in contact gets the sensed contact point
    (``FingerState.point_grasp``) and the contact frame (``FingerState.frame_grasp``: z =
    outward fingertip normal, x along the tangential force) as its orientation. A finger not in
    contact is left out (:func:`contact_slots`: no NaN is ever published); an empty array when
    no finger is in contact.
    """
    msg = PoseArray()
    msg.header.stamp = ns_to_stamp(state.stamp_ns)
    msg.header.frame_id = grasp_frame
    poses = []
    for finger in state.fingers:
        if not _published(finger):
            continue
        pose = Pose()
        position = pose.position
        position.x, position.y, position.z = finger.point_grasp
        o = pose.orientation
        o.x, o.y, o.z, o.w = quaternion_from_matrix(finger.frame_grasp)
        poses.append(pose)
    msg.poses = poses
    return msg


def contact_points_cdr(state: GraspState, grasp_frame: str) -> bytes:
    """
    Return :func:`contact_points_message` serialized (CDR, what ``publish`` sends).

    Built with :mod:`struct` instead of message objects: the same bytes as rclpy's
    ``serialize_message``.
    """
    values: list[float] = []
    for finger in state.fingers:
        if _published(finger):
            values += finger.point_grasp
            values += quaternion_from_matrix(finger.frame_grasp)
    return pose_array_cdr_values(state.stamp_ns, grasp_frame, values)


def index_cdr(state: GraspState) -> bytes:
    """:func:`index_message` serialized (CDR)."""
    return float64_cdr(state.index)


def format_value(value: object) -> str:
    """
    Format a value for a ``diagnostic_msgs/KeyValue`` (values are strings).

    Floats use ``repr`` (round-trip precision; ``nan``, ``inf``), booleans ``true``/``false``,
    sequences their elements separated by single spaces.
    """
    if isinstance(value, bool) or type(value).__name__ == 'bool_':
        return 'true' if value else 'false'
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))  # numpy scalars included: plain 'nan', '1.5', 'inf'
    if isinstance(value, str):
        return value
    if isinstance(value, Iterable):
        return ' '.join(format_value(v) for v in value)
    return str(value)


def key_values(pairs: Iterable[tuple[str, object]]) -> list[KeyValue]:
    """Give ``KeyValue`` messages for ``(key, value)`` pairs (values via :func:`format_value`)."""
    return [KeyValue(key=key, value=format_value(value)) for key, value in pairs]


def diagnostic_status(name: str, hardware_id: str, level: Level | int, message: str,
                      values: Iterable[tuple[str, object]] = ()) -> DiagnosticStatus:
    """
    Build one ``diagnostic_msgs/DiagnosticStatus``.

    Parameters
    ----------
    name : str
        ``'<node_name>: <task>'`` as diagnostic_updater names its tasks.
    hardware_id : str
        The device id; ``'none'`` when there is none (diagnostic_updater's advice).
    level : Level or int
        OK, WARN, ERROR or STALE.
    message : str
        Human-readable summary.
    values : iterable of (str, object)
        Key/value pairs (formatted with :func:`format_value`).

    """
    return DiagnosticStatus(level=level_to_byte(level), name=name,
                            hardware_id=hardware_id or 'none', message=message,
                            values=key_values(values))
