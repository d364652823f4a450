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
Paper section V, Case B (Fig. 13-14): grasp area [28] against the minimum eigenvalue.

Six groups of 31 three-finger grasps on the great circle of the standard spherical object
(aluminium, R2 = +40 mm, contacts 40 mm from the centre, rubber tips R1 = 10 mm): the symmetric
grasp first, then 30 random ones (``numpy.random.default_rng(seed)``). Both indices are normalised
by the symmetric grasp's value, as the paper does; per group the Spearman and Kendall rank
correlations (scipy.stats) and whether the symmetric grasp is the maximum of each.

Variants (docs/contact_mechanics.md §6, items 2 and 12):

* default: equal contact forces (5 N), soft-finger model, scaled index lambda_min(S K S);
* ``equilibrium``: contact forces that hold the object (zero external wrench) with friction 0.8,
  the solution of least friction use at the same total squeeze; configurations that cannot be
  held are excluded; Mindlin partial slip lowers kt by the tangential force;
* ``no_overlap``: equal forces, configurations whose fingertips overlap are excluded;
* ``equilibrium_no_overlap``: both exclusions, i.e. the grasps a real hand could make;
* ``paper_model``: eq. (20) literally; every lambda_min is 0 and the correlations are undefined
  (``None``), never a number.
"""
from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np
from scipy import stats

from .common import (
    assemble, CHARACTERISTIC_LENGTH, contact_coefficients, CONTACT_DISTANCE, ContactPair,
    FINGERTIP_RADIUS, FRICTION, great_circle_contacts, pyplot, save_figure, spectra,
    SYMMETRIC_ANGLES)
from ..core.indices import grasp_area, PD_RTOL

GROUPS = 6
RANDOM_PER_GROUP = 30
#: Contact force of each finger in the equal-force variants, N.
CONTACT_FORCE = 5.0
#: Local object radius: the standard spherical object (convex, R2 = d), m.
OBJECT_RADIUS = 0.040
VARIANTS = ('equal_forces', 'equilibrium', 'no_overlap', 'equilibrium_no_overlap', 'paper_model')
FIGURES = ('case_b_fig13.png', 'case_b_fig14.png', 'case_b_variants.png')
#: Least normal force of a finger in contact in the equilibrium variants (docs/design.md), N.
MIN_CONTACT_FORCE = 0.2
#: Bisection steps of the least-friction-use solve (2^-50 of the friction cone).
_BISECTION_STEPS = 50


def draw_configurations(seed: int = 0, groups: int = GROUPS,
                        per_group: int = RANDOM_PER_GROUP) -> np.ndarray:
    """
    Contact angles of Case B: per group the symmetric grasp (eq. 61) then random grasps.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``.
    groups, per_group : int
        Number of groups and of random configurations per group (paper: 6 and 30).

    Returns
    -------
    ndarray, shape [groups, per_group + 1, 3]
        Angles in [0, 2 pi), rad, sorted within each configuration.

    """
    rng = np.random.default_rng(seed)
    random = np.sort(rng.uniform(0.0, 2.0 * np.pi, size=(groups, per_group, 3)), axis=-1)
    sym = np.broadcast_to(np.array(SYMMETRIC_ANGLES), (groups, 1, 3))
    return np.concatenate([sym, random], axis=1)


def fingertips_overlap(theta, *, d: float = CONTACT_DISTANCE,
                       R1: float = FINGERTIP_RADIUS) -> np.ndarray:
    """
    Flag where two spherical fingertips (centres at d + R1 from the centre) intersect.

    Parameters
    ----------
    theta : array_like, shape [..., F]
        Contact angles, rad.
    d : float
        Contact distance, m.
    R1 : float
        Fingertip radius, m.

    Returns
    -------
    ndarray of bool, shape [...]
        Some pair of fingertip centres is closer than 2 R1.

    """
    t = np.asarray(theta, dtype=float)
    overlap = np.zeros(t.shape[:-1], dtype=bool)
    for i, j in combinations(range(t.shape[-1]), 2):
        chord = 2.0 * (d + R1) * np.abs(np.sin(0.5 * (t[..., i] - t[..., j])))
        overlap |= chord < 2.0 * R1
    return overlap


def _vertices(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Feasible vertices of the 2-D polygons ``A x <= b`` (A [n, m, 2], b [n, m]).

    Returns the candidate vertices [n, m(m-1)/2, 2] and their feasibility [n, m(m-1)/2].
    """
    pairs = list(combinations(range(A.shape[1]), 2))
    i, j = (np.array(k) for k in zip(*pairs))
    M = np.stack([A[:, i], A[:, j]], axis=-2)           # [n, pairs, 2, 2]
    rhs = np.stack([b[:, i], b[:, j]], axis=-1)         # [n, pairs, 2]
    det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    scale = np.abs(M).reshape(M.shape[:-2] + (4,)).max(axis=-1) ** 2
    ok = np.abs(det) > 1e-12 * np.maximum(scale, 1e-300)
    safe = np.where(ok, det, 1.0)
    x0 = (rhs[..., 0] * M[..., 1, 1] - M[..., 0, 1] * rhs[..., 1]) / safe
    x1 = (M[..., 0, 0] * rhs[..., 1] - rhs[..., 0] * M[..., 1, 0]) / safe
    x = np.stack([x0, x1], axis=-1)
    slack = np.einsum('nmk,npk->npm', A, x) - b[:, None, :]
    tol = 1e-9 * (1.0 + np.abs(b).max(axis=-1))[:, None, None]
    feasible = ok & np.all(slack <= tol, axis=-1)
    return x, feasible


def equilibrium_forces(theta, *, total: float = 3.0 * CONTACT_FORCE, mu: float = FRICTION,
                       min_force: float = MIN_CONTACT_FORCE) -> dict:
    """
    Contact forces that hold the object with no external wrench, least friction use first.

    docs/contact_mechanics.md §6 item 12 (equal normal forces are usually no equilibrium).
    Contacts on the great circle have normals through the centre, so out-of-plane forces and spin
    moments only use friction and are 0 in the least-friction solution; in the plane the unknowns
    are the normal forces P_i and the in-plane tangential forces Q_i (along contact x):
    ``sum_i P_i z_i + Q_i x_i = 0`` (force, eq. A-31's wrench balance), ``sum_i Q_i = 0``
    (moment about y, each Q_i acting at lever arm d), ``sum_i P_i = total`` and every finger in
    contact, ``P_i >= min_force``. Among these the forces minimising ``max_i |Q_i| / (mu P_i)``
    are found by bisection on that use, each step an exact 2-D feasibility test (vertex
    enumeration, vectorised over configurations). A grasp is held when the least use is < 1.

    Parameters
    ----------
    theta : array_like, shape [n, 3]
        Contact angles, rad.
    total : float
        Total normal force, N (default 3 x 5 N, the equal-force squeeze).
    mu : float
        Friction coefficient.
    min_force : float
        Least normal force of a finger in contact, N (docs/design.md ``min_contact_force``).

    Returns
    -------
    dict
        ``P`` [n, 3] and ``Q`` [n, 3] (N; NaN where not held), ``friction_use`` [n] (least
        max_i |Q_i|/(mu P_i); inf where no equilibrium within the friction cone exists) and
        ``held`` [n] bool.

    """
    t = np.asarray(theta, dtype=float).reshape(-1, 3)
    n = t.shape[0]
    R, _ = great_circle_contacts(t)
    x, z = R[..., :, 0], R[..., :, 2]                    # [n, 3, 3]
    A = np.zeros((n, 4, 6))
    A[:, 0, :3], A[:, 0, 3:] = z[..., 0], x[..., 0]
    A[:, 1, :3], A[:, 1, 3:] = z[..., 2], x[..., 2]
    A[:, 2, 3:] = 1.0
    A[:, 3, :3] = 1.0
    b = np.zeros((n, 4))
    b[:, 3] = total
    v0 = np.einsum('nij,nj->ni', np.linalg.pinv(A), b)
    _, _, vt = np.linalg.svd(A)
    N = np.swapaxes(vt[:, 4:, :], -1, -2)                # [n, 6, 2] null space
    eye = np.eye(6)
    sel_P, sel_Q = eye[:3], eye[3:]
    bound = np.concatenate([np.zeros(6), np.full(3, -min_force)])

    def feasible(use: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # friction |Q_i| <= use mu P_i and P_i >= 0 as half-planes in the null-space coordinates
        u = (use * mu)[:, None, None]
        rows = np.concatenate([sel_Q - u * sel_P, -sel_Q - u * sel_P,
                               np.broadcast_to(-sel_P, (n, 3, 6))], axis=1)
        verts, ok = _vertices(np.einsum('nkj,njm->nkm', rows, N),
                              bound - np.einsum('nkj,nj->nk', rows, v0))
        count = ok.sum(axis=1)
        mean = (verts * ok[..., None]).sum(axis=1) / np.maximum(count, 1)[:, None]
        return count > 0, np.where(count[:, None] > 0, mean, np.nan)

    held, best = feasible(np.ones(n))
    lo = np.zeros(n)
    hi = np.ones(n)
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        ok, point = feasible(mid)
        ok &= held
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
        best = np.where(ok[:, None], point, best)
    forces = v0 + np.einsum('nij,nj->ni', N, best)
    P, Q = forces[:, :3], forces[:, 3:]
    ratio = np.abs(Q) / (mu * np.where(held[:, None], P, 1.0))
    use = np.where(held, np.max(ratio, axis=1), np.inf)
    held = held & (use < 1.0) & np.all(P >= min_force * (1.0 - 1e-6), axis=1)
    P = np.where(held[:, None], P, np.nan)
    Q = np.where(held[:, None], Q, np.nan)
    return {'P': P, 'Q': Q, 'friction_use': np.where(held, use, np.inf), 'held': held}


def evaluate(theta, *, model: str = 'soft_finger', forces: dict | None = None) -> dict:
    """
    Compute the indices of great-circle grasps: area [28], raw and scaled lambda_min.

    The grasp stiffness follows paper eq. (19-20) and (60).

    Parameters
    ----------
    theta : array_like, shape [..., 3]
        Contact angles, rad.
    model : {'soft_finger', 'paper'}
        Contact stiffness model (``paper`` = eq. 20 literally, one tangent axis).
    forces : dict, optional
        ``P`` and ``Q`` arrays [..., 3] from :func:`equilibrium_forces` (Mindlin partial slip
        applied to kt); default equal normal forces of :data:`CONTACT_FORCE` with Q = 0.

    Returns
    -------
    dict of ndarray, shape [...]
        ``area`` (m^2), ``raw`` (SI) and ``scaled`` (N/m) lambda_min, ``raw_max`` and
        ``scaled_max`` (largest eigenvalues).

    """
    t = np.asarray(theta, dtype=float)
    pair = ContactPair.of('rubber', 'aluminium')
    if forces is None:
        c = contact_coefficients(np.full(t.shape, CONTACT_FORCE), OBJECT_RADIUS, pair)
    else:
        P = np.asarray(forces['P'], dtype=float).reshape(t.shape)
        Q = np.abs(np.asarray(forces['Q'], dtype=float).reshape(t.shape))
        c = contact_coefficients(P, OBJECT_RADIUS, pair, Q=Q, mu=FRICTION, partial_slip=True)
    K = assemble(t, c['kn'], c['kt'], c['ktau'], model)
    raw, scaled = spectra(K)
    _, p = great_circle_contacts(t)
    area = np.array([grasp_area(q) for q in p.reshape(-1, 3, 3)]).reshape(t.shape[:-1])
    return {'area': area, 'raw': raw[..., 0], 'scaled': scaled[..., 0],
            'raw_max': raw[..., -1], 'scaled_max': scaled[..., -1]}


def correlations(area, index, index_max) -> dict:
    """
    Rank agreement of the area [28] and a stiffness index within one group (Fig. 14).

    The first entry is the symmetric grasp. Both indices are normalised by its value. If every
    lambda_min is 0 to round-off (``|lambda_min| <= PD_RTOL lambda_max``, e.g. the literal
    eq. 20) the index carries no ranking: correlations and ``symmetric_max_index`` are ``None``.
    """
    area = np.asarray(area, dtype=float)
    index = np.asarray(index, dtype=float)
    singular = bool(np.all(np.abs(index) <= PD_RTOL * np.asarray(index_max, dtype=float)))
    out = {'n': int(area.size),
           'symmetric_max_area': bool(area[0] >= np.max(area)),
           'area_normalised': area / area[0]}
    if singular or area.size < 3:
        out.update(spearman=None, kendall=None, symmetric_max_index=None,
                   index_normalised=[None] * int(area.size),
                   undefined='lambda_min == 0 for every configuration (singular K)'
                   if singular else 'fewer than 3 configurations')
        return out
    out['spearman'] = float(stats.spearmanr(area, index)[0])
    out['kendall'] = float(stats.kendalltau(area, index)[0])
    out['symmetric_max_index'] = bool(index[0] >= np.max(index))
    out['index_normalised'] = index / index[0]
    return out


def _variant(theta, keep, values: dict, index: str, angles: bool = False) -> dict:
    """Per-group correlations of one variant (configurations where ``keep``)."""
    groups = []
    for g in range(theta.shape[0]):
        mask = keep[g]
        entry = correlations(values['area'][g][mask], values[index][g][mask],
                             values[index + '_max'][g][mask])
        raw = correlations(values['area'][g][mask], values['raw'][g][mask],
                           values['raw_max'][g][mask])
        entry['raw'] = {k: raw[k] for k in ('spearman', 'kendall', 'symmetric_max_index')}
        entry['excluded'] = int(np.count_nonzero(~mask))
        entry['configuration'] = np.nonzero(mask)[0] + 1
        if angles:
            entry['angles_deg'] = np.degrees(theta[g][mask])
        groups.append(entry)
    return _collect(groups, index)


def _collect(groups: list[dict], index: str) -> dict:
    """Group list plus the across-group extremes."""
    rho = [g['spearman'] for g in groups]
    tau = [g['kendall'] for g in groups]
    defined = all(r is not None for r in rho + tau)
    return {
        'index': index,
        'groups': groups,
        'spearman_min': min(rho) if defined else None,
        'kendall_min': min(tau) if defined else None,
        'all_symmetric_max_area': all(g['symmetric_max_area'] for g in groups),
        'all_symmetric_max_index': all(g['symmetric_max_index'] for g in groups)
        if all(g['symmetric_max_index'] is not None for g in groups) else None,
        'excluded': sum(g['excluded'] for g in groups),
    }


def compute(seed: int = 0, variants=VARIANTS) -> dict:
    """
    Case B (paper Fig. 13-14) for every requested variant.

    Returns ``{'theta': [6, 31, 3], variant: summary}`` plus the raw per-configuration values
    used by the plots under ``'_values'``.
    """
    theta = draw_configurations(seed)
    everything = np.ones(theta.shape[:-1], dtype=bool)
    out = {'theta': theta, '_values': {}}
    equal = evaluate(theta)
    overlap = fingertips_overlap(theta)
    if any(v.startswith('equilibrium') for v in variants):
        eq = equilibrium_forces(theta.reshape(-1, 3))
        held = eq['held'].reshape(theta.shape[:-1])
        P = np.where(held[..., None], eq['P'].reshape(theta.shape), CONTACT_FORCE)
        Q = np.where(held[..., None], eq['Q'].reshape(theta.shape), 0.0)
        balanced = evaluate(theta, forces={'P': P, 'Q': Q})
        out['_forces'] = {'P': P, 'Q': Q, 'held': held,
                          'friction_use': eq['friction_use'].reshape(theta.shape[:-1])}
    for variant in variants:
        if variant == 'equal_forces':
            values, keep = equal, everything
        elif variant == 'no_overlap':
            values, keep = equal, ~overlap
        elif variant == 'equilibrium':
            values, keep = balanced, held
        elif variant == 'equilibrium_no_overlap':
            values, keep = balanced, held & ~overlap
        elif variant == 'paper_model':
            values, keep = evaluate(theta, model='paper'), everything
        else:
            raise ValueError(f'unknown Case B variant {variant!r}')
        index = 'raw' if variant == 'paper_model' else 'scaled'
        out[variant] = _variant(theta, keep, values, index, angles=variant == 'equal_forces')
        out['_values'][variant] = (values, keep)
    return out


def summarise(result: dict, seed: int) -> dict:
    """
    Summarise Case B as JSON-able values (docs/design.md §6 key ``case_b``).

    The default variant (equal forces, soft finger, scaled index) sits at the top level, so the
    DESIGN keys are ``case_b.groups[i].spearman`` etc.; the others are nested by name.
    """
    top = dict(result['equal_forces'])
    top.update({
        'figures': list(FIGURES),
        'seed': seed,
        'setup': {
            'fingertip': 'rubber', 'object': 'aluminium', 'R1_mm': FINGERTIP_RADIUS * 1e3,
            'R2_mm': OBJECT_RADIUS * 1e3, 'd_mm': CONTACT_DISTANCE * 1e3,
            'L_mm': CHARACTERISTIC_LENGTH * 1e3, 'contact_force_N': CONTACT_FORCE,
            'groups': GROUPS, 'configurations_per_group': RANDOM_PER_GROUP + 1,
            'model': 'soft_finger', 'normal_stiffness': 'tangent',
            'index': 'scaled lambda_min(S K S)', 'friction_coefficient': FRICTION,
            'normalisation': 'each index divided by the symmetric grasp value (paper Fig. 14)',
        },
        'variant': 'equal_forces',
    })
    for name in VARIANTS[1:]:
        if name in result:
            top[name] = dict(result[name], variant=name)
    if '_forces' in result and 'equilibrium' in top:
        use = result['_forces']['friction_use']
        held = result['_forces']['held']
        top['equilibrium'].update({
            'held': int(held.sum()),
            'not_held': int((~held).sum()),
            'symmetric_friction_use': float(use[0, 0]),
            'random_held_without_friction': int(np.count_nonzero(use[:, 1:] < 1e-9)),
            'random_held': int(held[:, 1:].sum()),
            'random_total': int(held[:, 1:].size),
            'total_normal_force_N': 3.0 * CONTACT_FORCE,
            'min_contact_force_N': MIN_CONTACT_FORCE,
            'force_rule': 'zero external wrench, sum of normal forces 15 N, every finger >= '
                          '0.2 N, least max |Q|/(mu P); configurations with friction use >= 1 '
                          'cannot be held and are excluded; kt with Mindlin partial slip',
        })
    for name in ('no_overlap', 'equilibrium_no_overlap'):
        if name in top:
            top[name]['rule'] = ('fingertip centres at d + R1 = 50 mm closer than 2 R1 = 20 mm '
                                 'overlap; such configurations are excluded')
    return top


def plot_configurations(result: dict, out_dir: Path) -> str:
    """
    Fig. 13 analogue: the symmetric grasp (grey) and a small-area comparison grasp (blue).

    The comparison is the smallest-area configuration of group 1 whose fingertips do not overlap.
    """
    plt = pyplot()
    values, _ = result['_values']['equal_forces']
    theta = result['theta']
    area = np.where(fingertips_overlap(theta[0]), np.inf, values['area'][0])
    k = int(np.argmin(area[1:])) + 1
    fig, ax = plt.subplots(figsize=(4.6, 4.6))
    ring = np.linspace(0.0, 2.0 * np.pi, 200)
    d = CONTACT_DISTANCE * 1e3
    ax.plot(d * np.cos(ring), d * np.sin(ring), color='k', linewidth=1.0)
    for angles, colour, label in ((theta[0, 0], '0.6', 'symmetric (configuration 1)'),
                                  (theta[0, k], 'lightskyblue', f'configuration {k + 1}')):
        _, p = great_circle_contacts(angles)
        ax.fill(p[:, 0] * 1e3, p[:, 2] * 1e3, color=colour, alpha=0.7, label=label)
        for q in p:
            tip = q * (1.0 + FINGERTIP_RADIUS / CONTACT_DISTANCE) * 1e3
            ax.add_patch(plt.Circle((tip[0], tip[2]), FINGERTIP_RADIUS * 1e3, color=colour,
                                    alpha=0.9, fill=False, linewidth=1.5))
    ax.set_aspect('equal')
    ax.set_xlim(-65, 65)
    ax.set_ylim(-65, 65)
    ax.set_xlabel('x [mm]')
    ax.set_ylabel('z [mm]')
    ax.legend(fontsize=7, loc='lower left')
    ax.set_title('Fig. 13 reproduced: grasps on the great circle', fontsize=9)
    fig.tight_layout()
    return save_figure(fig, out_dir, FIGURES[0])


def plot_groups(summary: dict, out_dir: Path) -> str:
    """Fig. 14 analogue: normalised area and normalised lambda_min per configuration, 6 groups."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 3, figsize=(14, 6.4), sharey=True)
    for ax, (g, group) in zip(axes.flat, enumerate(summary['groups'])):
        n = np.arange(1, group['n'] + 1)
        ax.plot(n, group['area_normalised'], 's-', color='tab:gray', markersize=3.5,
                linewidth=0.8, label='grasp area [28]')
        ax.plot(n, group['index_normalised'], 'o-', color='tab:red', markersize=3.5,
                linewidth=0.8, label='$\\lambda_{min}(SKS)$, soft finger')
        ax.set_title(f'group {g + 1}: Spearman {group["spearman"]:.3f}, '
                     f'Kendall {group["kendall"]:.3f}', fontsize=9)
        ax.set_xlabel('configuration')
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel('normalised to the symmetric grasp')
    axes[1, 0].set_ylabel('normalised to the symmetric grasp')
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f'Fig. 14 reproduced: 6 groups of 31 grasps (seed {summary["seed"]}), equal '
                 'contact forces 5 N, configuration 1 = symmetric', fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out_dir, FIGURES[1])


def plot_variants(result: dict, summary: dict, out_dir: Path) -> str:
    """
    Plot area against lambda_min, all groups pooled, one panel per variant.

    The variants are equal forces, equilibrium and no overlap (Fig. 14 as a scatter;
    docs/contact_mechanics.md §6 item 12).
    """
    plt = pyplot()
    names = [v for v in ('equal_forces', 'equilibrium', 'no_overlap', 'equilibrium_no_overlap')
             if v in result['_values']]
    fig, axes = plt.subplots(1, len(names), figsize=(3.7 * len(names), 3.7), sharey=True)
    for ax, name in zip(np.atleast_1d(axes), names):
        values, keep = result['_values'][name]
        area = values['area'] / values['area'][:, :1]
        index = values['scaled'] / values['scaled'][:, :1]
        ax.plot(area[~keep], index[~keep], 'x', color='0.75', markersize=4, label='excluded')
        ax.plot(area[keep], index[keep], 'o', color='tab:red', markersize=3, alpha=0.7,
                label='kept')
        ax.plot([1.0], [1.0], '*', color='k', markersize=10, label='symmetric')
        entry = summary if name == 'equal_forces' else summary[name]
        ax.set_title(f'{name.replace("_", " ")}\nSpearman >= {entry["spearman_min"]:.3f}',
                     fontsize=9)
        ax.set_xlabel('area / symmetric area')
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel('$\\lambda_{min}(SKS)$ / symmetric')
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out_dir, FIGURES[2])


def run(out_dir: Path | None = None, seed: int = 0) -> dict:
    """Reproduce Case B (paper section V, Fig. 13-14); plots into ``out_dir`` if given."""
    result = compute(seed)
    summary = summarise(result, seed)
    if out_dir is not None:
        plot_configurations(result, Path(out_dir))
        plot_groups(summary, Path(out_dir))
        plot_variants(result, summary, Path(out_dir))
    return summary
