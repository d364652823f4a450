"""
The parameter specification and the configuration loader (DESIGN.md section 4).

One spec serves the node (it declares its ROS parameters from :data:`GLOBAL_PARAMETERS` and
:data:`FINGER_PARAMETERS`) and the offline tools (which read the same YAML file with
:func:`load_config`). Both paths end in :func:`config_from_parameters`, which applies the
defaults, coerces integer literals where a double is expected, checks every rule and returns a
resolved, immutable :class:`GraspConfig`. Every error is a
:class:`~grasp_stiffness_ros.core.errors.GraspConfigError` whose message starts with the
parameter's full name, e.g. ``contacts.f1.fingertip_radii: ...``.

Parameter layout: global names at the top level (``object.*`` included), per-finger names under
``contacts.<finger>.`` for every finger listed in ``fingers`` (the ros2_control ``__map_<key>``
idiom, ROS_CONVENTIONS.md A4). Names outside the spec are errors, so a typo never passes
silently; ``use_sim_time``, ``start_type_description_service``, ``qos_overrides.*`` and
``diagnostic_updater.*`` belong to rclpy and are ignored.

Sensor-frame conventions (see also :mod:`grasp_stiffness_ros.core.conventions`):
``sensor_position`` / ``sensor_orientation`` are the pose of the sensor frame in ``grasp_frame``
(``x_grasp = R x_sensor + p``, quaternion x y z w). The fingertip is an ellipsoid centred at
``fingertip_center`` in the sensor frame with semi-axes ``fingertip_radii`` along the sensor axes.
``fingertip_facing`` is the direction (sensor frame) the usable fingertip surface faces; the
default ``[0, 0, 0]`` resolves it from the pose, from the fingertip centre towards the grasp
origin, ``R^T (0 - p) - center``, normalised. When that is degenerate (the fingertip centre sits
on the grasp origin) the facing falls back to the sensor's +z axis, the usual F/T-sensor axis
pointing out of the tool face towards the fingertip. ``fingertip_half_angle`` bounds the angle
between a sensed contact normal and the facing direction (sensing reports ``sign_inverted`` or
``inconsistent`` outside it).
"""
from __future__ import annotations

import array
from collections.abc import Mapping, Sequence
import dataclasses
from dataclasses import dataclass, field
import difflib
import math
import numbers
import os
import re
from typing import Final

import numpy as np
import yaml

from grasp_stiffness_ros.core.errors import GraspConfigError
from grasp_stiffness_ros.core.materials import custom_material, get_material, Material

__all__ = [
    'PARAM_TYPES', 'ParamSpec', 'GLOBAL_PARAMETERS', 'OBJECT_PARAMETERS', 'FINGER_PARAMETERS',
    'MODELS', 'QUATERNION_TOLERANCE', 'DEFAULT_FACING', 'FingerConfig', 'GraspConfig',
    'defaults_for_model', 'finger_parameters', 'finger_defaults', 'parameter_spec',
    'config_from_parameters', 'flatten_parameters', 'load_parameters', 'load_config',
    'parameter_table_markdown',
]

#: Parameter types, named as ROS 2 names them (rcl_interfaces/ParameterType).
PARAM_TYPES: Final[tuple[str, ...]] = (
    'double', 'integer', 'bool', 'string', 'string_array', 'double_array')

#: Values of ``model``.
MODELS: Final[tuple[str, ...]] = ('soft_finger', 'paper')

#: A sensor_orientation whose norm differs from 1 by more than this is an error; within it the
#: quaternion is normalised.
QUATERNION_TOLERANCE: Final[float] = 1e-3

#: Fallback fingertip facing (sensor frame) when the automatic direction is degenerate.
DEFAULT_FACING: Final[tuple[float, float, float]] = (0.0, 0.0, 1.0)

_FINGER_TEMPLATE: Final = '{finger}'
_IGNORED_NAMES: Final = frozenset({'use_sim_time', 'start_type_description_service'})
_IGNORED_PREFIXES: Final = ('qos_overrides.', 'diagnostic_updater.')
_FINGER_NAME: Final = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
_TOPIC_NAME: Final = re.compile(r'(~/|/)?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*')


@dataclass(frozen=True)
class ParamSpec:
    """
    Specification of one parameter.

    Parameters
    ----------
    name : str
        Full name for a global parameter (``'object.material'``), name relative to
        ``contacts.<finger>.`` for a finger parameter (``'fingertip_radii'``).
    type : str
        One of :data:`PARAM_TYPES`.
    default : object
        Default value (arrays as tuples). In a finger parameter the string ``'{finger}'`` is
        replaced by the finger name. ``None`` only with ``required=True``.
    description : str
        One line for the ROS descriptor and the README table.
    unit : str
        SI unit, '' when dimensionless.
    minimum, maximum : float or None
        Bounds (element-wise for ``double_array``), inclusive unless ``exclusive_minimum`` /
        ``exclusive_maximum``. ROS ranges are inclusive only: a node maps an exclusive bound to
        the inclusive ROS range and relies on :func:`config_from_parameters` for the rest.
    read_only : bool
        Structural parameter: cannot change at run time.
    choices : tuple or None
        Allowed values (strings, or doubles such as ``wrench_sign``).
    length : int or None
        Fixed length of a ``double_array``.
    paper_default : object
        Default under ``model: paper`` (DESIGN.md section 3); ``None`` = same as ``default``.
    exclusive_minimum, exclusive_maximum : bool
        Make the bound strict.
    allow_infinite : bool
        Accept +-inf (``object_radius: .inf`` is a flat surface). NaN is never accepted.
    required : bool
        No default: the parameter must be given (``sensor_position``).
    """

    name: str
    type: str
    default: object
    description: str
    unit: str = ''
    minimum: float | None = None
    maximum: float | None = None
    read_only: bool = False
    choices: tuple | None = None
    length: int | None = None
    paper_default: object = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    allow_infinite: bool = False
    required: bool = False

    def __post_init__(self) -> None:
        if self.type not in PARAM_TYPES:
            raise ValueError(f'{self.name}: unknown parameter type {self.type!r}')
        if (self.default is None) != self.required:
            raise ValueError(f'{self.name}: default None if and only if required')

    def default_for(self, model: str = 'soft_finger', finger: str | None = None) -> object:
        """
        Give the default value under a model, for a finger.

        Parameters
        ----------
        model : str
            ``'soft_finger'`` or ``'paper'``.
        finger : str or None
            Finger name that replaces ``'{finger}'`` in a string default.

        Returns
        -------
        object
            The default (``None`` for a required parameter).
        """
        value = self.default
        if model == 'paper' and self.paper_default is not None:
            value = self.paper_default
        if finger is not None and isinstance(value, str):
            value = value.replace(_FINGER_TEMPLATE, finger)
        return value

    def full_name(self, finger: str | None = None) -> str:
        """
        Give the full parameter name.

        Parameters
        ----------
        finger : str or None
            Finger name for a finger parameter; ``None`` for a global one.

        Returns
        -------
        str
            ``name`` or ``contacts.<finger>.<name>``.
        """
        return self.name if finger is None else f'contacts.{finger}.{self.name}'

    def constraint_text(self) -> str:
        """
        Describe the bounds, length and choices in words.

        Returns
        -------
        str
            E.g. ``'> 0'``, ``'in (0, 30]'``, ``'one of: tangent, secant'``; '' if unconstrained.
        """
        parts = []
        if self.choices is not None:
            parts.append('one of: ' + ', '.join(_fmt(c) for c in self.choices))
        if self.length is not None:
            parts.append(f'length {self.length}')
        bound = _bound_text(self)
        if bound:
            parts.append(('each ' if self.type == 'double_array' else '') + bound)
        return '; '.join(parts)


def _fmt(value: object) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        if math.isinf(value):
            return '.inf' if value > 0 else '-.inf'
        if math.isnan(value) or value != int(value):
            return format(value, '.6g')
        return repr(value)
    if isinstance(value, str):
        return value if value else "''"
    if isinstance(value, (tuple, list)):
        return '[' + ', '.join(_fmt(v) for v in value) + ']'
    return repr(value)


def _bound_text(spec: ParamSpec) -> str:
    lo, hi = spec.minimum, spec.maximum
    if lo is None and hi is None:
        return ''
    if hi is None:
        return f"{'>' if spec.exclusive_minimum else '>='} {_fmt(lo)}"
    if lo is None:
        return f"{'<' if spec.exclusive_maximum else '<='} {_fmt(hi)}"
    left = '(' if spec.exclusive_minimum else '['
    right = ')' if spec.exclusive_maximum else ']'
    return f'in {left}{_fmt(lo)}, {_fmt(hi)}{right}'


_P = ParamSpec

#: Global parameters (full names), in DESIGN.md section 4 order, then the extensions.
GLOBAL_PARAMETERS: Final[tuple[ParamSpec, ...]] = (
    _P('grasp_frame', 'string', 'object',
       'frame of the grasp; its origin is the nominal object centre of mass, K is assembled '
       'about it (non-empty, no leading /)', read_only=True),
    _P('fingers', 'string_array', ('f1', 'f2', 'f3'),
       'finger names (unique, at least one); each needs a contacts.<finger> block',
       read_only=True),
    _P('model', 'string', 'soft_finger',
       'contact model: soft_finger (two tangent axes in K_c) or paper (eq. 20 literally, one '
       'tangent); paper also changes the defaults of normal_stiffness, partial_slip and index',
       read_only=True, choices=MODELS),
    _P('normal_stiffness', 'string', 'tangent',
       'Hertz normal stiffness: tangent dP/d(delta) = 2 a E* or secant P/delta (eq. 39)',
       choices=('tangent', 'secant'), paper_default='secant'),
    _P('partial_slip', 'bool', True,
       'Mindlin/Lubkin partial-slip softening kt0 (1 - Q/(mu P))^(1/3), k_tau0 (b/a)^3',
       paper_default=False),
    _P('geometric_stiffness', 'bool', False,
       'add the preload/curvature stiffness (CONTACT_MECHANICS section 5)'),
    _P('friction_coefficient', 'double', 0.8, 'Coulomb friction coefficient mu',
       minimum=0.0, exclusive_minimum=True),
    _P('index', 'string', 'scaled',
       'stability index: scaled = lambda_min(S K S), S = diag(I, I/L) [N/m]; raw = lambda_min(K) '
       'in SI', choices=('scaled', 'raw'), paper_default='raw'),
    _P('characteristic_length', 'double', 0.04,
       'L of the scaled index; 0.0 = RMS distance of the contacts from the grasp origin',
       unit='m', minimum=0.0),
    _P('min_contact_force', 'double', 0.2,
       'a finger whose normal force P is below this is not in contact', unit='N', minimum=0.0),
    _P('stability_threshold', 'double', 1000.0,
       'an index below this raises alert unstable (N/m for index scaled, SI for raw)',
       minimum=0.0),
    _P('slip_warning_ratio', 'double', 0.8,
       'friction use |f_t|/(mu P) or spin use above this raises alert slip_risk', minimum=0.0),
    _P('sync_slop', 'double', 0.0005,
       'one sample = one wrench per finger with stamps within this window', unit='s',
       minimum=0.0, exclusive_minimum=True),
    _P('stale_timeout', 'double', 0.1,
       'a finger whose last stamp is this far behind the newest raises alert stale '
       '(must exceed sync_slop)', unit='s', minimum=0.0, exclusive_minimum=True),
    _P('sync_wait_timeout', 'double', 0.5,
       'longest the node waits (arrival time) for a finger whose messages lag behind the '
       "others' before going on without it; the stamps alone decide each sample, this only "
       'bounds the wait (a busy executor or a DDS resend delays one topic); 0.0 = stamps '
       'only (for streams published faster than real time)', unit='s',
       minimum=0.0),
    _P('hertz_validity_ratio', 'double', 0.2,
       'a / min(R1, |R2|) above this raises alert hertz_validity', minimum=0.0),
    _P('tare_samples', 'integer', 100, 'samples averaged per finger by ~/tare', minimum=1),
    _P('tare_at_start', 'bool', False,
       'tare on the first tare_samples messages of each finger (fingers open at start)'),
    _P('wrench_filter_cutoff', 'double', 0.0,
       'first-order low-pass per finger on the stamps; 0.0 = off', unit='Hz', minimum=0.0),
    _P('alert_clear_samples', 'integer', 20,
       'consecutive samples a condition must be false before its alert clears', minimum=1),
    _P('alert_hysteresis', 'double', 0.1,
       'relative hysteresis h: unstable clears only above stability_threshold (1 + h), '
       'slip_risk only below slip_warning_ratio (1 - h)', minimum=0.0, maximum=1.0,
       exclusive_maximum=True),
    _P('max_force', 'double', 2000.0, 'a wrench with a larger |f| is bad_input', unit='N',
       minimum=0.0, exclusive_minimum=True),
    _P('max_torque', 'double', 200.0, 'a wrench with a larger |m| is bad_input', unit='N m',
       minimum=0.0, exclusive_minimum=True),
    _P('marker_rate', 'double', 30.0, 'maximum rate of ~/markers', unit='Hz',
       minimum=0.0, maximum=30.0, exclusive_minimum=True),
    _P('diagnostic_period', 'double', 1.0, 'period of /diagnostics (also sent on change)',
       unit='s', minimum=0.0, exclusive_minimum=True),
    _P('executor', 'string', 'events',
       "the node's executor: events = rclpy.experimental.EventsExecutor (about half the "
       'per-message cost; single_threaded where this rclpy lacks it), single_threaded = '
       "rclpy's default", read_only=True, choices=('events', 'single_threaded')),
    _P('object.material', 'string', 'aluminium',
       "object material: a library name (case-insensitive, 'aluminum' accepted) or custom"),
    _P('object.youngs_modulus', 'double', 0.0,
       'object E, read only with object.material: custom (then > 0)', unit='Pa', minimum=0.0),
    _P('object.poisson_ratio', 'double', 0.0,
       'object nu, read only with object.material: custom', minimum=-1.0, maximum=0.5,
       exclusive_minimum=True),
    _P('object.shear_modulus', 'double', 0.0,
       'object G, read only with object.material: custom; 0.0 = E/(2(1+nu))', unit='Pa',
       minimum=0.0),
)

#: The ``object.*`` subset of :data:`GLOBAL_PARAMETERS`.
OBJECT_PARAMETERS: Final[tuple[ParamSpec, ...]] = tuple(
    p for p in GLOBAL_PARAMETERS if p.name.startswith('object.'))

#: Per-finger parameters, names relative to ``contacts.<finger>.``.
FINGER_PARAMETERS: Final[tuple[ParamSpec, ...]] = (
    _P('wrench_topic', 'string', '{finger}/wrench',
       'geometry_msgs/WrenchStamped input topic (default relative: <finger>/wrench)',
       read_only=True),
    _P('frame_id', 'string', '', "expected header.frame_id; '' = not checked", read_only=True),
    _P('wrench_sign', 'double', 1.0,
       '+1.0: the sensor reports the wrench the object applies on the fingertip; -1.0: its '
       'reaction', choices=(1.0, -1.0)),
    _P('sensor_position', 'double_array', None, 'sensor origin in grasp_frame', unit='m',
       length=3, required=True),
    _P('sensor_orientation', 'double_array', (0.0, 0.0, 0.0, 1.0),
       'sensor frame in grasp_frame, quaternion x y z w (unit within 1e-3, then normalised)',
       length=4),
    _P('fingertip_center', 'double_array', (0.0, 0.0, 0.0),
       'ellipsoid centre in the sensor frame', unit='m', length=3),
    _P('fingertip_radii', 'double_array', (0.01, 0.01, 0.01),
       'ellipsoid semi-axes along the sensor axes', unit='m', length=3, minimum=0.0,
       exclusive_minimum=True),
    _P('fingertip_material', 'string', 'rubber',
       'fingertip material: a library name or custom (then fingertip_youngs_modulus, ... apply)'),
    _P('object_radius', 'double', 0.04,
       'signed local radius of the object at this contact: > 0 convex, .inf flat, < 0 concave '
       '(|R2| must exceed the fingertip radius of curvature); not 0', unit='m',
       allow_infinite=True),
    _P('fingertip_youngs_modulus', 'double', 0.0,
       'fingertip E, read only with fingertip_material: custom (then > 0)', unit='Pa',
       minimum=0.0),
    _P('fingertip_poisson_ratio', 'double', 0.0,
       'fingertip nu, read only with fingertip_material: custom', minimum=-1.0, maximum=0.5,
       exclusive_minimum=True),
    _P('fingertip_shear_modulus', 'double', 0.0,
       'fingertip G, read only with fingertip_material: custom; 0.0 = E/(2(1+nu))', unit='Pa',
       minimum=0.0),
    _P('fingertip_facing', 'double_array', (0.0, 0.0, 0.0),
       'direction (sensor frame) the usable fingertip surface faces; [0, 0, 0] = towards the '
       'grasp origin, from the pose (sensor +z if degenerate)', length=3),
    _P('fingertip_half_angle', 'double', math.pi / 2,
       'sensed contact normals must lie within this angle of the facing direction, else '
       'sign_inverted / inconsistent', unit='rad', minimum=0.0, maximum=math.pi,
       exclusive_minimum=True),
)

_GLOBAL_BY_NAME: Final[dict[str, ParamSpec]] = {p.name: p for p in GLOBAL_PARAMETERS}
_FINGER_BY_NAME: Final[dict[str, ParamSpec]] = {p.name: p for p in FINGER_PARAMETERS}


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
    """

    name: str
    wrench_topic: str
    frame_id: str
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


@dataclass(frozen=True, eq=False)
class GraspConfig:
    """
    Resolved, validated configuration of the whole monitor.

    Every global parameter of DESIGN.md section 4 is a typed field; ``object.*`` is resolved
    into ``object_material``, ``contacts.<finger>.*`` into ``contacts`` (in ``fingers`` order).
    ``parameters`` holds the flat resolved values (full names, defaults applied, numbers as
    float/int, arrays as tuples): a run-time change is applied by re-validating the merged dict,
    see :meth:`with_changes`.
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
    sync_wait_timeout: float
    hertz_validity_ratio: float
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
    object_material: Material
    contacts: tuple[FingerConfig, ...]
    parameters: dict[str, object] = field(default_factory=dict)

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
                    same = _coerce(spec, value, name) == old
                except GraspConfigError:
                    same = False
                if not same:
                    raise GraspConfigError(
                        name, 'is read-only (structural); restart the node to change it')
        merged = dict(self.parameters)
        merged.update(changes)
        return config_from_parameters(merged)


# --------------------------------------------------------------------------------------------
# Spec queries
# --------------------------------------------------------------------------------------------

def defaults_for_model(model: str) -> dict[str, object]:
    """
    Give the global defaults under a model.

    The node declares ``model`` first, then the other parameters with these defaults, so that
    ``model: paper`` switches ``normal_stiffness``, ``partial_slip`` and ``index`` to
    ``secant``, ``false``, ``raw`` unless they are set explicitly (DESIGN.md section 3).

    Parameters
    ----------
    model : str
        ``'soft_finger'`` or ``'paper'``.

    Returns
    -------
    dict
        Full name -> default, for every global parameter.

    Raises
    ------
    GraspConfigError
        If ``model`` is unknown.
    """
    model = _coerce(_GLOBAL_BY_NAME['model'], model, 'model')
    return {p.name: p.default_for(model) for p in GLOBAL_PARAMETERS}


def finger_parameters(finger: str) -> tuple[ParamSpec, ...]:
    """
    Give the finger parameter specs with full names and the finger's defaults.

    Parameters
    ----------
    finger : str
        Finger name.

    Returns
    -------
    tuple of ParamSpec
        ``contacts.<finger>.<name>`` specs, ``'{finger}'`` resolved in defaults.
    """
    out = []
    for spec in FINGER_PARAMETERS:
        default = spec.default_for(finger=finger)
        out.append(dataclasses.replace(spec, name=spec.full_name(finger), default=default))
    return tuple(out)


def finger_defaults(finger: str) -> dict[str, object]:
    """
    Give a finger's defaults by full name.

    Parameters
    ----------
    finger : str
        Finger name.

    Returns
    -------
    dict
        ``contacts.<finger>.<name>`` -> default; required parameters (``sensor_position``) are
        left out.
    """
    return {spec.full_name(finger): spec.default_for(finger=finger)
            for spec in FINGER_PARAMETERS if not spec.required}


def parameter_spec(name: str) -> ParamSpec | None:
    """
    Find the spec of a full parameter name.

    Parameters
    ----------
    name : str
        ``'stability_threshold'``, ``'contacts.f1.fingertip_radii'``, ...

    Returns
    -------
    ParamSpec or None
        The spec (the relative finger spec for ``contacts.*`` names), ``None`` if unknown.
    """
    if name in _GLOBAL_BY_NAME:
        return _GLOBAL_BY_NAME[name]
    if name.startswith('contacts.'):
        _, sep, sub = name[len('contacts.'):].partition('.')
        if sep:
            return _FINGER_BY_NAME.get(sub)
    return None


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------

def _is_real(value: object) -> bool:
    # bool is an int subclass and numpy.bool_ is not numbers.Real: a flag is never a number.
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _check_bounds(spec: ParamSpec, x: float, name: str, what: str = '') -> None:
    lo, hi = spec.minimum, spec.maximum
    bad = ((lo is not None and (x <= lo if spec.exclusive_minimum else x < lo))
           or (hi is not None and (x >= hi if spec.exclusive_maximum else x > hi)))
    if bad:
        raise GraspConfigError(name, f'{what}must be {_bound_text(spec)} (got {_fmt(x)})')


def _coerce_double(spec: ParamSpec, value: object, name: str, what: str = '') -> float:
    if not _is_real(value):
        raise GraspConfigError(name, f'{what}must be a number (got {value!r})')
    try:
        x = float(value)
    except OverflowError:
        raise GraspConfigError(name, f'{what}must be finite (got {value!r})') from None
    if math.isnan(x):
        raise GraspConfigError(name, f'{what}must not be NaN')
    if math.isinf(x) and not spec.allow_infinite:
        raise GraspConfigError(name, f'{what}must be finite (got {_fmt(x)})')
    _check_bounds(spec, x, name, what)
    return x


def _as_sequence(value: object, name: str, kind: str) -> list:
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise GraspConfigError(name, f'must be a list of {kind} (got an array of shape '
                                         f'{value.shape})')
        return value.tolist()
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, array.array)):
        raise GraspConfigError(name, f'must be a list of {kind} (got {value!r})')
    return list(value)


def _coerce(spec: ParamSpec, value: object, name: str) -> object:
    """Check one value against its spec and return it in canonical form."""
    kind = spec.type
    if kind == 'double':
        x = _coerce_double(spec, value, name)
        if spec.choices is not None and x not in spec.choices:
            raise GraspConfigError(name, f'must be {" or ".join(_fmt(c) for c in spec.choices)} '
                                         f'(got {value!r})')
        return x
    if kind == 'integer':
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise GraspConfigError(name, f'must be an integer (got {value!r})')
        n = int(value)
        _check_bounds(spec, n, name)
        return n
    if kind == 'bool':
        if not isinstance(value, (bool, np.bool_)):
            raise GraspConfigError(name, f'must be true or false (got {value!r})')
        return bool(value)
    if kind == 'string':
        if not isinstance(value, str):
            raise GraspConfigError(name, f'must be a string (got {value!r})')
        if spec.choices is not None and value not in spec.choices:
            raise GraspConfigError(
                name, f'must be one of {", ".join(spec.choices)} (got {value!r})')
        return value
    if kind == 'string_array':
        items = _as_sequence(value, name, 'strings')
        for i, item in enumerate(items):
            if not isinstance(item, str):
                raise GraspConfigError(name, f'element {i} must be a string (got {item!r})')
        return tuple(items)
    # double_array
    items = _as_sequence(value, name, 'numbers')
    if spec.length is not None and len(items) != spec.length:
        raise GraspConfigError(
            name, f'must have {spec.length} elements (got {len(items)}: {items!r})')
    return tuple(_coerce_double(spec, item, name, f'element {i} ')
                 for i, item in enumerate(items))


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
    )


def config_from_parameters(values: Mapping[str, object]) -> GraspConfig:
    """
    Validate flat parameters and resolve them into a :class:`GraspConfig`.

    Parameters
    ----------
    values : Mapping
        Full dotted names (``'object.material'``, ``'contacts.f1.fingertip_radii'``) to values
        as a YAML file or rclpy gives them. Missing parameters take their defaults (under
        ``model: paper`` the paper's defaults of DESIGN.md section 3); an integer is accepted
        where a double (or a list of doubles) is expected.

    Returns
    -------
    GraspConfig

    Raises
    ------
    GraspConfigError
        Naming the offending parameter in full: unknown names, wrong types (a bool is never a
        number), wrong lengths, out-of-range values, unknown choices or materials, a missing
        ``contacts.<finger>`` block or ``sensor_position``, duplicate fingers, a non-unit
        quaternion, a conforming concave contact, ``stale_timeout <= sync_slop``, ...
    """
    given: dict[str, object] = {}
    for name, value in values.items():
        if not isinstance(name, str):
            raise GraspConfigError(repr(name), 'parameter names must be strings')
        if not _ignored(name):
            given[name] = value

    def pick(spec: ParamSpec, full: str, default: object) -> object:
        if full in given:
            return _coerce(spec, given[full], full)
        if spec.required:
            raise GraspConfigError(full, 'is required')
        return _coerce(spec, default, full)

    model_spec = _GLOBAL_BY_NAME['model']
    model = pick(model_spec, 'model', model_spec.default)
    fingers = pick(_GLOBAL_BY_NAME['fingers'], 'fingers', _GLOBAL_BY_NAME['fingers'].default)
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

    # Unknown names: a typo must not pass silently.
    for name in given:
        if name in _GLOBAL_BY_NAME:
            continue
        if name == 'contacts' or name.startswith('contacts.'):
            finger, sep, sub = name[len('contacts.'):].partition('.')
            if not sep or not finger:
                raise GraspConfigError(
                    name, 'must be a block of finger parameters (contacts.<finger>.<name>)')
            if finger not in fingers:
                raise GraspConfigError(
                    f'contacts.{finger}', f'is not listed in fingers {list(fingers)}'
                    + _suggest(finger, fingers))
            if sub not in _FINGER_BY_NAME:
                raise GraspConfigError(
                    name, 'unknown finger parameter' + _suggest(sub, list(_FINGER_BY_NAME)))
            continue
        raise GraspConfigError(name, 'unknown parameter' + _suggest(name, list(_GLOBAL_BY_NAME)))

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
            'stale_timeout', f"must be > sync_slop = {_fmt(flat['sync_slop'])} s (got "
                             f"{_fmt(flat['stale_timeout'])})")
    object_material = _material(flat, 'object.material', 'object.')

    contacts = []
    for finger in fingers:
        prefix = f'contacts.{finger}.'
        if not any(name.startswith(prefix) for name in given):
            raise GraspConfigError(
                f'contacts.{finger}',
                f'missing: every finger in fingers needs a contacts.{finger} block with at '
                'least sensor_position')
        for spec in FINGER_PARAMETERS:
            full = spec.full_name(finger)
            flat[full] = pick(spec, full, spec.default_for(model, finger))
        contacts.append(_finger_config(finger, flat))

    typed = {spec.name: flat[spec.name] for spec in GLOBAL_PARAMETERS
             if not spec.name.startswith('object.')}
    return GraspConfig(
        **typed, object_material=object_material, contacts=tuple(contacts), parameters=flat)


# --------------------------------------------------------------------------------------------
# YAML
# --------------------------------------------------------------------------------------------

class _Loader(yaml.SafeLoader):
    """
    Safe YAML loader that reads scalars as rcl_yaml_param_parser does.

    PyYAML follows YAML 1.1, where ``2.5e6`` and ``1e-3`` are strings (a float needs a dot
    and a signed exponent); ROS reads them as doubles, so this loader does too. Duplicate keys
    are errors instead of silently keeping the last one.
    """


_Loader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$'),
    list('-+0123456789.'))


def _construct_mapping(loader: _Loader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)
    out: dict = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            duplicate = key in out
        except TypeError:
            raise yaml.constructor.ConstructorError(
                'while constructing a mapping', node.start_mark,
                f'unhashable key {key!r}', key_node.start_mark) from None
        if duplicate:
            raise yaml.constructor.ConstructorError(
                'while constructing a mapping', node.start_mark,
                f'duplicate key {key!r}', key_node.start_mark)
        out[key] = loader.construct_object(value_node, deep=True)
    return out


_Loader.add_constructor('tag:yaml.org,2002:map', _construct_mapping)


def flatten_parameters(tree: Mapping[str, object], prefix: str = '') -> dict[str, object]:
    """
    Flatten a nested ``ros__parameters`` mapping into dotted names.

    Parameters
    ----------
    tree : Mapping
        E.g. ``{'object': {'material': 'rubber'}}``.
    prefix : str
        Prepended to every name (used in recursion).

    Returns
    -------
    dict
        E.g. ``{'object.material': 'rubber'}``; lists stay values.

    Raises
    ------
    GraspConfigError
        For a key that is not a non-empty string.
    """
    flat: dict[str, object] = {}
    for key, value in tree.items():
        if not isinstance(key, str) or not key:
            raise GraspConfigError(
                f'{prefix}{key}', f'parameter names must be non-empty strings (got {key!r})')
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, name + '.'))
        else:
            flat[name] = value
    return flat


def _node_blocks(tree: Mapping, path: str, where: str, layout: str) -> list[tuple[str, Mapping]]:
    blocks = []
    for key, value in tree.items():
        name = f'{path}/{key}' if path else str(key)
        if isinstance(value, Mapping) and 'ros__parameters' in value:
            params = value['ros__parameters']
            extra = [k for k in value if k != 'ros__parameters']
            if extra:
                raise GraspConfigError(
                    where, f"unexpected keys beside 'ros__parameters' under {name!r}: {extra}")
            if params is None:
                params = {}
            if not isinstance(params, Mapping):
                raise GraspConfigError(
                    where, f"'ros__parameters' under {name!r} must be a mapping (got {params!r})")
            blocks.append((name, params))
        elif (isinstance(value, Mapping) and value
              and all(isinstance(v, Mapping) for v in value.values())):
            blocks.extend(_node_blocks(value, name, where, layout))  # a namespace level
        else:
            raise GraspConfigError(
                where, f"key {name!r} does not hold 'ros__parameters'; {layout}")
    return blocks


def _matches_node(key: str, node_name: str) -> bool:
    k = key.replace('//', '/').strip()
    if k in ('/**', '**', '/*', '*'):
        return True
    k = k.lstrip('/')
    return k == node_name or k.endswith('/' + node_name)


def load_parameters(path: str | os.PathLike, node_name: str = 'grasp_monitor') -> dict:
    """
    Read a ROS 2 parameter file into flat parameters.

    Parameters
    ----------
    path : str or os.PathLike
        YAML file in the ROS 2 layout: a top key ``/**`` or a node name (``grasp_monitor``,
        ``/grasp_monitor``, optionally under namespace keys) holding ``ros__parameters``.
    node_name : str
        With several node blocks, those for ``/**`` and for this node are merged in file order;
        a single block is used whatever its key.

    Returns
    -------
    dict
        Flat dotted names to values (``.inf`` / ``-.inf`` are floats; ``2.5e6`` is a float as
        in ROS).

    Raises
    ------
    GraspConfigError
        Named after the file, for an unreadable file, invalid YAML or a wrong layout.
    """
    where = os.fspath(path)
    try:
        with open(where, encoding='utf-8') as stream:
            text = stream.read()
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, 'strerror', None) or str(exc)
        raise GraspConfigError(where, f'cannot read parameter file: {reason}') from None
    try:
        tree = yaml.load(text, Loader=_Loader)  # a SafeLoader subclass: no arbitrary objects
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        problem = getattr(exc, 'problem', None) or str(exc)
        at = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
        raise GraspConfigError(where, f'not valid YAML: {problem}{at}') from None
    layout = "expected a top key '/**' or a node name holding 'ros__parameters'"
    if tree is None:
        raise GraspConfigError(where, f'the file is empty; {layout}')
    if not isinstance(tree, Mapping):
        raise GraspConfigError(where, f'{layout} (got a {type(tree).__name__})')
    every = _node_blocks(tree, '', where, layout)
    if not every:
        raise GraspConfigError(where, f'the file is empty; {layout}')
    blocks = every
    if len(every) > 1:
        blocks = [(k, b) for k, b in every if _matches_node(k, node_name)]
        if not blocks:
            raise GraspConfigError(
                where, f"no block for '/**' or node {node_name!r} among {[k for k, _ in every]}")
    flat: dict[str, object] = {}
    for _, params in blocks:
        flat.update(flatten_parameters(params))
    return flat


def load_config(path: str | os.PathLike, node_name: str = 'grasp_monitor') -> GraspConfig:
    """
    Read and validate a parameter file (the node's ``--params-file``).

    Parameters
    ----------
    path : str or os.PathLike
        YAML file, see :func:`load_parameters`.
    node_name : str
        Node whose block is read when the file has several.

    Returns
    -------
    GraspConfig

    Raises
    ------
    GraspConfigError
        Named after the parameter (the file is mentioned in the problem), or after the file for
        layout errors.
    """
    params = load_parameters(path, node_name)
    try:
        return config_from_parameters(params)
    except GraspConfigError as exc:
        raise GraspConfigError(exc.parameter, f'{exc.problem} (in {os.fspath(path)})') from None


# --------------------------------------------------------------------------------------------
# Documentation
# --------------------------------------------------------------------------------------------

def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def parameter_table_markdown() -> str:
    """
    Render the parameter spec as a Markdown table for the README.

    Returns
    -------
    str
        Columns name, type, default, unit, read-only, description (with constraints and the
        ``model: paper`` default); finger parameters appear as ``contacts.<finger>.<name>``.
    """
    lines = ['| name | type | default | unit | read-only | description |',
             '|---|---|---|---|---|---|']
    rows = [(p, p.name) for p in GLOBAL_PARAMETERS]
    rows += [(p, f'contacts.<finger>.{p.name}') for p in FINGER_PARAMETERS]
    for spec, name in rows:
        default = 'required' if spec.required else f'`{_fmt(spec.default)}`'
        if spec.paper_default is not None:
            default += f' (paper: `{_fmt(spec.paper_default)}`)'
        description = spec.description
        constraint = spec.constraint_text()
        if constraint:
            description += f' [{constraint}]'
        lines.append(
            f'| `{_cell(name)}` | {spec.type} | {_cell(default)} | {_cell(spec.unit)} | '
            f"{'yes' if spec.read_only else 'no'} | {_cell(description)} |")
    return '\n'.join(lines) + '\n'
