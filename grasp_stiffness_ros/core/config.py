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
The resolved configuration and its validation (docs/design.md §4).

The node (:mod:`grasp_stiffness_ros.ros.params`, from its ROS parameters) and the offline tools
(:func:`~grasp_stiffness_ros.core.param_file.load_config`, from the same YAML file) both end in
:func:`config_from_parameters`, which applies the defaults of the spec
(:mod:`~grasp_stiffness_ros.core.parameters`), coerces integer literals where a double is
expected, checks every rule and returns a resolved, immutable :class:`GraspConfig`. Every error
is a :class:`~grasp_stiffness_ros.core.errors.GraspConfigError` whose message starts with the
parameter's full name, e.g. ``contacts.f1.fingertip_radii: ...``.

Names outside the spec are not errors: a parameter file shared by several nodes (``/**:``)
holds other nodes' parameters (``robot_description``, ...). They are left out and listed in
:attr:`GraspConfig.ignored` with the reason, a "did you mean" suggestion included when a name is
close to a known one, so that the caller warns about them (:func:`ignored_warning`) and a typo
does not pass silently. ``use_sim_time``, ``start_type_description_service``,
``qos_overrides.*`` and ``diagnostic_updater.*`` belong to rclpy and are ignored without a word.
An invalid value of a known parameter is always an error.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import difflib
import re
from typing import Final

import numpy as np

from .errors import GraspConfigError
from .materials import custom_material, get_material, Material
from .parameters import (
    coerce_value, FINGER_BY_NAME, FINGER_PARAMETERS, format_value, GLOBAL_BY_NAME,
    GLOBAL_PARAMETERS, parameter_spec, ParamSpec)

__all__ = [
    'QUATERNION_TOLERANCE', 'DEFAULT_FACING', 'FingerConfig', 'GraspConfig',
    'config_from_parameters', 'ignored_warning',
]

#: A sensor_orientation whose norm differs from 1 by more than this is an error; within it the
#: quaternion is normalised.
QUATERNION_TOLERANCE: Final[float] = 1e-3

#: Fallback fingertip facing (sensor frame) when the automatic direction is degenerate.
DEFAULT_FACING: Final[tuple[float, float, float]] = (0.0, 0.0, 1.0)

_IGNORED_NAMES: Final = frozenset({'use_sim_time', 'start_type_description_service'})
_IGNORED_PREFIXES: Final = ('qos_overrides.', 'diagnostic_updater.')
_FINGER_NAME: Final = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
_TOPIC_NAME: Final = re.compile(r'(~/|/)?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*')


# --------------------------------------------------------------------------------------------
# Resolved configuration
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class FingerConfig:
    """
    Resolved configuration of one finger (arrays are read-only float64).

    Attributes
    ----------
    name : str
        Finger name.
    wrench_topic : str
        Input topic (as configured; may be relative).
    frame_id : str
        Expected header.frame_id, '' = not checked.
    pose_topic : str
        PoseStamped topic of the live sensor pose (:mod:`~grasp_stiffness_ros.core.poses`),
        '' = off (the parameter pose).
    wrench_sign : float
        +1.0 or -1.0.
    sensor_position : numpy.ndarray
        [3] sensor origin in grasp_frame [m].
    sensor_orientation : numpy.ndarray
        [4] unit quaternion x y z w of the sensor frame in grasp_frame.
    sensor_rotation : numpy.ndarray
        [3, 3] rotation matrix of ``sensor_orientation`` (``x_grasp = R x_sensor + p``).
    fingertip_center : numpy.ndarray
        [3] ellipsoid centre in the sensor frame [m].
    fingertip_radii : numpy.ndarray
        [3] ellipsoid semi-axes along the sensor axes [m].
    fingertip_material : Material
        Fingertip material.
    object_radius : float
        Signed local object radius at this contact [m] (inf flat, < 0 concave).
    facing : numpy.ndarray
        [3] unit vector, sensor frame: the direction the usable fingertip surface faces.
    half_angle : float
        Allowed angle between a contact normal and ``facing`` [rad].
    facing_auto : bool
        True when ``facing`` was computed from the pose (``fingertip_facing: [0, 0, 0]``).
    force_noise_std, torque_noise_std : float
        Sensor noise standard deviation per axis [N], [N m]; 0.0 = unknown (``index_std``).

    """

    name: str
    wrench_topic: str
    frame_id: str
    pose_topic: str
    wrench_sign: float
    sensor_position: np.ndarray
    sensor_orientation: np.ndarray
    sensor_rotation: np.ndarray
    fingertip_center: np.ndarray
    fingertip_radii: np.ndarray
    fingertip_material: Material
    object_radius: float
    facing: np.ndarray
    half_angle: float
    facing_auto: bool = False
    # -- sensor noise (core/measures.py)
    force_noise_std: float = 0.0
    torque_noise_std: float = 0.0


@dataclass(frozen=True, eq=False)
class GraspConfig:
    """
    Resolved, validated configuration of the whole monitor.

    Every global parameter of docs/design.md §4 is a typed field; ``object.*`` is resolved
    into ``object_material``, ``contacts.<finger>.*`` into ``contacts`` (in ``fingers`` order).
    ``parameters`` holds the flat resolved values (full names, defaults applied, numbers as
    float/int, arrays as tuples): a run-time change is applied by re-validating the merged dict,
    see :meth:`with_changes`. ``ignored`` maps each given name outside the spec to why it was
    ignored, e.g. ``unknown parameter (did you mean 'stability_threshold'?)``.
    """

    grasp_frame: str
    fingers: tuple[str, ...]
    model: str
    normal_stiffness: str
    partial_slip: bool
    geometric_stiffness: bool
    friction_coefficient: float
    index: str
    characteristic_length: float
    min_contact_force: float
    stability_threshold: float
    slip_warning_ratio: float
    sync_slop: float
    stale_timeout: float
    pose_timeout: float
    sync_wait_timeout: float
    max_stamp_lead: float
    hertz_validity_ratio: float
    hertz_validity_alert: bool
    tare_samples: int
    tare_at_start: bool
    wrench_filter_cutoff: float
    alert_clear_samples: int
    alert_hysteresis: float
    max_force: float
    max_torque: float
    marker_rate: float
    diagnostic_period: float
    executor: str
    # -- grasp measures beyond the paper (core/measures.py)
    alert_confidence: float
    ferrari_canny: bool
    ferrari_canny_rate: float
    object_mass: float
    #: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the grasp-frame origin [kg m^2], read-only array
    object_inertia: np.ndarray
    object_material: Material
    contacts: tuple[FingerConfig, ...]
    parameters: dict[str, object] = field(default_factory=dict)
    ignored: dict[str, str] = field(default_factory=dict)

    def finger(self, name: str) -> FingerConfig:
        """
        Look a finger's configuration up by name.

        Parameters
        ----------
        name : str
            A name listed in ``fingers``.

        Returns
        -------
        FingerConfig

        Raises
        ------
        KeyError
            If the finger is not configured.

        """
        for contact in self.contacts:
            if contact.name == name:
                return contact
        raise KeyError(name)

    def with_changes(self, changes: Mapping[str, object]) -> GraspConfig:
        """
        Apply run-time parameter changes by re-validating the merged parameters.

        Parameters
        ----------
        changes : Mapping
            Full parameter names to new values.

        Returns
        -------
        GraspConfig
            A new configuration; ``self`` is unchanged.

        Raises
        ------
        GraspConfigError
            If a change is invalid or alters a read-only (structural) parameter.

        """
        for name, value in changes.items():
            spec = parameter_spec(name) if isinstance(name, str) else None
            if spec is not None and spec.read_only and name in self.parameters:
                old = self.parameters[name]
                try:
                    same = coerce_value(spec, value, name) == old
                except GraspConfigError:
                    same = False
                if not same:
                    raise GraspConfigError(
                        name, 'is read-only (structural); restart the node to change it')
        merged = dict(self.parameters)
        merged.update(changes)
        return config_from_parameters(merged)


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------

def _ignored(name: str) -> bool:
    return name in _IGNORED_NAMES or name.startswith(_IGNORED_PREFIXES)


def _suggest(name: str, candidates: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, candidates, n=1)
    return f" (did you mean '{close[0]}'?)" if close else ''


def _quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w), active, ``x' = R x``."""
    x, y, z, w = q
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ])


def _frozen(values: Sequence[float]) -> np.ndarray:
    a = np.array(values, dtype=np.float64)
    a.setflags(write=False)
    return a


def _material(flat: Mapping[str, object], material_name: str, prefix: str) -> Material:
    name = flat[material_name]
    assert isinstance(name, str)
    if name.strip().lower() == 'custom':
        return custom_material(
            flat[prefix + 'youngs_modulus'], flat[prefix + 'poisson_ratio'],
            flat[prefix + 'shear_modulus'], parameter_prefix=prefix)
    return get_material(name, parameter=material_name)


def _finger_config(finger: str, flat: Mapping[str, object]) -> FingerConfig:
    def get(sub: str) -> object:
        return flat[f'contacts.{finger}.{sub}']

    def full(sub: str) -> str:
        return f'contacts.{finger}.{sub}'

    topic = get('wrench_topic')
    assert isinstance(topic, str)
    if not _TOPIC_NAME.fullmatch(topic):
        raise GraspConfigError(full('wrench_topic'), f'is not a valid ROS topic name ({topic!r})')
    pose_topic = get('pose_topic')
    assert isinstance(pose_topic, str)
    if pose_topic and not _TOPIC_NAME.fullmatch(pose_topic):
        raise GraspConfigError(full('pose_topic'),
                               f"is not a valid ROS topic name ({pose_topic!r}; '' = off)")
    q = np.array(get('sensor_orientation'), dtype=np.float64)
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise GraspConfigError(
            full('sensor_orientation'),
            f'must be a unit quaternion x y z w (|q| = {norm:.6g}, tolerance '
            f'{QUATERNION_TOLERANCE:g})')
    q = q / norm
    rotation = _quaternion_matrix(q)
    position = np.array(get('sensor_position'), dtype=np.float64)
    center = np.array(get('fingertip_center'), dtype=np.float64)
    radii = np.array(get('fingertip_radii'), dtype=np.float64)
    material = _material(flat, full('fingertip_material'), full('fingertip_'))

    object_radius = float(get('object_radius'))
    if object_radius == 0.0:
        raise GraspConfigError(
            full('object_radius'), 'must not be 0 (> 0 convex, .inf flat, < 0 concave)')
    r1_max = float(radii.max() ** 2 / radii.min())
    if object_radius < 0.0 and -object_radius <= r1_max:
        raise GraspConfigError(
            full('object_radius'),
            f'a concave object needs |R2| > R1 (got |R2| = {-object_radius:.6g} m <= the '
            f"fingertip's largest radius of curvature max(r)^2/min(r) = {r1_max:.6g} m): "
            'conforming contact, Hertz does not apply')

    facing = np.array(get('fingertip_facing'), dtype=np.float64)
    f_norm = float(np.linalg.norm(facing))
    auto = f_norm == 0.0
    if auto:
        facing = rotation.T @ (-position) - center
        f_norm = float(np.linalg.norm(facing))
        facing = np.array(DEFAULT_FACING) if f_norm < 1e-9 else facing / f_norm
    elif f_norm < 1e-9:
        raise GraspConfigError(
            full('fingertip_facing'),
            f'must be [0, 0, 0] (automatic) or a non-zero direction (|v| = {f_norm:.3g})')
    else:
        facing = facing / f_norm

    return FingerConfig(
        name=finger,
        wrench_topic=topic,
        frame_id=get('frame_id'),
        pose_topic=pose_topic,
        wrench_sign=float(get('wrench_sign')),
        sensor_position=_frozen(position),
        sensor_orientation=_frozen(q),
        sensor_rotation=_frozen(rotation),
        fingertip_center=_frozen(center),
        fingertip_radii=_frozen(radii),
        fingertip_material=material,
        object_radius=object_radius,
        facing=_frozen(facing),
        half_angle=float(get('fingertip_half_angle')),
        facing_auto=auto,
        force_noise_std=float(get('force_noise_std')),
        torque_noise_std=float(get('torque_noise_std')),
    )


def config_from_parameters(values: Mapping[str, object]) -> GraspConfig:
    """
    Validate flat parameters and resolve them into a :class:`GraspConfig`.

    Parameters
    ----------
    values : Mapping
        Full dotted names (``'object.material'``, ``'contacts.f1.fingertip_radii'``) to values
        as a YAML file or rclpy gives them. Missing parameters take their defaults (under
        ``model: paper`` the paper's defaults of docs/design.md §3); an integer is accepted
        where a double (or a list of doubles) is expected.

    Returns
    -------
    GraspConfig

    Raises
    ------
    GraspConfigError
        Naming the offending parameter in full: wrong types (a bool is never a number), wrong
        lengths, out-of-range values, unknown choices or materials, a missing
        ``contacts.<finger>`` block or ``sensor_position``, duplicate fingers, a non-unit
        quaternion, a conforming concave contact, ``stale_timeout <= sync_slop``, ...

    """
    given: dict[str, object] = {}
    ignored: dict[str, str] = {}
    for name, value in values.items():
        if not isinstance(name, str):
            raise GraspConfigError(repr(name), 'parameter names must be strings')
        if not _ignored(name):
            given[name] = value

    def pick(spec: ParamSpec, full: str, default: object) -> object:
        if full in given:
            return coerce_value(spec, given[full], full)
        if spec.required:
            raise GraspConfigError(full, 'is required' + _ignored_near(full, ignored))
        return coerce_value(spec, default, full)

    model_spec = GLOBAL_BY_NAME['model']
    model = pick(model_spec, 'model', model_spec.default)
    fingers = pick(GLOBAL_BY_NAME['fingers'], 'fingers', GLOBAL_BY_NAME['fingers'].default)
    assert isinstance(model, str) and isinstance(fingers, tuple)
    if not fingers:
        raise GraspConfigError('fingers', 'must list at least one finger')
    for finger in fingers:
        if not _FINGER_NAME.fullmatch(finger):
            raise GraspConfigError(
                'fingers', f'{finger!r} is not a valid finger name (a letter, then letters, '
                           'digits or _)')
    duplicates = sorted({f for f in fingers if fingers.count(f) > 1})
    if duplicates:
        raise GraspConfigError('fingers', f'names must be unique (repeated: {duplicates})')

    # Names outside the spec (another node's, or a typo): left out, reported by the caller.
    ignored.update((name, reason) for name in given
                   if (reason := _unknown_reason(name, fingers)) is not None)
    for name in ignored:
        del given[name]

    flat: dict[str, object] = {}
    for spec in GLOBAL_PARAMETERS:
        flat[spec.name] = pick(spec, spec.name, spec.default_for(model))
    if not flat['grasp_frame']:
        raise GraspConfigError('grasp_frame', 'must not be empty')
    if str(flat['grasp_frame']).startswith('/'):
        raise GraspConfigError(
            'grasp_frame', f"tf2 frame ids must not start with '/' (got {flat['grasp_frame']!r})")
    if flat['stale_timeout'] <= flat['sync_slop']:
        raise GraspConfigError(
            'stale_timeout', f"must be > sync_slop = {format_value(flat['sync_slop'])} s (got "
                             f"{format_value(flat['stale_timeout'])})")
    object_material = _material(flat, 'object.material', 'object.')

    contacts = []
    for finger in fingers:
        prefix = f'contacts.{finger}.'
        if not any(name.startswith(prefix) for name in given):
            raise GraspConfigError(
                f'contacts.{finger}',
                f'missing: every finger in fingers needs a contacts.{finger} block with at '
                'least sensor_position' + _ignored_near(f'contacts.{finger}', ignored))
        for spec in FINGER_PARAMETERS:
            full = spec.full_name(finger)
            flat[full] = pick(spec, full, spec.default_for(model, finger))
        contacts.append(_finger_config(finger, flat))

    typed = {spec.name: flat[spec.name] for spec in GLOBAL_PARAMETERS
             if not spec.name.startswith('object.')}
    typed.update(_object_inertia(flat))
    return GraspConfig(
        **typed, object_material=object_material, contacts=tuple(contacts), parameters=flat,
        ignored=ignored)


def _object_inertia(flat: Mapping[str, object]) -> dict[str, object]:
    """
    Check ``object.mass`` / ``object.inertia`` and give the typed fields.

    ``index: frequency`` needs both; an inertia that is given must be positive definite (a
    rigid body's, so that ``M = blockdiag(m I, I_o)`` has a Cholesky factor, core/dynamics.py).
    """
    mass = float(flat['object.mass'])
    inertia = np.array(flat['object.inertia'], dtype=np.float64)
    given = bool(np.any(inertia != 0.0))
    if flat['index'] == 'frequency':
        if mass <= 0.0:
            raise GraspConfigError('object.mass', 'index frequency requires object.mass > 0 '
                                                  '(the mass of the held object, kg)')
        if not given:
            raise GraspConfigError(
                'object.inertia', 'index frequency requires object.inertia [Ixx, Iyy, Izz, Ixy, '
                                  'Ixz, Iyz] about the grasp_frame origin (kg m^2)')
    if given:
        xx, yy, zz, xy, xz, yz = inertia
        tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        if np.linalg.eigvalsh(tensor)[0] <= 0.0:
            got = format_value(tuple(float(v) for v in inertia))
            raise GraspConfigError(
                'object.inertia', f'must be positive definite (got {got}; the products enter '
                                  'the tensor with their sign, I[0, 1] = Ixy)')
    return {'object_mass': mass, 'object_inertia': _frozen(inertia)}


def _unknown_reason(name: str, fingers: Sequence[str]) -> str | None:
    """Say why a given name is not a parameter of this configuration; ``None`` if it is one."""
    if name in GLOBAL_BY_NAME:
        return None
    if name == 'contacts' or name.startswith('contacts.'):
        finger, sep, sub = name[len('contacts.'):].partition('.')
        if not sep or not finger:
            return 'not a finger parameter (contacts.<finger>.<name>)'
        if finger not in fingers:
            return f'finger {finger!r} is not listed in fingers {list(fingers)}' + _suggest(
                finger, fingers)
        if sub not in FINGER_BY_NAME:
            return 'unknown finger parameter' + _suggest(sub, list(FINGER_BY_NAME))
        return None
    return 'unknown parameter' + _suggest(name, list(GLOBAL_BY_NAME))


def _ignored_near(name: str, ignored: Mapping[str, str]) -> str:
    """Name the ignored names of the same finger block, to explain a missing parameter."""
    block = name if name.count('.') == 1 else name.rpartition('.')[0]
    near = [f'{n}: {r}' for n, r in ignored.items() if n.startswith(block + '.')]
    return f' (ignored {"; ".join(near)})' if near else ''


def ignored_warning(ignored: Mapping[str, str]) -> str:
    """
    Word the warning about ignored parameter names.

    Parameters
    ----------
    ignored : Mapping
        :attr:`GraspConfig.ignored`: name -> reason.

    Returns
    -------
    str
        One line naming every ignored parameter and why, '' when there is none.

    """
    if not ignored:
        return ''
    return ("ignoring parameters grasp_monitor does not know (another node's, or a typo): "
            + '; '.join(f'{name}: {reason}' for name, reason in ignored.items()))
