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
What a simulated grasp is made of: time profiles, fingers, faults and the scenario itself.

A :class:`Scenario` fixes everything the simulator needs: the fingers and their fingertip
geometry, the sensor poses in the grasp frame, the materials, the object, and the time profiles
of the squeeze force, the external load and the injected faults. The catalogue of named
scenarios is :mod:`.scenarios`.

Conventions (docs/design.md §2): SI units (m, N, N*m, Pa, s); wrenches ``[f; m]``;
quaternions ROS ``(x, y, z, w)``. The grasp frame has its origin at the object centre (a sphere of
radius ``object_radius``). Each fingertip is an ellipsoid given in its sensor frame (centre and
semi-axes along the sensor axes). A finger's *contact direction* ``u`` is the unit vector, in the
grasp frame, from the object centre to the contact point ``R2 u``; the contact normal
``z = -u`` is the outward fingertip normal (it points into the object). The sensor pose is
chosen (:func:`mount_finger`) so that the fingertip point whose outward normal is ``z`` touches
the object exactly there (undeformed touching pose; the Hertz approach, below 1 mm, is not
modelled).

Scenario times are seconds from the scenario start; every scenario runs at 1 kHz per finger.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Final

import numpy as np
from numpy.typing import NDArray

from .geometry import (
    ellipsoid_point_with_normal, Quat, quaternion_from_rotation, rotation_about_x,
    rotation_about_z, rotation_from_quaternion, Vec3,
)


@dataclass(frozen=True)
class Profile:
    """
    A piecewise-linear time profile of a fixed-size vector.

    Attributes
    ----------
    times : tuple of float
        Knot times [s], strictly increasing, shape (K,).
    values : tuple of tuple of float
        Values at the knots, shape (K, D). Held constant before the first and after the last knot.

    """

    times: tuple[float, ...]
    values: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        """Validate the knots."""
        if len(self.times) != len(self.values) or not self.times:
            raise ValueError('Profile needs as many values as times, at least one')
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError(f'Profile times must increase strictly: {self.times}')
        if len({len(v) for v in self.values}) != 1:
            raise ValueError('Profile values must all have the same length')

    @property
    def size(self) -> int:
        """Length D of each value."""
        return len(self.values[0])

    def sample(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        Evaluate the profile.

        Parameters
        ----------
        t : ndarray, shape (N,)
            Times [s].

        Returns
        -------
        ndarray, shape (N, D)
            Linearly interpolated values.

        """
        t = np.asarray(t, dtype=np.float64)
        knots = np.asarray(self.times, dtype=np.float64)
        vals = np.asarray(self.values, dtype=np.float64)
        return np.stack([np.interp(t, knots, vals[:, d]) for d in range(self.size)], axis=-1)


def scalar_profile(*points: tuple[float, float]) -> Profile:
    """
    Build a scalar profile from ``(time_s, value)`` knots.

    Parameters
    ----------
    *points : tuple of (float, float)
        Knots ``(t [s], value)``.

    Returns
    -------
    Profile
        With D = 1.

    """
    return Profile(tuple(float(p[0]) for p in points), tuple((float(p[1]),) for p in points))


def wrench_profile(*points: tuple[float, tuple[float, ...]]) -> Profile:
    """
    Build a wrench profile from ``(time_s, [fx, fy, fz, mx, my, mz])`` knots.

    Parameters
    ----------
    *points : tuple of (float, sequence of 6 float)
        Knots; force [N] and moment about the grasp origin [N*m], grasp frame.

    Returns
    -------
    Profile
        With D = 6.

    """
    return Profile(tuple(float(p[0]) for p in points),
                   tuple(tuple(float(x) for x in p[1]) for p in points))


ZERO_WRENCH: Final[Profile] = wrench_profile((0.0, (0.0,) * 6))


@dataclass(frozen=True)
class FingerSpec:
    """
    One finger: sensor pose, fingertip geometry and squeeze profile.

    Attributes
    ----------
    name : str
        Finger name as in the ``fingers`` parameter.
    frame_id : str
        ``header.frame_id`` of its wrench messages (the sensor frame).
    contact_direction : tuple of 3 float
        Unit vector u (grasp frame) from the object centre to the contact point ``R2 u``.
    sensor_position : tuple of 3 float
        Sensor origin in the grasp frame [m].
    sensor_orientation : tuple of 4 float
        Sensor frame in the grasp frame, quaternion ``(x, y, z, w)``.
    fingertip_center : tuple of 3 float
        Ellipsoid centre in the sensor frame [m].
    fingertip_radii : tuple of 3 float
        Ellipsoid semi-axes along the sensor axes [m].
    fingertip_material : str
        Library name of the fingertip material.
    squeeze : Profile
        Nominal normal force [N] (D = 1). 0 means the finger is not touching.
    tangential_share : float
        Relative weight of this finger's tangential force in the load-sharing correction
        (a tangentially stiffer finger takes more tangential load). Default 1.
    wrench_sign : float
        +1.0: the driver reports the wrench the object applies on the fingertip;
        -1.0: it reports the reaction.
    phase_offset_ns : int
        Constant offset of this finger's sample stamps from the 1 kHz tick [ns], < 0.2 ms.
    transport_delay_ns : int
        Base delay from stamp to bag log time [ns].

    """

    name: str
    frame_id: str
    contact_direction: Vec3
    sensor_position: Vec3
    sensor_orientation: Quat
    fingertip_center: Vec3
    fingertip_radii: Vec3
    fingertip_material: str
    squeeze: Profile
    tangential_share: float = 1.0
    wrench_sign: float = 1.0
    phase_offset_ns: int = 0
    transport_delay_ns: int = 300_000


#: Fault kinds a scenario can inject into the recorded wrench stream.
FAULT_KINDS: Final[tuple[str, ...]] = (
    'nan', 'inf', 'spike', 'reorder', 'duplicate', 'wrong_frame', 'dropout',
)


@dataclass(frozen=True)
class Fault:
    """
    A fault injected into one finger's wrench messages.

    Attributes
    ----------
    kind : str
        One of :data:`FAULT_KINDS`:
        ``nan``/``inf``/``spike``: component ``axis`` of the message at ``time_s`` is replaced by
        ``value``; ``reorder``: the messages at ``time_s`` and the next one arrive swapped (the
        first one then arrives with a stamp older than the last one received);
        ``duplicate``: the message at ``time_s`` is recorded twice (same stamp and values, 0.2 ms
        apart); ``wrong_frame``: the message at ``time_s`` carries ``frame_id``;
        ``dropout``: no message at all in ``[time_s, time_s + duration_s)``.
    finger : str
        Finger name.
    time_s : float
        Scenario time of the (first) affected 1 kHz tick [s].
    duration_s : float
        Length of a dropout [s].
    axis : int
        Wrench component 0..5 (fx fy fz mx my mz) for ``nan``/``inf``/``spike``.
    value : float
        The injected value for ``nan``/``inf``/``spike``.
    frame_id : str
        The wrong frame id for ``wrong_frame``.

    """

    kind: str
    finger: str
    time_s: float
    duration_s: float = 0.0
    axis: int = 0
    value: float = math.nan
    frame_id: str = ''

    def __post_init__(self) -> None:
        """Validate the kind."""
        if self.kind not in FAULT_KINDS:
            raise ValueError(f'unknown fault kind {self.kind!r}')


@dataclass(frozen=True)
class Scenario:
    """
    A complete simulated grasp.

    Attributes
    ----------
    name : str
        Scenario name (also the bag directory name in ``bags/``).
    summary : str
        One-line description.
    duration_s : float
        Length [s]; ticks at ``k / rate_hz`` for ``k = 0 .. duration_s * rate_hz - 1``.
    fingers : tuple of FingerSpec
        In ``fingers`` parameter order.
    object_radius : float
        Sphere radius R2 [m]; the sphere is centred at the grasp origin.
    object_material : str
        Library name.
    object_mass : float
        [kg].
    gravity : tuple of 3 float
        Gravitational acceleration in the grasp frame [m/s^2].
    load_share : Profile
        Fraction (0..1) of the object weight carried by the fingers (0 while the object still
        rests on its support), D = 1.
    disturbance : Profile
        Additional external wrench on the object, about the grasp origin, grasp frame, D = 6.
    friction_coefficient : float
        mu, the same for every contact.
    torsion_length : float
        Length l [m] that weights the torsion unknowns in the load-sharing correction: the
        correction minimises ``|df|^2 + (dtau / l)^2``. About the Hertz contact radius (the
        ratio sqrt(k_tau / k_t) of a rubber tip is ~a), slightly generous so torsion is visible.
    stability_threshold : float
        Threshold for the scaled index [N/m] written to the params file.
    characteristic_length : float
        L [m] of the scaled index.
    min_contact_force : float
        [N].
    slip_warning_ratio : float
        Friction use above it: ``slip_risk``.
    hertz_validity_ratio : float
        ``a / min(R1, |R2|)`` above it: the ``hertz_validity`` caveat.
    hertz_validity_alert : bool
        Whether that caveat is also an alert (the monitor's ``hertz_validity_alert``): only
        then is it among the expected events.
    stale_timeout : float
        [s].
    sync_slop : float
        [s].
    grasp_frame : str
        Name of the grasp frame.
    rate_hz : float
        Sample rate per finger [Hz].
    start_time_ns : int
        Stamp of tick 0 [ns since the epoch].
    faults : tuple of Fault
        Injected faults.
    timeline : tuple of (float, float, str)
        ``(t0 [s], t1 [s], what happens)`` for the documentation.

    """

    name: str
    summary: str
    duration_s: float
    fingers: tuple[FingerSpec, ...]
    object_radius: float
    object_material: str
    object_mass: float
    gravity: Vec3
    load_share: Profile
    disturbance: Profile = ZERO_WRENCH
    friction_coefficient: float = 0.8
    torsion_length: float = 0.005
    stability_threshold: float = 9000.0
    characteristic_length: float = 0.04
    min_contact_force: float = 0.2
    slip_warning_ratio: float = 0.8
    hertz_validity_ratio: float = 0.2
    hertz_validity_alert: bool = False
    stale_timeout: float = 0.1
    sync_slop: float = 0.0005
    grasp_frame: str = 'object'
    rate_hz: float = 1000.0
    start_time_ns: int = 1_700_000_000_000_000_000
    faults: tuple[Fault, ...] = ()
    timeline: tuple[tuple[float, float, str], ...] = field(default=())

    @property
    def finger_names(self) -> tuple[str, ...]:
        """Finger names in order."""
        return tuple(f.name for f in self.fingers)

    @property
    def n_ticks(self) -> int:
        """Return the number of 1 kHz ticks."""
        return int(round(self.duration_s * self.rate_hz))

    def finger(self, name: str) -> FingerSpec:
        """Return the finger called ``name``."""
        for f in self.fingers:
            if f.name == name:
                return f
        raise KeyError(name)

    def external_wrench(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        External wrench on the object (gravity share + disturbance).

        Parameters
        ----------
        t : ndarray, shape (N,)
            Scenario times [s].

        Returns
        -------
        ndarray, shape (N, 6)
            ``[f; m]`` in the grasp frame, moment about the grasp origin [N, N*m]. Gravity acts
            at the origin (the centre of mass), so it has no moment.

        """
        share = self.load_share.sample(t)[:, 0]
        weight = self.object_mass * np.asarray(self.gravity, dtype=np.float64)
        w = self.disturbance.sample(t).copy()
        w[:, :3] += share[:, None] * weight[None, :]
        return w


def mount_finger(name: str, direction: Vec3, object_radius: float, *, up: Vec3,
                 tip_center: Vec3, tip_radii: Vec3, material: str, squeeze: Profile,
                 tilt_deg: float = 0.0, roll_deg: float = 0.0, tangential_share: float = 1.0,
                 wrench_sign: float = 1.0, phase_offset_ns: int = 0,
                 transport_delay_ns: int = 300_000) -> FingerSpec:
    """
    Place a finger's sensor so that its fingertip touches the object at ``R2 u``.

    The sensor z axis points roughly at the object: the base frame has z along the contact
    normal ``-u`` and y along ``up`` (made orthogonal); the sensor frame is that base frame
    turned by ``tilt_deg`` about its x axis, then by ``roll_deg`` about the new z axis, so the
    contact is off the fingertip apex. The fingertip point with outward normal ``-u`` (sensor
    frame ``n_s = R^T (-u)``) then sits at the contact.

    Parameters
    ----------
    name : str
        Finger name; the frame id is ``<name>_ft_link``.
    direction : tuple of 3 float
        Contact direction u (grasp frame), normalised here.
    object_radius : float
        R2 [m].
    up : tuple of 3 float
        Reference for the base frame's y axis (not parallel to u).
    tip_center, tip_radii : tuple of 3 float
        Ellipsoid centre and semi-axes in the sensor frame [m].
    material : str
        Fingertip material.
    squeeze : Profile
        Nominal normal force [N].
    tilt_deg, roll_deg : float
        Sensor tilt and roll [deg].
    tangential_share : float
        See :class:`FingerSpec`.
    wrench_sign : float
        See :class:`FingerSpec`.
    phase_offset_ns, transport_delay_ns : int
        See :class:`FingerSpec`.

    Returns
    -------
    FingerSpec
        With sensor_position and sensor_orientation computed.

    """
    u = np.asarray(direction, dtype=np.float64)
    u = u / np.linalg.norm(u)
    z = -u
    y = np.asarray(up, dtype=np.float64)
    y = y - np.dot(y, z) * z
    y = y / np.linalg.norm(y)
    x = np.cross(y, z)
    base = np.column_stack([x, y, z])
    q = quaternion_from_rotation(base @ rotation_about_x(tilt_deg) @ rotation_about_z(roll_deg))
    rot = rotation_from_quaternion(q)
    tip = ellipsoid_point_with_normal(tip_center, tip_radii, rot.T @ z)
    position = object_radius * u - rot @ tip
    return FingerSpec(
        name=name, frame_id=f'{name}_ft_link',
        contact_direction=(float(u[0]), float(u[1]), float(u[2])),
        sensor_position=(float(position[0]), float(position[1]), float(position[2])),
        sensor_orientation=q, fingertip_center=tip_center, fingertip_radii=tip_radii,
        fingertip_material=material, squeeze=squeeze, tangential_share=tangential_share,
        wrench_sign=wrench_sign, phase_offset_ns=phase_offset_ns,
        transport_delay_ns=transport_delay_ns)
