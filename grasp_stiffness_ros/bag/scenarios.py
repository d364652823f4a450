"""
Simulated grasp scenarios, as data.

A scenario fixes everything the simulator (:mod:`grasp_stiffness_ros.bag.simulate`) needs: the
fingers and their fingertip geometry, the sensor poses in the grasp frame, the materials, the
object, and the time profiles of the squeeze force, the external load and the injected faults.
Nothing here depends on the package's contact-sensing solver: the scenarios and the simulator
are the independent ground truth that the solver is tested against.

Conventions (DESIGN.md section 2): SI units (m, N, N*m, Pa, s); wrenches ``[f; m]``;
quaternions ROS ``(x, y, z, w)``. The grasp frame has its origin at the object centre (a sphere of
radius ``object_radius``). Each fingertip is an ellipsoid given in its sensor frame (centre and
semi-axes along the sensor axes). A finger's *contact direction* ``u`` is the unit vector, in the
grasp frame, from the object centre to the contact point ``R2 u``; the contact normal
``z = -u`` is the outward fingertip normal (it points into the object). The sensor pose is
chosen so that the fingertip point whose outward normal is ``z`` touches the object exactly
there (undeformed touching pose; the Hertz approach, below 1 mm, is not modelled).

Scenario times are seconds from the scenario start; every scenario runs at 1 kHz per finger.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import math
from typing import Final

import numpy as np
from numpy.typing import NDArray

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

#: Standard gravity [m/s^2].
STANDARD_GRAVITY: Final[float] = 9.80665


@dataclass(frozen=True)
class MaterialProperties:
    """
    Elastic constants of one material, as the simulator uses them.

    Attributes
    ----------
    name : str
        Library name (DESIGN.md section 4), e.g. ``'rubber'``.
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        nu [-].
    shear_modulus : float
        G [Pa].
    source : str
        Where the numbers come from.

    """

    name: str
    youngs_modulus: float
    poisson_ratio: float
    shear_modulus: float
    source: str


#: The materials the scenarios use. Table I of the paper exactly (rubber, polyethylene,
#: aluminium); PLA from typical data sheets. Rubber tips dominate E*, so a different PLA value in
#: a library changes E* by less than 0.1 %.
MATERIAL_PROPERTIES: Final[dict[str, MaterialProperties]] = {
    'rubber': MaterialProperties('rubber', 2.5e6, 0.5, 8.3e5, 'paper Table I'),
    'polyethylene': MaterialProperties('polyethylene', 1.1e9, 0.42, 3.87e8, 'paper Table I'),
    'aluminium': MaterialProperties('aluminium', 7.1e10, 0.33, 2.67e10, 'paper Table I'),
    'pla': MaterialProperties(
        'pla', 3.5e9, 0.36, 3.5e9 / (2.0 * 1.36),
        'typical PLA data sheets (E ~ 3.5 GPa, nu ~ 0.36), G = E / (2 (1 + nu))'),
}


def material_properties(name: str) -> MaterialProperties:
    """
    Look up a scenario material by library name.

    Parameters
    ----------
    name : str
        Case-insensitive; ``'aluminum'`` is accepted for ``'aluminium'``.

    Returns
    -------
    MaterialProperties
        The elastic constants.

    Raises
    ------
    KeyError
        If the material is not one the scenarios know.

    """
    key = name.strip().lower()
    key = 'aluminium' if key == 'aluminum' else key
    return MATERIAL_PROPERTIES[key]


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
        ``a / min(R1, |R2|)`` above it: ``hertz_validity``.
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
        """Number of 1 kHz ticks."""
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


# ---------------------------------------------------------------------------------------------
# geometry helpers (also used by the simulator)


def rotation_from_quaternion(q: tuple[float, ...] | NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Compute the rotation matrix of a unit quaternion.

    Parameters
    ----------
    q : array_like, shape (4,)
        ``(x, y, z, w)``; normalised here.

    Returns
    -------
    ndarray, shape (3, 3)
        R with ``v_parent = R v_child``.

    """
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion_from_rotation(rot: NDArray[np.float64]) -> Quat:
    """
    Convert a rotation matrix to a unit quaternion ``(x, y, z, w)`` with ``w >= 0``.

    Parameters
    ----------
    rot : ndarray, shape (3, 3)
        Proper rotation.

    Returns
    -------
    tuple of 4 float
        ``(x, y, z, w)``.

    """
    m = np.asarray(rot, dtype=np.float64)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s,
                      (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.empty(4)
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    q = q / np.linalg.norm(q)
    if q[3] < 0.0:
        q = -q
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def ellipsoid_point_with_normal(center: tuple[float, ...] | NDArray[np.float64],
                                radii: tuple[float, ...] | NDArray[np.float64],
                                normal: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Find the point of an axis-aligned ellipsoid whose outward unit normal is ``normal``.

    Parameters
    ----------
    center : array_like, shape (3,)
        Ellipsoid centre [m].
    radii : array_like, shape (3,)
        Semi-axes [m].
    normal : ndarray, shape (3,)
        Unit outward normal, same frame.

    Returns
    -------
    ndarray, shape (3,)
        ``x = c + D^2 n / sqrt(n^T D^2 n)``, D = diag(radii): the gradient of
        ``(x - c)^T D^-2 (x - c) = 1`` is parallel to ``n`` there.

    """
    r2 = np.asarray(radii, dtype=np.float64) ** 2
    n = np.asarray(normal, dtype=np.float64)
    return np.asarray(center, dtype=np.float64) + r2 * n / math.sqrt(float(np.dot(r2, n * n)))


def _rot_x(deg: float) -> NDArray[np.float64]:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(deg: float) -> NDArray[np.float64]:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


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
    q = quaternion_from_rotation(base @ _rot_x(tilt_deg) @ _rot_z(roll_deg))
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


# ---------------------------------------------------------------------------------------------
# the scenarios

#: The paper's section V grasp: contacts at d (sin t, 0, -cos t), t = pi/2, 7 pi/6, 11 pi/6.
PAPER_ANGLES: Final[tuple[float, ...]] = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)
PAPER_OBJECT_RADIUS: Final[float] = 0.04
#: Per-finger sensor mounting of the three-finger hand: (tip centre, tilt, roll, phase offset).
_PAPER_MOUNTS: Final[tuple[tuple[Vec3, float, float, int], ...]] = (
    ((0.0, 0.0, 0.012), 12.0, 0.0, 0),
    ((0.001, -0.0005, 0.012), -8.0, 30.0, 70_000),
    ((0.0, 0.0005, 0.013), 5.0, -60.0, 140_000),
)
#: A hollow aluminium sphere shell (r = 40 mm, ~1 mm wall) [kg].
_PAPER_MASS: Final[float] = 0.05


def _paper_grasp(name: str, summary: str, duration_s: float, squeezes: tuple[Profile, ...], *,
                 load_share: Profile, disturbance: Profile = ZERO_WRENCH,
                 shares: tuple[float, ...] = (1.0, 1.0, 1.0), faults: tuple[Fault, ...] = (),
                 timeline: tuple[tuple[float, float, str], ...] = ()) -> Scenario:
    fingers = []
    for i, (angle, (center, tilt, roll, phase)) in enumerate(zip(PAPER_ANGLES, _PAPER_MOUNTS)):
        direction = (math.sin(angle), 0.0, -math.cos(angle))
        fingers.append(mount_finger(
            f'f{i + 1}', direction, PAPER_OBJECT_RADIUS, up=(0.0, 1.0, 0.0),
            tip_center=center, tip_radii=(0.01, 0.01, 0.01), material='rubber',
            squeeze=squeezes[i], tilt_deg=tilt, roll_deg=roll, tangential_share=shares[i],
            phase_offset_ns=phase, transport_delay_ns=300_000 + 50_000 * i))
    return Scenario(
        name=name, summary=summary, duration_s=duration_s, fingers=tuple(fingers),
        object_radius=PAPER_OBJECT_RADIUS, object_material='aluminium',
        object_mass=_PAPER_MASS, gravity=(0.0, 0.0, -STANDARD_GRAVITY), load_share=load_share,
        disturbance=disturbance, stability_threshold=9000.0, characteristic_length=0.04,
        faults=faults, timeline=timeline)


def _ramp(t0: float, t1: float, force: float, *later: tuple[float, float]) -> Profile:
    return scalar_profile((0.0, 0.0), (t0, 0.0), (t1, force), *later)


def three_finger_hold() -> Scenario:
    """
    Build the paper's section V grasp: squeeze to 10 N, lift, a force/moment pulse, hold.

    Returns
    -------
    Scenario
        4 s.

    """
    squeeze = _ramp(0.2, 1.7, 10.0)
    pulse = (0.0, 1.0, 0.5, 0.02, 0.03, -0.02)
    return _paper_grasp(
        'three_finger_hold', 'three rubber tips squeeze a 40 mm aluminium sphere (paper sec. V)',
        4.0, (squeeze,) * 3,
        load_share=scalar_profile((0.0, 0.0), (1.9, 0.0), (2.2, 1.0)),
        disturbance=wrench_profile((0.0, (0.0,) * 6), (2.4, (0.0,) * 6), (2.5, pulse),
                                   (2.8, pulse), (2.9, (0.0,) * 6)),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0): tare window'),
            (0.2, 1.7, 'squeeze ramp 0 -> 10 N on every finger'),
            (1.7, 1.9, 'hold at 10 N, object on its support'),
            (1.9, 2.2, 'lift: the 0.05 kg object weight (gravity -z) moves onto the fingers'),
            (2.2, 2.4, 'hold'),
            (2.4, 2.9, 'disturbance pulse on the object: F = (0, 1, 0.5) N, '
                       'M = (0.02, 0.03, -0.02) N m (0.1 s rise, 0.3 s flat, 0.1 s fall)'),
            (2.9, 4.0, 'hold'),
        ))


def slip_onset() -> Scenario:
    """
    Build a grasp where an in-plane moment loads f1 tangentially past the friction limit.

    f1 is the tangentially stiff finger (``tangential_share`` 1 against 0.05), so it takes
    almost all the tangential load; f2 and f3 balance the resulting force with normal force.

    Returns
    -------
    Scenario
        3.8 s.

    """
    squeeze = _ramp(0.2, 1.2, 2.0)
    zero = (0.0,) * 6
    peak = (0.0, 0.0, 0.0, 0.0, SLIP_PEAK_MOMENT, 0.0)
    return _paper_grasp(
        'slip_onset', 'f1 is loaded tangentially past mu P (friction use 0.8, then 1.0)',
        3.8, (squeeze,) * 3, shares=(1.0, 0.05, 0.05),
        load_share=scalar_profile((0.0, 0.0)),
        disturbance=wrench_profile((0.0, zero), (1.5, zero), (3.0, peak), (3.3, zero)),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 2 N; the object stays on its support (no weight)'),
            (1.2, 1.5, 'hold'),
            (1.5, 3.0, f'moment about the grasp-plane normal y ramps 0 -> {SLIP_PEAK_MOMENT} N m;'
                       ' f1 friction use |f_t| / (mu P) rises linearly to ~1.1'),
            (3.0, 3.3, 'moment ramps back to 0'),
            (3.3, 3.8, 'hold'),
        ))


#: Peak moment of ``slip_onset`` [N*m] (gives f1 a peak friction use of ~1.1).
SLIP_PEAK_MOMENT: Final[float] = 0.085


def contact_loss() -> Scenario:
    """
    f3 releases (normal force to 0) while f1 and f2 keep holding.

    Returns
    -------
    Scenario
        3 s.

    """
    hold = _ramp(0.2, 1.2, 3.0)
    release = _ramp(0.2, 1.2, 3.0, (1.6, 3.0), (1.9, 0.0))
    return _paper_grasp(
        'contact_loss', 'f3 releases its contact; f1 and f2 hold alone', 3.0,
        (hold, hold, release), load_share=scalar_profile((0.0, 0.0)),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 3 N; the object stays on its support (no weight)'),
            (1.2, 1.6, 'hold'),
            (1.6, 1.9, 'f3 releases: its nominal normal force ramps 3 -> 0 N; f1 and f2 '
                       'redistribute to hold the object alone (forces along their chord)'),
            (1.9, 3.0, 'f1 and f2 hold; f3 out of contact (its wrench is 0 plus noise)'),
        ))


def sensor_dropout() -> Scenario:
    """
    f2's topic is silent for 300 ms during a steady hold.

    Returns
    -------
    Scenario
        3 s.

    """
    squeeze = _ramp(0.2, 1.2, 3.0)
    return _paper_grasp(
        'sensor_dropout', "f2's wrench topic is silent for 300 ms", 3.0, (squeeze,) * 3,
        load_share=scalar_profile((0.0, 0.0), (1.2, 0.0), (1.4, 1.0)),
        faults=(Fault('dropout', 'f2', 1.5, duration_s=0.3),),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 3 N'),
            (1.2, 1.4, 'lift: the object weight moves onto the fingers'),
            (1.5, 1.8, 'f2 publishes nothing (no wrench, no ground truth); the grasp itself '
                       'continues unchanged'),
            (1.8, 3.0, 'f2 resumes; hold'),
        ))


def corrupt_input() -> Scenario:
    """
    NaN, Inf, spikes, reordered and duplicated stamps and a wrong frame_id on a steady hold.

    Returns
    -------
    Scenario
        3 s.

    """
    squeeze = _ramp(0.2, 1.2, 3.0)
    faults = (
        Fault('nan', 'f1', 1.0, axis=0, value=math.nan),
        Fault('inf', 'f2', 1.2, axis=5, value=math.inf),
        Fault('spike', 'f3', 1.4, axis=2, value=1.0e7),
        Fault('reorder', 'f1', 1.6),
        Fault('duplicate', 'f2', 1.8),
        Fault('wrong_frame', 'f3', 2.0, frame_id='base_link'),
        Fault('spike', 'f1', 2.2, axis=4, value=-1.0e5),
        Fault('nan', 'f2', 2.4, axis=3, value=math.nan),
    )
    return _paper_grasp(
        'corrupt_input', 'bad messages at known times on top of a steady 3 N hold', 3.0,
        (squeeze,) * 3, load_share=scalar_profile((0.0, 0.0), (1.2, 0.0), (1.4, 1.0)),
        faults=faults,
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 3 N'),
            (1.2, 1.4, 'lift: the object weight moves onto the fingers'),
            (1.0, 2.4, 'one bad message at each of 1.0 (f1 fx NaN), 1.2 (f2 mz +Inf), '
                       '1.4 (f3 fz 1e7 N), 1.6 (f1 two messages swapped), 1.8 (f2 duplicate), '
                       '2.0 (f3 frame_id base_link), 2.2 (f1 my -1e5 N m), 2.4 (f2 mx NaN)'),
            (2.4, 3.0, 'hold'),
        ))


#: A solid PLA sphere of radius 30 mm [kg].
_PINCH_MASS: Final[float] = 4.0 / 3.0 * math.pi * 0.03 ** 3 * 1240.0


def two_finger_pinch() -> Scenario:
    """
    Build a parallel-gripper pinch of a 30 mm PLA sphere (ellipsoidal rubber pads), and lift.

    The ``right`` finger's driver reports the reaction wrench (``wrench_sign: -1.0``).

    Returns
    -------
    Scenario
        3 s.

    """
    squeeze = _ramp(0.2, 1.2, 4.0)
    radius = 0.03
    left = mount_finger(
        'left', (0.0, 1.0, 0.0), radius, up=(0.0, 0.0, 1.0), tip_center=(0.0, 0.0, 0.014),
        tip_radii=(0.009, 0.012, 0.010), material='rubber', squeeze=squeeze, tilt_deg=10.0,
        roll_deg=20.0, phase_offset_ns=0, transport_delay_ns=250_000)
    right = mount_finger(
        'right', (0.0, -1.0, 0.0), radius, up=(0.0, 0.0, 1.0), tip_center=(0.0005, 0.0, 0.014),
        tip_radii=(0.009, 0.012, 0.010), material='rubber', squeeze=squeeze, tilt_deg=-6.0,
        roll_deg=-15.0, wrench_sign=-1.0, phase_offset_ns=110_000, transport_delay_ns=320_000)
    return Scenario(
        name='two_finger_pinch',
        summary='parallel gripper, two ellipsoidal rubber pads, 30 mm PLA sphere, lift',
        duration_s=3.0, fingers=(left, right), object_radius=radius, object_material='pla',
        object_mass=_PINCH_MASS, gravity=(0.0, 0.0, -STANDARD_GRAVITY),
        load_share=scalar_profile((0.0, 0.0), (1.5, 0.0), (1.8, 1.0)),
        stability_threshold=PINCH_STABILITY_THRESHOLD, characteristic_length=0.03,
        timeline=(
            (0.0, 3.0, "the right pad's driver reports the reaction: its messages are the negated "
                       'object-on-fingertip wrench (grasp_monitor.yaml: wrench_sign -1.0)'),
            (0.0, 0.2, 'pads not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 4 N (contacts at +-30 mm along grasp y)'),
            (1.2, 1.5, 'hold, object on its support'),
            (1.5, 1.8, f'lift: the {_PINCH_MASS:.3f} kg weight (gravity -z) moves onto the pads '
                       '(tangential load ~0.69 N per pad)'),
            (1.8, 3.0, 'hold'),
        ))


#: Stability threshold of the pinch [N/m]: about a third of its scaled index in the hold
#: (L = 0.03 m); the weakest mode is the rotation about the line through both contacts,
#: resisted by torsion only.
PINCH_STABILITY_THRESHOLD: Final[float] = 25.0

#: Every scenario, by name, as a factory.
SCENARIOS: Final[dict[str, Callable[[], Scenario]]] = {
    'three_finger_hold': three_finger_hold,
    'slip_onset': slip_onset,
    'contact_loss': contact_loss,
    'sensor_dropout': sensor_dropout,
    'corrupt_input': corrupt_input,
    'two_finger_pinch': two_finger_pinch,
}
SCENARIO_NAMES: Final[tuple[str, ...]] = tuple(SCENARIOS)


def get_scenario(name: str) -> Scenario:
    """
    Build a scenario by name.

    Parameters
    ----------
    name : str
        One of :data:`SCENARIO_NAMES`.

    Returns
    -------
    Scenario
        A new instance (scenarios are immutable; building one is cheap).

    Raises
    ------
    KeyError
        With the list of known names.

    """
    try:
        factory = SCENARIOS[name]
    except KeyError:
        raise KeyError(f'unknown scenario {name!r}; known: {", ".join(SCENARIO_NAMES)}') from None
    return factory()
