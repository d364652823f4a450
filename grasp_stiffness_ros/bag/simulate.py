r"""
Physically consistent fingertip wrenches from a known grasp, written as rosbag2 MCAP bags.

This is an *independent forward model*: it never imports the package's contact-sensing solver
or stiffness code, so the bags it writes are the ground truth those are tested against.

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
origin (DESIGN.md section 2 and CONTACT_MECHANICS section 2.1): with ``R_s`` the sensor
orientation in the grasp frame, ``x_s`` the contact point and ``n_s = R_s^T z_i`` the outward
normal, both in the sensor frame,

.. math:: f_s = -R_s^T f_i, \qquad m_s = x_s \times f_s + \tau_s n_s, \qquad
          \tau_s = -\tau_i .

The object's moment on the fingertip about the contact point is ``-tau_i z_i``, so the torsion
*signed about the outward fingertip normal* of the object-on-fingertip wrench (what a solver
following DESIGN.md section 6 ``torsion`` reports) is ``tau_s = -tau_i``. Every ``torsion`` in
this module (arrays, ground truth, docs) is ``tau_s``. ``f_s . n_s = -P < 0`` in contact. A finger
whose ``wrench_sign`` is -1.0 publishes ``-[f_s; m_s]`` (a driver reporting the reaction).
The contact point ``x_s`` is the point of the fingertip ellipsoid whose outward normal is
``n_s``; the sensor pose was chosen (:func:`~grasp_stiffness_ros.bag.scenarios.mount_finger`) so
that it coincides with ``c_i``.

Sensor model (``noise=True``)
-----------------------------
An ATI Nano17 SI-25-0.25 (ATI Industrial Automation, Nano17 data sheet: ranges +-25 N
(Fx, Fy), +-35 N (Fz), +-250 N*mm; resolution 1/160 N and 1/32 N*mm). Per finger and axis a
constant bias ~ N(0, 30 mN) / N(0, 0.1 N*mm) (drawn once; a tare removes it), white Gaussian noise
sigma 4 mN / 0.02 N*mm per sample, then quantisation to the resolution. ``noise=False`` gives
the exact wrenches (no bias, noise or quantisation). Saturation is not modelled.

Timing
------
Tick ``k`` of the scenario is at ``start_time_ns + k * 1 ms``. Finger i's sample k is stamped
``tick_k + phase_offset_i + jitter`` (phase < 0.2 ms, jitter uniform in [0, 0.1 ms), seeded) and
logged at ``stamp + transport_delay_i + uniform [0, 50 us)``. The grasp state of a sample is the
state at its tick (the stamp offset, < 0.3 ms, is ignored: all fingers of a tick see the same
instant, so equilibrium holds exactly per tick). The stamps depend on the seed only, not on
``noise``.

Bag layout (topics)
-------------------
- ``/<finger>/wrench`` geometry_msgs/msg/WrenchStamped, frame_id ``<finger>_ft_link``.
- ``/ground_truth/<finger>/contact`` geometry_msgs/msg/PointStamped: the true contact point in
  that finger's sensor frame, same stamp and frame_id as the regular wrench sample; NaN x, y, z
  while the finger does not touch (P = 0). One per regular wrench sample (none for injected
  duplicates, none during a dropout).
- ``/ground_truth/<finger>/normal_force`` std_msgs/msg/Float64: the true P [N], one per contact
  message, in the same order (Float64 has no stamp: pair them by order or by log time).
- ``/ground_truth/<finger>/torsion`` std_msgs/msg/Float64: the true ``tau_s`` [N*m] (signed
  about the outward fingertip normal, object-on-fingertip), same pairing.
- ``/ground_truth/external_wrench`` geometry_msgs/msg/WrenchStamped: the external wrench on the
  object (grasp frame, about the origin), stamped and logged at each tick.
- ``/ground_truth/events`` std_msgs/msg/String: one JSON object per expected alert
  ``{"kind", "finger", "start_ns", "end_ns", "note", "reason"}``, logged at the bag start.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
import json
import math
from pathlib import Path
import shutil
import sys
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray
from scipy.special import ellipe
import yaml

from .scenarios import (
    FingerSpec, get_scenario, material_properties, rotation_from_quaternion, Scenario,
    SCENARIO_NAMES,
)

#: Sensor model (ATI Nano17 SI-25-0.25), SI units.
FORCE_RESOLUTION: Final[float] = 1.0 / 160.0          # N
TORQUE_RESOLUTION: Final[float] = 1.0 / 32.0 * 1e-3   # N*m (1/32 N*mm)
FORCE_NOISE_SIGMA: Final[float] = 0.004               # N
TORQUE_NOISE_SIGMA: Final[float] = 0.02e-3            # N*m (0.02 N*mm)
FORCE_BIAS_SIGMA: Final[float] = 0.03                 # N
TORQUE_BIAS_SIGMA: Final[float] = 0.1e-3              # N*m (0.1 N*mm)
STAMP_JITTER_NS: Final[int] = 100_000                 # jitter in [0, 0.1 ms)
DELAY_JITTER_NS: Final[int] = 50_000                  # transport delay jitter in [0, 50 us)
DUPLICATE_DELAY_NS: Final[int] = 200_000              # a duplicate arrives 0.2 ms later

WRENCH_TYPE: Final[str] = 'geometry_msgs/msg/WrenchStamped'
POINT_TYPE: Final[str] = 'geometry_msgs/msg/PointStamped'
FLOAT_TYPE: Final[str] = 'std_msgs/msg/Float64'
STRING_TYPE: Final[str] = 'std_msgs/msg/String'
EVENTS_TOPIC: Final[str] = '/ground_truth/events'
EXTERNAL_TOPIC: Final[str] = '/ground_truth/external_wrench'
PARAMS_FILE: Final[str] = 'grasp_monitor.yaml'


def wrench_topic(finger: str) -> str:
    """Wrench topic of a finger."""
    return f'/{finger}/wrench'


def contact_topic(finger: str) -> str:
    """Ground-truth contact-point topic of a finger."""
    return f'/ground_truth/{finger}/contact'


def normal_force_topic(finger: str) -> str:
    """Ground-truth normal-force topic of a finger."""
    return f'/ground_truth/{finger}/normal_force'


def torsion_topic(finger: str) -> str:
    """Ground-truth torsion topic of a finger."""
    return f'/ground_truth/{finger}/torsion'


# ---------------------------------------------------------------------------------------------
# geometry and contact mechanics (independent of grasp_stiffness_ros.core)


def _skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def ellipsoid_mean_radius(center: NDArray[np.float64], radii: NDArray[np.float64],
                          point: NDArray[np.float64]) -> float:
    """
    Geometric mean of the principal radii of curvature of an ellipsoid at a surface point.

    Parameters
    ----------
    center, radii : ndarray, shape (3,)
        Centre and semi-axes ``(a, b, c)`` [m] (axis-aligned).
    point : ndarray, shape (3,)
        A point on the surface [m].

    Returns
    -------
    float
        ``1 / sqrt(K)`` [m] with the Gaussian curvature
        ``K = 1 / (a^2 b^2 c^2 (x^2/a^4 + y^2/b^4 + z^2/c^4)^2)`` (x, y, z from the centre).

    """
    p = np.asarray(point) - np.asarray(center)
    r = np.asarray(radii, dtype=np.float64)
    return float(np.prod(r) * np.sum(p * p / r ** 4))


def _lubkin_table() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Spin moment ratio M / M_max against stick ratio x = b / a (CONTACT_MECHANICS 1.6)."""
    x = np.linspace(0.0, 1.0, 4001)
    integrand = x * x * ellipe(1.0 - x * x)        # scipy takes the parameter m = k^2
    seg = 0.5 * (integrand[1:] + integrand[:-1]) * np.diff(x)
    tail = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])   # integral from x to 1
    return x, tail / tail[0]


_LUBKIN_X, _LUBKIN_RATIO = _lubkin_table()


def torsional_stick_ratio(moment_ratio: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Stick radius ratio b / a under a spin moment (Lubkin/Deresiewicz, CONTACT_MECHANICS 1.6).

    Parameters
    ----------
    moment_ratio : ndarray
        ``|M| / M_max`` with ``M_max = (3 pi / 16) mu P a``, clipped to [0, 1].

    Returns
    -------
    ndarray
        b / a, from ``M / M_max = (64 / 3 pi^2) int_x^1 y^2 E(sqrt(1 - y^2)) dy``.

    """
    r = np.clip(moment_ratio, 0.0, 1.0)
    return np.interp(r, _LUBKIN_RATIO[::-1], _LUBKIN_X[::-1])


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
    x_s = center + radii ** 2 * n_s / math.sqrt(float(np.dot(radii ** 2, n_s * n_s)))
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
        Scaled index ``lambda_min(S K S)`` [N/m] of the DESIGN.md section 3 default model.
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
    """Nominal squeeze + weighted minimum-norm balancing correction (module docstring)."""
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
        grasp_map[3:, cols] = _skew(geo.contact_grasp)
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


def _scaled_index(scenario: Scenario, geometry: tuple[FingerGeometry, ...],
                  normal: NDArray[np.float64], tangential: NDArray[np.float64],
                  torsion: NDArray[np.float64], a: NDArray[np.float64],
                  in_contact: NDArray[np.bool_]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """
    Scaled index of the DESIGN.md section 3 default model, from the true state.

    Isotropic soft finger ``K_c = diag(kt, kt, kn, 0, 0, ktau)``, tangent ``kn = 2 a E*``,
    ``kt = 8 a / S (1 - Q / mu P)^(1/3)``, ``ktau = (16/3) G* a^3 (b/a)^3``,
    ``K = sum Ad K_c Ad^T`` about the grasp origin, index ``lambda_min(S K S)``,
    ``S = diag(I, I / L)``.
    """
    mu = scenario.friction_coefficient
    obj = material_properties(scenario.object_material)
    n_t = normal.shape[1]
    stiffness = np.zeros((n_t, 6, 6))
    for i, (geo, spec) in enumerate(zip(geometry, scenario.fingers)):
        tip = material_properties(spec.fingertip_material)
        e_star = 1.0 / ((1 - tip.poisson_ratio ** 2) / tip.youngs_modulus
                        + (1 - obj.poisson_ratio ** 2) / obj.youngs_modulus)
        compliance = ((2 - tip.poisson_ratio) / tip.shear_modulus
                      + (2 - obj.poisson_ratio) / obj.shear_modulus)
        g_star = 1.0 / (1.0 / tip.shear_modulus + 1.0 / obj.shear_modulus)
        p = np.where(in_contact[i], normal[i], 0.0)
        ai = np.where(in_contact[i], a[i], 0.0)
        safe = np.where(p > 0.0, mu * p, 1.0)
        q_ratio = np.clip(tangential[i] / safe, 0.0, 1.0)
        m_max = np.where(p > 0.0, 3.0 * math.pi / 16.0 * mu * p * ai, 1.0)
        stick = torsional_stick_ratio(np.abs(torsion[i]) / m_max)
        kn = 2.0 * ai * e_star
        kt = 8.0 * ai / compliance * (1.0 - q_ratio) ** (1.0 / 3.0)
        ktau = 16.0 / 3.0 * g_star * ai ** 3 * stick ** 3
        z = geo.normal_grasp
        zz = np.outer(z, z)
        k_tt = kt[:, None, None] * np.eye(3)[None] + (kn - kt)[:, None, None] * zz[None]
        k_rr_c = ktau[:, None, None] * zz[None]
        cross = _skew(geo.contact_grasp)
        stiffness[:, :3, :3] += k_tt
        stiffness[:, :3, 3:] += k_tt @ cross.T
        stiffness[:, 3:, :3] += cross @ k_tt
        stiffness[:, 3:, 3:] += cross @ k_tt @ cross.T + k_rr_c
    scale = np.diag([1.0, 1.0, 1.0] + [1.0 / scenario.characteristic_length] * 3)
    eig = np.linalg.eigvalsh(scale @ stiffness @ scale)
    lam_min, lam_max = eig[:, 0], eig[:, -1]
    positive = (lam_max > 0.0) & (lam_min > 1e-9 * lam_max)
    return np.maximum(lam_min, 0.0), positive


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
        tip = material_properties(spec.fingertip_material)
        r1 = geo.fingertip_radius
        rc = 1.0 / (1.0 / r1 + 1.0 / scenario.object_radius)
        e_star = 1.0 / ((1 - tip.poisson_ratio ** 2) / tip.youngs_modulus
                        + (1 - obj.poisson_ratio ** 2) / obj.youngs_modulus)
        a[i] = np.cbrt(3.0 * p * rc / (4.0 * e_star))
        ratio[i] = a[i] / min(r1, abs(scenario.object_radius))
    torsion = -tau_obj
    in_contact = normal >= scenario.min_contact_force
    safe_p = np.where(in_contact, mu * normal, 1.0)
    safe_m = np.where(in_contact, 3.0 * math.pi / 16.0 * mu * normal * a, 1.0)
    use = np.where(in_contact, np.maximum(tangential / safe_p, np.abs(torsion) / safe_m), 0.0)
    index, positive = _scaled_index(scenario, geometry, normal, tangential, torsion, a,
                                    in_contact)
    return GroundTruth(
        scenario=scenario, geometry=geometry, time_s=t, tick_ns=tick_ns, external_wrench=w_ext,
        force_on_object=forces, normal_force=normal, tangential_force=tangential,
        torsion=torsion, sensor_wrench=sensor_wrench, contact_radius=a, hertz_ratio=ratio,
        friction_use=use, in_contact=in_contact, index=index, positive_definite=positive)


# ---------------------------------------------------------------------------------------------
# recorded streams: timing, noise, faults


@dataclass(frozen=True)
class WrenchRecord:
    """
    One recorded wrench message.

    Attributes
    ----------
    finger : str
        Finger name.
    tick : int
        Tick index of the state it carries.
    stamp_ns, log_ns : int
        Header stamp and bag log time [ns].
    frame_id : str
        header.frame_id.
    wrench : tuple of 6 float
        As published (after wrench_sign, bias, noise, faults).
    regular : bool
        False for an injected duplicate.

    """

    finger: str
    tick: int
    stamp_ns: int
    log_ns: int
    frame_id: str
    wrench: tuple[float, ...]
    regular: bool = True


@dataclass(frozen=True)
class Recording:
    """
    Everything a bag holds for a scenario, before serialisation.

    Attributes
    ----------
    truth : GroundTruth
        The exact state.
    wrenches : tuple of WrenchRecord
        Per finger in tick order (duplicates right after their original).
    bias : ndarray, shape (F, 6)
        The constant sensor bias of each finger (zeros when ``noise=False``).
    events : tuple of dict
        Expected alerts (the ``/ground_truth/events`` payloads).
    seed : int
        The seed.
    noise : bool
        Whether noise was on.

    """

    truth: GroundTruth
    wrenches: tuple[WrenchRecord, ...]
    bias: NDArray[np.float64]
    events: tuple[dict[str, Any], ...]
    seed: int
    noise: bool


def _quantize(values: NDArray[np.float64], step: float) -> NDArray[np.float64]:
    return np.round(values / step) * step


def record(scenario: Scenario | str, *, seed: int = 0, noise: bool = True) -> Recording:
    """
    Produce the recorded message streams of a scenario.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario or its name.
    seed : int
        Seeds the stamp jitter, the transport delays and the sensor noise.
    noise : bool
        False: exact wrenches (no bias, noise or quantisation); stamps are unchanged.

    Returns
    -------
    Recording
        Deterministic for a given (scenario, seed, noise).

    """
    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    truth = ground_truth(sc)
    n_t = sc.n_ticks
    records: list[WrenchRecord] = []
    biases = np.zeros((len(sc.fingers), 6))
    bad: list[dict[str, Any]] = []
    stamps_by_finger: dict[str, NDArray[np.int64]] = {}
    kept_by_finger: dict[str, NDArray[np.bool_]] = {}
    for i, spec in enumerate(sc.fingers):
        timing = np.random.default_rng([seed, 1, i])
        stamps = (truth.tick_ns + spec.phase_offset_ns
                  + timing.integers(0, STAMP_JITTER_NS, n_t)).astype(np.int64)
        logs = stamps + spec.transport_delay_ns + timing.integers(0, DELAY_JITTER_NS, n_t)
        values = spec.wrench_sign * truth.sensor_wrench[i]
        if noise:
            rng = np.random.default_rng([seed, 2, i])
            sigma_b = np.array([FORCE_BIAS_SIGMA] * 3 + [TORQUE_BIAS_SIGMA] * 3)
            sigma_n = np.array([FORCE_NOISE_SIGMA] * 3 + [TORQUE_NOISE_SIGMA] * 3)
            biases[i] = rng.normal(0.0, sigma_b)
            values = values + biases[i] + rng.normal(0.0, 1.0, (n_t, 6)) * sigma_n
            values[:, :3] = _quantize(values[:, :3], FORCE_RESOLUTION)
            values[:, 3:] = _quantize(values[:, 3:], TORQUE_RESOLUTION)
        frames = [spec.frame_id] * n_t
        keep = np.ones(n_t, dtype=bool)
        duplicates: set[int] = set()
        for fault in sc.faults:
            if fault.finger != spec.name:
                continue
            k = int(round(fault.time_s * sc.rate_hz))
            note = ''
            reason = 'bad_input'
            if fault.kind == 'dropout':
                k1 = int(round((fault.time_s + fault.duration_s) * sc.rate_hz))
                keep[k:k1] = False
                continue
            if fault.kind in ('nan', 'inf', 'spike'):
                values[k, fault.axis] = fault.value
                axis = ('fx', 'fy', 'fz', 'mx', 'my', 'mz')[fault.axis]
                note = f'{fault.kind}: {axis} = {fault.value!r}'
            elif fault.kind == 'wrong_frame':
                frames[k] = fault.frame_id
                reason = 'wrong_frame'
                note = f'frame_id {fault.frame_id!r} instead of {spec.frame_id!r}'
            elif fault.kind == 'reorder':
                logs[k], logs[k + 1] = logs[k + 1], logs[k]
                reason = 'out_of_order'
                note = (f'messages of ticks {k} and {k + 1} arrive swapped: the one stamped '
                        f'{int(stamps[k])} arrives after {int(stamps[k + 1])}')
            elif fault.kind == 'duplicate':
                duplicates.add(k)
                reason = 'out_of_order'
                note = ('the message is recorded twice (same stamp and values): the copy '
                        'arrives 0.2 ms later with a stamp equal to the last one received')
            bad.append({'kind': 'bad_input', 'finger': spec.name, 'start_ns': int(stamps[k]),
                        'end_ns': int(stamps[k]), 'note': note, 'reason': reason})
        for k in range(n_t):
            if not keep[k]:
                continue
            wrench = tuple(float(v) for v in values[k])
            records.append(WrenchRecord(spec.name, k, int(stamps[k]), int(logs[k]), frames[k],
                                        wrench))
            if k in duplicates:
                records.append(WrenchRecord(spec.name, k, int(stamps[k]),
                                            int(logs[k]) + DUPLICATE_DELAY_NS, frames[k],
                                            wrench, regular=False))
        stamps_by_finger[spec.name] = stamps
        kept_by_finger[spec.name] = keep
    events = _expected_events(truth, stamps_by_finger, kept_by_finger) + bad
    events.sort(key=lambda e: (e['start_ns'], e['kind'], e['finger']))
    return Recording(truth=truth, wrenches=tuple(records), bias=biases, events=tuple(events),
                     seed=seed, noise=noise)


def _windows(mask: NDArray[np.bool_], tick_ns: NDArray[np.int64]) -> list[tuple[int, int | None]]:
    """Contiguous True runs of ``mask`` as ``(start_ns, end_ns or None)``."""
    out: list[tuple[int, int | None]] = []
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    for start, end in zip(edges[::2], edges[1::2]):
        out.append((int(tick_ns[start]), int(tick_ns[end]) if end < len(tick_ns) else None))
    return out


def _time_of(truth: GroundTruth, mask: NDArray[np.bool_]) -> str:
    k = np.flatnonzero(mask)
    return f'{truth.time_s[k[0]]:.3f} s' if k.size else 'never'


def _expected_events(truth: GroundTruth, stamps: dict[str, NDArray[np.int64]],
                     kept: dict[str, NDArray[np.bool_]]) -> list[dict[str, Any]]:
    """Alerts implied by the true state, with DESIGN.md's formulas and the scenario params."""
    sc = truth.scenario
    ticks = truth.tick_ns
    events: list[dict[str, Any]] = []

    def add(kind: str, finger: str, mask: NDArray[np.bool_], note: str) -> None:
        for start, end in _windows(mask, ticks):
            events.append({'kind': kind, 'finger': finger, 'start_ns': start, 'end_ns': end,
                           'note': note, 'reason': ''})

    add('unstable', '', truth.index < sc.stability_threshold,
        f'true scaled index (soft finger, tangent kn, partial slip, L = '
        f'{sc.characteristic_length} m; fingers with P < {sc.min_contact_force} N contribute '
        f'nothing) below stability_threshold {sc.stability_threshold} N/m; computed by the '
        f'simulator, crossings uncertain by the sensor noise')
    add('not_positive_definite', '', ~truth.positive_definite,
        'true K not positive definite (no finger in contact, or too few contacts)')
    for i, spec in enumerate(sc.fingers):
        use = truth.friction_use[i]
        over = use > sc.slip_warning_ratio
        add('slip_risk', spec.name, over,
            f'true friction use max(|f_t|/(mu P), |tau|/((3 pi/16) mu P a)) above '
            f'{sc.slip_warning_ratio}; peak {use.max():.3f}; crosses 1.0 at '
            f'{_time_of(truth, use > 1.0)}')
        p = truth.normal_force[i]
        contact = truth.in_contact[i]
        was = np.maximum.accumulate(contact)
        add('contact_lost', spec.name, was & ~contact,
            f'true normal force below min_contact_force {sc.min_contact_force} N after contact '
            f'(P min {p[was].min() if was.any() else 0.0:.3f} N)')
        invalid = contact & (truth.hertz_ratio[i] > sc.hertz_validity_ratio)
        add('hertz_validity', spec.name, invalid,
            f'true a / min(R1, |R2|) above {sc.hertz_validity_ratio} (R1 = '
            f'{truth.geometry[i].fingertip_radius * 1e3:.2f} mm, peak ratio '
            f'{truth.hertz_ratio[i].max():.3f})')
        keep = kept[spec.name]
        gone = np.flatnonzero(~keep)
        if gone.size:
            runs = _windows(~keep, ticks)
            for start_tick_ns, _ in runs:
                k0 = int(np.searchsorted(ticks, start_tick_ns))
                if k0 == 0:
                    continue        # silent from the start: nothing to be stale against
                k1 = k0 + int(np.argmax(keep[k0:])) if keep[k0:].any() else None
                last = int(stamps[spec.name][k0 - 1])
                start = last + int(round(sc.stale_timeout * 1e9))
                end = int(stamps[spec.name][k1]) if k1 is not None else None
                events.append({
                    'kind': 'stale', 'finger': spec.name, 'start_ns': start, 'end_ns': end,
                    'note': f'no message from {spec.name} between stamps {last} and {end}; '
                            f'stale once the newest stamp of another finger is more than '
                            f'stale_timeout {sc.stale_timeout} s past {last}',
                    'reason': ''})
    return events


# ---------------------------------------------------------------------------------------------
# bag writing


def _params_document(sc: Scenario) -> dict[str, Any]:
    contacts: dict[str, Any] = {}
    for f in sc.fingers:
        contacts[f.name] = {
            'wrench_topic': wrench_topic(f.name),
            'frame_id': f.frame_id,
            'wrench_sign': float(f.wrench_sign),
            'sensor_position': [float(v) for v in f.sensor_position],
            'sensor_orientation': [float(v) for v in f.sensor_orientation],
            'fingertip_center': [float(v) for v in f.fingertip_center],
            'fingertip_radii': [float(v) for v in f.fingertip_radii],
            'fingertip_material': f.fingertip_material,
            'object_radius': float(sc.object_radius),
        }
    params = {
        'grasp_frame': sc.grasp_frame,
        'fingers': list(sc.finger_names),
        'model': 'soft_finger',
        'normal_stiffness': 'tangent',
        'partial_slip': True,
        'geometric_stiffness': False,
        'friction_coefficient': float(sc.friction_coefficient),
        'index': 'scaled',
        'characteristic_length': float(sc.characteristic_length),
        'min_contact_force': float(sc.min_contact_force),
        'stability_threshold': float(sc.stability_threshold),
        'slip_warning_ratio': float(sc.slip_warning_ratio),
        'sync_slop': float(sc.sync_slop),
        'stale_timeout': float(sc.stale_timeout),
        'sync_wait_timeout': 0.5,
        'hertz_validity_ratio': float(sc.hertz_validity_ratio),
        'tare_samples': 100,
        'tare_at_start': True,
        'wrench_filter_cutoff': 0.0,
        'object': {'material': sc.object_material},
        'contacts': contacts,
    }
    return {'/**': {'ros__parameters': params}}


def params_yaml(scenario: Scenario | str) -> str:
    """
    Render the DESIGN.md section 4 parameters file of a scenario.

    Parameters
    ----------
    scenario : Scenario or str
        The scenario.

    Returns
    -------
    str
        YAML text (``/**: ros__parameters:``), floats in round-trip precision.

    """
    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    head = (f'# grasp_monitor parameters of the simulated scenario {sc.name!r}:\n'
            f'# {sc.summary}.\n'
            f'# Written by `grasp-stiffness simulate {sc.name}` (DESIGN.md section 4 layout).\n')
    return head + yaml.safe_dump(_params_document(sc), default_flow_style=None, sort_keys=False,
                                 width=99)


def _time(ts: Any, ns: int) -> Any:
    return ts.types['builtin_interfaces/msg/Time'](sec=ns // 1_000_000_000,
                                                   nanosec=ns % 1_000_000_000)


def bag_messages(rec: Recording, typestore: Any) -> list[tuple[str, str, int, Any]]:
    """
    List the messages of a recording, in the order they are written.

    Parameters
    ----------
    rec : Recording
        From :func:`record`.
    typestore : rosbags.typesys.store.Typestore
        A ROS 2 Jazzy typestore.

    Returns
    -------
    list of (topic, msgtype, log_ns, message)
        Sorted by log time (ties: topic order, then generation order).

    """
    ts = typestore
    t = ts.types
    header_t, vec_t = t['std_msgs/msg/Header'], t['geometry_msgs/msg/Vector3']
    wrench_t, wstamped_t = t['geometry_msgs/msg/Wrench'], t[WRENCH_TYPE]
    point_t, pstamped_t = t['geometry_msgs/msg/Point'], t[POINT_TYPE]
    float_t, string_t = t[FLOAT_TYPE], t[STRING_TYPE]
    sc = rec.truth.scenario
    truth = rec.truth
    out: list[tuple[int, int, int, str, str, Any]] = []
    order = {name: j for j, name in enumerate(topic_list(sc))}
    start = int(truth.tick_ns[0])
    for j, ev in enumerate(rec.events):
        out.append((start, order[EVENTS_TOPIC], j, EVENTS_TOPIC, STRING_TYPE,
                    string_t(data=json.dumps(ev, sort_keys=True))))
    for k in range(sc.n_ticks):
        stamp = int(truth.tick_ns[k])
        w = truth.external_wrench[k]
        msg = wstamped_t(header=header_t(stamp=_time(ts, stamp), frame_id=sc.grasp_frame),
                         wrench=wrench_t(force=vec_t(x=float(w[0]), y=float(w[1]), z=float(w[2])),
                                         torque=vec_t(x=float(w[3]), y=float(w[4]),
                                                      z=float(w[5]))))
        out.append((stamp, order[EXTERNAL_TOPIC], k, EXTERNAL_TOPIC, WRENCH_TYPE, msg))
    index = {f.name: i for i, f in enumerate(sc.fingers)}
    for seq, r in enumerate(rec.wrenches):
        i = index[r.finger]
        w = r.wrench
        header = header_t(stamp=_time(ts, r.stamp_ns), frame_id=r.frame_id)
        msg = wstamped_t(header=header, wrench=wrench_t(force=vec_t(x=w[0], y=w[1], z=w[2]),
                                                        torque=vec_t(x=w[3], y=w[4], z=w[5])))
        topic = wrench_topic(r.finger)
        out.append((r.log_ns, order[topic], seq, topic, WRENCH_TYPE, msg))
        if not r.regular:
            continue
        spec = sc.fingers[i]
        p = float(truth.normal_force[i, r.tick])
        c = truth.geometry[i].contact_sensor if p > 0.0 else np.full(3, math.nan)
        point = pstamped_t(header=header_t(stamp=_time(ts, r.stamp_ns), frame_id=spec.frame_id),
                           point=point_t(x=float(c[0]), y=float(c[1]), z=float(c[2])))
        log = r.log_ns
        for topic, mtype, m in (
                (contact_topic(r.finger), POINT_TYPE, point),
                (normal_force_topic(r.finger), FLOAT_TYPE, float_t(data=p)),
                (torsion_topic(r.finger), FLOAT_TYPE,
                 float_t(data=float(truth.torsion[i, r.tick])))):
            out.append((log, order[topic], seq, topic, mtype, m))
    out.sort(key=lambda x: (x[0], x[1], x[2]))
    return [(topic, mtype, log, msg) for log, _, _, topic, mtype, msg in out]


def topic_list(sc: Scenario) -> list[str]:
    """
    Every topic of a scenario's bag, in connection order.

    Parameters
    ----------
    sc : Scenario
        The scenario.

    Returns
    -------
    list of str
        Wrench topics, then ground truth.

    """
    topics = [wrench_topic(f) for f in sc.finger_names] + [EVENTS_TOPIC, EXTERNAL_TOPIC]
    for f in sc.finger_names:
        topics += [contact_topic(f), normal_force_topic(f), torsion_topic(f)]
    return topics


def topic_types(sc: Scenario) -> dict[str, str]:
    """Message type of every topic of a scenario's bag."""
    types = {wrench_topic(f): WRENCH_TYPE for f in sc.finger_names}
    types[EVENTS_TOPIC] = STRING_TYPE
    types[EXTERNAL_TOPIC] = WRENCH_TYPE
    for f in sc.finger_names:
        types[contact_topic(f)] = POINT_TYPE
        types[normal_force_topic(f)] = FLOAT_TYPE
        types[torsion_topic(f)] = FLOAT_TYPE
    return types


def _reliable_qos() -> Any:
    from rosbags.interfaces import (
        Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime,
    )
    infinite = QosTime(sec=9223372036, nsec=854775807)
    return Qos(history=QosHistory.KEEP_LAST, depth=10, reliability=QosReliability.RELIABLE,
               durability=QosDurability.VOLATILE, deadline=infinite, lifespan=infinite,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=infinite,
               avoid_ros_namespace_conventions=False)


def write_bag(rec: Recording, out_dir: str | Path) -> Path:
    """
    Write a recording as a rosbag2 directory (metadata.yaml v9 + zstd-chunked MCAP).

    Parameters
    ----------
    rec : Recording
        From :func:`record`.
    out_dir : str or Path
        Must not exist.

    Returns
    -------
    Path
        The bag directory; it also holds the scenario's ``grasp_monitor.yaml``.

    """
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores

    out = Path(out_dir)
    ts = get_typestore(Stores.ROS2_JAZZY)
    sc = rec.truth.scenario
    qos = _reliable_qos()
    types = topic_types(sc)
    messages = bag_messages(rec, ts)
    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    # STORAGE mode = MCAP chunk compression (zstd); metadata.yaml then declares no rosbag2
    # file/message compression, as `ros2 bag record --storage mcap` with chunk compression.
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.set_custom_data('grasp_stiffness_ros.scenario', sc.name)
    writer.set_custom_data('grasp_stiffness_ros.seed', str(rec.seed))
    writer.set_custom_data('grasp_stiffness_ros.noise', 'true' if rec.noise else 'false')
    with writer:
        conns = {topic: writer.add_connection(topic, types[topic], typestore=ts,
                                              offered_qos_profiles=[qos])
                 for topic in topic_list(sc)}
        for topic, mtype, log_ns, msg in messages:
            writer.write(conns[topic], log_ns, ts.serialize_cdr(msg, mtype))
    (out / PARAMS_FILE).write_text(params_yaml(sc), encoding='utf-8')
    return out


def simulate(scenario_name: str, out_dir: str | Path, *, seed: int = 0, noise: bool = True,
             overwrite: bool = False) -> Path:
    """
    Simulate a scenario and write it as a bag.

    Parameters
    ----------
    scenario_name : str
        One of :data:`~grasp_stiffness_ros.bag.scenarios.SCENARIO_NAMES`.
    out_dir : str or Path
        Bag directory to create (``<out_dir>/<name>.mcap``, ``metadata.yaml``,
        ``grasp_monitor.yaml``).
    seed : int
        Seed of stamps jitter, delays and noise. Same seed, same messages.
    noise : bool
        False: exact wrenches (no bias, noise or quantisation).
    overwrite : bool
        Replace an existing ``out_dir`` (otherwise it is an error).

    Returns
    -------
    Path
        ``out_dir``.

    Raises
    ------
    KeyError
        Unknown scenario.
    FileExistsError
        ``out_dir`` exists and ``overwrite`` is False.

    """
    sc = get_scenario(scenario_name)
    out = Path(out_dir)
    if out.exists():
        if not overwrite:
            raise FileExistsError(f'{out} exists (use overwrite / --force)')
        shutil.rmtree(out)
    return write_bag(record(sc, seed=seed, noise=noise), out)


# ---------------------------------------------------------------------------------------------
# CLI glue


def add_simulate_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """
    Add the ``simulate`` arguments to a (sub)parser.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        For ``grasp-stiffness simulate SCENARIO --out BAG [--seed N] [--no-noise] [--force]``.

    Returns
    -------
    argparse.ArgumentParser
        The same parser.

    """
    parser.add_argument('scenario', choices=SCENARIO_NAMES, help='scenario to simulate')
    parser.add_argument('--out', required=True, type=Path, help='bag directory to create')
    parser.add_argument('--seed', type=int, default=0, help='random seed (default 0)')
    parser.add_argument('--no-noise', action='store_true',
                        help='exact wrenches: no sensor bias, noise or quantisation')
    parser.add_argument('--force', action='store_true', help='replace an existing --out')
    return parser


def run_simulate(args: argparse.Namespace) -> int:
    """
    Run ``grasp-stiffness simulate`` from parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        From a parser set up by :func:`add_simulate_arguments`.

    Returns
    -------
    int
        0 on success, 2 when ``--out`` exists (without ``--force``) or the seed is negative.

    """
    if args.seed < 0:
        print('error: --seed must be >= 0', file=sys.stderr)
        return 2
    try:
        path = simulate(args.scenario, args.out, seed=args.seed, noise=not args.no_noise,
                        overwrite=args.force)
    except FileExistsError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print(path)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry point (``python -m grasp_stiffness_ros.bag.simulate``)."""
    parser = add_simulate_arguments(argparse.ArgumentParser(
        prog='grasp-stiffness simulate', description=__doc__.split('\n')[1]))
    return run_simulate(parser.parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())
