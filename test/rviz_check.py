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
RViz-style acceptance checks of published messages, for the tests.

RViz's displays reject a message (PoseArray: the whole message; MarkerArray: the marker) that
carries a non-finite float (``validateFloats``) and warn about orientations that are not unit
quaternions (``validateQuaternions``). These helpers return a list of problems (empty: accepted),
stricter than RViz: every float of the message must be finite, every orientation unit to 1e-6,
``DELETE`` markers included.
"""
from __future__ import annotations

import math

__all__ = ['pose_array_problems', 'marker_array_problems', 'floats_problems']

_UNIT_TOL = 1e-6


def floats_problems(what: str, values) -> list[str]:
    """Name every non-finite value of ``values``."""
    return [f'{what}[{i}] = {v!r}' for i, v in enumerate(values) if not math.isfinite(v)]


def _pose(what: str, pose) -> list[str]:
    p, o = pose.position, pose.orientation
    problems = floats_problems(f'{what}.position', (p.x, p.y, p.z))
    q = (o.x, o.y, o.z, o.w)
    problems += floats_problems(f'{what}.orientation', q)
    if not problems and abs(math.sqrt(sum(v * v for v in q)) - 1.0) > _UNIT_TOL:
        problems.append(f'{what}.orientation not unit: {q}')
    return problems


def pose_array_problems(msg) -> list[str]:
    """Check a ``geometry_msgs/PoseArray`` as RViz's PoseArray display does (stricter)."""
    problems = []
    for i, pose in enumerate(msg.poses):
        problems += _pose(f'poses[{i}]', pose)
    return problems


def marker_array_problems(msg) -> list[str]:
    """Check every marker of a ``visualization_msgs/MarkerArray`` (pose, scale, colours)."""
    problems = []
    for m in msg.markers:
        what = f'{m.ns}/{m.id}'
        problems += _pose(f'{what}.pose', m.pose)
        problems += floats_problems(f'{what}.scale', (m.scale.x, m.scale.y, m.scale.z))
        color = m.color
        problems += floats_problems(f'{what}.color', (color.r, color.g, color.b, color.a))
        for k, p in enumerate(m.points):
            problems += floats_problems(f'{what}.points[{k}]', (p.x, p.y, p.z))
        for k, c in enumerate(m.colors):
            problems += floats_problems(f'{what}.colors[{k}]', (c.r, c.g, c.b, c.a))
        if m.action == m.ADD and not (m.scale.x > 0 and m.scale.y > 0 and m.scale.z > 0):
            problems.append(f'{what}: ADD with a zero scale')
    return problems
