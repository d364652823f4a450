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
r"""
Launch ``grasp_monitor`` with a parameter file, a namespace and any topic remappings.

The launch arguments:

* ``params_file``: the node's parameters (default: this package's
  ``share/grasp_stiffness_ros/config/three_finger_paper.yaml``; see docs/design.md §4).
* ``namespace``: namespace of the node ('' = root, so the outputs are ``/grasp_monitor/...``).
  It moves the node's own topics (``~/stability_index`` ...) and relative topic names;
  the absolute ``wrench_topic`` of a params file stays where it is (remap it).
* ``node_name``: default ``grasp_monitor``.
* ``remappings``: ``FROM:=TO`` pairs separated by ``;`` (or ``,``), applied to the node, for
  any number of fingers, e.g. ``/f1/wrench:=/left/f1/wrench;/f2/wrench:=/left/f2/wrench``.
  FROM is a finger's ``wrench_topic`` as the params file configures it (the bundled configs
  use absolute ``/<finger>/wrench``; a relative FROM is resolved in ``namespace``).
* ``use_sim_time``: ``false`` by default (``true`` for a bag replayed with ``--clock``).

For example::

    ros2 launch grasp_stiffness_ros grasp_monitor.launch.py \
        params_file:=/path/to/my_gripper.yaml namespace:=left \
        remappings:='/f1/wrench:=/ft_thumb/wrench;/f2/wrench:=/ft_index/wrench'

``launch`` and ``launch_ros`` are imported only when the description is built, so that
:func:`parse_remappings` can be tested where they are not installed.
"""
from __future__ import annotations

import os
import re

PACKAGE = 'grasp_stiffness_ros'
DEFAULT_CONFIG = 'three_finger_paper.yaml'
_SEPARATORS = re.compile(r'[;,]')


def parse_remappings(text: str | None) -> list[tuple[str, str]]:
    """
    Turn ``'A:=B;C:=D'`` (``;`` or ``,`` between pairs) into ``[('A', 'B'), ('C', 'D')]``.

    Whitespace around items and empty items are ignored; an item that is not ``FROM:=TO`` with
    both sides non-empty raises ValueError naming it.
    """
    pairs = []
    for item in _SEPARATORS.split(text or ''):
        item = item.strip()
        if not item:
            continue
        source, sep, target = item.partition(':=')
        if not sep or not source.strip() or not target.strip() or ':=' in target:
            raise ValueError(f'remapping {item!r} is not of the form FROM:=TO')
        pairs.append((source.strip(), target.strip()))
    return pairs


def _node(context):
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    def arg(name):
        return LaunchConfiguration(name).perform(context)

    use_sim_time = arg('use_sim_time').strip().lower() in ('true', '1', 'yes')
    return [Node(
        package=PACKAGE,
        executable='grasp_monitor',
        name=arg('node_name'),
        namespace=arg('namespace'),
        parameters=[arg('params_file'), {'use_sim_time': use_sim_time}],
        remappings=parse_remappings(arg('remappings')),
        output='screen',
        emulate_tty=True,
    )]


def generate_launch_description():
    """Declare the arguments and the node."""
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction

    default_params = os.path.join(
        get_package_share_directory(PACKAGE), 'config', DEFAULT_CONFIG)
    arguments = [
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='grasp_monitor parameter file (docs/design.md §4)'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the node'),
        DeclareLaunchArgument('node_name', default_value='grasp_monitor',
                              description='name of the node'),
        DeclareLaunchArgument('remappings', default_value='',
                              description="FROM:=TO topic remappings separated by ';', e.g. "
                                          '/f1/wrench:=/ft1/wrench;/f2/wrench:=/ft2/wrench'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='use /clock (bag replay with --clock)'),
    ]
    return LaunchDescription(arguments + [OpaqueFunction(function=_node)])
