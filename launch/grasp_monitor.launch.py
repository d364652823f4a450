r"""
Launch ``grasp_monitor`` with a parameter file and per-finger topic remappings (full ROS installs).

The launch arguments:

* ``params_file``: the node's parameters (default: this package's
  ``share/grasp_stiffness_ros/config/three_finger_paper.yaml``).
* ``namespace``: namespace of the node ('' = root, so the outputs are ``/grasp_monitor/...``).
* ``node_name``: default ``grasp_monitor``.
* ``remappings``: comma-separated ``FROM:=TO`` pairs applied to the node, e.g.
  ``/f1/wrench:=/ft1/wrench,/f2/wrench:=/ft2/wrench`` (FROM is the finger's ``wrench_topic`` as
  configured; the bundled configs use absolute ``/<finger>/wrench``).
* ``f1_topic``, ``f2_topic``, ``f3_topic``: shorthand for remapping ``/f1/wrench`` ... to a
  driver topic, e.g. ``f1_topic:=/force_torque_sensor_broadcaster_1/wrench``.
* ``use_sim_time``: ``false`` by default.

For example::

    ros2 launch grasp_stiffness_ros grasp_monitor.launch.py \
        params_file:=/path/to/my_gripper.yaml f1_topic:=/ft_thumb/wrench
"""
from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'grasp_stiffness_ros'
FINGER_SHORTHANDS = ('f1', 'f2', 'f3')


def parse_remappings(text, shorthands=None):
    """
    Turn ``'A:=B,C:=D'`` (and ``{'f1': '/x'}`` shorthands) into ``[('A', 'B'), ...]``.

    Empty items and empty shorthand values are skipped; an item without ``:=`` is an error.
    """
    pairs = []
    for item in (text or '').split(','):
        item = item.strip()
        if not item:
            continue
        source, sep, target = item.partition(':=')
        if not sep or not source.strip() or not target.strip():
            raise ValueError(f'remapping {item!r} is not of the form FROM:=TO')
        pairs.append((source.strip(), target.strip()))
    for finger, target in (shorthands or {}).items():
        if target:
            pairs.append((f'/{finger}/wrench', target))
    return pairs


def _node(context):
    remappings = parse_remappings(
        LaunchConfiguration('remappings').perform(context),
        {f: LaunchConfiguration(f'{f}_topic').perform(context) for f in FINGER_SHORTHANDS})
    use_sim_time = LaunchConfiguration('use_sim_time').perform(context).lower() in (
        'true', '1', 'yes')
    return [Node(
        package=PACKAGE,
        executable='grasp_monitor',
        name=LaunchConfiguration('node_name').perform(context),
        namespace=LaunchConfiguration('namespace').perform(context),
        parameters=[LaunchConfiguration('params_file').perform(context),
                    {'use_sim_time': use_sim_time}],
        remappings=remappings,
        output='screen',
        emulate_tty=True,
    )]


def generate_launch_description():
    """Declare the arguments and the node."""
    default_params = os.path.join(
        get_package_share_directory(PACKAGE), 'config', 'three_finger_paper.yaml')
    arguments = [
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='grasp_monitor parameter file (DESIGN.md section 4)'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the node'),
        DeclareLaunchArgument('node_name', default_value='grasp_monitor',
                              description='name of the node'),
        DeclareLaunchArgument('remappings', default_value='',
                              description='comma-separated FROM:=TO topic remappings, e.g. '
                                          '/f1/wrench:=/ft1/wrench,/f2/wrench:=/ft2/wrench'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='use /clock (bag replay with --clock)'),
    ]
    arguments += [
        DeclareLaunchArgument(f'{f}_topic', default_value='',
                              description=f'remap /{f}/wrench to this topic (empty: no remap)')
        for f in FINGER_SHORTHANDS]
    return LaunchDescription(arguments + [OpaqueFunction(function=_node)])
