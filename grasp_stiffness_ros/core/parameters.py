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
The parameter specification: every parameter's name, type, default, bounds and description.

One spec serves the node (it declares its ROS parameters from :data:`GLOBAL_PARAMETERS` and
:data:`FINGER_PARAMETERS`), the offline tools (:mod:`~grasp_stiffness_ros.core.param_file`
reads the same YAML file), the validation (:mod:`~grasp_stiffness_ros.core.config`) and the
README's parameter table (:mod:`~grasp_stiffness_ros.core.param_docs`). This module also checks
one value against its spec (:func:`coerce_value`); the rules that tie several parameters
together live in :func:`~grasp_stiffness_ros.core.config.config_from_parameters`.

Parameter layout: global names at the top level (``object.*`` included), per-finger names under
``contacts.<finger>.`` for every finger listed in ``fingers`` (the ros2_control ``__map_<key>``
idiom, ROS_CONVENTIONS.md A4).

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

Bounds (issue #14). Every number has a stated range, so that no value that passes the
validation can stall or overflow the node later: a period or timeout is bounded below (a timer
firing at GHz starves the input callbacks) and above (nanosecond timer periods must fit in
int64); a count is bounded by what the node can wait for (:data:`MAX_SAMPLES`, 100 s at 1 kHz);
a position lies within :data:`REACH_M` of the grasp origin, a fingertip's offset and semi-axes
within :data:`FINGERTIP_SIZE_M`; moduli, forces, masses and ratios are finite and within a
physical range. The bounds are part of the spec, so the ROS descriptors, the generated
parameter tables (:mod:`~grasp_stiffness_ros.core.param_docs`) and the messages of
:func:`coerce_value` all state them; ``grasp-stiffness params``, ``load_config``, the node's
declaration and its run-time changes all go through :func:`coerce_value`.

The module is over 500 lines because the spec table alone is about 300 of them; the per-value
check stays beside the spec it reads.
"""
from __future__ import annotations

import array
from collections.abc import Sequence
import dataclasses
from dataclasses import dataclass
import math
import numbers
from types import MappingProxyType
from typing import Final, Mapping

import numpy as np

from .errors import GraspConfigError

__all__ = [
    'PARAM_TYPES', 'MODELS', 'ParamSpec', 'GLOBAL_PARAMETERS', 'OBJECT_PARAMETERS',
    'FINGER_PARAMETERS', 'GLOBAL_BY_NAME', 'FINGER_BY_NAME', 'defaults_for_model',
    'finger_parameters', 'finger_defaults', 'parameter_spec', 'coerce_value', 'format_value',
    'bound_text', 'REACH_M', 'FINGERTIP_SIZE_M', 'MIN_TIMEOUT_S', 'MAX_PERIOD_S', 'MAX_SAMPLES',
    'MAX_MODULUS_PA', 'MIN_DIAGNOSTIC_PERIOD_S',
]

#: Parameter types, named as ROS 2 names them (rcl_interfaces/ParameterType).
PARAM_TYPES: Final[tuple[str, ...]] = (
    'double', 'integer', 'bool', 'string', 'string_array', 'double_array')

#: Values of ``model``.
MODELS: Final[tuple[str, ...]] = ('soft_finger', 'paper')

_FINGER_TEMPLATE: Final = '{finger}'

#: Reach of a position in ``grasp_frame`` (``sensor_position``), per axis [m].
REACH_M: Final[float] = 10.0
#: Largest fingertip offset from its sensor and largest semi-axis, per axis [m].
FINGERTIP_SIZE_M: Final[float] = 1.0
#: Shortest timeout [s]: one sample period at 1 kHz.
MIN_TIMEOUT_S: Final[float] = 0.001
#: Longest period or timeout [s] (an hour; its nanoseconds fit an int64 timer period).
MAX_PERIOD_S: Final[float] = 3600.0
#: Shortest ``diagnostic_period`` [s]: /diagnostics is a status topic (diagnostic_updater
#: publishes it at 1 Hz); 10 Hz at most keeps its cost off the 1 kHz input path (at 1e-9 s the
#: node sent ~800 per second and computed 11 % of its samples, issue #14).
MIN_DIAGNOSTIC_PERIOD_S: Final[float] = 0.1
#: Largest sample count (``tare_samples``, ``alert_clear_samples``): 100 s at 1 kHz.
MAX_SAMPLES: Final[int] = 100_000
#: Largest elastic modulus [Pa]: ten times diamond's (E = 1.2e12 Pa).
MAX_MODULUS_PA: Final[float] = 1e13


@dataclass(frozen=True)
class ParamSpec:
    """
    Specification of one parameter.

    Parameters
    ----------
    name : str
        Full name for a global parameter (``'object.material'``), name relative to
        ``contacts.<finger>.`` for a finger parameter (``'fingertip_radii'``).
    param_type : str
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
        Default under ``model: paper`` (docs/design.md §3); ``None`` = same as ``default``.
    exclusive_minimum, exclusive_maximum : bool
        Make the bound strict.
    allow_infinite : bool
        Accept +-inf beyond the bounds, which then apply to the finite values
        (``object_radius: .inf`` is a flat surface). NaN is never accepted.
    required : bool
        No default: the parameter must be given (``sensor_position``).

    """

    name: str
    param_type: str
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
        if self.param_type not in PARAM_TYPES:
            raise ValueError(f'{self.name}: unknown parameter type {self.param_type!r}')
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
            parts.append('one of: ' + ', '.join(format_value(c) for c in self.choices))
        if self.length is not None:
            parts.append(f'length {self.length}')
        bound = bound_text(self)
        if bound:
            if self.allow_infinite:
                bound += ' or .inf / -.inf'
            parts.append(('each ' if self.param_type == 'double_array' else '') + bound)
        return '; '.join(parts)


def format_value(value: object) -> str:
    """Write a value as YAML would (``true``, ``.inf``, ``[0.0, 1.0]``, ``''``) for messages."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        if math.isinf(value):
            return '.inf' if value > 0 else '-.inf'
        if math.isnan(value) or value != int(value) or abs(value) >= 1e6:
            return format(value, '.6g')  # 1e+13, not 10000000000000.0
        return repr(value)
    if isinstance(value, str):
        return value if value else "''"
    if isinstance(value, (tuple, list)):
        return '[' + ', '.join(format_value(v) for v in value) + ']'
    return repr(value)


def bound_text(spec: ParamSpec) -> str:
    """Describe a spec's bounds: ``'> 0'``, ``'in (0, 30]'``; '' when it has none."""
    lo, hi = spec.minimum, spec.maximum
    if lo is None and hi is None:
        return ''
    if hi is None:
        return f"{'>' if spec.exclusive_minimum else '>='} {format_value(lo)}"
    if lo is None:
        return f"{'<' if spec.exclusive_maximum else '<='} {format_value(hi)}"
    left = '(' if spec.exclusive_minimum else '['
    right = ')' if spec.exclusive_maximum else ']'
    return f'in {left}{format_value(lo)}, {format_value(hi)}{right}'


_P = ParamSpec

#: Global parameters (full names), in docs/design.md §4 order, then the extensions.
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
       'add the preload/curvature stiffness (docs/contact_mechanics.md §5)'),
    _P('friction_coefficient', 'double', 0.8, 'Coulomb friction coefficient mu',
       minimum=0.0, maximum=10.0, exclusive_minimum=True),
    _P('index', 'string', 'scaled',
       'stability index: scaled = lambda_min(S K S), S = diag(I, I/L) [N/m]; raw = lambda_min(K) '
       'in SI; frequency = lowest natural frequency of the held object [Hz] (needs object.mass '
       'and object.inertia)', choices=('scaled', 'raw', 'frequency'), paper_default='raw'),
    _P('characteristic_length', 'double', 0.04,
       'L of the scaled index; 0.0 = RMS distance of the contacts from the grasp origin',
       unit='m', minimum=0.0, maximum=REACH_M),
    # -- grasp measures beyond the paper (core/measures.py)
    _P('alert_confidence', 'double', 0.0,
       'z of the unstable alert: raised when index + z index_std < stability_threshold (needs '
       'the contacts.<finger> noise std); 0.0 = off, the index alone', minimum=0.0,
       maximum=10.0),
    _P('ferrari_canny', 'bool', False,
       'compute the Ferrari-Canny epsilon (L1, 8-edge cones, torque / characteristic length) '
       'of the sensed contacts: every sample offline, at ferrari_canny_rate in the node'),
    _P('ferrari_canny_rate', 'double', 10.0,
       'rate of the epsilon computation in the node, on the latest sample', unit='Hz',
       minimum=0.0, maximum=100.0, exclusive_minimum=True),
    _P('min_contact_force', 'double', 0.2,
       'a finger whose normal force P is below this is not in contact', unit='N', minimum=0.0,
       maximum=1e4),
    _P('stability_threshold', 'double', 1000.0,
       'an index below this raises alert unstable (N/m for index scaled, SI for raw)',
       minimum=0.0, maximum=1e12),
    _P('slip_warning_ratio', 'double', 0.8,
       'friction use |f_t|/(mu P) or spin use above this raises alert slip_risk', minimum=0.0,
       maximum=10.0),
    _P('sync_slop', 'double', 0.0005,
       'one sample = one wrench per finger with stamps within this window', unit='s',
       minimum=0.0, maximum=1.0, exclusive_minimum=True),
    _P('stale_timeout', 'double', 0.1,
       'a finger whose last stamp is this far behind the newest raises alert stale '
       '(must exceed sync_slop)', unit='s', minimum=MIN_TIMEOUT_S, maximum=MAX_PERIOD_S),
    _P('pose_timeout', 'double', 0.1,
       'a finger with a pose_topic whose latest pose at or before a sample is older than this '
       '(or that has none) raises alert pose_stale', unit='s', minimum=MIN_TIMEOUT_S,
       maximum=MAX_PERIOD_S),
    _P('sync_wait_timeout', 'double', 0.5,
       'longest the node waits (arrival time) for a finger whose messages lag behind the '
       "others' before going on without it; the stamps alone decide each sample, this only "
       'bounds the wait (a busy executor or a DDS resend delays one topic); 0.0 = stamps '
       'only (for streams published faster than real time)', unit='s',
       minimum=0.0, maximum=60.0),
    _P('max_stamp_lead', 'double', 1.0,
       'a message stamped further ahead than this of the reference clock (the node: its '
       'clock at reception; analyze: the log time of the message) is rejected as stamp_ahead '
       '(bad_input for the finger) and never enters the synchronisation', unit='s',
       minimum=0.0, exclusive_minimum=True, maximum=3600.0),
    _P('hertz_validity_ratio', 'double', 0.2,
       'a / min(R1, |R2|) (largest contact semi-axis over the smallest principal radius) '
       'above this marks the Hertz caveat hertz_validity', minimum=0.0, maximum=10.0),
    _P('hertz_validity_alert', 'bool', False,
       'make the hertz_validity caveat an alert (WARN, in ~/alert and the level); by '
       'default it is only shown (<f>.hertz_caveat, /diagnostics hertz_validity)'),
    _P('tare_samples', 'integer', 100, 'samples averaged per finger by ~/tare', minimum=1,
       maximum=MAX_SAMPLES),
    _P('tare_at_start', 'bool', False,
       'tare on the first tare_samples messages of each finger (fingers open at start)'),
    _P('wrench_filter_cutoff', 'double', 0.0,
       'first-order low-pass per finger on the stamps; 0.0 = off', unit='Hz', minimum=0.0,
       maximum=1e4),
    _P('alert_clear_samples', 'integer', 20,
       'consecutive samples a condition must be false before its alert clears', minimum=1,
       maximum=MAX_SAMPLES),
    _P('alert_hysteresis', 'double', 0.1,
       'relative hysteresis h: unstable clears only above stability_threshold (1 + h), '
       'slip_risk only below slip_warning_ratio (1 - h)', minimum=0.0, maximum=1.0,
       exclusive_maximum=True),
    _P('max_force', 'double', 2000.0, 'a wrench with a larger |f| is bad_input', unit='N',
       minimum=0.0, maximum=1e6, exclusive_minimum=True),
    _P('max_torque', 'double', 200.0, 'a wrench with a larger |m| is bad_input', unit='N m',
       minimum=0.0, maximum=1e5, exclusive_minimum=True),
    _P('marker_rate', 'double', 30.0, 'maximum rate of ~/markers', unit='Hz',
       minimum=0.0, maximum=30.0, exclusive_minimum=True),
    _P('diagnostic_period', 'double', 1.0, 'period of /diagnostics (also sent on change)',
       unit='s', minimum=MIN_DIAGNOSTIC_PERIOD_S, maximum=60.0),
    _P('executor', 'string', 'events',
       "the node's executor: events = rclpy.experimental.EventsExecutor (about half the "
       'per-message cost; single_threaded where this rclpy lacks it), single_threaded = '
       "rclpy's default", read_only=True, choices=('events', 'single_threaded')),
    _P('object.material', 'string', 'aluminium',
       "object material: a library name (case-insensitive, 'aluminum' accepted) or custom"),
    _P('object.youngs_modulus', 'double', 0.0,
       'object E, read only with object.material: custom (then > 0)', unit='Pa', minimum=0.0,
       maximum=MAX_MODULUS_PA),
    _P('object.poisson_ratio', 'double', 0.0,
       'object nu, read only with object.material: custom', minimum=-1.0, maximum=0.5,
       exclusive_minimum=True),
    _P('object.shear_modulus', 'double', 0.0,
       'object G, read only with object.material: custom; 0.0 = E/(2(1+nu))', unit='Pa',
       minimum=0.0, maximum=MAX_MODULUS_PA),
    # -- the held object's inertia (natural frequency, core/measures.py)
    _P('object.mass', 'double', 0.0,
       'object mass for the natural frequency; 0.0 = not given', unit='kg', minimum=0.0,
       maximum=1e4),
    _P('object.inertia', 'double_array', (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
       'object inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the grasp_frame origin, in its axes '
       '(positive definite); all 0.0 = not given', unit='kg m^2', length=6, minimum=-1e4,
       maximum=1e4),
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
    _P('pose_topic', 'string', '',
       'geometry_msgs/PoseStamped of the sensor frame in grasp_frame, the live source of the '
       "sensor pose (latest at or before each sample's stamp); '' = off: sensor_position / "
       'sensor_orientation', read_only=True),
    _P('wrench_sign', 'double', 1.0,
       '+1.0: the sensor reports the wrench the object applies on the fingertip; -1.0: its '
       'reaction', choices=(1.0, -1.0)),
    _P('sensor_position', 'double_array', None, 'sensor origin in grasp_frame', unit='m',
       length=3, required=True, minimum=-REACH_M, maximum=REACH_M),
    _P('sensor_orientation', 'double_array', (0.0, 0.0, 0.0, 1.0),
       'sensor frame in grasp_frame, quaternion x y z w (unit within 1e-3, then normalised)',
       length=4),
    _P('fingertip_center', 'double_array', (0.0, 0.0, 0.0),
       'ellipsoid centre in the sensor frame', unit='m', length=3, minimum=-FINGERTIP_SIZE_M,
       maximum=FINGERTIP_SIZE_M),
    _P('fingertip_radii', 'double_array', (0.01, 0.01, 0.01),
       'ellipsoid semi-axes along the sensor axes', unit='m', length=3, minimum=0.0,
       maximum=FINGERTIP_SIZE_M, exclusive_minimum=True),
    _P('fingertip_material', 'string', 'rubber',
       'fingertip material: a library name or custom (then fingertip_youngs_modulus, ... apply)'),
    _P('object_radius', 'double', 0.04,
       'signed local radius of the object at this contact: > 0 convex, .inf flat, < 0 concave '
       '(|R2| must exceed the fingertip radius of curvature); not 0', unit='m',
       allow_infinite=True, minimum=-1000.0, maximum=1000.0),
    _P('fingertip_youngs_modulus', 'double', 0.0,
       'fingertip E, read only with fingertip_material: custom (then > 0)', unit='Pa',
       minimum=0.0, maximum=MAX_MODULUS_PA),
    _P('fingertip_poisson_ratio', 'double', 0.0,
       'fingertip nu, read only with fingertip_material: custom', minimum=-1.0, maximum=0.5,
       exclusive_minimum=True),
    _P('fingertip_shear_modulus', 'double', 0.0,
       'fingertip G, read only with fingertip_material: custom; 0.0 = E/(2(1+nu))', unit='Pa',
       minimum=0.0, maximum=MAX_MODULUS_PA),
    _P('fingertip_facing', 'double_array', (0.0, 0.0, 0.0),
       'direction (sensor frame) the usable fingertip surface faces; [0, 0, 0] = towards the '
       'grasp origin, from the pose (sensor +z if degenerate); any length, normalised', length=3,
       minimum=-1000.0, maximum=1000.0),
    _P('fingertip_half_angle', 'double', math.pi / 2,
       'sensed contact normals must lie within this angle of the facing direction, else '
       'sign_inverted / inconsistent', unit='rad', minimum=0.0, maximum=math.pi,
       exclusive_minimum=True),
    # -- sensor noise (index_std, core/measures.py)
    _P('force_noise_std', 'double', 0.0,
       'force noise standard deviation per axis, for index_std; 0.0 = unknown', unit='N',
       minimum=0.0, maximum=1e3),
    _P('torque_noise_std', 'double', 0.0,
       'torque noise standard deviation per axis, for index_std; 0.0 = unknown', unit='N m',
       minimum=0.0, maximum=1e2),
)

#: Global specs by full name (read-only).
GLOBAL_BY_NAME: Final[Mapping[str, ParamSpec]] = MappingProxyType(
    {p.name: p for p in GLOBAL_PARAMETERS})
#: Finger specs by name relative to ``contacts.<finger>.`` (read-only).
FINGER_BY_NAME: Final[Mapping[str, ParamSpec]] = MappingProxyType(
    {p.name: p for p in FINGER_PARAMETERS})


# --------------------------------------------------------------------------------------------
# Spec queries
# --------------------------------------------------------------------------------------------

def defaults_for_model(model: str) -> dict[str, object]:
    """
    Give the global defaults under a model.

    The node declares ``model`` first, then the other parameters with these defaults, so that
    ``model: paper`` switches ``normal_stiffness``, ``partial_slip`` and ``index`` to
    ``secant``, ``false``, ``raw`` unless they are set explicitly (docs/design.md §3).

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
    model = coerce_value(GLOBAL_BY_NAME['model'], model, 'model')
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
    if name in GLOBAL_BY_NAME:
        return GLOBAL_BY_NAME[name]
    if name.startswith('contacts.'):
        _, sep, sub = name[len('contacts.'):].partition('.')
        if sep:
            return FINGER_BY_NAME.get(sub)
    return None


# --------------------------------------------------------------------------------------------
# One value against its spec
# --------------------------------------------------------------------------------------------

def _is_real(value: object) -> bool:
    # bool is an int subclass and numpy.bool_ is not numbers.Real: a flag is never a number.
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _check_bounds(spec: ParamSpec, x: float, name: str, what: str = '') -> None:
    lo, hi = spec.minimum, spec.maximum
    bad = ((lo is not None and (x <= lo if spec.exclusive_minimum else x < lo))
           or (hi is not None and (x >= hi if spec.exclusive_maximum else x > hi)))
    if bad:
        raise GraspConfigError(name, f'{what}must be {bound_text(spec)} (got {format_value(x)})')


def _coerce_double(spec: ParamSpec, value: object, name: str, what: str = '') -> float:
    if not _is_real(value):
        raise GraspConfigError(name, f'{what}must be a number (got {value!r})')
    try:
        x = float(value)
    except OverflowError:
        raise GraspConfigError(name, f'{what}must be finite (got {value!r})') from None
    if math.isnan(x):
        raise GraspConfigError(name, f'{what}must not be NaN')
    if math.isinf(x):
        if spec.allow_infinite:
            return x
        raise GraspConfigError(name, f'{what}must be finite (got {format_value(x)})')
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


def coerce_value(spec: ParamSpec, value: object, name: str) -> object:
    """
    Check one value against its spec and return it in canonical form.

    Parameters
    ----------
    spec : ParamSpec
        The parameter's spec.
    value : object
        As a YAML file or rclpy gives it; an integer is accepted where a double (or a list of
        doubles) is expected, a bool never counts as a number.
    name : str
        Full parameter name for the error.

    Returns
    -------
    object
        ``float``, ``int``, ``bool``, ``str``, or a tuple for the array types.

    Raises
    ------
    GraspConfigError
        Naming the parameter: wrong type or length, NaN, out of bounds, not one of the choices.

    """
    kind = spec.param_type
    if kind == 'double':
        x = _coerce_double(spec, value, name)
        if spec.choices is not None and x not in spec.choices:
            allowed = ' or '.join(format_value(c) for c in spec.choices)
            raise GraspConfigError(name, f'must be {allowed} (got {value!r})')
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
