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
Paper section V, Case A (Fig. 11-12): minimum eigenvalue of the symmetric grasp against force.

Three rubber fingertips (R1 = 10 mm) hold an aluminium object at ``d (sin t, 0, -cos t)``,
``t = pi/2, 7 pi/6, 11 pi/6``, ``d = 40 mm`` (eq. 60-61 decoded, docs/contact_mechanics.md §4.1),
with convex (R2 = +40 mm), flat and concave (R2 = -40 mm) local curvature; the contact force goes
from 0 to 10 N. Both contact models are evaluated: the paper's eq. (20) literally (one tangent
axis, K singular, lambda_min == 0) and the package default isotropic soft finger; the raw
lambda_min (SI, the paper's index) and the scaled lambda_min(S K S) with L = 40 mm; the tangent
normal stiffness and the paper's secant eq. (39). Every spectrum is compared with the closed
forms of docs/contact_mechanics.md §4.2-4.3.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .common import (
    assemble, CHARACTERISTIC_LENGTH, contact_coefficients, CONTACT_DISTANCE, ContactPair,
    FINGERTIP_RADIUS, great_circle_contacts, printed_tolerance, pyplot, radius_label,
    save_figure, spectra, spectrum_error, SYMMETRIC_ANGLES)
from ..core.geometric_stiffness import geometric_stiffness
from ..core.indices import invariant_pair, PD_RTOL, positive_definite, scaled_stiffness

#: Local curvatures of Fig. 11: name -> signed object radius R2 (m).
CURVATURES = (('convex', 0.040), ('flat', math.inf), ('concave', -0.040))
#: Contact force grid of Fig. 12, N.
FORCES = np.linspace(0.0, 10.0, 101)
MODELS = ('soft_finger', 'paper')
KINDS = ('tangent', 'secant')
FIGURES = ('case_a_fig11.png', 'case_a_fig12.png')
#: docs/contact_mechanics.md §4.3: eigenvalues at 5 N, convex, soft finger, tangent kn (SI).
CHECK_5N_CONVEX = ('22.16', '22.16', '44.20', '27623', '34612', '34612')
#: docs/contact_mechanics.md §4.6: scaled index at the COM and 20 mm off it, 5 N convex (N/m).
CHECK_SHIFT = ('13849', '10222')


def closed_form_spectrum(kn, kt, ktau, model: str, *, d: float = CONTACT_DISTANCE,
                         L: float | None = None) -> np.ndarray:
    """
    Closed-form spectrum of the symmetric three-finger grasp (docs/contact_mechanics.md §4.2, 4.3).

    soft finger: (3/2)(kn + kt) twice, 3 kt, 3 kt d^2, (3/2)(kt d^2 + ktau) twice;
    paper eq. (20): (3/2)(kn + kt) twice, 0, 3 kt d^2, (3/2) ktau twice. The symmetric K is
    block diagonal, so ``S K S`` divides the three rotational eigenvalues by L^2.

    Parameters
    ----------
    kn, kt, ktau : array_like, shape [n]
        Contact coefficients (N/m, N/m, N m/rad), equal for the three contacts.
    model : {'soft_finger', 'paper'}
        Contact stiffness model (``paper`` = eq. 20 literally, one tangent axis).
    d : float
        Contact distance, m.
    L : float, optional
        Characteristic length of the scaled index; None for the raw spectrum.

    Returns
    -------
    ndarray, shape [n, 6]
        Ascending eigenvalues.

    """
    kn, kt, ktau = (np.asarray(v, dtype=float) for v in (kn, kt, ktau))
    rot = 1.0 if L is None else 1.0 / (L * L)
    trans = 1.5 * (kn + kt)
    if model == 'soft_finger':
        cols = [trans, trans, 3.0 * kt, 3.0 * kt * d * d * rot,
                1.5 * (kt * d * d + ktau) * rot, 1.5 * (kt * d * d + ktau) * rot]
    elif model == 'paper':
        cols = [trans, trans, np.zeros_like(kt), 3.0 * kt * d * d * rot,
                1.5 * ktau * rot, 1.5 * ktau * rot]
    else:
        raise ValueError(f'unknown model {model!r}')
    return np.sort(np.stack(cols, axis=-1), axis=-1)


def symmetric_grasp(P, R2: float, model: str, kind: str, *,
                    pair: ContactPair | None = None) -> dict:
    """
    Grasp stiffness of the symmetric grasp at equal contact forces (paper eq. 60-61, Fig. 12).

    Parameters
    ----------
    P : array_like, shape [n]
        Contact force of each finger, N.
    R2 : float
        Signed local object radius, m.
    model : {'soft_finger', 'paper'}
        Contact stiffness model (``paper`` = eq. 20 literally, one tangent axis).
    kind : {'tangent', 'secant'}
        Normal stiffness: tangent ``2 a E*`` or the paper's eq. (39) secant.
    pair : ContactPair, optional
        Materials (default rubber on aluminium).

    Returns
    -------
    dict
        ``K`` [n, 6, 6], ``raw`` and ``scaled`` eigenvalues [n, 6], closed forms of both, the
        contact coefficients.

    """
    pair = pair or ContactPair.of('rubber', 'aluminium')
    c = contact_coefficients(P, R2, pair, kind=kind)
    kn, kt, ktau = (c[k][..., None] for k in ('kn', 'kt', 'ktau'))
    K = assemble(SYMMETRIC_ANGLES, kn, kt, ktau, model)
    raw, scaled = spectra(K)
    return {
        'K': K, 'raw': raw, 'scaled': scaled, 'coefficients': c,
        'raw_closed': closed_form_spectrum(c['kn'], c['kt'], c['ktau'], model),
        'scaled_closed': closed_form_spectrum(c['kn'], c['kt'], c['ktau'], model,
                                              L=CHARACTERISTIC_LENGTH),
    }


def compute(forces=FORCES) -> dict:
    """Fig. 12 data: ``{curvature: {model: {kind: symmetric_grasp(...)}}}``."""
    return {name: {model: {kind: symmetric_grasp(forces, R2, model, kind) for kind in KINDS}
                   for model in MODELS}
            for name, R2 in CURVATURES}


def describe_mode(vector) -> str:
    """Name an eigenvector of K: translation or rotation, along y (plane normal) or in-plane."""
    v = np.asarray(vector, dtype=float)
    t, r = v[:3], v[3:]
    part, word = (t, 'translation along') if np.linalg.norm(t) >= np.linalg.norm(r) else (
        r, 'rotation about')
    axis = 'y (normal of the grasp plane)' if abs(part[1]) >= np.linalg.norm(part) * 0.99 \
        else 'an in-plane axis'
    return f'{word} {axis}'


def _ordered(data: dict, model: str, kind: str, index: str, loaded) -> bool:
    """Concave > flat > convex at every loaded force (Fig. 12 ordering)."""
    cc, fl, cv = (data[name][model][kind][index][loaded, 0]
                  for name in ('concave', 'flat', 'convex'))
    return bool(np.all(cc > fl) and np.all(fl > cv))


def _growing(data: dict, model: str, kind: str, index: str) -> bool:
    """lambda_min strictly increasing with the contact force for every curvature."""
    return all(bool(np.all(np.diff(data[name][model][kind][index][:, 0]) > 0.0))
               for name, _ in CURVATURES)


def reference_shift(P: float = 5.0, shift: float = 0.020) -> dict:
    """
    Reference-point dependence of the index (docs/contact_mechanics.md §4.6, pitfall 4).

    The soft-finger K of the convex symmetric grasp at ``P`` assembled about the object centre
    and about points ``shift`` off it (out of the grasp plane, y, and in it, x): the scaled
    lambda_min changes, the invariant pair (k_trans, k_rot) does not.
    """
    pair = ContactPair.of('rubber', 'aluminium')
    c = contact_coefficients(np.array([P]), 0.040, pair)
    coeffs = [float(c[k][0]) for k in ('kn', 'kt', 'ktau')]
    out = {'P_N': P, 'shift_mm': shift * 1e3, 'L_mm': CHARACTERISTIC_LENGTH * 1e3}
    base = None
    for label, ref in (('centre', (0.0, 0.0, 0.0)), ('y', (0.0, shift, 0.0)),
                       ('x', (shift, 0.0, 0.0))):
        K = assemble(SYMMETRIC_ANGLES, *coeffs, 'soft_finger', reference=ref)
        value = float(np.linalg.eigvalsh(scaled_stiffness(K, CHARACTERISTIC_LENGTH))[0])
        k_trans, k_rot = invariant_pair(K)
        base = value if base is None else base
        out[label] = {'scaled_lambda_min': value, 'relative_change': value / base - 1.0,
                      'k_trans': float(k_trans), 'k_rot': float(k_rot)}
    out['expected'] = {'centre': float(CHECK_SHIFT[0]), 'y': float(CHECK_SHIFT[1])}
    out['ok'] = all(abs(out[key]['scaled_lambda_min'] - float(text)) <= printed_tolerance(text)
                    for key, text in zip(('centre', 'y'), CHECK_SHIFT))
    return out


def unit_dependence(K) -> dict:
    """
    Compare the raw lambda_min and its mode in SI and in mm units.

    The raw lambda_min depends on the unit system (docs/contact_mechanics.md §4.6, pitfall 3).
    In SI (m, rad) the weakest mode of the symmetric grasp is a rotation (N m/rad); in mm the
    same K (N/mm, N, N mm/rad) = 1e-3 S K S with L = 1 mm has a translational weakest mode.
    """
    K = np.asarray(K, dtype=float)
    w, v = np.linalg.eigh(K)
    K_mm = 1e-3 * scaled_stiffness(K, 1e-3)
    w_mm, v_mm = np.linalg.eigh(K_mm)
    return {
        'si': {'lambda_min': float(w[0]), 'unit': 'N m/rad', 'mode': describe_mode(v[:, 0])},
        'mm': {'lambda_min': float(w_mm[0]), 'unit': 'N/mm', 'mode': describe_mode(v_mm[:, 0])},
    }


def with_geometric_stiffness(P: float = 10.0) -> dict:
    """
    lambda_min with the preload/curvature term of docs/contact_mechanics.md §5 added.

    ``K + sum_i P H_i`` (off by default in the package) for both models at ``P``; the literal
    eq. (20) becomes indefinite on the convex object (-3 P / (R1 + R2) out of plane, 4.2).
    """
    pair = ContactPair.of('rubber', 'aluminium')
    R, p = great_circle_contacts(SYMMETRIC_ANGLES)
    z = R[..., :, 2]
    out = {'P_N': P}
    for name, R2 in CURVATURES:
        c = contact_coefficients(np.array([P]), R2, pair)
        coeffs = [float(c[k][0]) for k in ('kn', 'kt', 'ktau')]
        Kgeo = geometric_stiffness(P, z, p, FINGERTIP_RADIUS, R2).sum(axis=0)
        out[name] = {}
        for model in MODELS:
            K = assemble(SYMMETRIC_ANGLES, *coeffs, model) + Kgeo
            raw, scaled = spectra(K)
            _, vec = np.linalg.eigh(K)
            out[name][model] = {'raw_lambda_min': float(raw[0]),
                                'scaled_lambda_min': float(scaled[0]),
                                'weakest_mode': describe_mode(vec[:, 0])}
    return out


def euler_eq18_check() -> dict:
    """
    Rebuild the symmetric grasp's contact frames from the paper's eq. (18) Euler angles.

    Eq. (18) literally: ``psi = acos(n_z)``, ``phi = atan(n_y / n_x)``,
    ``gamma = acos(-t_z / sqrt(1 - n_z^2))`` with n = contact z and t = contact x (the tangent),
    then eq. (13) with its typo corrected, ``R = R_z(phi) R_y(psi) R_z(gamma)``. ``atan`` loses
    the quadrant (docs/contact_mechanics.md §3): the package builds R from vectors instead.

    Returns
    -------
    dict
        Per contact the angle between the rebuilt and the true normal and the rotation error of
        the rebuilt frame, degrees.

    """
    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    R, _ = great_circle_contacts(SYMMETRIC_ANGLES)
    rows = []
    for Ri in R:
        n, t = Ri[:, 2], Ri[:, 0]
        psi = math.acos(float(n[2]))
        phi = math.atan(float(n[1]) / float(n[0]))
        gamma = math.acos(max(-1.0, min(1.0, float(-t[2]) / math.sqrt(1.0 - float(n[2]) ** 2))))
        rebuilt = rz(phi) @ ry(psi) @ rz(gamma)
        cos_n = float(np.clip(rebuilt[:, 2] @ n, -1.0, 1.0))
        cos_r = float(np.clip((np.trace(rebuilt.T @ Ri) - 1.0) / 2.0, -1.0, 1.0))
        rows.append({'normal_error_deg': math.degrees(math.acos(cos_n)),
                     'frame_error_deg': math.degrees(math.acos(cos_r))})
    return {'contacts': rows,
            'wrong_frames': sum(1 for r in rows if r['frame_error_deg'] > 1e-6)}


def summarise(data: dict, forces=FORCES) -> dict:
    """Summarise Case A as JSON-able values (docs/design.md §6 key ``case_a``)."""
    P = np.asarray(forces, dtype=float)
    loaded = P > 0.0
    i5 = int(np.argmin(np.abs(P - 5.0)))
    curv = {}
    for name, R2 in CURVATURES:
        entry = {'R2_mm': radius_label(R2)}
        for model in MODELS:
            entry[model] = {}
            for kind in KINDS:
                r = data[name][model][kind]
                _, vec = np.linalg.eigh(r['K'][i5])
                entry[model][kind] = {
                    'raw_lambda_min': r['raw'][:, 0],
                    'scaled_lambda_min': r['scaled'][:, 0],
                    'raw_at_max_force': float(r['raw'][-1, 0]),
                    'scaled_at_max_force': float(r['scaled'][-1, 0]),
                    'raw_at_5N': float(r['raw'][i5, 0]),
                    'scaled_at_5N': float(r['scaled'][i5, 0]),
                    'eigenvalues_raw_at_5N': r['raw'][i5],
                    'eigenvalues_scaled_at_5N': r['scaled'][i5],
                    'weakest_mode_at_5N': describe_mode(vec[:, 0]),
                }
        c = data[name]['soft_finger']['tangent']['coefficients']
        entry['Rc_mm'] = float(c['Rc'][-1]) * 1e3
        entry['a_over_R1_at_max_force'] = float(c['a'][-1]) / FINGERTIP_RADIUS
        curv[name] = entry
    ordering = {m: {k: {ix: _ordered(data, m, k, ix, loaded) for ix in ('raw', 'scaled')}
                    for k in KINDS} for m in MODELS}
    growth = {m: {k: {ix: _growing(data, m, k, ix) for ix in ('raw', 'scaled')}
                  for k in KINDS} for m in MODELS}
    errors = {m: {ix: max(spectrum_error(data[n][m][k][ix], data[n][m][k][ix + '_closed'])
                          for n, _ in CURVATURES for k in KINDS)
                  for ix in ('raw', 'scaled')} for m in MODELS}
    paper_abs = max(float(np.max(np.abs(data[n]['paper'][k][ix][:, 0])))
                    for n, _ in CURVATURES for k in KINDS for ix in ('raw', 'scaled'))
    paper_rel = max(float(np.max(np.abs(data[n]['paper'][k][ix][loaded, 0])
                                 / data[n]['paper'][k][ix][loaded, -1]))
                    for n, _ in CURVATURES for k in KINDS for ix in ('raw', 'scaled'))
    kn_free = max(float(np.max(np.abs(
        data[n]['soft_finger']['tangent'][ix][loaded, 0]
        / data[n]['soft_finger']['secant'][ix][loaded, 0] - 1.0)))
        for n, _ in CURVATURES for ix in ('raw', 'scaled'))
    check = data['convex']['soft_finger']['tangent']['raw'][i5]
    expected = np.array([float(v) for v in CHECK_5N_CONVEX])
    tolerance = np.array([printed_tolerance(v) for v in CHECK_5N_CONVEX])
    return {
        'figures': list(FIGURES),
        'setup': {
            'fingertip': 'rubber', 'object': 'aluminium', 'R1_mm': FINGERTIP_RADIUS * 1e3,
            'd_mm': CONTACT_DISTANCE * 1e3, 'L_mm': CHARACTERISTIC_LENGTH * 1e3,
            'angles_deg': [math.degrees(t) for t in SYMMETRIC_ANGLES],
            'reference': 'object centre', 'kt': 'Mindlin full stick (no tangential load)',
        },
        'force_N': P,
        'curvatures': curv,
        'ordering_concave_flat_convex': ordering,
        'increasing_with_force': growth,
        'closed_form_max_relative_error': errors,
        'paper_model_lambda_min_max_abs': paper_abs,
        'paper_model_lambda_min_max_rel': paper_rel,
        'paper_model_positive_definite_anywhere': any(
            bool(np.any(positive_definite(data[n]['paper'][k]['raw'])))
            for n, _ in CURVATURES for k in KINDS),
        'paper_model_singular_everywhere': paper_rel <= PD_RTOL,
        'soft_finger_lambda_min_kn_dependence_max_rel': kn_free,
        'check_5N_convex': {
            'expected': expected, 'computed': check,
            'ok': bool(np.all(np.abs(check - expected) <= tolerance))},
        'reference_shift': reference_shift(),
        'unit_dependence': unit_dependence(data['convex']['soft_finger']['tangent']['K'][i5]),
        'with_geometric_stiffness': with_geometric_stiffness(),
        'euler_eq18': euler_eq18_check(),
    }


def plot_configurations(out_dir: Path) -> str:
    """Fig. 11 analogue: the symmetric grasp with convex, flat and concave local contacts."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.9))
    R, p = great_circle_contacts(SYMMETRIC_ANGLES)
    phi = np.linspace(-0.5, 0.5, 60)
    ring = np.linspace(0.0, 2.0 * np.pi, 200)
    for ax, (name, R2) in zip(axes, CURVATURES):
        d = CONTACT_DISTANCE * 1e3
        ax.plot(d * np.cos(ring), d * np.sin(ring), color='0.8', linewidth=0.8, linestyle=':')
        for i in range(3):
            x, z = R[i, :, 0], R[i, :, 2]
            pi = p[i]
            if math.isinf(R2):
                surf = pi[None, :] + np.outer(phi * 0.04, x)
            else:
                centre = pi + R2 * z
                surf = centre[None, :] - R2 * (np.outer(np.cos(phi * 0.04 / abs(R2)), z)
                                               + np.outer(np.sin(phi * 0.04 / abs(R2)), x))
            ax.plot(surf[:, 0] * 1e3, surf[:, 2] * 1e3, color='tab:gray', linewidth=2.0)
            tip = (pi - FINGERTIP_RADIUS * z) * 1e3
            ax.add_patch(plt.Circle((tip[0], tip[2]), FINGERTIP_RADIUS * 1e3, color='tab:orange',
                                    alpha=0.6))
            ax.annotate('', xy=(pi[0] * 1e3 + 8 * z[0], pi[2] * 1e3 + 8 * z[2]),
                        xytext=(pi[0] * 1e3, pi[2] * 1e3),
                        arrowprops={'arrowstyle': '->', 'color': 'k'})
        ax.plot([0.0], [0.0], 'k+')
        ax.set_aspect('equal')
        ax.set_xlim(-65, 65)
        ax.set_ylim(-65, 65)
        ax.set_title(f'{name}: $R_2$ = {radius_label(R2)} mm', fontsize=10)
        ax.set_xlabel('x [mm]')
        ax.set_ylabel('z [mm]')
    fig.suptitle('Fig. 11 reproduced: symmetric grasp, contacts 40 mm from the centre, '
                 'rubber tips $R_1$ = 10 mm (arrows: contact z, towards the centre)', fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out_dir, FIGURES[0])


def plot_eigenvalues(data: dict, out_dir: Path, forces=FORCES) -> str:
    """Fig. 12 analogue: lambda_min against the contact force for the three curvatures."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    colours = {'convex': 'tab:blue', 'flat': 'tab:gray', 'concave': 'tab:red'}
    for name, _ in CURVATURES:
        col = colours[name]
        soft_t = data[name]['soft_finger']['tangent']
        soft_s = data[name]['soft_finger']['secant']
        axes[0].plot(forces, soft_t['raw'][:, 0], color=col, label=f'{name} (tangent $k_n$)')
        axes[0].plot(forces[::5], soft_s['raw'][::5, 0], 'o', color=col, markersize=4,
                     fillstyle='none', label=f'{name} (secant eq. 39)')
        axes[1].plot(forces, soft_t['scaled'][:, 0], color=col, label=f'{name} (tangent)')
        axes[1].plot(forces[::5], soft_s['scaled'][::5, 0], 'o', color=col, markersize=4,
                     fillstyle='none', label=f'{name} (secant)')
        paper = data[name]['paper']['tangent']
        axes[2].plot(forces, paper['raw'][:, 0], color=col, linewidth=2.0,
                     label=f'{name}: $\\lambda_{{min}}$')
        axes[2].plot(forces, paper['raw'][:, 1], color=col, linestyle='--',
                     label=f'{name}: next eigenvalue $1.5k_\\tau$')
    axes[0].set_title('soft finger (package default): raw $\\lambda_{min}(K)$, SI', fontsize=10)
    axes[0].set_ylabel('$\\lambda_{min}$ [N m/rad] (a rotation mode)')
    axes[1].set_title('soft finger: scaled $\\lambda_{min}(SKS)$, L = 40 mm', fontsize=10)
    axes[1].set_ylabel('$\\lambda_{min}$ [N/m]')
    axes[2].set_title('paper eq. (20) literally: $\\lambda_{min} \\equiv 0$ (y translation)',
                      fontsize=10)
    axes[2].set_ylabel('eigenvalue [SI]')
    for ax in axes:
        ax.set_xlabel('contact force [N]')
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle('Fig. 12 reproduced: minimum eigenvalue of the symmetric grasp against the '
                 'contact force (rubber on aluminium)', fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out_dir, FIGURES[1])


def run(out_dir: Path | None = None) -> dict:
    """Reproduce Case A (paper section V, Fig. 11-12); plots into ``out_dir`` if given."""
    data = compute()
    summary = summarise(data)
    if out_dir is not None:
        plot_configurations(Path(out_dir))
        plot_eigenvalues(data, Path(out_dir))
    return summary
