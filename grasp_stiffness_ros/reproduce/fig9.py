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
Paper section IV, Fig. 9: contact stiffness coefficients against the normal force.

A rubber fingertip (Table I, R1 = 10 mm) touches rubber, polyethylene and aluminium objects of
signed radius ratio R2/R1 in {-4, -2, +2, +4, inf} (Table I allows R2 in [-inf, -20] U [20, inf]
mm). For P in [0, 10] N the normal stiffness is shown both as the paper's eq. (39), which is the
secant P/delta, and as the tangent dP/d delta = 2 a E* (1.5 x larger, docs/contact_mechanics.md
§1.3); kt is Mindlin's full-stick value (eq. 48) and ktau Lubkin's (eq. 59). The summary carries
the check values of docs/contact_mechanics.md §1.7 and the finding that ktau = 4 (G*/E*) P Rc does
not depend on the object's modulus.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .common import (
    ContactPair, FINGERTIP_RADIUS, printed_tolerance, pyplot, radius_label, save_figure)
from ..core import contact_stiffness as cs

MATERIALS = ('rubber', 'polyethylene', 'aluminium')
#: Signed radius ratios R2 / R1 (paper Fig. 8-9; inf = flat object).
RATIOS = (-4.0, -2.0, 2.0, 4.0, math.inf)
#: Normal force grid, N (paper Fig. 9: 0-10 N).
FORCES = np.linspace(0.0, 10.0, 201)
COEFFICIENTS = ('kn_secant', 'kn_tangent', 'kt0', 'ktau0')
FIGURE = 'fig9.png'

#: docs/contact_mechanics.md §1.7, as printed: (object, R2 in mm, P in N, {quantity: value}).
CHECK_TABLE = (
    ('aluminium', 40.0, 1.0, {'Rc_mm': '8.000', 'a_mm': '1.216', 'a_over_R1': '0.122',
                              'delta_mm': '0.185', 'kn_secant': '5406', 'kn_tangent': '8109',
                              'kt0': '5385', 'ktau0': '0.00797'}),
    ('aluminium', 40.0, 10.0, {'Rc_mm': '8.000', 'a_mm': '2.621', 'a_over_R1': '0.262',
                               'delta_mm': '0.859', 'kn_secant': '11647', 'kn_tangent': '17471',
                               'kt0': '11601', 'ktau0': '0.0797'}),
    ('aluminium', math.inf, 1.0, {'Rc_mm': '10.00', 'a_mm': '1.310', 'a_over_R1': '0.131',
                                  'delta_mm': '0.172', 'kn_secant': '5824',
                                  'kn_tangent': '8736', 'kt0': '5800', 'ktau0': '0.00996'}),
    ('aluminium', -40.0, 1.0, {'Rc_mm': '13.33', 'a_mm': '1.442', 'a_over_R1': '0.144',
                               'delta_mm': '0.156', 'kn_secant': '6410', 'kn_tangent': '9615',
                               'kt0': '6384', 'ktau0': '0.01328'}),
    ('aluminium', -20.0, 10.0, {'Rc_mm': '20.00', 'a_mm': '3.557', 'a_over_R1': '0.356',
                                'delta_mm': '0.633', 'kn_secant': '15808',
                                'kn_tangent': '23712', 'kt0': '15745', 'ktau0': '0.1992'}),
    ('rubber', 40.0, 1.0, {'Rc_mm': '8.000', 'a_mm': '1.533', 'a_over_R1': '0.153',
                           'delta_mm': '0.294', 'kn_secant': '3406', 'kn_tangent': '5109',
                           'kt0': '3392', 'ktau0': '0.00797'}),
    ('polyethylene', 40.0, 1.0, {'Rc_mm': '8.000', 'a_mm': '1.217', 'a_over_R1': '0.122',
                                 'delta_mm': '0.185', 'kn_secant': '5397',
                                 'kn_tangent': '8096', 'kt0': '5377', 'ktau0': '0.00797'}),
)
#: docs/contact_mechanics.md §1.5 and 1.7: E* in MPa and ktau0 at 1 N, Rc = 8 mm.
CHECK_MODULI = {'aluminium': '3.333', 'polyethylene': '3.325', 'rubber': '1.667'}
CHECK_KTAU_1N = {'rubber': '0.007968', 'polyethylene': '0.007971', 'aluminium': '0.007968'}


def _check(name: str, computed: float, printed: str, **where) -> dict:
    """One check of a printed value: ok when ``computed`` rounds to it."""
    expected = float(printed)
    tol = printed_tolerance(printed)
    return dict(where, quantity=name, expected=expected, computed=computed, tolerance=tol,
                ok=bool(abs(computed - expected) <= tol))


def coefficients(obj: str, R2: float, forces=FORCES, *, R1: float = FINGERTIP_RADIUS) -> dict:
    """
    Compute the Fig. 9 curves of one object against the normal force P.

    The curves are a (eq. 37), kn secant (eq. 39) and tangent, kt0 (eq. 48) and ktau0 (eq. 59).

    Parameters
    ----------
    obj : str
        Object material (Table I name).
    R2 : float
        Signed object radius, m.
    forces : array_like, shape [n]
        Normal forces, N.
    R1 : float
        Fingertip radius, m (rubber tip).

    Returns
    -------
    dict of ndarray, shape [n]
        ``Rc``, ``a``, ``delta``, ``kn_secant``, ``kn_tangent`` (N/m), ``kt0`` (N/m), ``ktau0``
        (N m/rad).

    """
    pair = ContactPair.of('rubber', obj)
    P = np.asarray(forces, dtype=float)
    Rc = cs.relative_radius(R1, R2)
    a = cs.contact_radius(P, Rc, pair.estar)
    return {
        'Rc': np.full(P.shape, Rc),
        'a': a,
        'delta': cs.normal_approach(P, Rc, pair.estar),
        'kn_secant': cs.normal_stiffness(P, Rc, pair.estar, kind='secant'),
        'kn_tangent': cs.normal_stiffness(P, Rc, pair.estar, kind='tangent'),
        'kt0': cs.tangential_stiffness(a, pair.compliance, partial_slip=False),
        'ktau0': cs.torsional_stiffness(a, pair.gstar, partial_slip=False),
    }


def compute(forces=FORCES) -> dict:
    """All Fig. 9 curves: ``{material: {ratio label: coefficients}}`` (paper Fig. 9)."""
    return {obj: {_ratio_label(r): coefficients(obj, r * FINGERTIP_RADIUS, forces)
                  for r in RATIOS} for obj in MATERIALS}


def _ratio_label(ratio: float) -> str:
    return 'inf' if math.isinf(ratio) else f'{ratio:+.0f}'


def check_values() -> list[dict]:
    """Recompute the printed table of docs/contact_mechanics.md §1.7 (Fig. 9 analogue)."""
    rows = []
    for obj, R2_mm, P, printed in CHECK_TABLE:
        c = coefficients(obj, R2_mm * 1e-3, np.array([P]))
        got = {
            'Rc_mm': float(c['Rc'][0]) * 1e3,
            'a_mm': float(c['a'][0]) * 1e3,
            'a_over_R1': float(c['a'][0]) / FINGERTIP_RADIUS,
            'delta_mm': float(c['delta'][0]) * 1e3,
            'kn_secant': float(c['kn_secant'][0]),
            'kn_tangent': float(c['kn_tangent'][0]),
            'kt0': float(c['kt0'][0]),
            'ktau0': float(c['ktau0'][0]),
        }
        where = {'object': obj, 'R2_mm': radius_label(R2_mm * 1e-3), 'P_N': P}
        rows.extend(_check(name, got[name], text, **where) for name, text in printed.items())
    for obj, text in CHECK_MODULI.items():
        pair = ContactPair.of('rubber', obj)
        rows.append(_check('Estar_MPa', pair.estar * 1e-6, text, object=obj))
    for obj, text in CHECK_KTAU_1N.items():
        ktau = float(coefficients(obj, 0.040, np.array([1.0]))['ktau0'][0])
        rows.append(_check('ktau0', ktau, text, object=obj, R2_mm='+40', P_N=1.0))
    return rows


def torsion_finding(curves: dict, forces=FORCES) -> dict:
    """
    ktau0 = (16/3) G* a^3 = 4 (G*/E*) P Rc (eq. 59 with eq. 37): independent of the modulus level.

    Returns the largest relative spread of ktau0 across the three object materials (same P and
    R2), the largest deviation from ``4 (G*/E*) P Rc`` and the ratio G*/E* of each pair.
    """
    P = np.asarray(forces, dtype=float)
    loaded = P > 0.0
    spread = 0.0
    law = 0.0
    for label in curves[MATERIALS[0]]:
        stack = np.array([curves[obj][label]['ktau0'][loaded] for obj in MATERIALS])
        spread = max(spread, float(np.max((stack.max(0) - stack.min(0)) / stack.mean(0))))
        for obj in MATERIALS:
            pair = ContactPair.of('rubber', obj)
            c = curves[obj][label]
            expect = 4.0 * pair.gstar / pair.estar * P[loaded] * c['Rc'][loaded]
            law = max(law, float(np.max(np.abs(c['ktau0'][loaded] / expect - 1.0))))
    ratios = {}
    for obj in MATERIALS:
        pair = ContactPair.of('rubber', obj)
        ratios[obj] = pair.gstar / pair.estar
    return {
        'max_relative_spread_across_materials': spread,
        'max_relative_error_vs_4_Gstar_over_Estar_P_Rc': law,
        'Gstar_over_Estar': ratios,
        'statement': 'ktau0 = 4 (G*/E*) P Rc: linear in P and Rc, independent of the object '
                     "modulus (contradicts the paper's section IV claim that all three "
                     'coefficients grow with E and G)',
    }


def _strictly_increasing(values: np.ndarray) -> bool:
    return bool(np.all(np.diff(values) > 0.0))


def paper_claims(curves: dict, forces=FORCES) -> dict:
    """Test the qualitative statements of paper section IV on the Fig. 9 curves."""
    loaded = np.asarray(forces) > 0.0
    labels = [_ratio_label(r) for r in RATIOS]
    negative = [lab for lab, r in zip(labels, RATIOS) if r < 0.0]
    positive = [lab for lab, r in zip(labels, RATIOS) if 0.0 < r < math.inf]
    grow = all(_strictly_increasing(curves[m][lab][k][loaded])
               for m in MATERIALS for lab in labels for k in COEFFICIENTS)
    concave = {}
    modulus = {}
    for k in COEFFICIENTS:
        concave[k] = all(
            bool(np.all(np.min([curves[m][lab][k][loaded] for lab in negative], axis=0)
                        > np.max([curves[m][lab][k][loaded] for lab in positive], axis=0)))
            for m in MATERIALS)
        modulus[k] = all(
            bool(np.all((curves['rubber'][lab][k][loaded] < curves['polyethylene'][lab][k][loaded])
                        & (curves['polyethylene'][lab][k][loaded]
                           < curves['aluminium'][lab][k][loaded])))
            for lab in labels)
    pe_al = max(float(np.max(np.abs(curves['polyethylene'][lab]['kn_tangent'][loaded]
                                    / curves['aluminium'][lab]['kn_tangent'][loaded] - 1.0)))
                for lab in labels)
    linear = 0.0
    for m in MATERIALS:
        for lab in labels:
            per_newton = curves[m][lab]['ktau0'][loaded] / np.asarray(forces)[loaded]
            linear = max(linear, float(np.max(np.abs(per_newton / per_newton[-1] - 1.0))))
    return {
        'all_coefficients_increase_with_force': grow,
        'concave_stiffer_than_convex': concave,
        'increase_with_object_modulus': modulus,
        'polyethylene_vs_aluminium_kn_max_relative_difference': pe_al,
        'ktau_linear_in_force': linear < 1e-9,
        'ktau_over_P_max_relative_deviation': linear,
    }


def plot(curves: dict, out_dir: Path, forces=FORCES) -> str:
    """
    Draw the Fig. 9 analogue in four panels.

    The panels: kn secant (eq. 39), kn tangent, kt0 (eq. 48) and ktau0 (eq. 59).
    """
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.4))
    colours = dict(zip([_ratio_label(r) for r in RATIOS],
                       ('tab:purple', 'tab:red', 'tab:blue', 'tab:cyan', 'tab:gray')))
    styles = {'rubber': ':', 'polyethylene': '--', 'aluminium': '-'}
    titles = {
        'kn_secant': ('$k_n$ secant $P/\\delta$ (paper eq. 39)', 'N/m'),
        'kn_tangent': ('$k_n$ tangent $dP/d\\delta = 2aE^*$', 'N/m'),
        'kt0': ('$k_t$ Mindlin, full stick (eq. 48)', 'N/m'),
        'ktau0': ('$k_\\tau$ Lubkin, no slip (eq. 59)', 'N m/rad'),
    }
    top = max(float(np.max(curves[m][lab][k])) for m in MATERIALS for lab in curves[m]
              for k in ('kn_secant', 'kn_tangent', 'kt0'))
    for ax, k in zip(axes, COEFFICIENTS):
        for m in MATERIALS:
            for lab, c in curves[m].items():
                ax.plot(forces, c[k], color=colours[lab], linestyle=styles[m], linewidth=1.3)
        title, unit = titles[k]
        ax.set_title(title, fontsize=10)
        ax.set_xlabel('normal force P [N]')
        ax.set_ylabel(f'[{unit}]')
        ax.grid(alpha=0.3)
        if k != 'ktau0':
            ax.set_ylim(0.0, 1.05 * top)
    for lab, colour in colours.items():
        axes[0].plot([], [], color=colour, label=f'$R_2/R_1$ = {lab}')
    for m, style in styles.items():
        axes[3].plot([], [], color='k', linestyle=style, label=m)
    axes[0].legend(fontsize=8, loc='lower right')
    axes[3].legend(fontsize=8, loc='upper left', title='object', title_fontsize=8)
    fig.suptitle('Fig. 9 reproduced: rubber fingertip $R_1$ = 10 mm on Table I objects '
                 '(PE and aluminium curves nearly coincide; $k_\\tau$ identical for all three)',
                 fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out_dir, FIGURE)


def summarise(curves: dict, forces=FORCES) -> dict:
    """Summarise Fig. 9 as JSON-able values: endpoints, check values, findings."""
    P = np.asarray(forces, dtype=float)
    at_max = {}
    for m in MATERIALS:
        at_max[m] = {}
        for ratio in RATIOS:
            lab = _ratio_label(ratio)
            c = curves[m][lab]
            R2 = ratio * FINGERTIP_RADIUS
            at_max[m][lab] = {
                'R2_mm': radius_label(R2),
                'Rc_mm': float(c['Rc'][-1]) * 1e3,
                'a_mm': float(c['a'][-1]) * 1e3,
                'hertz_validity': float(cs.hertz_validity(float(c['a'][-1]),
                                                          FINGERTIP_RADIUS, R2)),
                **{k: float(c[k][-1]) for k in COEFFICIENTS},
            }
    checks = check_values()
    ratio = np.array([curves[m][lab]['kn_tangent'][P > 0] / curves[m][lab]['kn_secant'][P > 0]
                      for m in MATERIALS for lab in curves[m]])
    return {
        'figure': FIGURE,
        'fingertip': {'material': 'rubber', 'R1_mm': FINGERTIP_RADIUS * 1e3},
        'materials': list(MATERIALS),
        'radius_ratios': [_ratio_label(r) for r in RATIOS],
        'force_N': {'min': float(P[0]), 'max': float(P[-1]), 'points': int(P.size)},
        'contact_modulus_Pa': {m: ContactPair.of('rubber', m).estar for m in MATERIALS},
        'at_max_force': at_max,
        'check_values': checks,
        'check_values_all_ok': all(row['ok'] for row in checks),
        'tangent_over_secant': {'expected': 1.5,
                                'max_abs_deviation': float(np.max(np.abs(ratio - 1.5)))},
        'ktau_independent_of_object_modulus': torsion_finding(curves, forces),
        'paper_claims': paper_claims(curves, forces),
    }


def run(out_dir: Path | None = None) -> dict:
    """Reproduce Fig. 9 (paper section IV); write ``fig9.png`` into ``out_dir`` when given."""
    curves = compute()
    summary = summarise(curves)
    if out_dir is not None:
        plot(curves, Path(out_dir))
    return summary
