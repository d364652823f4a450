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
Shared set-up of the paper's experiments: materials, the great-circle grasp, spectra, JSON, plots.

Paper section V (eq. 60-61, Table I) decoded as in docs/contact_mechanics.md §4.1: the contact
of angle ``t`` sits at ``d (sin t, 0, -cos t)`` on the x-z great circle of the object, its frame
has z towards the object centre, x the in-plane tangent and y the global y (the normal of the
grasp plane); ``R = R_y(t)^T`` is a proper rotation built from vectors, never from the Euler
angles of eq. (18). Everything is computed with the package's own core only.
"""
from __future__ import annotations

from dataclasses import dataclass
from decimal import Decimal
import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..core import contact_stiffness as cs
from ..core.grasp_stiffness import contact_stiffness_matrix, grasp_stiffness
from ..core.indices import scaled_stiffness
from ..core.materials import get_material, Material

#: Fingertip radius R1 (Table I), m.
FINGERTIP_RADIUS = 0.010
#: Distance from the object centre to each contact (section V, Case A), m.
CONTACT_DISTANCE = 0.040
#: Characteristic length L of the scaled index S K S (docs/design.md §4 default), m.
CHARACTERISTIC_LENGTH = 0.040
#: Friction coefficient (docs/design.md §4 default).
FRICTION = 0.8
#: Contact angles of the paper's symmetric grasp, eq. (61): 2 pi (i - 1) / 3 + pi / 2.
SYMMETRIC_ANGLES = (math.pi / 2.0, 7.0 * math.pi / 6.0, 11.0 * math.pi / 6.0)
#: Plot resolution and palette size (commit-sized PNGs).
DPI = 80
PNG_COLOURS = 64


@dataclass(frozen=True)
class ContactPair:
    """
    Elastic constants of one fingertip/object material pair (paper eq. 32, 48, 59).

    Attributes
    ----------
    fingertip, obj : Material
        Table I materials.
    estar : float
        Contact modulus E* (eq. 32), Pa.
    compliance : float
        Mindlin compliance S = (2 - nu1)/G1 + (2 - nu2)/G2 (eq. 48), 1/Pa.
    gstar : float
        Torsional modulus G* = 1/(1/G1 + 1/G2) (eq. 59), Pa.

    """

    fingertip: Material
    obj: Material
    estar: float
    compliance: float
    gstar: float

    @classmethod
    def of(cls, fingertip: str = 'rubber', obj: str = 'aluminium') -> ContactPair:
        """Build the pair from two library names (Table I: rubber, polyethylene, aluminium)."""
        tip = get_material(fingertip)
        other = get_material(obj)
        return cls(
            fingertip=tip,
            obj=other,
            estar=cs.contact_modulus(tip.youngs_modulus, tip.poisson_ratio,
                                     other.youngs_modulus, other.poisson_ratio),
            compliance=cs.tangential_compliance(tip.shear_modulus, tip.poisson_ratio,
                                                other.shear_modulus, other.poisson_ratio),
            gstar=cs.torsional_modulus(tip.shear_modulus, other.shear_modulus),
        )


def contact_coefficients(P, R2, pair: ContactPair, *, kind: str = 'tangent',
                         R1: float = FINGERTIP_RADIUS, Q=0.0, mu: float = math.inf,
                         partial_slip: bool = False) -> dict[str, np.ndarray]:
    """
    Hertz, Mindlin and Lubkin coefficients of a contact (paper eq. 29, 37, 39, 48, 59).

    Parameters
    ----------
    P : array_like, shape [...]
        Normal force, N.
    R2 : float or array_like
        Signed object radius, m (convex > 0, concave < 0, flat ``inf``).
    pair : ContactPair
        Materials.
    kind : {'tangent', 'secant'}
        Normal stiffness: tangent ``2 a E*`` (default) or the paper's eq. (39) secant.
    R1 : float
        Fingertip radius, m.
    Q : array_like, shape [...]
        Tangential force magnitude, N (only with ``partial_slip``).
    mu : float
        Friction coefficient (only with ``partial_slip``).
    partial_slip : bool
        Apply Mindlin's ``kt0 (1 - Q/(mu P))^(1/3)`` (docs/contact_mechanics.md §1.4).

    Returns
    -------
    dict
        ``Rc`` (m), ``a`` (m), ``kn`` (N/m), ``kt`` (N/m), ``ktau`` (N m/rad), arrays [...].

    """
    P = np.asarray(P, dtype=float)
    Rc = cs.relative_radius(R1, R2)
    a = cs.contact_radius(P, Rc, pair.estar)
    kn = cs.normal_stiffness(P, Rc, pair.estar, kind=kind)
    if partial_slip:
        kt = cs.tangential_stiffness(a, pair.compliance, Q=Q, mu=mu, P=P)
    else:
        kt = cs.tangential_stiffness(a, pair.compliance, partial_slip=False)
    ktau = cs.torsional_stiffness(a, pair.gstar, partial_slip=False)
    shape = np.broadcast(P, np.asarray(R2, dtype=float), np.asarray(Q, dtype=float)).shape
    return {name: np.broadcast_to(np.asarray(value, dtype=float), shape).copy()
            for name, value in (('Rc', Rc), ('a', a), ('kn', kn), ('kt', kt),
                                ('ktau', ktau))}


def great_circle_contacts(theta, d: float = CONTACT_DISTANCE) -> tuple[np.ndarray, np.ndarray]:
    """
    Contact frames and points of contacts on the x-z great circle (paper eq. 60-61, section V).

    docs/contact_mechanics.md §4.1: ``R_oc = R_y(t)^T``, columns ``x = (cos t, 0, sin t)``,
    ``y = (0, 1, 0)``, ``z = (-sin t, 0, cos t)`` (towards the centre), point
    ``p = d (sin t, 0, -cos t) = -d z``.

    Parameters
    ----------
    theta : array_like, shape [..., F]
        Contact angles, rad.
    d : float
        Distance of the contacts from the object centre, m.

    Returns
    -------
    R : ndarray, shape [..., F, 3, 3]
        Contact frames in the object frame (columns x, y, z), proper rotations.
    p : ndarray, shape [..., F, 3]
        Contact points, m.

    """
    t = np.asarray(theta, dtype=float)
    s, c = np.sin(t), np.cos(t)
    zero, one = np.zeros_like(t), np.ones_like(t)
    x = np.stack([c, zero, s], axis=-1)
    y = np.stack([zero, one, zero], axis=-1)
    z = np.stack([-s, zero, c], axis=-1)
    R = np.stack([x, y, z], axis=-1)
    return R, -d * z


def assemble(theta, kn, kt, ktau, model: str, *, d: float = CONTACT_DISTANCE,
             reference=(0.0, 0.0, 0.0)) -> np.ndarray:
    """
    Grasp stiffness ``K = sum_i Ad_i K_c,i Ad_i^T`` of a great-circle grasp (eq. 19, 20, 60).

    Parameters
    ----------
    theta : array_like, shape [..., F]
        Contact angles, rad.
    kn, kt, ktau : array_like, shape broadcastable to [..., F]
        Contact stiffness coefficients (N/m, N/m, N m/rad).
    model : {'soft_finger', 'paper'}
        Contact stiffness model (``paper`` = eq. 20 literally, one tangent axis).
    d : float
        Contact distance from the object centre, m.
    reference : sequence of 3 floats
        Point about which K is assembled, m (default the object centre).

    Returns
    -------
    ndarray, shape [..., 6, 6]
        K in SI units.

    """
    R, p = great_circle_contacts(theta, d)
    p = p - np.asarray(reference, dtype=float)
    Kc = contact_stiffness_matrix(kn, kt, ktau, model=model)
    return grasp_stiffness(R, p, Kc)


def spectra(K, L: float = CHARACTERISTIC_LENGTH) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the ascending eigenvalues of K (raw, SI) and of ``S K S`` (scaled, N/m).

    The scaling is that of docs/contact_mechanics.md §4.6.

    Parameters
    ----------
    K : array_like, shape [..., 6, 6]
        Grasp stiffness in SI units.
    L : float
        Characteristic length of ``S = diag(I3, I3 / L)``, m.

    Returns
    -------
    raw, scaled : ndarray, shape [..., 6]

    """
    K = np.asarray(K, dtype=float)
    return np.linalg.eigvalsh(K), np.linalg.eigvalsh(scaled_stiffness(K, L))


def spectrum_error(numeric, closed) -> float:
    """
    Largest relative deviation of sorted numeric eigenvalues from a closed-form spectrum.

    Each eigenvalue is compared relative to its own closed-form value; a closed-form zero is
    compared relative to the largest eigenvalue of its spectrum. Spectra that are all zero
    (no load) count only if the numeric one is not exactly zero.

    Parameters
    ----------
    numeric, closed : array_like, shape [..., 6]
        Eigenvalues computed numerically and the closed-form spectrum, any order.

    Returns
    -------
    float
        Largest relative deviation; inf where an all-zero closed form meets a nonzero numeric
        spectrum, 0 for empty input.

    """
    num = np.sort(np.asarray(numeric, dtype=float), axis=-1)
    ref = np.sort(np.asarray(closed, dtype=float), axis=-1)
    top = np.max(np.abs(ref), axis=-1, keepdims=True)
    denom = np.where(ref != 0.0, np.abs(ref), top)
    diff = np.abs(num - ref)
    with np.errstate(divide='ignore', invalid='ignore'):
        rel = np.where(denom > 0.0, diff / denom, np.where(diff > 0.0, np.inf, 0.0))
    return float(np.max(rel)) if rel.size else 0.0


def printed_tolerance(printed: str) -> float:
    """
    Return the rounding bound of a printed decimal: half a unit in its last digit.

    ``'5406'`` -> 0.5, ``'0.25'`` -> 0.005.
    """
    return 0.5 * 10.0 ** Decimal(printed).as_tuple().exponent * (1.0 + 1e-9)


def radius_label(R2: float) -> str:
    """Signed radius in mm as a summary key: ``'+40'``, ``'-20'``, ``'inf'``."""
    if math.isinf(R2):
        return 'inf'
    return f'{R2 * 1e3:+.0f}'


def json_safe(value: Any) -> Any:
    """Convert numpy values to JSON types; NaN and infinities become ``None`` (JSON has no NaN)."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return x if math.isfinite(x) else None
    return value


def pyplot():
    """Return ``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, out_dir: Path, name: str) -> str:
    """
    Write ``fig`` as ``out_dir/name`` (PNG, :data:`DPI`), close it and return the file name.

    The image is reduced to a 64-colour palette (Pillow, a matplotlib dependency), which keeps
    line plots sharp at about a third of the size.
    """
    plt = pyplot()
    buffer = io.BytesIO()
    fig.savefig(buffer, format='png', dpi=DPI)
    plt.close(fig)
    path = Path(out_dir) / name
    try:
        from PIL import Image
        with Image.open(io.BytesIO(buffer.getvalue())) as image:
            palette = image.convert('RGB').quantize(
                colors=PNG_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
            palette.save(path, format='PNG', optimize=True)
    except (ImportError, AttributeError, OSError):
        path.write_bytes(buffer.getvalue())
    return name
