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
The true state of a simulated grasp: contact geometry, loads, sensor wrenches, stiffness.

Physics (quasi-static, rigid geometry)
--------------------------------------
The object is a sphere of radius R2 centred at the grasp origin. Finger i touches it at
``c_i = R2 u_i`` (grasp frame) with contact normal ``z_i = -u_i``, the outward fingertip normal
(it points into the object). The unknowns per finger are the force ``f_i`` [N] that the finger
applies *on the object* (grasp frame) and the torsion ``tau_i`` [N*m], the moment
``tau_i z_i`` it applies on the object about ``z_i``. Equilibrium of the object under the
external wrench ``w_ext`` (its weight share plus the scenario's disturbance, about the origin):

.. math:: \sum_i G_i x_i + w_{ext} = 0, \quad
          G_i = \begin{bmatrix} I & 0 \\ [c_i]_\times & z_i \end{bmatrix},
          \quad x_i = [f_i; \tau_i].

The loads are the nominal squeeze ``x0_i = [P0_i z_i; 0]`` (a self-balanced internal force)
plus the weighted minimum-norm correction
``dx = -W G^T (G W G^T)^+ (G x0 + w_ext)``, where per finger
``W_i = c_i blockdiag(s_i (I - z z^T) + z z^T, l^2)``: ``c_i = P0_i / max_j P0_j`` (a finger
that does not touch takes no load), ``s_i`` its ``tangential_share`` and ``l`` the scenario's
``torsion_length`` (i.e. minimise ``sum_i c_i^-1 (|df_n|^2 + |df_t|^2 / s_i + (dtau / l)^2)``).
The result is checked: equilibrium to 1e-9 and ``P_i = f_i . z_i >= 0``.

What a sensor measures
----------------------
The wrench the object applies on the fingertip, in the sensor frame, moment about the sensor
origin (docs/design.md §2 and docs/contact_mechanics.md §2.1): with ``R_s`` the sensor
orientation in the grasp frame, ``x_s`` the contact point and ``n_s = R_s^T z_i`` the outward
normal, both in the sensor frame,

.. math:: f_s = -R_s^T f_i, \qquad m_s = x_s \times f_s + \tau_s n_s, \qquad
          \tau_s = -\tau_i .

The object's moment on the fingertip about the contact point is ``-tau_i z_i``, so the torsion
*signed about the outward fingertip normal* of the object-on-fingertip wrench (what a solver
following docs/design.md §6 ``torsion`` reports) is ``tau_s = -tau_i``. Every ``torsion`` of the
simulator (arrays, ground truth, docs) is ``tau_s``. ``f_s . n_s = -P < 0`` in contact. (A
finger whose ``wrench_sign`` is -1.0 publishes ``-[f_s; m_s]``: :mod:`.sensor`.) The contact
point ``x_s`` is the point of the fingertip ellipsoid whose outward normal is ``n_s``; the sensor
pose was chosen (:func:`~grasp_stiffness_ros.sim.specs.mount_finger`) so that it coincides with
``c_i``.

The Hertz quantities, friction use and the scaled index of the docs/design.md §3 default model
come from :mod:`.mechanics`. Nothing here uses ``grasp_stiffness_ros.core``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .geometry import (
    ellipsoid_mean_radius, ellipsoid_point_with_normal, rotation_from_quaternion, skew,
)
from .materials import material_properties
from .mechanics import (
    add_soft_finger_stiffness, contact_moduli, hertz_contact_radius, limit_surface_use,
    max_spin_moment,
    scaled_index, soft_finger_coefficients,
)
from .specs import FingerSpec, Scenario


@dataclass(frozen=True)
class FingerGeometry:
    """
    Static geometry of one finger in a scenario.

    Attributes
    ----------
    rotation : ndarray, shape (3, 3)
        Sensor orientation R_s in the grasp frame.
    position : ndarray, shape (3,)
        Sensor origin in the grasp frame [m].
    contact_grasp : ndarray, shape (3,)
        Contact point in the grasp frame, ``R2 u`` [m].
    normal_grasp : ndarray, shape (3,)
        Outward fingertip normal z in the grasp frame.
    contact_sensor : ndarray, shape (3,)
        Contact point x_s on the fingertip ellipsoid, sensor frame [m].
    normal_sensor : ndarray, shape (3,)
        Outward normal n_s, sensor frame.
    fingertip_radius : float
        R1: geometric mean of the principal radii of curvature at x_s [m].

    """

    rotation: NDArray[np.float64]
    position: NDArray[np.float64]
    contact_grasp: NDArray[np.float64]
    normal_grasp: NDArray[np.float64]
    contact_sensor: NDArray[np.float64]
    normal_sensor: NDArray[np.float64]
    fingertip_radius: float


def finger_geometry(scenario: Scenario, finger: FingerSpec) -> FingerGeometry:
    """
    Compute a finger's static contact geometry.

    Parameters
    ----------
    scenario : Scenario
        For the object radius.
    finger : FingerSpec
        The finger.

    Returns
    -------
    FingerGeometry
        The contact point ``x_s = c + D^2 n_s / sqrt(n_s^T D^2 n_s)`` (D = diag(radii)) is the
        ellipsoid point whose outward normal is ``n_s = R_s^T z``.

    """
    rot = rotation_from_quaternion(finger.sensor_orientation)
    u = np.asarray(finger.contact_direction, dtype=np.float64)
    z = -u
    n_s = rot.T @ z
    center = np.asarray(finger.fingertip_center, dtype=np.float64)
    radii = np.asarray(finger.fingertip_radii, dtype=np.float64)
    x_s = ellipsoid_point_with_normal(center, radii, n_s)
    return FingerGeometry(
        rotation=rot, position=np.asarray(finger.sensor_position, dtype=np.float64),
        contact_grasp=scenario.object_radius * u, normal_grasp=z, contact_sensor=x_s,
        normal_sensor=n_s, fingertip_radius=ellipsoid_mean_radius(center, radii, x_s))


@dataclass(frozen=True)
class GroundTruth:
    """
    The true state of a scenario at every tick (no noise, no timing, no faults).

    Shapes: T ticks, F fingers. Frames: ``grasp`` = grasp frame, ``sensor`` = that finger's
    sensor frame.

    Attributes
    ----------
    scenario : Scenario
        The scenario.
    geometry : tuple of FingerGeometry
        Per finger.
    time_s : ndarray, shape (T,)
        Scenario time of each tick [s].
    tick_ns : ndarray, shape (T,), int64
        Nominal stamp of each tick [ns].
    external_wrench : ndarray, shape (T, 6)
        External wrench on the object, grasp frame, about the origin [N, N*m].
    force_on_object : ndarray, shape (F, T, 3)
        f_i, grasp frame [N].
    normal_force : ndarray, shape (F, T)
        P [N].
    tangential_force : ndarray, shape (F, T)
        |f_t| [N].
    torsion : ndarray, shape (F, T)
        tau_s, object-on-fingertip, signed about the outward normal [N*m].
    sensor_wrench : ndarray, shape (F, T, 6)
        Object-on-fingertip wrench, sensor frame, moment about the sensor origin (before
        ``wrench_sign``) [N, N*m].
    contact_radius : ndarray, shape (F, T)
        Hertz a [m] (0 where P = 0).
    hertz_ratio : ndarray, shape (F, T)
        ``a / min(R1, |R2|)``.
    friction_use : ndarray, shape (F, T)
        ``max(|f_t| / (mu P), |tau| / ((3 pi / 16) mu P a))``; 0 where P < min_contact_force.
    in_contact : ndarray, shape (F, T), bool
        ``P >= min_contact_force``.
    index : ndarray, shape (T,)
        Scaled index ``lambda_min(S K S)`` [N/m] of the docs/design.md §3 default model.
    positive_definite : ndarray, shape (T,), bool
        Whether K is positive definite.

    """

    scenario: Scenario
    geometry: tuple[FingerGeometry, ...]
    time_s: NDArray[np.float64]
    tick_ns: NDArray[np.int64]
    external_wrench: NDArray[np.float64]
    force_on_object: NDArray[np.float64]
    normal_force: NDArray[np.float64]
    tangential_force: NDArray[np.float64]
    torsion: NDArray[np.float64]
    sensor_wrench: NDArray[np.float64]
    contact_radius: NDArray[np.float64]
    hertz_ratio: NDArray[np.float64]
    friction_use: NDArray[np.float64]
    in_contact: NDArray[np.bool_]
    index: NDArray[np.float64]
    positive_definite: NDArray[np.bool_]


def _contact_forces(scenario: Scenario, geometry: tuple[FingerGeometry, ...],
                    nominal: NDArray[np.float64], w_ext: NDArray[np.float64]
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Return the contact loads: nominal squeeze + weighted minimum-norm balancing correction.

    See the module docstring (``dx = -W G^T (G W G^T)^+ (G x0 + w_ext)``).

    Parameters
    ----------
    scenario : Scenario
        For the tangential shares, the torsion length and the error message.
    geometry : tuple of FingerGeometry
        Per finger (F).
    nominal : ndarray, shape (F, T)
        Nominal normal force P0 [N].
    w_ext : ndarray, shape (T, 6)
        External wrench on the object, grasp frame, about the origin [N, N*m].

    Returns
    -------
    forces : ndarray, shape (F, T, 3)
        f_i on the object, grasp frame [N].
    tau_obj : ndarray, shape (F, T)
        tau_i, the finger's moment on the object about z_i [N*m].

    Raises
    ------
    ValueError
        If the contacts cannot balance ``w_ext`` to 1e-9.

    """
    n_f, n_t = nominal.shape
    grasp_map = np.zeros((6, 4 * n_f))
    x0 = np.zeros((n_t, 4 * n_f))
    peak = nominal.max(axis=0)
    share = np.divide(nominal, peak, out=np.zeros_like(nominal), where=peak > 0.0)
    weights = np.zeros((n_t, 4 * n_f, 4 * n_f))
    ell2 = scenario.torsion_length ** 2
    for i, (geo, spec) in enumerate(zip(geometry, scenario.fingers)):
        z = geo.normal_grasp
        cols = slice(4 * i, 4 * i + 3)
        grasp_map[:3, cols] = np.eye(3)
        grasp_map[3:, cols] = skew(geo.contact_grasp)
        grasp_map[3:, 4 * i + 3] = z
        x0[:, cols] = nominal[i][:, None] * z[None, :]
        block = spec.tangential_share * (np.eye(3) - np.outer(z, z)) + np.outer(z, z)
        weights[:, cols, cols] = share[i][:, None, None] * block[None]
        weights[:, 4 * i + 3, 4 * i + 3] = share[i] * ell2
    residual = x0 @ grasp_map.T + w_ext
    gwg = grasp_map[None] @ weights @ grasp_map.T[None]
    lam = np.einsum('tij,tj->ti', np.linalg.pinv(gwg, rcond=1e-12, hermitian=True), residual)
    x = x0 - np.einsum('tij,jk,tk->ti', weights, grasp_map.T, lam)
    err = np.abs(x @ grasp_map.T + w_ext).max(axis=1)
    if np.any(err > 1e-9):
        k = int(np.argmax(err))
        raise ValueError(f'scenario {scenario.name!r}: the contacts cannot balance the external '
                         f'wrench at t = {k / scenario.rate_hz:.3f} s (residual {err[k]:.3g})')
    x = x.reshape(n_t, n_f, 4).transpose(1, 0, 2)
    return x[..., :3], x[..., 3]


def _grasp_stiffness(scenario: Scenario, geometry: tuple[FingerGeometry, ...],
                     normal: NDArray[np.float64], tangential: NDArray[np.float64],
                     torsion: NDArray[np.float64], a: NDArray[np.float64],
                     in_contact: NDArray[np.bool_]) -> NDArray[np.float64]:
    """
    Return the true grasp stiffness K of the docs/design.md §3 default model.

    Isotropic soft finger per contact (:func:`~.mechanics.soft_finger_coefficients`: tangent
    ``kn``, partial slip), ``K = sum Ad K_c Ad^T`` about the grasp origin (paper eq. 20); a
    finger below ``min_contact_force`` contributes nothing.

    Parameters
    ----------
    scenario : Scenario
        For mu and the materials.
    geometry : tuple of FingerGeometry
        Per finger (F).
    normal, tangential, torsion, a : ndarray, shape (F, T)
        True P [N], |f_t| [N], tau_s [N*m] and Hertz a [m].
    in_contact : ndarray, shape (F, T), bool
        ``P >= min_contact_force``.

    Returns
    -------
    ndarray, shape (T, 6, 6)
        K [N/m, N, N*m/rad], twist ``[translation; rotation]`` to wrench.

    """
    mu = scenario.friction_coefficient
    obj = material_properties(scenario.object_material)
    stiffness = np.zeros((normal.shape[1], 6, 6))
    for i, (geo, spec) in enumerate(zip(geometry, scenario.fingers)):
        e_star, compliance, g_star = contact_moduli(
            material_properties(spec.fingertip_material), obj)
        p = np.where(in_contact[i], normal[i], 0.0)
        ai = np.where(in_contact[i], a[i], 0.0)
        kn, kt, ktau = soft_finger_coefficients(p, tangential[i], torsion[i], ai, mu, e_star,
                                                compliance, g_star)
        add_soft_finger_stiffness(stiffness, kn, kt, ktau, geo.contact_grasp, geo.normal_grasp)
    return stiffness


def ground_truth(scenario: Scenario) -> GroundTruth:
    """
    Solve the scenario's quasi-static grasp at every tick.

    Parameters
    ----------
    scenario : Scenario
        The scenario.

    Returns
    -------
    GroundTruth
        Exact loads, sensor wrenches, Hertz quantities, friction use and stiffness index.

    Raises
    ------
    ValueError
        If the loads cannot be balanced or a normal force comes out negative.

    """
    n_t = scenario.n_ticks
    k = np.arange(n_t, dtype=np.int64)
    tick_ns = scenario.start_time_ns + (k * int(round(1e9 / scenario.rate_hz))).astype(np.int64)
    t = k / scenario.rate_hz
    geometry = tuple(finger_geometry(scenario, f) for f in scenario.fingers)
    nominal = np.stack([f.squeeze.sample(t)[:, 0] for f in scenario.fingers])
    w_ext = scenario.external_wrench(t)
    forces, tau_obj = _contact_forces(scenario, geometry, nominal, w_ext)

    obj = material_properties(scenario.object_material)
    mu = scenario.friction_coefficient
    n_f = len(scenario.fingers)
    normal = np.empty((n_f, n_t))
    tangential = np.empty((n_f, n_t))
    sensor_wrench = np.empty((n_f, n_t, 6))
    a = np.empty((n_f, n_t))
    ratio = np.empty((n_f, n_t))
    for i, (geo, spec) in enumerate(zip(geometry, scenario.fingers)):
        z = geo.normal_grasp
        p = forces[i] @ z
        if np.any(p < -1e-9):
            raise ValueError(f'scenario {scenario.name!r}: finger {spec.name} would pull '
                             f'(P = {p.min():.3g} N)')
        p = np.maximum(p, 0.0)
        normal[i] = p
        tangential[i] = np.linalg.norm(forces[i] - p[:, None] * z[None], axis=1)
        f_s = -forces[i] @ geo.rotation          # rows: R^T (-f)
        m_s = np.cross(geo.contact_sensor[None], f_s) - tau_obj[i][:, None] * geo.normal_sensor
        sensor_wrench[i] = np.concatenate([f_s, m_s], axis=1)
        e_star = contact_moduli(material_properties(spec.fingertip_material), obj)[0]
        r1 = geo.fingertip_radius
        a[i] = hertz_contact_radius(p, r1, scenario.object_radius, e_star)
        ratio[i] = a[i] / min(r1, abs(scenario.object_radius))
    torsion = -tau_obj
    in_contact = normal >= scenario.min_contact_force
    safe_p = np.where(in_contact, mu * normal, 1.0)
    safe_m = np.where(in_contact, max_spin_moment(mu, normal, a), 1.0)
    use = np.where(in_contact, limit_surface_use(tangential / safe_p, np.abs(torsion) / safe_m),
                   0.0)
    stiffness = _grasp_stiffness(scenario, geometry, normal, tangential, torsion, a, in_contact)
    index, positive = scaled_index(stiffness, scenario.characteristic_length)
    return GroundTruth(
        scenario=scenario, geometry=geometry, time_s=t, tick_ns=tick_ns, external_wrench=w_ext,
        force_on_object=forces, normal_force=normal, tangential_force=tangential,
        torsion=torsion, sensor_wrench=sensor_wrench, contact_radius=a, hertz_ratio=ratio,
        friction_use=use, in_contact=in_contact, index=index, positive_definite=positive)
