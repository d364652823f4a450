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
``grasp_monitor --help`` and ``--version``: answered before ROS is imported or initialised.

Only the arguments outside ``--ros-args ... [--]`` sections are the program's own, so
``--ros-args -p name:=--help`` still reaches rcl untouched.
"""
from __future__ import annotations

import sys
from typing import Sequence

__all__ = ['MONITOR_USAGE', 'user_arguments', 'answer_info_flags']

MONITOR_USAGE = """\
usage: grasp_monitor [-h] [--version] [--ros-args --params-file FILE [-p NAME:=VALUE ...]]

The grasp_monitor ROS 2 node: subscribes to one geometry_msgs/WrenchStamped topic per
fingertip F/T sensor, locates each contact (intrinsic contact sensing), builds the 6x6 grasp
stiffness from Hertz/Mindlin/torsional contact stiffness, and publishes ~/stability_index,
~/stiffness, ~/contact_points, ~/markers, ~/alert and /diagnostics; service ~/tare.

options:
  -h, --help       show this help and exit (ROS is not started)
  --version        print the version and exit (ROS is not started)
  --ros-args ...   ROS arguments, e.g. --ros-args --params-file config/three_finger_paper.yaml
                   (bundled configs: share/grasp_stiffness_ros/config/*.yaml), -p NAME:=VALUE,
                   -r FROM:=TO (remap a finger's wrench topic), -r __ns:=/NAMESPACE

Exit status: 0 after a clean shutdown (SIGINT/SIGTERM), 2 for invalid parameters or arguments.
Parameters, topics and QoS: docs/design.md (sections 4 and 5) and docs/node.md.
Also: ros2 launch grasp_stiffness_ros grasp_monitor.launch.py params_file:=FILE"""


def user_arguments(argv: Sequence[str]) -> list[str]:
    """Return the arguments outside ``--ros-args ... --`` sections (``argv`` without argv[0])."""
    out: list[str] = []
    in_ros = False
    for arg in argv:
        if arg == '--ros-args':
            in_ros = True
        elif in_ros and arg == '--':
            in_ros = False
        elif not in_ros:
            out.append(arg)
    return out


def answer_info_flags(argv: Sequence[str], prog: str = 'grasp_monitor') -> int | None:
    """
    Print the usage for ``-h``/``--help`` or the version for ``--version``; return 0 if done.

    ``argv`` is ``sys.argv``-style without the program name. Returns None when neither flag is
    among the program's own arguments (the caller then starts the node).
    """
    own = user_arguments(argv)
    if '-h' in own or '--help' in own:
        print(MONITOR_USAGE)
        return 0
    if '--version' in own:
        from .. import __version__
        print(f'{prog} {__version__}')
        sys.stdout.flush()
        return 0
    return None
