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
The pipeline's per-finger constants, its results and its batch input.

:class:`FingerModel` holds the constants of one finger derived from the configuration;
:class:`FingerState` and :class:`GraspState` are one sample's results (per-sample path),
:class:`BatchResult` the arrays of N samples (batch path), :class:`GatheredWrenches` the batch
path's wrenches gathered from per-finger arrays. SI units throughout (m, N, N*m, N/m, N*m/rad).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
import math
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from . import contact_stiffness as cs
from .alerts import alert_message, AlertKey
from .config import FingerConfig, GraspConfig
from .conventions import Level
from .eigen_worker import in_blocks
from .elliptic_stiffness import ElasticPair
from .fingertip import Fingertip
from .indices import grasp_area, invariant_pair, positive_definite, scaled_stiffness

_NAN3 = (math.nan, math.nan, math.nan)


@dataclass(frozen=True)
class FingerModel:
    """Per-finger constants derived from the configuration (materials, geometry, pose)."""

    name: str
    fingertip: Fingertip
    sphere_radius: float  # > 0 for a spherical tip (R1 constant), 0.0 for an ellipsoid
    object_radius: float
    contact_modulus: float
    tangential_compliance: float
    torsional_modulus: float
    rotation: tuple[tuple[float, float, float], ...]  # sensor -> grasp, rows
    position: tuple[float, float, float]
    facing: tuple[float, float, float]
    half_angle: float
    #: The elliptical-contact constants of an ellipsoidal tip (None for a sphere, whose
    #: circular formulas are the per-sample fast path).
    elastic: ElasticPair | None = None

    @classmethod
    def from_config(cls, finger: FingerConfig, config: GraspConfig) -> 'FingerModel':
        """Derive the constants of one finger."""
        tip = finger.fingertip_material
        obj = config.object_material
        radii = tuple(float(r) for r in finger.fingertip_radii)
        sphere = radii[0] if radii[0] == radii[1] == radii[2] else 0.0
        R = np.asarray(finger.sensor_rotation, dtype=float)
        return cls(
            name=finger.name,
            fingertip=Fingertip(np.asarray(finger.fingertip_center, dtype=float),
                                np.asarray(radii, dtype=float)),
            sphere_radius=sphere,
            object_radius=float(finger.object_radius),
            contact_modulus=cs.contact_modulus(tip.youngs_modulus, tip.poisson_ratio,
                                               obj.youngs_modulus, obj.poisson_ratio),
            tangential_compliance=cs.tangential_compliance(
                tip.shear_modulus, tip.poisson_ratio, obj.shear_modulus, obj.poisson_ratio),
            torsional_modulus=cs.torsional_modulus(tip.shear_modulus, obj.shear_modulus),
            rotation=tuple(tuple(float(v) for v in row) for row in R),
            position=tuple(float(v) for v in finger.sensor_position),
            facing=tuple(float(v) for v in finger.facing),
            half_angle=float(finger.half_angle),
            elastic=None if sphere else ElasticPair.of(
                tip.youngs_modulus, tip.poisson_ratio, tip.shear_modulus, obj.youngs_modulus,
                obj.poisson_ratio, obj.shear_modulus),
        )

    def fingertip_radius(self, point: Sequence[float]) -> float:
        """R1 at a sensed point: the sphere radius, or the ellipsoid's geometric-mean radius."""
        if self.sphere_radius > 0.0:
            return self.sphere_radius
        return float(self.fingertip.mean_radius_of_curvature(np.asarray(point, dtype=float)))


@dataclass(slots=True)
class FingerState:
    """
    One finger's reading at a sample.

    Geometry (``point``, ``normal``, ``tangential``) is in the finger's sensor frame and NaN when
    the finger is not in contact; ``point_grasp`` and ``frame_grasp`` (columns x, y, z) are in the
    grasp frame. Forces in N, torsion in N*m (signed about the outward normal), stiffness in N/m
    and N*m/rad. ``contact_radius`` is the contact's semi-major axis (the radius of a circular
    contact), ``contact_semi_minor`` its semi-minor axis; ``tangential_stiffness`` is the
    stiffness along the contact frame's x axis (the same in every direction for a circle).
    ``hertz_caveat`` is the Hertz-validity caveat with the alerts' hysteresis, shown whether or
    not it is an alert (``hertz_validity_alert``).
    """

    name: str
    status: str
    in_contact: bool
    stale: bool
    point: tuple[float, float, float] = _NAN3
    normal: tuple[float, float, float] = _NAN3
    normal_force: float = 0.0
    tangential: tuple[float, float, float] = _NAN3
    tangential_force: float = math.nan
    torsion: float = math.nan
    friction_use: float = math.nan
    contact_radius: float = math.nan
    hertz_ratio: float = math.nan
    normal_stiffness: float = 0.0
    tangential_stiffness: float = 0.0
    torsional_stiffness: float = 0.0
    point_grasp: tuple[float, float, float] = _NAN3
    frame_grasp: tuple[tuple[float, float, float], ...] | None = None
    contact_semi_minor: float = math.nan
    hertz_caveat: bool = False


@dataclass
class GraspState:
    """
    Everything computed for one sample.

    ``index`` is the configured index (scaled N/m or raw SI); ``eigenvalues`` (ascending, 6) and
    ``weakest`` (unit eigenvector of the smallest) belong to ``decomposed``, the matrix that index
    decomposes (``S K S``, or ``K`` itself for the raw index). ``stiffness`` is K in SI, about the
    grasp-frame origin.
    """

    stamp_ns: int
    fingers: list[FingerState]
    stiffness: NDArray[np.float64]
    index: float
    eigenvalues: NDArray[np.float64]
    decomposed: NDArray[np.float64]
    positive_definite: bool
    characteristic_length: float
    alerts: tuple[AlertKey, ...] = ()
    alerts_changed: bool = False
    level: Level = Level.OK
    raw_is_index: bool = False
    # -- optional measures (core/measures.py)
    #: Lowest natural frequency, Hz (NaN without object.mass / object.inertia).
    natural_frequency_min: float = math.nan
    #: ``L_M^-T`` for ``index: frequency``: maps the decomposed matrix's eigenvector to the
    #: mode shape (the weakest direction); None otherwise.
    mode_transform: NDArray[np.float64] | None = field(default=None, repr=False)
    #: Computes :attr:`index_std` on first read (None: noise unknown).
    std_source: Callable[[], float] | None = field(default=None, repr=False)
    #: Ferrari-Canny epsilon, set when computed (NaN otherwise).
    epsilon: float = math.nan

    @cached_property
    def index_std(self) -> float:
        """First-order std of the index from the sensor noise (NaN when unknown)."""
        return math.nan if self.std_source is None else self.std_source()

    @cached_property
    def weakest(self) -> NDArray[np.float64]:
        """Return the unit eigenvector of the smallest eigenvalue, largest component positive."""
        # On demand: the node reads it for markers and diagnostics only, far below 1 kHz.
        v = np.linalg.eigh(self.decomposed)[1][:, 0]
        if self.mode_transform is not None:  # index frequency: the lowest mode's shape
            v = self.mode_transform @ v
            v = v / np.linalg.norm(v)
        return canonical_sign(v)

    @cached_property
    def raw_min_eigenvalue(self) -> float:
        """lambda_min(K) in SI units (the paper's index)."""
        if self.raw_is_index:
            return self.index
        return float(np.linalg.eigvalsh(self.stiffness)[0])

    @cached_property
    def invariant_pair(self) -> tuple[float, float]:
        """(k_trans N/m, k_rot N*m/rad), independent of the reference point."""
        kt, kr = invariant_pair(self.stiffness)
        return float(kt), float(kr)

    @cached_property
    def grasp_area(self) -> float:
        """Area of the polygon of the in-contact contact points, m^2 (index of [28])."""
        pts = [f.point_grasp for f in self.fingers if f.in_contact]
        return grasp_area(np.asarray(pts, dtype=float).reshape(-1, 3))

    @property
    def message(self) -> str:
        """Alert message naming every active kind with its fingers ('' when OK)."""
        return alert_message(self.alerts)


@dataclass
class BatchResult:
    """
    Arrays for N samples and F fingers (same meaning as :class:`GraspState` fields).

    Per-finger arrays have shape (N, F) or (N, F, 3); ``status`` holds
    :data:`conventions.STATUS_CODES` plus ``STATUS_STALE`` (5) and ``STATUS_MISSING`` (6) of
    :mod:`conventions`.
    """

    stamp_ns: NDArray[np.int64]
    stiffness: NDArray[np.float64]
    index: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    positive_definite: NDArray[np.bool_]
    characteristic_length: NDArray[np.float64]
    status: NDArray[np.int8]
    in_contact: NDArray[np.bool_]
    stale: NDArray[np.bool_]
    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    normal_force: NDArray[np.float64]
    tangential_force: NDArray[np.float64]
    torsion: NDArray[np.float64]
    friction_use: NDArray[np.float64]
    hertz_ratio: NDArray[np.float64]
    point_grasp: NDArray[np.float64]
    frame_grasp: NDArray[np.float64]
    level: NDArray[np.int8]
    alerts: list[tuple[AlertKey, ...]]
    alerts_changed: NDArray[np.bool_]
    #: (N, F) normal stiffness kn of K (N/m, 0 out of contact), contact semi-axes (m, NaN out
    #: of contact; equal for a circle) and the Hertz-validity caveat (FingerState fields)
    normal_stiffness: NDArray[np.float64] | None = None
    contact_semi_major: NDArray[np.float64] | None = None
    contact_semi_minor: NDArray[np.float64] | None = None
    hertz_caveat: NDArray[np.bool_] | None = None
    raw_is_index: bool = False
    #: lambda_min(K), filled with the batch (``update_many(raw_min_eigenvalue=True)``) or
    #: on the first read of :attr:`raw_min_eigenvalue`
    raw_min: NDArray[np.float64] | None = None
    # -- optional measures (core/measures.py): None when off
    #: (N,) first-order std of the index (noise given).
    index_std: NDArray[np.float64] | None = None
    #: (N,) lowest natural frequency, Hz (object inertia given).
    natural_frequency_min: NDArray[np.float64] | None = None
    #: (N,) Ferrari-Canny epsilon (``ferrari_canny: true``).
    epsilon: NDArray[np.float64] | None = None
    #: ``L_M^-T`` for ``index: frequency`` (as :attr:`GraspState.mode_transform`).
    mode_transform: NDArray[np.float64] | None = None

    @cached_property
    def raw_min_eigenvalue(self) -> NDArray[np.float64]:
        """(N,) lambda_min(K) in SI (on demand, as :attr:`GraspState.raw_min_eigenvalue`)."""
        if self.raw_is_index:
            return self.index
        if self.raw_min is None:
            self.raw_min = np.empty(len(self.index))
            in_blocks(len(self.index), self.fill_raw_min)
        return self.raw_min

    @cached_property
    def weakest(self) -> NDArray[np.float64]:
        """(N, 6) unit eigenvectors of the smallest eigenvalues (as :attr:`GraspState.weakest`)."""
        M = self.stiffness
        T = self.mode_transform
        if T is not None:  # index frequency: L_M^-1 K L_M^-T, mode shape L_M^-T y
            M = T.T @ M @ T
            v = np.linalg.eigh(0.5 * (M + np.swapaxes(M, -1, -2)))[1][..., 0] @ T.T
            return canonical_sign(v / np.linalg.norm(v, axis=-1, keepdims=True))
        if not self.raw_is_index:
            M = scaled_stiffness(M, self.characteristic_length)
        return canonical_sign(np.linalg.eigh(M)[1][..., 0])

    def fill_eigenvalues(self, rows: slice, M: NDArray[np.float64]) -> None:
        """Eigenvalues (ascending) of the (n, 6, 6) ``M`` into ``[rows]``: index and PD flag."""
        eig = np.linalg.eigvalsh(M)
        self.eigenvalues[rows] = eig
        self.index[rows] = eig[:, 0]
        self.positive_definite[rows] = positive_definite(eig)

    def fill_raw_min(self, rows: slice) -> None:
        """lambda_min(K) of the stored ``stiffness[rows]`` into ``raw_min[rows]``."""
        self.raw_min[rows] = np.linalg.eigvalsh(self.stiffness[rows])[:, 0]


class GatheredWrenches:
    """
    Wrenches (N, F, 6) gathered block by block from per-finger arrays.

    For :meth:`GraspPipeline.update_many`: the whole (N, F, 6) array is never built.

    Parameters
    ----------
    per_finger : sequence of F ndarray (n_j, 6)
        Each finger's wrenches.
    index : ndarray int (N, F)
        Row of each sample's wrench in its finger's array, -1 when the finger is absent
        (the gathered row is NaN, as update_many expects).

    """

    def __init__(self, per_finger: Sequence[NDArray[np.float64]], index: NDArray[np.int64]):
        self.per_finger = [np.asarray(w, dtype=float).reshape(-1, 6) for w in per_finger]
        self.index = np.asarray(index, dtype=np.int64)
        self.shape = self.index.shape + (6,)

    def __getitem__(self, rows: slice) -> NDArray[np.float64]:
        idx = self.index[rows]
        out = np.full(idx.shape + (6,), np.nan)
        for j, w in enumerate(self.per_finger):
            have = idx[:, j] >= 0
            out[have, j] = w[idx[have, j]]
        return out


def canonical_sign(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip eigenvectors (..., 6) so their largest-magnitude component is positive."""
    idx = np.argmax(np.abs(v), axis=-1)
    s = np.sign(np.take_along_axis(v, idx[..., None], axis=-1))
    s[s == 0] = 1.0
    return v * s
