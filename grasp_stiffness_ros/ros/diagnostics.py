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
The ``/diagnostics`` array, built the way diagnostic_updater builds it (ROS_CONVENTIONS A5).

diagnostic_updater is not available on a PyPI-only machine, so this module reproduces what it
publishes: a ``diagnostic_msgs/DiagnosticArray`` with ``header.stamp`` = now, one
``DiagnosticStatus`` per task named ``'<node_name>: <task>'``, ``hardware_id`` set (``'none'``
when there is no device id) and string ``KeyValue`` pairs. The tasks are ``grasp`` (the grasp as
a whole) and ``finger <f>`` (one per finger). Every number comes from
:class:`~..core.monitor.MonitorCore` and the last :class:`~..core.state.GraspState`; the only
thing measured here is the message rate per finger, over the last diagnostics period on the
node's clock (as diagnostic_updater's ``FrequencyStatus`` does).
"""
from __future__ import annotations

import math
from typing import Iterable, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from .conversions import contact_slots, diagnostic_status, format_value
from ..cdr import diagnostic_array_fields_cdr
from ..core.alerts import alert_level, alert_message, AlertKey
from ..core.config import GraspConfig
from ..core.conventions import ALERT_KINDS, Level, NS_PER_S, REJECT_REASONS
from ..core.monitor import MonitorCore
from ..core.state import GraspState

__all__ = ['RateMeter', 'merge_alerts', 'finger_alerts', 'grasp_status', 'finger_status',
           'diagnostic_array', 'diagnostic_array_cdr', 'rejected_pairs']

_KIND_ORDER = {kind: i for i, kind in enumerate(ALERT_KINDS)}


class RateMeter:
    """
    Message rate per finger, measured over the last diagnostics period on the node's clock.

    The node counts received messages per finger in ``counts`` (a plain list it increments in
    the subscription callbacks); :meth:`update` turns the counts since the previous update into
    rates. Before the first period closes the rates are NaN.

    Parameters
    ----------
    finger_count : int
        Number of fingers.
    start_ns : int or None
        Node-clock time the counting starts (the first period runs from it).

    """

    def __init__(self, finger_count: int, start_ns: int | None = None) -> None:
        self.counts = [0] * finger_count
        self.rates = [math.nan] * finger_count
        self._previous = [0] * finger_count
        self._previous_ns: int | None = start_ns or None  # 0: sim time not started

    def update(self, now_ns: int) -> list[float]:
        """
        Close the current period at ``now_ns`` and return the rates in Hz.

        Parameters
        ----------
        now_ns : int
            Node-clock time (sim time aware), nanoseconds.

        """
        counts = list(self.counts)
        if self._previous_ns is not None and now_ns > self._previous_ns:
            dt = (now_ns - self._previous_ns) / NS_PER_S
            self.rates = [(c - p) / dt for c, p in zip(counts, self._previous)]
        if self._previous_ns is None or now_ns > self._previous_ns:
            self._previous = counts
            self._previous_ns = now_ns
        return self.rates


def merge_alerts(active: Iterable[AlertKey], extra: Iterable[AlertKey],
                 fingers: Sequence[str]) -> tuple[AlertKey, ...]:
    """
    Union of two alert sets in the canonical order of :mod:`..core.alerts`.

    Used for the node's watchdog, whose ``stale`` alerts (every finger silent on the node's
    clock) join the core's active set. Order: kind order of docs/design.md, then finger order.
    """
    order = {name: i + 1 for i, name in enumerate(fingers)}
    keys = set(active) | set(extra)
    return tuple(sorted(keys, key=lambda k: (_KIND_ORDER.get(k[0], len(_KIND_ORDER)),
                                             order.get(k[1], 0))))


def finger_alerts(alerts: Iterable[AlertKey], finger: str) -> tuple[AlertKey, ...]:
    """Select the alerts of one finger, in their given order."""
    return tuple(key for key in alerts if key[1] == finger)


def rejected_pairs(counts, prefix: str = 'rejected.') -> list[tuple[str, int]]:
    """
    Give ``('rejected.<reason>', count)`` for every reason of REJECT_REASONS, then any other.

    Parameters
    ----------
    counts : Mapping[str, int]
        A ``Counter`` of :class:`~..core.monitor.MonitorCore` (``rejected`` or one of
        ``finger_rejected``).
    prefix : str, optional
        Prepended to every reason (default ``'rejected.'``).

    """
    reasons = list(REJECT_REASONS) + sorted(r for r in counts if r not in REJECT_REASONS)
    return [(prefix + reason, int(counts.get(reason, 0))) for reason in reasons]


def grasp_status(node_name: str, config: GraspConfig, monitor: MonitorCore,
                 state: GraspState | None, alerts: Sequence[AlertKey],
                 watchdog: bool = False) -> DiagnosticStatus:
    """
    Build the ``'<node_name>: grasp'`` status: the active alerts' level and message, indices.

    Parameters
    ----------
    node_name : str
        The node's name (not the fully qualified one, as diagnostic_updater does by default).
    config : GraspConfig
        Current configuration (``grasp_frame`` is the hardware id).
    monitor : MonitorCore
        Source of the sample count and of the rejection counters.
    state : GraspState or None
        The last evaluated sample, None before the first one.
    alerts : sequence of (kind, finger)
        The active alerts (the core's, plus the watchdog's stale alerts).
    watchdog : bool
        True while every finger is silent on the node's clock.

    """
    return diagnostic_status(*_grasp_fields(node_name, config, monitor, state, alerts, watchdog))


def _grasp_fields(node_name: str, config: GraspConfig, monitor: MonitorCore,
                  state: GraspState | None, alerts: Sequence[AlertKey], watchdog: bool
                  ) -> tuple[str, str, Level, str, list[tuple[str, object]]]:
    """Give name, hardware id, level, message and values of :func:`grasp_status`."""
    level = alert_level(alerts)
    message = alert_message(alerts)
    if not message:
        message = 'OK' if state is not None else 'no sample yet'
    values: list[tuple[str, object]] = [('alerts', alert_message(alerts))]
    if state is not None:
        k_trans, k_rot = state.invariant_pair
        values += [
            ('stamp_ns', state.stamp_ns),
            ('index', state.index),
            ('index_mode', config.index),
            ('stability_threshold', config.stability_threshold),
            ('raw_min_eigenvalue', state.raw_min_eigenvalue),
            ('eigenvalues', state.eigenvalues),
            ('weakest_direction', state.weakest),
            ('positive_definite', state.positive_definite),
            ('k_trans', k_trans),
            ('k_rot', k_rot),
            ('grasp_area', state.grasp_area),
            ('characteristic_length', state.characteristic_length),
            ('fingers_in_contact', sum(1 for f in state.fingers if f.in_contact)),
            ('contact_points_fingers', [f.name for f, slot in zip(state.fingers,
                                                                  contact_slots(state))
                                        if slot >= 0]),
        ]
        # -- optional measures (core/measures.py): nan when off or unknown
        epsilon = monitor.pipeline.last_epsilon  # (stamp_ns, value), at ferrari_canny_rate
        values += [
            ('index_std', state.index_std),
            ('natural_frequency_min', state.natural_frequency_min),
            ('epsilon', epsilon[1] if epsilon is not None else math.nan),
            ('epsilon_stamp_ns', epsilon[0] if epsilon is not None else 0),
        ]
    values += [
        ('samples', monitor.samples),
        ('taring', monitor.taring),
        ('watchdog_stale', watchdog),
        ('rejected', sum(monitor.rejected.values())),
    ]
    values += rejected_pairs(monitor.rejected)
    return f'{node_name}: grasp', config.grasp_frame, level, message, values


def finger_status(node_name: str, config: GraspConfig, monitor: MonitorCore, j: int,
                  state: GraspState | None, alerts: Sequence[AlertKey], rate_hz: float,
                  received: int = 0, topic: str = '') -> DiagnosticStatus:
    """
    Build the ``'<node_name>: finger <f>'`` status of finger ``j``.

    Level and message are those of the finger's own alerts (``stale``, ``contact_lost``,
    ``bad_input``, ...); without one the message is the finger's sensing status. The
    ``hertz_validity`` value is the finger's Hertz caveat (``true``/``false``), shown whether or
    not ``hertz_validity_alert`` makes it an alert (it never raises the level by itself;
    docs/design.md §5); ``friction_use`` is the limit-surface measure, ``contact_radius`` and
    ``contact_semi_minor`` the contact's semi-axes. The values
    hold the last reading (sensor frame), the finger's pose index in that sample's
    ``~/contact_points`` (``contact_points_slot``, -1 when left out: see
    :func:`~.conversions.contact_slots`), the message rate, the rejection counts by reason and
    the tare bias.

    Parameters
    ----------
    node_name : str
        The node's name (not the fully qualified one).
    config : GraspConfig
        Current configuration (the finger's ``frame_id`` and ``wrench_topic``).
    monitor : MonitorCore
        Source of the finger's gate (accepted count, tare bias) and rejection counters.
    j : int
        Index of the finger in ``config.contacts``.
    state : GraspState or None
        The last evaluated sample, None before the first one.
    alerts : sequence of (kind, finger)
        The active alerts; only the finger's own are used.
    rate_hz : float
        Messages per second over the last diagnostics period (node clock).
    received : int
        Messages received on the finger's topic since the start.
    topic : str
        The resolved input topic ('' = the configured ``wrench_topic``).

    """
    return diagnostic_status(*_finger_fields(node_name, config, monitor, j, state, alerts,
                                             rate_hz, received, topic))


def _finger_fields(node_name: str, config: GraspConfig, monitor: MonitorCore, j: int,
                   state: GraspState | None, alerts: Sequence[AlertKey], rate_hz: float,
                   received: int, topic: str
                   ) -> tuple[str, str, Level, str, list[tuple[str, object]]]:
    """Give name, hardware id, level, message and values of :func:`finger_status`."""
    finger = config.contacts[j]
    name = finger.name
    mine = finger_alerts(alerts, name)
    level = alert_level(mine)
    fs = state.fingers[j] if state is not None else None
    message = alert_message(mine) or (fs.status if fs is not None else 'no sample yet')
    values: list[tuple[str, object]] = [
        ('alerts', alert_message(mine)),
        ('topic', topic or finger.wrench_topic),
        ('frame_id', finger.frame_id),
    ]
    if fs is not None:
        values += [
            ('status', fs.status),
            ('in_contact', fs.in_contact),
            ('contact_points_slot', contact_slots(state)[j]),
            ('stale', fs.stale),
            ('normal_force', fs.normal_force),
            ('tangential_force', fs.tangential_force),
            ('torsion', fs.torsion),
            ('friction_use', fs.friction_use),
            ('contact_point', fs.point),
            ('contact_normal', fs.normal),
            ('contact_point_grasp', fs.point_grasp),
            ('contact_radius', fs.contact_radius),
            ('hertz_ratio', fs.hertz_ratio),
            ('hertz_validity', fs.hertz_caveat),
            ('contact_semi_minor', fs.contact_semi_minor),
            ('normal_stiffness', fs.normal_stiffness),
            ('tangential_stiffness', fs.tangential_stiffness),
            ('torsional_stiffness', fs.torsional_stiffness),
        ]
    gate = monitor.gates[j]
    counts = monitor.finger_rejected[j]
    values += [
        ('message_rate_hz', rate_hz),
        ('received', received),
        ('accepted', gate.accepted),
        ('rejected', sum(counts.values())),
    ]
    values += rejected_pairs(counts)
    values += [('bias', gate.bias), ('taring', gate.taring)]
    return f'{node_name}: finger {name}', finger.frame_id or 'none', level, message, values


def diagnostic_array(stamp: Time, node_name: str, config: GraspConfig, monitor: MonitorCore,
                     state: GraspState | None, alerts: Sequence[AlertKey],
                     rates: Sequence[float], received: Sequence[int] = (),
                     topics: Sequence[str] = (), watchdog: bool = False) -> DiagnosticArray:
    """
    Build the whole ``/diagnostics`` message: the grasp status, then one status per finger.

    Parameters
    ----------
    stamp : builtin_interfaces.msg.Time
        ``header.stamp`` (the node clock's now, as diagnostic_updater stamps it).
    node_name, config, monitor, state, alerts, watchdog
        See :func:`grasp_status`.
    rates : sequence of float
        Message rate per finger, Hz (:class:`RateMeter`).
    received : sequence of int
        Messages received per finger since the start.
    topics : sequence of str
        Resolved input topic per finger (optional).

    """
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [diagnostic_status(*fields) for fields in _status_fields(
        node_name, config, monitor, state, alerts, rates, received, topics, watchdog)]
    return msg


def _status_fields(node_name, config, monitor, state, alerts, rates, received, topics,
                   watchdog):
    """Give the fields of every status of :func:`diagnostic_array`, grasp first."""
    out = [_grasp_fields(node_name, config, monitor, state, alerts, watchdog)]
    for j in range(len(config.contacts)):
        topic = topics[j] if j < len(topics) else ''
        rate = rates[j] if j < len(rates) else math.nan
        count = received[j] if j < len(received) else 0
        out.append(_finger_fields(node_name, config, monitor, j, state, alerts, rate, count,
                                  topic))
    return out


def diagnostic_array_cdr(stamp_ns: int, node_name: str, config: GraspConfig,
                         monitor: MonitorCore, state: GraspState | None,
                         alerts: Sequence[AlertKey], rates: Sequence[float],
                         received: Sequence[int] = (), topics: Sequence[str] = (),
                         watchdog: bool = False) -> bytes:
    """
    Give :func:`diagnostic_array` serialized (CDR, what ``publish`` sends), built with struct.

    The same statuses, keys and value strings, with ``header.stamp`` = ``stamp_ns`` and an
    empty ``frame_id``: rclpy deserializes the bytes to the message :func:`diagnostic_array`
    builds. About a tenth of the CPU of building the message objects and serializing them
    (some 3 ms, a stall that made the node lose input at depth 5 and 1 kHz once per period).
    """
    statuses = _status_fields(node_name, config, monitor, state, alerts, rates, received,
                              topics, watchdog)
    return diagnostic_array_fields_cdr(stamp_ns, [
        (name, hardware_id or 'none', int(level), message,
         [(key, _text(value)) for key, value in values])
        for name, hardware_id, level, message, values in statuses])


def _text(value: object) -> str:
    """:func:`~.conversions.format_value` (same strings), without its ABC checks."""
    kind = type(value)
    if kind is str:
        return value
    if kind is float:
        return repr(value)
    if kind is bool:
        return 'true' if value else 'false'
    if kind is int:
        return str(value)
    if kind is tuple or kind is list:
        return ' '.join([_text(v) for v in value])
    tolist = getattr(value, 'tolist', None)  # numpy scalars and arrays: Python values
    if tolist is not None:
        return _text(tolist())
    return format_value(value)


def level_name(level: Level | int) -> str:
    """Name a level: ``'OK'``, ``'WARN'``, ``'ERROR'`` or ``'STALE'``."""
    return Level(int(level)).name
