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
ROS parameters of the node, declared from the core's spec (:mod:`..core.parameters`).

Start-up (:meth:`NodeParameters.declare`):

1. The explicitly given values (parameter overrides from ``--params-file``, ``-p`` or
   ``parameter_overrides``) are validated with :func:`~..core.config.config_from_parameters`,
   exactly as the offline tools validate the same YAML file. An invalid value raises
   :class:`~..core.errors.GraspConfigError` naming the parameter before anything is declared;
   a name outside the spec (another node's parameter in a shared ``/**`` file, or a typo) is
   logged in one warning naming it, with a "did you mean" suggestion, and left undeclared.
2. ``model`` is declared first; every other global parameter is declared with the default of
   that model (:func:`~..core.parameters.defaults_for_model`: ``model: paper`` switches
   ``normal_stiffness``, ``partial_slip`` and ``index``) unless it was given; then
   ``contacts.<f>.*`` for each finger in ``fingers``.
3. Each parameter gets a ``ParameterDescriptor``: its ROS type, the description (unit and
   constraints in words), ``read_only`` for the structural ones and a
   ``FloatingPointRange``/``IntegerRange`` where the spec has bounds (an exclusive bound maps
   to the inclusive ROS range; the core enforces the strictness).

Integer literals. rclpy types a parameter statically from its declared default and rejects an
INTEGER value for a DOUBLE parameter, and rcl cannot even parse a YAML list that mixes integers
and doubles (``[0, 0.05, 0]``). Both are accepted here, as docs/design.md §4 requires:

* the values given at start-up are read from the node's overrides, coerced by the core
  (``1000`` -> ``1000.0``, ``[0, 1, 0]`` -> ``[0.0, 1.0, 0.0]``) and declared with
  ``ignore_override=True``, so the declared parameters are DOUBLE / DOUBLE_ARRAY;
* a run-time INTEGER (or INTEGER_ARRAY) for a double parameter is turned into a DOUBLE by a
  pre-set callback; the descriptors use ``dynamic_typing`` so that a value of a wrong type
  reaches the on-set callback and is rejected with the core's message naming the parameter
  (rclpy's own type error does not name it), and the stored values keep the spec's types;
* :func:`prepare_ros_args` (called by ``main``) rewrites a ``--params-file`` or ``-p`` value
  whose lists mix integers and doubles into a temporary copy with doubles only, before
  ``rclpy.init`` hands it to rcl.

Run time: an on-set callback validates the merged parameters with
:meth:`~..core.config.GraspConfig.with_changes` and rejects a change with the
``GraspConfigError`` text (which starts with the parameter's name); a post-set callback hands the
new configuration to the node, which applies it atomically (``MonitorCore.reconfigure`` runs in
the executor, between two messages).
"""
from __future__ import annotations

import math
import os
import re
import tempfile
from typing import Callable, Iterable, Mapping, Sequence

from rcl_interfaces.msg import (
    FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult)
from rclpy.exceptions import (
    InvalidParameterTypeException, InvalidParameterValueException, ParameterException)
from rclpy.node import Node
from rclpy.parameter import Parameter
import yaml

from ..core.config import config_from_parameters, GraspConfig, ignored_warning
from ..core.errors import GraspConfigError
from ..core.param_file import RosSafeLoader
from ..core.parameters import (
    defaults_for_model, FINGER_PARAMETERS, GLOBAL_PARAMETERS, parameter_spec, ParamSpec)

__all__ = ['NodeParameters', 'descriptor_for', 'prepare_ros_args', 'PreparedArgs',
           'coerce_parameter']

_ROS_TYPES = {
    'double': ParameterType.PARAMETER_DOUBLE,
    'integer': ParameterType.PARAMETER_INTEGER,
    'bool': ParameterType.PARAMETER_BOOL,
    'string': ParameterType.PARAMETER_STRING,
    'string_array': ParameterType.PARAMETER_STRING_ARRAY,
    'double_array': ParameterType.PARAMETER_DOUBLE_ARRAY,
}
_INT64_MAX = 2 ** 63 - 1


def descriptor_for(spec: ParamSpec, name: str) -> ParameterDescriptor:
    """
    Build the ``ParameterDescriptor`` of one parameter from its spec.

    Parameters
    ----------
    spec : ParamSpec
        The parameter's spec (:data:`~..core.parameters.GLOBAL_PARAMETERS` or
        :data:`~..core.parameters.FINGER_PARAMETERS`).
    name : str
        Full parameter name.

    Returns
    -------
    ParameterDescriptor
        Type, description (with the unit), constraints in words, read-only flag, and a range
        for a bounded ``double`` / ``integer`` (not for a double that also accepts +-inf;
        rclpy checks the range before the on-set callback, with its own message naming the
        parameter and the bounds). ``dynamic_typing`` is set so that rclpy does not reject a
        value of the wrong type with its own message (which does not name the parameter): the
        on-set callback rejects it with the core's message instead, so the stored values keep
        the spec's types.

    """
    description = spec.description + (f' [{spec.unit}]' if spec.unit else '')
    descriptor = ParameterDescriptor(
        name=name, type=_ROS_TYPES[spec.param_type], description=description,
        additional_constraints=spec.constraint_text(), read_only=spec.read_only,
        dynamic_typing=True)
    if spec.minimum is None and spec.maximum is None:
        return descriptor
    if spec.param_type == 'double' and spec.choices is None and not spec.allow_infinite:
        # (a ROS range would refuse the +-inf that allow_infinite accepts beyond the bounds)
        lo = -math.inf if spec.minimum is None else float(spec.minimum)
        hi = math.inf if spec.maximum is None else float(spec.maximum)
        descriptor.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi,
                                                              step=0.0)]
    elif spec.param_type == 'integer':
        lo = -_INT64_MAX - 1 if spec.minimum is None else int(math.ceil(spec.minimum))
        hi = _INT64_MAX if spec.maximum is None else int(math.floor(spec.maximum))
        descriptor.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    return descriptor


def coerce_parameter(parameter: Parameter) -> Parameter:
    """
    Turn an INTEGER (array) value for a double (array) parameter into a DOUBLE (array).

    Any other parameter is returned unchanged (the core validates it).
    """
    spec = parameter_spec(parameter.name)
    if spec is None:
        return parameter
    kind = parameter.type_
    if spec.param_type == 'double' and kind == Parameter.Type.INTEGER:
        return Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
    if spec.param_type == 'double_array' and kind == Parameter.Type.INTEGER_ARRAY:
        return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY,
                         [float(v) for v in parameter.value])
    return parameter


def _ros_value(value: object) -> object:
    """Convert a resolved core value as rclpy wants it (tuples -> lists)."""
    if isinstance(value, tuple):
        return list(value)
    return value


class NodeParameters:
    """
    The node's parameters: declaration from the spec and validated run-time updates.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the parameters.
    apply : callable
        ``apply(config)``, called with every accepted new :class:`GraspConfig` at run time.

    """

    def __init__(self, node: Node, apply: Callable[[GraspConfig], None]) -> None:
        self._node = node
        self._apply = apply
        self.config: GraspConfig | None = None
        self._pending: tuple[frozenset[str], GraspConfig] | None = None

    # ------------------------------------------------------------------ start-up
    def given_values(self) -> dict[str, object]:
        """
        Read the parameter values given to the node (its overrides), by full name.

        rclpy keeps the overrides of ``--params-file``, ``-p`` and ``parameter_overrides`` in
        ``Node._parameter_overrides`` and has no public reader for them before a parameter is
        declared; they are read here once, so that integer literals can be coerced before the
        typed declaration.
        """
        overrides = getattr(self._node, '_parameter_overrides', None) or {}
        values: dict[str, object] = {}
        for name, parameter in overrides.items():
            value = parameter.value
            if not isinstance(value, (str, bool, int, float)) and value is not None:
                value = list(value)  # array.array from rcl
            values[name] = value
        return values

    def declare(self) -> GraspConfig:
        """
        Validate the given values, declare every parameter, register the callbacks.

        Returns
        -------
        GraspConfig
            The start-up configuration.

        Raises
        ------
        GraspConfigError
            Naming the first invalid parameter (the node must not start). Names outside the
            spec are not errors: they are logged in one warning and left alone.

        """
        given = self.given_values()
        config = config_from_parameters(given)
        if config.ignored:  # another node's parameters in a shared /** file, or a typo
            self._node.get_logger().warning(ignored_warning(config.ignored))
        resolved = config.parameters
        model = config.model
        defaults = defaults_for_model(model)
        order: list[tuple[str, ParamSpec]] = [('model', parameter_spec('model'))]
        order += [(spec.name, spec) for spec in GLOBAL_PARAMETERS if spec.name != 'model']
        for finger in config.fingers:
            order += [(spec.full_name(finger), spec) for spec in FINGER_PARAMETERS]
        for name, spec in order:
            if name in given or name not in defaults:
                value = resolved[name]  # given (coerced), or a finger default
            else:
                value = defaults[name]  # the model's default
            self._declare(name, spec, value)
        self.config = config
        node = self._node
        node.add_pre_set_parameters_callback(self._pre_set)
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)
        return config

    def _declare(self, name: str, spec: ParamSpec, value: object) -> None:
        try:
            self._node.declare_parameter(name, _ros_value(value), descriptor_for(spec, name),
                                         ignore_override=True)
        except InvalidParameterValueException as err:
            raise GraspConfigError(name, _reason(err)) from None
        except (InvalidParameterTypeException, ParameterException, TypeError,
                ValueError) as err:
            raise GraspConfigError(name, f'cannot be declared: {err}') from None

    # ------------------------------------------------------------------ run time
    def _pre_set(self, parameters: list[Parameter]) -> list[Parameter]:
        return [coerce_parameter(p) for p in parameters]

    def _on_set(self, parameters: list[Parameter]) -> SetParametersResult:
        if self.config is None:
            return SetParametersResult(successful=True)
        changes = {p.name: _plain(p.value) for p in parameters
                   if parameter_spec(p.name) is not None}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            config = self.config.with_changes(changes)
        except GraspConfigError as err:
            self._pending = None
            return SetParametersResult(successful=False, reason=str(err))
        self._pending = (frozenset(changes), config)
        return SetParametersResult(successful=True)

    def _post_set(self, parameters: list[Parameter]) -> None:
        pending = self._pending
        if pending is None or not pending[0].intersection(p.name for p in parameters):
            return
        self._pending = None
        self.config = pending[1]
        self._apply(pending[1])


def _plain(value: object) -> object:
    if value is None or isinstance(value, (str, bool, int, float)):
        return value
    return list(value)


def _reason(err: InvalidParameterValueException) -> str:
    text = str(err)
    match = re.search(r'Reason: (.*)', text, re.S)
    return (match.group(1) if match else text).strip()


# ---------------------------------------------------------------------------- argument files
class _RosDumper(yaml.SafeDumper):
    """SafeDumper that quotes every string, so rcl reads it back as a string (``'1e3'``)."""


_RosDumper.add_representer(
    str, lambda dumper, value: dumper.represent_scalar('tag:yaml.org,2002:str', value,
                                                       style="'"))


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _fix_value(name: str, value: object) -> tuple[object, bool]:
    """Make one YAML value parseable by rcl and typed as the spec wants; report a change."""
    spec = parameter_spec(name)
    if isinstance(value, list) and value:
        ints = [_is_int(v) for v in value]
        floats = [isinstance(v, float) for v in value]
        mixed = any(ints) and any(floats) and all(i or f for i, f in zip(ints, floats))
        if mixed or (spec is not None and spec.param_type == 'double_array' and all(ints)):
            return [float(v) for v in value], True
        return value, False
    if spec is not None and spec.param_type == 'double' and _is_int(value):
        return float(value), True
    return value, False


def _fix_tree(tree: object, prefix: str = '', inside: bool = False) -> bool:
    """Fix every value under each ``ros__parameters`` of a parameter file, in place."""
    changed = False
    if not isinstance(tree, dict):
        return False
    for key, value in list(tree.items()):
        if not inside:
            if key == 'ros__parameters' and isinstance(value, dict):
                changed |= _fix_tree(value, '', True)
            elif isinstance(value, dict):
                changed |= _fix_tree(value, '', False)
            continue
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            changed |= _fix_tree(value, name + '.', True)
        else:
            fixed, did = _fix_value(name, value)
            if did:
                tree[key] = fixed
                changed = True
    return changed


class PreparedArgs:
    """
    Command-line arguments made safe for rcl; a context manager that removes its temp files.

    Attributes
    ----------
    args : list of str or None
        The arguments to hand to ``rclpy.init``.
    files : list of str
        Temporary parameter files written (removed by :meth:`cleanup`).
    errors : list of str
        Parameter files that cannot be read or are not YAML, one line each (rcl would reject
        them with a multi-line message).

    """

    def __init__(self, args: list[str] | None, files: list[str],
                 errors: list[str] | None = None) -> None:
        self.args = args
        self.files = files
        self.errors = errors or []

    def cleanup(self) -> None:
        """Remove the temporary files (rcl has parsed them once ``rclpy.init`` returned)."""
        for path in self.files:
            try:
                os.unlink(path)
            except OSError:
                pass
        self.files = []

    def __enter__(self) -> list[str] | None:
        return self.args

    def __exit__(self, *exc: object) -> None:
        self.cleanup()


def _rewrite_params_file(path: str, files: list[str], errors: list[str]) -> str:
    try:
        with open(path, encoding='utf-8') as stream:
            tree = yaml.load(stream, Loader=RosSafeLoader)
    except (OSError, UnicodeDecodeError) as err:
        errors.append(f'{path}: cannot read parameter file: {getattr(err, "strerror", err)}')
        return path
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        problem = getattr(err, 'problem', None) or str(err).splitlines()[0]
        errors.append(f'{path}: not valid YAML: {problem}{where}')
        return path
    if not _fix_tree(tree):
        return path
    fd, out = tempfile.mkstemp(prefix='grasp_monitor_', suffix='.yaml')
    with os.fdopen(fd, 'w', encoding='utf-8') as stream:
        stream.write(f'# {path}, integer literals of double parameters as doubles\n')
        yaml.dump(tree, stream, Dumper=_RosDumper, default_flow_style=None,
                  sort_keys=False)
    files.append(out)
    return out


def _rewrite_param_arg(arg: str) -> str:
    name, sep, text = arg.partition(':=')
    if not sep:
        return arg
    try:
        value = yaml.load(text, Loader=RosSafeLoader)
    except yaml.YAMLError:
        return arg
    fixed, did = _fix_value(name, value)
    if not did:
        return arg
    text = yaml.dump(fixed, Dumper=_RosDumper, default_flow_style=True).strip()
    return f'{name}:={text}'


def prepare_ros_args(args: Sequence[str] | None) -> PreparedArgs:
    """
    Rewrite ``--params-file`` files and ``-p`` values so that integer literals are accepted.

    rcl rejects a YAML sequence that mixes integers and doubles (``[0, 0.05, 0]``), and reads
    ``1000`` as an INTEGER. Inside each ``--ros-args`` section, a parameter file with such a
    list, or with an integer for a parameter the spec types as double, is copied to a temporary
    file with those values written as doubles; a ``-p name:=value`` is rewritten the same way.
    Everything else is passed through untouched, so rcl still reports real errors.

    Parameters
    ----------
    args : sequence of str or None
        ``sys.argv``-style arguments (None is passed through: rclpy then reads ``sys.argv``,
        which is read here instead).

    Returns
    -------
    PreparedArgs
        Use as ``with prepare_ros_args(argv) as args: rclpy.init(args=args)``.

    """
    import sys
    source = list(sys.argv if args is None else args)
    files: list[str] = []
    errors: list[str] = []
    out: list[str] = []
    inside = False
    i = 0
    while i < len(source):
        token = source[i]
        out.append(token)
        i += 1
        if token == '--ros-args':
            inside = True
        elif token == '--' and inside:
            inside = False
        elif inside and token == '--params-file' and i < len(source):
            out.append(_rewrite_params_file(source[i], files, errors))
            i += 1
        elif inside and token in ('-p', '--param') and i < len(source):
            out.append(_rewrite_param_arg(source[i]))
            i += 1
    if args is None and not files and out == source:
        return PreparedArgs(None, files, errors)
    return PreparedArgs(out, files, errors)


def parameter_names(config: GraspConfig) -> Iterable[str]:
    """Yield every parameter name the node declares for ``config``, in declaration order."""
    yield 'model'
    for spec in GLOBAL_PARAMETERS:
        if spec.name != 'model':
            yield spec.name
    for finger in config.fingers:
        for spec in FINGER_PARAMETERS:
            yield spec.full_name(finger)


def current_values(node: Node, config: GraspConfig) -> Mapping[str, object]:
    """Read the node's current values of its spec parameters (for tests and tools)."""
    return {name: node.get_parameter(name).value for name in parameter_names(config)}
