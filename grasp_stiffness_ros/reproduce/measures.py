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
Ferrari-Canny epsilon, the stiffness index and the natural frequency on the paper's grasps.

Case A (the symmetric grasp at 1, 5 and 10 N, convex / flat / concave object, rubber or the
softer silicone fingertip), Case B (the random great-circle grasps of Fig. 13 at equal
forces) and the bundled bags (``three_finger_hold``, ``two_finger_pinch``) are evaluated with
the package's functions:

* ``epsilon``: :func:`core.ferrari_canny.ferrari_canny` of the contact points and normals (hard
  fingers, 8-edge cones, mu = 0.8, moments / L with L = 40 mm; docs/paper_reproduction.md);
* ``index``: the scaled ``lambda_min(S K S)`` (N/m), docs/contact_mechanics.md §4.6;
* ``f_min``: :func:`core.dynamics.lowest_natural_frequency` with the object a solid sphere of
  the contact radius (aluminium 2700 kg/m^3 for Case A/B and the three-finger bag, PLA 1240 kg/m^3
  for the pinch): ``m = rho 4/3 pi r^3``, ``I = 2/5 m r^2`` about its centre (the grasp origin).

``python -m grasp_stiffness_ros.reproduce.measures`` prints the markdown tables of
docs/paper_reproduction.md (section "Epsilon, index and natural frequency").
"""
from __future__ import annotations

import math
from pathlib import Path

from grasp_stiffness_ros.core.dynamics import lowest_natural_frequency, spatial_inertia
from grasp_stiffness_ros.core.ferrari_canny import ferrari_canny, ferrari_canny_many
from grasp_stiffness_ros.core.indices import scaled_stiffness
from grasp_stiffness_ros.reproduce.case_b import draw_configurations
from grasp_stiffness_ros.reproduce.common import (
    assemble, CHARACTERISTIC_LENGTH, contact_coefficients, CONTACT_DISTANCE, ContactPair,
    FRICTION, great_circle_contacts, SYMMETRIC_ANGLES)
import numpy as np
from scipy import stats

ROOT = Path(__file__).resolve().parents[2]
ALUMINIUM_DENSITY = 2700.0  # kg/m^3
PLA_DENSITY = 1240.0  # kg/m^3


def sphere_inertia(radius: float, density: float) -> np.ndarray:
    """Return the 6x6 spatial inertia of a solid sphere about its centre (m, 2/5 m r^2)."""
    m = density * 4.0 / 3.0 * math.pi * radius ** 3
    J = 0.4 * m * radius * radius
    return spatial_inertia(m, [J, J, J, 0.0, 0.0, 0.0])


def great_circle_measures(theta, P, R2: float, pair: ContactPair) -> dict:
    """Return epsilon, scaled index (N/m) and f_min (Hz) of great-circle grasps [..., 3]."""
    t = np.asarray(theta, dtype=float)
    c = contact_coefficients(np.broadcast_to(P, t.shape), R2, pair)
    K = assemble(t, c['kn'], c['kt'], c['ktau'], 'soft_finger')
    index = np.linalg.eigvalsh(scaled_stiffness(K, CHARACTERISTIC_LENGTH))[..., 0]
    f_min, _ = lowest_natural_frequency(K, sphere_inertia(CONTACT_DISTANCE, ALUMINIUM_DENSITY))
    R, p = great_circle_contacts(t)
    n = R[..., :, 2]
    flat_p, flat_n = p.reshape(-1, 3, 3), n.reshape(-1, 3, 3)
    eps = np.array([ferrari_canny(a, b, FRICTION, length=CHARACTERISTIC_LENGTH)
                    for a, b in zip(flat_p, flat_n)]).reshape(t.shape[:-1])
    return {'epsilon': eps, 'index': index, 'f_min': np.asarray(f_min)}


def case_a_rows() -> list[dict]:
    """Rows of the Case A table: the symmetric grasp over load, curvature and material."""
    rows = []
    for tip in ('rubber', 'silicone'):
        pair = ContactPair.of(tip, 'aluminium')
        for name, R2 in (('convex', 0.040), ('flat', math.inf), ('concave', -0.040)):
            for P in (1.0, 5.0, 10.0):
                m = great_circle_measures(np.array(SYMMETRIC_ANGLES), P, R2, pair)
                rows.append({'fingertip': tip, 'object': name, 'P': P,
                             **{k: float(v) for k, v in m.items()}})
    return rows


def case_b_summary(seed: int = 0) -> dict:
    """Case B (equal forces, 5 N, convex): rank agreement of the three measures, 180 grasps."""
    theta = draw_configurations(seed)[:, 1:].reshape(-1, 3)
    m = great_circle_measures(theta, 5.0, 0.040, ContactPair.of('rubber', 'aluminium'))
    eps, index, f = m['epsilon'], m['index'], m['f_min']
    closure = eps > 0.0
    rho = {
        'epsilon_index': stats.spearmanr(eps[closure], index[closure]).statistic,
        'epsilon_f_min': stats.spearmanr(eps[closure], f[closure]).statistic,
        'index_f_min': stats.spearmanr(index, f).statistic,
    }
    # Pairs of force-closure grasps the two orders rank the other way round.
    e, i = eps[closure], index[closure]
    de = np.sign(e[:, None] - e[None, :])
    di = np.sign(i[:, None] - i[None, :])
    iu = np.triu_indices(len(e), 1)
    discordant = float(np.mean(de[iu] * di[iu] < 0))
    best_eps, best_index = int(np.argmax(eps)), int(np.argmax(index))
    return {'grasps': int(len(eps)), 'force_closure': int(closure.sum()),
            'spearman': {k: float(v) for k, v in rho.items()}, 'discordant_pairs': discordant,
            'index_positive_not_closure': int(np.sum((index > 0) & ~closure)),
            'best_by_epsilon': {k: float(v[best_eps]) for k, v in m.items()},
            'best_by_index': {k: float(v[best_index]) for k, v in m.items()}}


def bag_rows(samples: int = 40) -> list[dict]:
    """Rows of the bag table: median over the samples with every finger in contact."""
    from grasp_stiffness_ros.bag.analyze import resolve_topic, run_pipeline
    from grasp_stiffness_ros.bag.reader import read_wrenches
    from grasp_stiffness_ros.core.param_file import load_config

    rows = []
    for name, density in (('three_finger_hold', ALUMINIUM_DENSITY),
                          ('two_finger_pinch', PLA_DENSITY)):
        bag = ROOT / 'bags' / name
        cfg = load_config(bag / 'grasp_monitor.yaml')
        r2 = abs(cfg.contacts[0].object_radius)
        Mi = sphere_inertia(r2, density)
        mass, inertia = Mi[0, 0], Mi[3, 3]
        cfg = cfg.with_changes({'object.mass': float(mass),
                                'object.inertia': [float(inertia)] * 3 + [0.0] * 3})
        topics = tuple(resolve_topic(f.wrench_topic) for f in cfg.contacts)
        result, _ = run_pipeline(cfg, read_wrenches(bag, list(topics)), topics)
        held = np.flatnonzero(result.in_contact.all(axis=1))
        pick = held[np.linspace(0, len(held) - 1, min(samples, len(held))).astype(int)]
        eps = ferrari_canny_many(result.point_grasp[pick], result.frame_grasp[pick][..., :, 2],
                                 cfg.friction_coefficient, result.in_contact[pick],
                                 length=result.characteristic_length[pick])
        rows.append({'bag': name, 'fingers': len(cfg.fingers), 'held_samples': int(len(held)),
                     'mass': float(mass), 'epsilon': float(np.median(eps)),
                     'epsilon_spread': float(np.ptp(eps)),
                     'index': float(np.median(result.index[held])),
                     'f_min': float(np.median(result.natural_frequency_min[held])),
                     'normal_force': float(np.median(result.normal_force[held]))})
    return rows


def markdown() -> str:
    """Return the three tables and the Case B figures as markdown."""
    out = ['| fingertip | object | P (N) | epsilon | index (N/m) | f_min (Hz) |',
           '|---|---|---|---|---|---|']
    for r in case_a_rows():
        out.append(f"| {r['fingertip']} | {r['object']} | {r['P']:g} | {r['epsilon']:.4f} | "
                   f"{r['index']:.0f} | {r['f_min']:.1f} |")
    b = case_b_summary()
    out += ['', f"Case B: {b['grasps']} random grasps, {b['force_closure']} force closure; "
            f"Spearman rho epsilon-index {b['spearman']['epsilon_index']:.2f}, epsilon-f_min "
            f"{b['spearman']['epsilon_f_min']:.2f}, index-f_min "
            f"{b['spearman']['index_f_min']:.2f}; {100 * b['discordant_pairs']:.0f} % of the "
            'pairs ranked the other way round by epsilon and the index; '
            f"{b['index_positive_not_closure']} grasps with index > 0 but epsilon = 0.",
            f"best by epsilon: {b['best_by_epsilon']}", f"best by index: {b['best_by_index']}",
            '', '| bag | fingers | held samples | P median (N) | epsilon | index (N/m) | '
            'f_min (Hz) |', '|---|---|---|---|---|---|---|']
    for r in bag_rows():
        out.append(f"| {r['bag']} | {r['fingers']} | {r['held_samples']} | "
                   f"{r['normal_force']:.2f} | {r['epsilon']:.4f} | {r['index']:.0f} | "
                   f"{r['f_min']:.1f} |")
    return '\n'.join(out)


if __name__ == '__main__':
    print(markdown())
