"""Test helpers: forward models of fingertip wrenches, written independently of the solver."""
from __future__ import annotations

import numpy as np

from grasp_stiffness_ros.core.fingertip import Fingertip


def facing_contact(finger):
    """Contact point and outward normal (sensor frame) where the tip faces the grasp origin."""
    n = np.asarray(finger.facing, dtype=float)
    tip = Fingertip(np.asarray(finger.fingertip_center), np.asarray(finger.fingertip_radii))
    return np.asarray(tip.point_from_normal(n), dtype=float), n


def squeeze_wrench(finger, P, tangential=(0.0, 0.0, 0.0), torsion=0.0):
    """
    The wrench [f; m] the object applies on the fingertip (sensor frame, moment about the sensor
    origin) for normal force P, a tangential force (projected on the tangent plane) and a
    torsion about the outward normal: f = -P n + f_t, m = c x f + tau n.
    """
    c, n = facing_contact(finger)
    ft = np.asarray(tangential, dtype=float)
    ft = ft - ft.dot(n) * n
    f = -P * n + ft
    m = np.cross(c, f) + torsion * n
    return tuple(float(v) for v in np.r_[f, m])
