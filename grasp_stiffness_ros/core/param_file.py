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
Reading ROS 2 parameter files (``--params-file`` YAML) for the offline tools.

:func:`load_parameters` reads the file as rcl reads it (:class:`RosSafeLoader`: ``2.5e6`` is a
double) into flat dotted names; :func:`load_config` validates them with
:func:`~grasp_stiffness_ros.core.config.config_from_parameters`, exactly as the node validates
the same file. The node's argument rewriting
(:func:`grasp_stiffness_ros.ros.params.prepare_ros_args`) reads YAML with the same float rule.
"""
from __future__ import annotations

from collections.abc import Mapping
import logging
import os
import re
from typing import Final

import yaml

from .config import config_from_parameters, GraspConfig, ignored_warning
from .errors import GraspConfigError

__all__ = ['RosSafeLoader', 'flatten_parameters', 'load_parameters', 'load_config']

_LOG: Final = logging.getLogger(__name__)

# Exponent-form numbers (1e-3, 2.5e6, 1.0e+3): YAML 1.1, which PyYAML follows, needs a dot and a
# signed exponent for a float and reads the others as strings; rcl_yaml_param_parser reads them
# all as doubles.
_ROS_FLOAT: Final = re.compile(r'^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$')


class RosSafeLoader(yaml.SafeLoader):
    """Safe YAML loader that reads ``1e3`` / ``2.5e-6`` as floats, as rcl does (PyYAML not)."""


RosSafeLoader.add_implicit_resolver('tag:yaml.org,2002:float', _ROS_FLOAT, list('-+0123456789.'))


class _Loader(RosSafeLoader):
    """
    :class:`RosSafeLoader` that also makes duplicate keys errors.

    PyYAML silently keeps the last of two equal keys; a parameter file with a repeated name is
    a mistake, so it is reported instead.
    """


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
        Names in the file that are not parameters of the monitor (another node's in a shared
        ``/**`` block, or a typo) are not errors: they are listed in ``config.ignored`` and
        logged at WARNING on this module's logger (stderr unless logging is configured), one
        line naming them all, with a "did you mean" suggestion where there is one.

    Raises
    ------
    GraspConfigError
        Named after the parameter (the file is mentioned in the problem), or after the file for
        layout errors.

    """
    params = load_parameters(path, node_name)
    try:
        config = config_from_parameters(params)
    except GraspConfigError as exc:
        raise GraspConfigError(exc.parameter, f'{exc.problem} (in {os.fspath(path)})') from None
    if config.ignored:
        _LOG.warning('%s: %s', os.fspath(path), ignored_warning(config.ignored))
    return config
