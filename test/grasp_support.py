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
"""Test helpers: forward models of fingertip wrenches, written independently of the solver."""
from __future__ import annotations

from grasp_stiffness_ros.core.fingertip import Fingertip
import numpy as np


def facing_contact(finger):
    """Contact point and outward normal (sensor frame) where the tip faces the grasp origin."""
    n = np.asarray(finger.facing, dtype=float)
    tip = Fingertip(np.asarray(finger.fingertip_center), np.asarray(finger.fingertip_radii))
    return np.asarray(tip.point_from_normal(n), dtype=float), n


def squeeze_wrench(finger, P, tangential=(0.0, 0.0, 0.0), torsion=0.0):
    """
    Return the wrench [f; m] the object applies on the fingertip, in the sensor frame.

    The moment is about the sensor origin; the load is the normal force P, a tangential force
    (projected on the tangent plane) and a torsion about the outward normal:
    f = -P n + f_t, m = c x f + tau n.
    """
    c, n = facing_contact(finger)
    ft = np.asarray(tangential, dtype=float)
    ft = ft - ft.dot(n) * n
    f = -P * n + ft
    m = np.cross(c, f) + torsion * n
    return tuple(float(v) for v in np.r_[f, m])
